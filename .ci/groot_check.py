"""Asks BehaviorTree.CPP's own Groot2Publisher and betr's (`tick --groot`) the same
questions over ZeroMQ, as Groot2 does, after the same ticks of the same trees: the full
tree (T), the node statuses (S), and requests they refuse. Then both are stepped tick by
tick through a debugging session: a breakpoint set, hit (announced on the PUB socket),
unlocked with a status, turned into a replace hook, the transitions recorded, the hooks
dumped, removed and refused, the blackboard read while paused and after. The replies
must agree: the headers byte for byte (the tree's random UUID aside), the XML's nodes as
(UID, tag, name, path), status buffers, hook dumps, recorded (UID, status) sequences and
blackboards exactly. Exits non-zero on any difference."""
import json
import queue
import re
import struct
import subprocess
import sys
import time

import behaviortreepy as bt
import msgpack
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
    xml = ask(port, [header("T")])[1].decode()
    # The main tree's blackboard is named by its ID (the first tree), a SubTree's by its path.
    names = re.findall(r'<BehaviorTree ID="([^"]*)"', xml)[:1]
    names += sorted(set(re.findall(r'_fullpath="([^"]*)"', xml)) - {""})
    out["B " + ";".join(names)] = repr(msgpack.unpackb(ask(port, [header("B"), ";".join(names).encode()])[1]))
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


STEPPED = "examples/trees/groot/patrol_scripted.xml"


def serve_btcpp(path, port):
    """BT.CPP's side of the stepped session: one tick per line of stdin, each root status
    printed as `tick N: STATUS`."""
    tree = bt.BehaviorTreeFactory().create_tree_from_text(open(path).read())
    publisher = bt.Groot2Publisher(tree, port)
    n = 0
    for _ in sys.stdin:
        n += 1
        print("tick %d: %s" % (n, tree.tick_once().name), flush=True)
    del publisher


class Stepped:
    """A server ticked by hand: its stdin ticks, its stdout's tick lines and the PUB
    socket's messages are the events."""

    def __init__(self, command, port):
        self.port = port
        self.p = subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                  stderr=None if "-v" in sys.argv else subprocess.DEVNULL, text=True)
        self.lines = queue.Queue()
        import threading
        threading.Thread(target=self._read, daemon=True).start()
        for _ in range(100):
            try:
                ask(port, [header("T")])
                break
            except zmq.error.Again:
                time.sleep(0.2)
        self.sub = CTX.socket(zmq.SUB)
        self.sub.setsockopt(zmq.SUBSCRIBE, b"")
        self.sub.connect("tcp://127.0.0.1:%d" % (port + 1))
        time.sleep(0.5)  # the subscription reaches the publisher

    def _read(self):
        for line in self.p.stdout:
            if line.startswith("tick "):
                self.lines.put(line.strip())

    def tick(self):
        self.p.stdin.write("\n")
        self.p.stdin.flush()

    def event(self, timeout=5.0):
        """The next breakpoint announcement (`N` and the UID) or tick line."""
        end = time.time() + timeout
        while time.time() < end:
            if self.sub.poll(20):
                head, uid = self.sub.recv_multipart()
                return ["N", head[:2].hex(), uid.decode()]
            try:
                return ["tick", self.lines.get_nowait()]
            except queue.Empty:
                pass
        return ["nothing within %.0f s" % timeout]

    def ask(self, kind, body=None):
        """A request's reply: its header's first 6 bytes, then the payload decoded."""
        parts = [header(kind)] + ([] if body is None else [body.encode()])
        try:
            reply = ask(self.port, parts)
        except zmq.error.Again:
            return ["no reply within 3 s"]
        if reply[0] == b"error":
            return ["error", reply[1].decode()]
        out = [reply[0][:6].hex(), len(reply[0])]
        for part in reply[1:]:
            if kind == "B":
                out.append(msgpack.unpackb(part))
            elif kind == "D":
                out.append(sorted(json.loads(part), key=lambda h: h["uid"]))
            elif kind == "t":
                out.append([(uid, status) for _, uid, status in
                            (struct.unpack("<6sHB", part[k:k + 9]) for k in range(0, len(part), 9))])
            elif kind == "r":
                out.append("a time" if part.isdigit() else part)
            else:
                out.append(part.hex())
        return out

    def close(self):
        self.p.kill()
        self.p.wait(timeout=10)
        self.sub.close()


