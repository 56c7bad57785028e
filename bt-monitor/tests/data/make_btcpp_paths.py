# Writes bt-monitor/tests/data/btcpp_paths.json: the UID and full path BT.CPP 4.8.2
# (behaviortreepy 0.1.4) gives the root and every leaf of paths.xml, as its SQLite logger
# stores them in the Nodes table. Run: python make_btcpp_paths.py paths.xml btcpp_paths.json
import behaviortreepy as bt, json, sys
seen = {}
def remember(node, status):
    seen[node.uid()] = node.full_path()
    return status
f = bt.BehaviorTreeFactory()
f.register_simple_action("A", lambda n: remember(n, bt.NodeStatus.SUCCESS))
f.register_simple_condition("C", lambda n: remember(n, bt.NodeStatus.SUCCESS))
t = f.create_tree_from_text(open(sys.argv[1]).read())
t.tick_once()
seen[t.root_node().uid()] = t.root_node().full_path()
json.dump(sorted(seen.items()), open(sys.argv[2], "w"), indent=0)
