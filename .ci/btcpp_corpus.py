"""Loads betr's v4 exports of the corpus trees (bt-core/tests/corpus) in BehaviorTree.CPP
itself (the behaviortreepy bindings), with the nodes each export's <TreeNodesModel> declares
registered: actions and conditions as simple nodes, decorators as simple decorators.
behaviortreepy cannot register a control of one's own, and its simple nodes declare no
ports, so custom controls are loaded as BT.CPP Sequences and the ports of declared nodes
are removed first: BT.CPP checks the file's format, the built-in nodes and their
attributes, the structure and every node's registration."""
import sys
import glob
import xml.etree.ElementTree as ET
import behaviortreepy as bt


def load(path):
    root = ET.parse(path).getroot()
    model = root.find("TreeNodesModel")
    factory = bt.BehaviorTreeFactory()
    declared = {}
    for entry in (model if model is not None else []):
        declared[entry.get("ID")] = entry.tag
        if entry.tag == "Condition":
            factory.register_simple_condition(entry.get("ID"), lambda n: bt.NodeStatus.FAILURE)
        elif entry.tag == "Action":
            factory.register_simple_action(entry.get("ID"), lambda n: bt.NodeStatus.FAILURE)
        elif entry.tag == "Decorator":
            factory.register_simple_decorator(entry.get("ID"), lambda s, n: s)
    nodes = 0
    for tree in root.findall("BehaviorTree"):
        for el in tree.iter():
            if el is tree:
                continue
            nodes += 1
            if el.tag in declared:
                for k in [k for k in el.attrib if k != "name"]:
                    del el.attrib[k]
                if declared[el.tag] == "Control":
                    el.tag = "Sequence"
    if model is not None:
        root.remove(model)
    factory.create_tree_from_text(ET.tostring(root, encoding="unicode"))
    return nodes


def main():
    files = sorted(glob.glob(sys.argv[1] + "/*.xml"))
    bad = 0
    nodes = 0
    for f in files:
        try:
            nodes += load(f)
        except Exception as e:  # BT.CPP refusing the file is the failure we look for
            bad += 1
            print("BT.CPP refused %s: %s" % (f, e))
    print("BT.CPP corpus: %d of %d v4 exports loaded (%d nodes)" % (len(files) - bad, len(files), nodes))
    sys.exit(1 if bad or not files else 0)


if __name__ == "__main__":
    main()
