"""Ticks the cases written by `cargo run --example btcpp_cases` in BehaviorTree.CPP itself
(the behaviortreepy bindings) and compares, tick by tick, the root status, the order of
leaf calls (check / start / resume / halt) and the blackboard its Script and
ScriptCondition leaves write, with ours. Also loads every study-library XML file
with its node model through BT.CPP's parser. Exits non-zero on any difference."""
import json
import os
import struct
import sys
import tempfile
import time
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
    log_path = os.path.join(LOG_DIR, "case.btlog")
    logger = bt.FileLogger(tree, log_path)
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
    # FileLogger2's writer thread takes the queued transitions every 10 ms and drops what
    # is still queued when it is destroyed: give it time first.
    time.sleep(0.03)
    logger.flush()
    del logger
    KEPT.append(tree)
    return got, read_btlog(log_path)


def read_btlog(path):
    """BT.CPP's FileLogger2 file: its header checked, the XML's nodes as (uid, tag, name or
    ID, _fullpath), the transitions as [uid, status]."""
    data = open(path, "rb").read()
    assert data[:18] == b"BTCPP4-FileLogger2" and data[18] == 1, data[:19]
    n = struct.unpack("<I", data[19:23])[0]
    xml = data[23:23 + n].decode()
    at = 23 + n + 8
    transitions = []
    while at + 9 <= len(data):
        uid = int.from_bytes(data[at + 6:at + 8], "little")
        transitions.append([uid, data[at + 8]])
        at += 9
    return uid_nodes(xml), transitions


def uid_nodes(xml):
    root = ET.fromstring(xml)
    out = []
    for el in root.iter():
        if "_uid" in el.attrib:
            label = el.get("ID") if el.tag == "SubTree" else el.get("name")
            out.append((int(el.get("_uid")), el.tag, label, el.get("_fullpath")))
    return sorted(out)


KEPT = []
LOG_DIR = tempfile.mkdtemp()


def main():
    doc = json.load(open(sys.argv[1]))
    bad = 0
    logged = 0
    for i, case in enumerate(doc["cases"]):
        try:
            got, (nodes, transitions) = run_case(case)
        except Exception as e:  # a BT.CPP exception is a difference too
            got, nodes, transitions = "exception: %s" % e, None, None
        if case["transitions"] is not None and got == case["ticks"]:
            logged += 1
            if nodes != uid_nodes(case["uid_xml"]) or transitions != case["transitions"]:
                bad += 1
                print("case %d logs differently: %s" % (i, case["string_form"]))
                print("  ours:   %s %s" % (uid_nodes(case["uid_xml"]), case["transitions"]))
                print("  BT.CPP: %s %s" % (nodes, transitions))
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
    print("BT.CPP FileLogger2: %d runs logged with the same node UIDs and transitions" % logged)
    print("%d passed, %d failed" % (n + len(doc["study_xml"]) - bad, bad))
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