def hook(uid, mode, desired, once=False):
    return json.dumps({"enabled": True, "uid": uid, "mode": mode, "once": once,
                       "desired_status": desired, "position": 0})


def unlock(uid, desired):
    return json.dumps({"uid": uid, "desired_status": desired, "position": 0,
                       "remove_when_done": False})


def session(s):
    """The debugging session on the patrol tree (UID 5: the ScriptCondition under
    RetryUntilSuccessful, UID 3: the LoopString)."""
    out = []
    out.append(["D", s.ask("D")])
    out.append(["I", s.ask("I", hook(5, 0, "SKIPPED"))])
    out.append(["I unknown UID", s.ask("I", hook(40, 0, "SKIPPED"))])
    out.append(["D", s.ask("D")])
    s.tick()
    out.append(["hit", s.event()])
    out.append(["S paused", s.ask("S")])
    out.append(["B paused", s.ask("B", "Patrol")])
    out.append(["U FAILURE", s.ask("U", unlock(5, "FAILURE"))])
    out.append(["retried, hit again", s.event()])
    out.append(["U SUCCESS", s.ask("U", unlock(5, "SUCCESS"))])
    out.append(["tick 1 ends", s.event()])
    out.append(["S", s.ask("S")])
    out.append(["U no hook", s.ask("U", unlock(4, "SUCCESS"))])
    out.append(["r start", s.ask("r", "start")])
    out.append(["I replace", s.ask("I", hook(5, 1, "SUCCESS"))])
    s.tick()
    out.append(["replaced, announced", s.event()])
    out.append(["tick 2 ends", s.event()])
    out.append(["t", s.ask("t")])
    out.append(["r stop", s.ask("r", "stop")])
    out.append(["S replaced", s.ask("S")])
    out.append(["D", s.ask("D")])
    out.append(["R", s.ask("R", json.dumps({"uid": 5, "position": 0}))])
    out.append(["R again", s.ask("R", json.dumps({"uid": 5, "position": 0}))])
    out.append(["I once", s.ask("I", hook(3, 1, "SUCCESS", once=True))])
    out.append(["I last", s.ask("I", hook(6, 0, "SKIPPED"))])
    s.tick()
    out.append(["once replaced", s.event()])
    out.append(["hit last", s.event()])
    out.append(["X while paused", s.ask("X")])
    out.append(["tick 3 ends", s.event()])
    out.append(["D after once", s.ask("D")])
    out.append(["A", s.ask("A")])
    out.append(["D after A", s.ask("D")])
    out.append(["B", s.ask("B", "Patrol;nothing")])
    out.append(["B none", s.ask("B", "nothing")])
    out.append(["B one part", s.ask("B")])
    s.close()
    return out


def stepped(port):
    """The session on both sides: (ours, BT.CPP's)."""
    theirs = Stepped([sys.executable, __file__, "--serve-btcpp", STEPPED, str(port)], port)
    theirs = session(theirs)
    ours = Stepped(["target/debug/examples/tick", STEPPED, "--groot", str(port + 4), "--step",
                    "--hold", "60"],
                   port + 4)
    return session(ours), theirs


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
        elif "-v" in sys.argv:
            print("%s after %d ticks: %s" % (path, ticks, {k: v for k, v in ours.items() if k.startswith("B")}))
    print("Groot2 monitor: %d of %d runs answered alike (T, S, B, refusals)" % (len(TREES) - bad, len(TREES)))
    ours, theirs = stepped(port + 10)
    if "-v" in sys.argv:
        for a, b in zip(ours, theirs):
            print("%s\n  ours:   %s\n  BT.CPP: %s" % (a[0], a[1], b[1]))
    # repr tells an integer from a double.
    alike = sum(repr(a) == repr(b) for a, b in zip(ours, theirs))
    for a, b in zip(ours, theirs):
        if repr(a) != repr(b):
            print("  differs at %s:\n    ours:   %s\n    BT.CPP: %s" % (a[0], a[1], b[1]))
    print("Groot2 debugging session: %d of %d replies alike (breakpoints, replace hooks, "
          "recording, blackboard)" % (alike, len(theirs)))
    sys.exit(1 if bad or alike != len(theirs) else 0)


if __name__ == "__main__":
    if sys.argv[1:2] == ["--serve-btcpp"]:
        serve_btcpp(sys.argv[2], int(sys.argv[3]))
    else:
        main()
