"""Ticks the cases written by `cargo run --example btcpp_cases` in BehaviorTree.CPP itself
(the behaviortreepy bindings) and compares, tick by tick, the root status, the order of
leaf calls (check / start / resume / halt) and the blackboard its Script and
ScriptCondition leaves write, with ours. Also loads every study-library XML file
with its node model through BT.CPP's parser. Exits non-zero on any difference."""
import json
import sys
import xml.etree.ElementTree as ET

import behaviortreepy as bt

S = {"SUCCESS": bt.NodeStatus.SUCCESS, "FAILURE": bt.NodeStatus.FAILURE, "RUNNING": bt.NodeStatus.RUNNING}


def run_case(case):
    scripts = case["scripts"]
    used = {k: 0 for k in scripts}
    calls = []

    def next_status(name):
        s = scripts[name]
        i = min(used[name], len(s) - 1)
        used[name] += 1
        return S[s[i]]

    def cond(node):
        calls.append("check " + node.name())
        return next_status(node.name())

    def start(node):
        calls.append("start " + node.name())
        return next_status(node.name())

    def running(node):
        calls.append("resume " + node.name())
        return next_status(node.name())

    def halted(node):
        calls.append("halt " + node.name())

    factory = bt.BehaviorTreeFactory()
    factory.register_simple_condition("C", cond)
    factory.register_simple_stateful_action("A", start, running, halted)
    # The entries exist before the tree is created, as ours exist before the first tick:
    # BT.CPP declares the entries that ports name ({x}) when it creates the tree.
    bb = bt.Blackboard.create()
    bb.set_int("x", 0)
    bb.set_string("y", "")
    tree = factory.create_tree_from_text(case["xml"], bb)
    bb = tree.root_blackboard()
    got = []
    for _ in case["ticks"]:
        calls.clear()
        try:
            root = tree.tick_once()
        except Exception:  # ours refuses the same tick (it ends the case)
            got.append({"error": True})
            break
        entries = {}
        for k in bb.get_keys():
            if k == "q":  # a loop's queue: BT.CPP cannot print it
                continue
            # BT.CPP declares an output port's entry (SetBlackboard's output_key) when it
            # creates the tree; until written it has no value to compare.
            try:
                entries[k] = bb.get_string(k)
            except Exception:
                pass
        got.append({"root": root.name, "calls": list(calls), "blackboard": entries})
    # BT.CPP's destructor halts the tree, and an _onHalted script that fails there (a
    # SubTree's literal x is a string) terminates the process: halt it here, where the
    # error is an exception, and keep the tree alive.
    try:
        tree.halt_tree()
    except Exception:
        pass
    KEPT.append(tree)
    return got


KEPT = []


def main():
    doc = json.load(open(sys.argv[1]))
    bad = 0
    for i, case in enumerate(doc["cases"]):
        try:
            got = run_case(case)
        except Exception as e:  # a BT.CPP exception is a difference too
            got = "exception: %s" % e
        if got != case["ticks"]:
            bad += 1
            print("case %d differs: %s" % (i, case["string_form"]))
            print("  ours:   %s" % json.dumps(case["ticks"]))
            print("  BT.CPP: %s" % json.dumps(got))
    parsed = 0
    for xml in doc["study_xml"]:
        factory = bt.BehaviorTreeFactory()
        try:
            root = ET.fromstring(xml)
            model = root.find("TreeNodesModel")
            for entry in model:
                if entry.tag == "Condition":
                    factory.register_simple_condition(entry.get("ID"), lambda n: bt.NodeStatus.FAILURE)
                else:
                    factory.register_simple_action(entry.get("ID"), lambda n: bt.NodeStatus.FAILURE)
            # Simple nodes take no ports: strip them from the leaves, keep everything else.
            ids = {e.get("ID") for e in model}
            for el in root.find("BehaviorTree").iter():
                if el.tag in ids:
                    for k in [k for k in el.attrib if k != "name"]:
                        del el.attrib[k]
            tree = factory.create_tree_from_text(ET.tostring(root, encoding="unicode"))
            tree.tick_once()
            parsed += 1
        except Exception as e:
            bad += 1
            print("BT.CPP refused a study XML file: %s" % e)
    n = len(doc["cases"])
    print("BT.CPP comparison: %d scripted trees ticked alike, %d study-library files loaded and ticked" % (n, parsed))
    print("%d passed, %d failed" % (n + len(doc["study_xml"]) - bad, bad))
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
