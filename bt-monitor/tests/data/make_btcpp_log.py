# Writes bt-monitor/tests/data/btcpp_subtree.btlog: BT.CPP 4.8.2's FileLogger2 over four
# ticks of a small tree (behaviortreepy 0.1.4).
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
