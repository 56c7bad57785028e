# Writes a BT.CPP 4.8.2 FileLogger2 log over four ticks of a small tree (behaviortreepy
# 0.1.4): python make_btcpp_log.py TREE.xml OUT.btlog. btcpp_subtree.btlog is subtree.xml's,
# btcpp_nested.btlog nested.xml's (a copy of examples/trees/groot/nested.xml).
import behaviortreepy as bt, sys, time
f = bt.BehaviorTreeFactory()
st = iter([bt.NodeStatus.RUNNING, bt.NodeStatus.SUCCESS] * 10)
f.register_simple_stateful_action("A", lambda n: next(st), lambda n: next(st), lambda n: None)
f.register_simple_condition("C", lambda n: bt.NodeStatus.FAILURE)
xml = open(sys.argv[1]).read()
t = f.create_tree_from_text(xml)
lg = bt.FileLogger(t, sys.argv[2])
for i in range(4):
    t.tick_once()
time.sleep(0.05)
lg.flush()
del lg
