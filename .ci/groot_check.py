"""Asks BehaviorTree.CPP's own Groot2Publisher and betr's (`tick --groot`) the same
questions over ZeroMQ, as Groot2 does, after the same ticks of the same trees: the full
tree (T), the node statuses (S), and requests they refuse. The replies must agree: the
headers byte for byte (the tree's random UUID aside), the XML's nodes as (UID, tag, name,
path), the status buffers exactly. Exits non-zero on any difference."""
import struct
import subprocess
import sys
import time

import behaviortreepy as bt
import zmq
from btcpp_compare import uid_nodes

TREES = [("examples/trees/groot/nested.xml", 3), ("examples/trees/groot/patrol_scripted.xml", 2),
         ("examples/trees/groot/patrol_scripted.xml", 4)]
CTX = zmq.Context()


def ask(port, parts):
    s = CTX.socket(zmq.REQ)
    s.setsockopt(zmq.RCVTIMEO, 3000)
    s.setsockopt(zmq.LINGER, 0)
    s.connect("tcp://127.0.0.1:%d" % port)
    s.send_multipart(parts)
    reply = s.recv_multipart()
    s.close()
    return reply


def header(kind, request_id=0x01020304):
    return struct.pack("<BBI", 2, ord(kind), request_id)


def questions(port):
    """The replies to T, S, an unknown request and a bad header, in a comparable form."""
    out = {}
    for kind in "TS":
        reply = ask(port, [header(kind)])
        head = reply[0]
        assert len(head) == 22 and len(reply) == 2, (kind, reply)
        out[kind + " header"] = head[:6].hex()
        out[kind] = uid_nodes(reply[1].decode()) if kind == "T" else reply[1].hex()
    out["Z"] = ask(port, [header("Z")])
    out["short"] = ask(port, [b"\x02T"])
    return out


def btcpp(path, ticks, port):
    tree = bt.BehaviorTreeFactory().create_tree_from_text(open(path).read())
    publisher = bt.Groot2Publisher(tree, port)
    for _ in range(ticks):
        tree.tick_once()
    got = questions(port)
    del publisher
    return got


def betr(path, ticks, port):
    p = subprocess.Popen(["target/debug/examples/tick", path, "--ticks", str(ticks), "--groot", str(port),
                          "--hold", "20"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        for _ in range(100):  # until its last tick ran and it serves
            if p.poll() is not None:
                raise RuntimeError("tick --groot exited with %s" % p.returncode)
            try:
                ask(port, [header("T")])  # it serves; its few ticks run right after
                time.sleep(0.3)
                return questions(port)
            except zmq.error.Again:
                time.sleep(0.2)
        raise RuntimeError("tick --groot never answered")
    finally:
        p.kill()
        p.wait()


def main():
    bad = 0
    port = 16670
    for path, ticks in TREES:
        port += 10
        theirs = btcpp(path, ticks, port)
        ours = betr(path, ticks, port + 4)
        if ours != theirs:
            bad += 1
            print("%s after %d ticks differs:\n  ours:   %s\n  BT.CPP: %s" % (path, ticks, ours, theirs))
    print("Groot2 monitor: %d of %d runs answered alike (T, S, refusals)" % (len(TREES) - bad, len(TREES)))
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
