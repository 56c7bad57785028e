"""Runs the scripts written by `cargo run --example btcpp_scripts` in BehaviorTree.CPP itself
(a `Script` node of the behaviortreepy bindings) and compares with ours: whether each ran,
and every blackboard entry after it as BT.CPP prints it. An entry BT.CPP created but left
empty (a `:=` whose value failed) has no value to compare and is skipped. Exits non-zero on
any difference."""
import json
import sys
from xml.sax.saxutils import quoteattr

import behaviortreepy as bt


def run(code):
    xml = ('<root BTCPP_format="4"><BehaviorTree ID="Main"><Script code=%s/></BehaviorTree>'
           '</root>' % quoteattr(code))
    tree = bt.BehaviorTreeFactory().create_tree_from_text(xml)
    try:
        ok = tree.tick_once() == bt.NodeStatus.SUCCESS
    except Exception:  # BT.CPP throws on a script that fails while it runs
        ok = False
    bb = tree.root_blackboard()
    entries = {}
    for key in bb.get_keys():
        try:
            entries[key] = bb.get_string(key)
        except Exception:
            pass
    return ok, entries


def main():
    cases = json.load(open(sys.argv[1]))["cases"]
    bad = 0
    for case in cases:
        ok, entries = run(case["code"])
        if ok != case["ok"] or entries != case["entries"]:
            bad += 1
            if bad <= 10:
                print("script differs: %s" % case["code"])
                print("  ours:   ok=%s %s %s" % (case["ok"], json.dumps(case["entries"]), case["error"] or ""))
                print("  BT.CPP: ok=%s %s" % (ok, json.dumps(entries)))
    ran = sum(1 for c in cases if c["ok"])
    print("BT.CPP scripts: %d of %d alike (%d ran, %d refused at run time by both)"
          % (len(cases) - bad, len(cases), ran, len(cases) - ran))
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
