#!/usr/bin/env python3
"""A client of the assistant protocol (bt-assistant/README.md, v1) in another language: it
drives `serve` over stdio through a whole editor session, then through one with a language
model (a chat server on 127.0.0.1 that this script runs, answering by what each prompt asks;
attached only with `serve --llm`), then sends garbage and checks that every bad line gets
`ok: false` naming the field while the server keeps serving. Every line the server writes,
and every request sent, is validated against the published schema
(bt-assistant/protocol.schema.json) with `jsonschema` (Debian's python3-jsonschema); replies
and events may carry no field the schema does not name.

    python3 tests/protocol_client.py target/release/examples/serve
"""

import http.server
import json
import os
import queue
import subprocess
import sys
import threading

try:
    import jsonschema
except ImportError:
    sys.exit("protocol_client.py needs jsonschema: apt-get install python3-jsonschema "
             "(or pip install jsonschema)")

TIMEOUT = 300  # seconds any one answer may take
SCHEMA_FILE = os.path.join(os.path.dirname(__file__), "..", "bt-assistant", "protocol.schema.json")


def strict(schema):
    """`schema` with no unnamed fields allowed in any object it describes by its properties."""
    if isinstance(schema, list):
        return [strict(s) for s in schema]
    if not isinstance(schema, dict):
        return schema
    out = {k: strict(v) for k, v in schema.items()}
    if "properties" in out and "additionalProperties" not in out:
        out["unevaluatedProperties"] = False
    return out


class Schema:
    """The published schema: a validator per entry point, and how many lines each checked."""

    def __init__(self, path):
        with open(path) as f:
            doc = json.load(f)
        jsonschema.Draft202012Validator.check_schema(doc)
        defs = doc["$defs"]
        # Requests as written (the input contract allows defaults left out); everything the
        # server writes held to the letter.
        out_defs = dict(defs, output=strict(defs["output"]))
        self.validators = {}
        for name in defs:
            if name in ("input", "output"):
                continue
            table = defs if name == "request" else out_defs
            root = {"$ref": f"#/$defs/{name}", "$defs": table}
            self.validators[name] = jsonschema.Draft202012Validator(root)
        self.checked = {}

    def check(self, name, msg):
        errors = sorted(self.validators[name].iter_errors(msg), key=lambda e: list(e.path))
        if errors:
            e = errors[0]
            where = "/".join(str(p) for p in e.absolute_path)
            raise AssertionError(f"{name} does not fit the schema at /{where}: {e.message}\n"
                                 f"{json.dumps(msg)[:2000]}")
        self.checked[name] = self.checked.get(name, 0) + 1


SCHEMA = Schema(SCHEMA_FILE)


class Server:
    """`serve` as a child process: requests in, replies and events out."""

    def __init__(self, path, env=None, args=()):
        self.proc = subprocess.Popen(
            [path, *args], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, bufsize=1,
            env=env,
        )
        self.lines = queue.Queue()
        self.events = []
        self.next_id = 0
        self.pending = []  # the commands sent and not answered yet, in order
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self):
        for line in self.proc.stdout:
            self.lines.put(json.loads(line))
        self.lines.put(None)

    def _next(self):
        msg = self.lines.get(timeout=TIMEOUT)
        if msg is None:
            raise AssertionError("the server closed its output")
        if "event" in msg:
            SCHEMA.check("event", msg)
        else:
            cmd = self._answered(msg.get("reply"))
            if msg.get("ok") is False:
                SCHEMA.check("error_reply", msg)
            else:
                assert cmd is not None, f"ok: true to a line that is no request: {msg}"
                SCHEMA.check(f"reply_{cmd}", msg)
        return msg

    def _answered(self, id):
        """The command of the request a reply with `id` answers (a cancel is answered at once,
        ahead of earlier requests; a line that is no request gets `null`)."""
        for i, (sent, cmd) in enumerate(self.pending):
            if sent == id and type(sent) is type(id):
                return self.pending.pop(i)[1]
        if id is None and self.pending:
            return self.pending.pop(0)[1]
        raise AssertionError(f"a reply to no request: {id}")

    def send_raw(self, text):
        """Sends one line, remembering its id and command to check the reply by."""
        try:
            request = json.loads(text)
        except ValueError:
            request = None
        if not isinstance(request, dict):
            request = {}
        cmd = request.get("cmd")
        known = isinstance(cmd, str) and f"reply_{cmd}" in SCHEMA.validators
        self.pending.append((request.get("id"), cmd if known else None))
        self.proc.stdin.write(text + "\n")
        self.proc.stdin.flush()

    def reply(self):
        """The next reply; events before it are kept in order."""
        while True:
            msg = self._next()
            if "event" in msg:
                self.events.append(msg)
            else:
                return msg

    def call(self, cmd, **args):
        self.next_id += 1
        request = {"id": self.next_id, "cmd": cmd, **args}
        SCHEMA.check("request", request)
        self.send_raw(json.dumps(request))
        r = self.reply()
        assert r["reply"] == self.next_id, r
        return r

    def ok(self, cmd, **args):
        r = self.call(cmd, **args)
        assert r["ok"], f"{cmd}: {r}"
        return r

    def until_finished(self, run):
        """Events of run `run` up to its one `finished`."""
        seen = []
        while True:
            if self.events:
                e = self.events.pop(0)
            else:
                e = self._next()
                assert "event" in e, f"a reply nobody asked for: {e}"
            if e.get("run") == run:
                seen.append(e)
                if e["event"] == "finished":
                    return seen


def strip_ids(node):
    """A node's content without ids, names and locks (what a lock protects)."""
    out = {k: v for k, v in node.items() if k not in ("id", "name", "locked", "children")}
    out["children"] = [strip_ids(c) for c in node.get("children", [])]
    return out


def preorder(node, depth=0):
    yield node, depth
    for c in node.get("children", []):
        yield from preorder(c, depth + 1)


def locks_kept(tree, seed):
    """Every locked node of `seed` in `tree`, in order, at its depth, with its content."""
    want = [(strip_ids(n), d) for n, d in preorder(seed["root"]) if n.get("locked")]
    have = iter([(strip_ids(n), d) for n, d in preorder(tree["root"]) if n.get("locked")])
    return all(any(h == w for h in have) for w in want)


GOALS = (
    's( "red cube" at pos "yellow cube" (0.0, 0.0, 0.06) 0.0? '
    '"blue cube" at pos "red cube" (0.0, 0.0, 0.06) 0.0? "green cube" in "bowl"? )'
)


def editor_session(path):
    s = Server(path)
    hello = s.ok("hello")
    assert hello["protocol"] == 1 and "cubes_and_bowl" in hello["tasks"], hello
    start = s.ok("start", task="cubes_and_bowl", evaluations=160, seed=1)
    assert start["session"]["library"]["behaviors"], start

    # A seed of bare goal conditions: Send plans it, then GP improves it.
    run = s.ok("send", tree=GOALS)["run"]
    events = s.until_finished(run)
    kinds = [e["event"] for e in events]
    assert "planned" in kinds, kinds
    improved = [e for e in events if e["event"] == "improved"]
    assert improved and improved[-1]["success"], improved[-1:]
    assert improved[-1]["goals_reached"] == 3, improved[-1]
    scores = [e["score"] for e in improved]
    assert scores == sorted(scores), scores

    # Lock two nodes of the best tree (the first subtree and the last leaf), send it again.
    best = s.ok("best")
    tree = best["tree"]
    tree["root"]["children"][0]["locked"] = True
    leaves = [n for n, _ in preorder(tree["root"]) if "leaf" in n]
    leaves[-1]["locked"] = True
    run = s.ok("send", tree=tree)["run"]
    events = s.until_finished(run)
    later = [e for e in events if e["event"] in ("planned", "improved")]
    assert later, events
    for e in later:
        assert locks_kept(e["tree"], tree), e["text"]
    print(f"locks kept in {len(later)} planned and improved trees")

    # Structure changes off: BO on the current structure improves the best.
    run = s.ok("allow_structure", allow=False)["run"]
    events = s.until_finished(run)
    bo = [e for e in events if e["event"] == "improved" and e["method"] == "bo"]
    finished = events[-1]
    assert finished["metrics"].get("samples", 0) > 0, finished
    assert bo, f"BO improved nothing: {events}"
    for e in bo:
        assert locks_kept(e["tree"], tree), e["text"]
    print(f"BO improved {len(bo)} times; best score {bo[-1]['score']:.2f}")

    best = s.ok("best")
    sim = s.ok("simulate", tree=best["tree"])
    assert sim["success"] and sim["goals_reached"] == 3, sim
    xml = s.ok("export", tree=best["text"], format="xml")["text"]
    assert "<root" in xml and "BTCPP_format" in xml, xml[:200]

    # Editor features: watch the best tree run, a picture, the goal preview, plan in place.
    replay = s.ok("replay", tree=best["tree"], every=10)
    last = replay["frames"][-1]
    assert last["root"] == "success" and replay["end"] == "success", last
    assert {o["name"] for o in last["objects"]} >= {"red cube", "yellow cube"}, last
    assert replay["svg"].startswith("<svg"), replay["svg"][:40]
    assert "tick 5" in s.ok("picture", tree=best["tree"], tick=5)["svg"]
    one = 's( "green cube" in "bowl"? )'
    expanded = s.ok("expand", tree=one, node=1)
    assert expanded["text"].count("!") >= 2, expanded["text"]
    assert s.ok("simulate", tree=expanded["tree"])["goals_reached"] >= 1
    run = s.ok("goals", tree=GOALS)["run"]
    preview = s.ok("preview")
    assert len(preview["moved"]) == 3 and "goal preview" in preview["svg"], preview["moved"]
    s.ok("cancel")
    s.until_finished(run)
    fb = s.ok("feedback", text="No, move the green cube first")
    assert fb["request"] == {"kind": "first", "object": "green cube"}, fb
    # Structure changes are off here, so the reordered goals are optimised, not planned.
    assert fb["changes"][0].startswith('goal order: s( "green cube" in "bowl"?'), fb
    assert s.until_finished(fb["run"])[0]["event"] == "feedback_applied"
    suggestions = s.ok("complete", tree=one)["suggestions"]
    assert len(suggestions) == 1 and "place \"green cube\" in \"bowl\"!" in suggestions[0]["text"], suggestions
    said = s.ok("goals_text", text="stack them: yellow at the bottom, then red, then blue on top, "
                "and the green cube in the bowl, then tidy up")
    assert len(said["goals"]) == 3 and said["rejected"] == [], said
    assert said["unparsed"] == [{"line": "tidy up", "reason": "names no object of the scene"}], said
    s.ok("cancel")
    s.until_finished(said["run"])
    enabled = ["at pos", "grasped", "in", "robot near", "grasp", "place", "place in", "move to"]
    assert s.ok("skills", enabled=enabled)["enabled"] == enabled
    print("editor features: replay, picture, expand, preview, complete, skills, feedback ok")

    run = s.ok("allow_structure", allow=True)["run"]
    s.ok("cancel")
    events = s.until_finished(run)
    assert events[-1]["reason"] in ("cancelled", "evaluations"), events[-1]
    s.ok("close")
    assert s.proc.wait(timeout=TIMEOUT) == 0
    print("editor session: ok")


DEMO_TREE = 's( f( "red ball" in "goal area"? s( grasp "red ball"! place "red ball" in "goal area"! ) ) )'


def model_answer(prompt):
    """What the test model says to each kind of prompt."""
    if "Write one tree" in prompt:
        return "Reasoning: grasp the ball, then drop it in.\nTree:\n" + DEMO_TREE
    if "Propose up to three completed trees" in prompt:
        return "Reasoning: add the actions.\nTree 1: " + DEMO_TREE
    if "A person editing" in prompt:
        return '{"kind": "first", "object": "red ball"}'
    if "goal, given in words" in prompt:
        return 'Reasoning: one goal.\nConditions:\n"red ball" in "goal area"?'
    return "Conditions:\n"


class ChatHandler(http.server.BaseHTTPRequestHandler):
    """An OpenAI-compatible chat completions endpoint answering with `model_answer`."""

    prompts = []

    def do_POST(self):
        body = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
        prompt = "\n".join(m["content"] for m in body["messages"])
        ChatHandler.prompts.append(prompt)
        reply = {"choices": [{"message": {"role": "assistant", "content": model_answer(prompt)}}]}
        data = json.dumps(reply).encode()
        self.send_response(200)
        self.send_header("Content-Type", "application/json")
        self.send_header("Content-Length", str(len(data)))
        self.end_headers()
        self.wfile.write(data)

    def log_message(self, *args):
        pass


def model_session(path):
    chat = http.server.ThreadingHTTPServer(("127.0.0.1", 0), ChatHandler)
    threading.Thread(target=chat.serve_forever, daemon=True).start()
    env = dict(os.environ, BETR_LLM_BASE_URL=f"http://127.0.0.1:{chat.server_port}/v1",
               BETR_LLM_MODEL="test-model")
    # The environment names a model, but only --llm attaches it.
    offline = Server(path, env)
    started = offline.ok("start", task="demo", evaluations=10)
    assert started["session"]["language_model"] is False, started["session"]
    said = offline.ok("goals_text", text="put the red ball in the goal area")
    assert said["translator"] == "offline" and not ChatHandler.prompts, said
    offline.ok("close")
    assert offline.proc.wait(timeout=TIMEOUT) == 0
    s = Server(path, env, ["--llm"])
    started = s.ok("start", task="demo", evaluations=60, seed=1)
    assert started["session"]["language_model"] is True, started["session"]
    said = s.ok("goals_text", text="the small red one should end up in the goal area")
    assert said["translator"] == "llm" and said["goals"] == ['"red ball" in "goal area"?'], said
    events = s.until_finished(said["run"])
    # The model's whole tree joined GP's population and was evaluated (GP's own metrics
    # carry the prefix `gp.` when it runs together with BO, FULL's default).
    metrics = events[-1]["metrics"]
    assert metrics.get("gp.injected", metrics.get("injected", 0)) >= 1, events[-1]
    suggestions = s.ok("complete", tree='s( "red ball" in "goal area"? )')["suggestions"]
    assert [c["method"] for c in suggestions] == ["llm", "planner"], suggestions
    assert suggestions[0]["text"] == DEMO_TREE, suggestions[0]
    fb = s.ok("feedback", text="deal with the red ball before anything else")
    assert fb["request"] == {"kind": "first", "object": "red ball"}, fb
    s.until_finished(fb["run"])
    kinds = {p.split("\n")[0][:40] for p in ChatHandler.prompts}
    assert len(ChatHandler.prompts) >= 4, kinds
    s.ok("close")
    assert s.proc.wait(timeout=TIMEOUT) == 0
    chat.shutdown()
    print(f"model session: goals, tree for GP, completion and feedback from the model "
          f"({len(ChatHandler.prompts)} prompts)")


def garbage(path):
    s = Server(path)

    def refused(line, kind, *needles):
        s.send_raw(line)
        r = s.reply()
        assert r["ok"] is False and r["error"]["kind"] == kind, (line[:80], r)
        for n in needles:
            assert n in r["error"]["message"], (n, r)

    refused("this is not json", "parse")
    refused("[1, 2]", "invalid_request")
    refused('{"id": [1], "cmd": "hello"}', "invalid_request", "id")
    refused('{"id": 1}', "invalid_request", "cmd")
    refused('{"id": 2, "cmd": "dance"}', "unknown_command", "dance")
    refused('{"id": 3, "cmd": "send", "tree": "s( idle! )"}', "no_session", "start")
    refused('{"id": 4, "cmd": "start", "task": 5}', "session")
    # A task is a name, never a path: an existing file and a missing one, one message.
    refused('{"id": 23, "cmd": "start", "task": "bt-sim/tasks/demo.json"}', "session", "unknown task")
    refused('{"id": 24, "cmd": "start", "task": "/etc/shadow"}', "session", "unknown task")
    refused('{"id": 25, "cmd": "start", "task": "demo", "config": {"settings": {"threads": 400}}}',
            "invalid_argument", "threads: 400")
    refused('{"id": 5, "cmd": "start", "task": "cubes_and_bowl", "seed": "x"}', "invalid_argument", "seed")
    refused('{"id": 6, "cmd": "start", "task": "cubes_and_bowl", "colour": 1}', "invalid_argument", "colour")
    refused('{"id": 7, "cmd": "start", "task": "cubes_and_bowl", "config": {"gp": {"populaton": 3}}}',
            "invalid_argument", "populaton")
    s.ok("start", task="cubes_and_bowl", evaluations=10)
    refused('{"id": 8, "cmd": "send", "tree": "s( dance! )"}', "invalid_tree", "dance")
    refused('{"id": 9, "cmd": "send", "tree": {"version": 1, "root": {"id": 0}}}', "invalid_tree", "tree")
    refused('{"id": 10, "cmd": "send", "tree": 7}', "invalid_tree", "tree")
    refused('{"id": 11, "cmd": "goals_text", "text": 7}', "invalid_argument", "text")
    refused('{"id": 12, "cmd": "allow_structure"}', "invalid_argument", "allow")
    refused('{"id": 13, "cmd": "export", "tree": "s( idle! )", "format": "pdf"}', "invalid_argument", "format")
    refused('{"id": 14, "cmd": "goals_text", "text": "make the robot dance"}', "not_understood", "dance")
    refused('{"id": 15, "cmd": "feedback", "text": "no"}', "not_understood", "names no object")
    refused('{"id": 20, "cmd": "skills", "enabled": ["fly"]}', "session", "fly")
    refused('{"id": 17, "cmd": "replay", "tree": "s( idle! )", "every": 0}', "invalid_argument", "every")
    refused('{"id": 23, "cmd": "skills", "enabled": []}', "invalid_argument", "enabled")
    refused('{"id": 24, "cmd": "send", "tree": "s( grasp \\"purple cube\\"! )"}',
            "unknown_object", "node #1", "target_object", "purple cube")
    refused('{"id": 25, "cmd": "goals", "tree": "s( grasp \\"red cube\\"! )"}',
            "not_a_condition", "an action")
    refused('{"id": 18, "cmd": "expand", "tree": "s( idle! )", "node": 1}', "not_a_condition", "not a condition")
    refused('{"id": 19, "cmd": "preview"}', "no_goals", "no goals")
    circular = ('s( "red cube" at pos "blue cube" (0.0, 0.0, 0.06) 0.0? '
                '"blue cube" at pos "red cube" (0.0, 0.0, 0.06) 0.0? )')
    refused(json.dumps({"id": 21, "cmd": "goals", "tree": circular}), "goals_conflict", "circular")
    refused('{"id": 26, "cmd": "start", "task": "demo", "evaluations": 0}', "invalid_argument", "evaluations")
    assert s.ok("best")["tree"] is None, "the refused start kept the session"
    # Trashpicking with place in disabled: its goals are refused, naming the skill.
    s.ok("start", task="trashpicking", evaluations=10)
    s.ok("skills", enabled=["in", "grasped", "robot near", "grasp", "move to"])
    refused('{"id": 22, "cmd": "goals_text", "text": "put the paper in the green bin"}',
            "skill_disabled", "place in", "not enabled")
    refused('{"id": 16, "cmd": "hello", "pad": "' + "x" * (2 << 20) + '"}', "line_too_long", "limit")
    # Still serving.
    assert s.ok("hello")["protocol"] == 1
    assert s.ok("simulate", tree="s( idle! )")["ticks"] >= 1
    s.ok("close")
    assert s.proc.wait(timeout=TIMEOUT) == 0
    print("garbage: every bad line refused, naming the field; the server kept serving")


SWAPPED = ("throw the banana into the green bin, the can in the yellow one "
           "and the paper into the blue bin")


def swapped_bins_session(path):
    """Goals of the user's own, not the task's: every report is about the user's goals, and
    the task's benchmark is reported apart, under its own name."""
    s = Server(path)
    s.ok("start", task="trashpicking", evaluations=40, seed=2)
    said = s.ok("goals_text", text=SWAPPED)
    assert sorted(said["goals"]) == sorted([
        '"banana" in "green bin"?', '"can" in "yellow bin"?', '"paper" in "blue bin"?']), said
    improved = [e for e in s.until_finished(said["run"]) if e["event"] == "improved"]
    assert improved, "nothing improved"
    last = improved[-1]
    assert last["success"] and last["goals_reached"] == 3, last
    assert {g["goal"] for g in last["goals"]} == set(said["goals"]), last["goals"]
    bench = last["benchmark"]
    assert not bench["success"] and bench["goals_reached"] < 3, bench
    assert {g["goal"] for g in bench["goals"]} != set(said["goals"]), bench
    sim = s.ok("simulate", tree=last["tree"])
    assert sim["success"] and sim["goals_reached"] == 3, sim
    assert not sim["benchmark"]["success"], sim["benchmark"]
    best = s.ok("best")
    assert best["score"] == last["score"] and not best["benchmark"]["success"], best
    # A worse tree of the user's own: no improvement, but its evaluation is reported.
    run = s.ok("send", tree='s( grasp "banana"! )')["run"]
    events = s.until_finished(run)
    evaluated = [e for e in events if e["event"] == "evaluated"]
    assert len(evaluated) == 1 and evaluated[0]["score"] < best["score"], events
    assert not evaluated[0]["success"] and "benchmark" in evaluated[0], evaluated
    # A start replacing a session with a running run: that run ends `superseded` before the
    # reply, and the new session's runs get new ids.
    old = s.ok("goals_text", text=SWAPPED)["run"]
    s.events.clear()
    s.ok("start", task="demo", evaluations=20)
    ends = [e for e in s.events if e["event"] == "finished" and e["run"] == old]
    assert [e["reason"] for e in ends] == ["superseded"], s.events
    s.events.clear()
    run = s.ok("send", tree=DEMO_TREE)["run"]
    assert run > old, (run, old)
    improved = [e for e in s.until_finished(run) if e["event"] == "improved"]
    assert improved[-1]["success"] == improved[-1]["benchmark"]["success"], improved[-1]
    s.ok("close")
    assert s.proc.wait(timeout=TIMEOUT) == 0
    print("swapped bins: success on the user's goals, the benchmark apart")


if __name__ == "__main__":
    serve = sys.argv[1] if len(sys.argv) > 1 else "target/release/examples/serve"
    editor_session(serve)
    swapped_bins_session(serve)
    model_session(serve)
    garbage(serve)
    counts = ", ".join(f"{n} {name}" for name, n in sorted(SCHEMA.checked.items()))
    assert SCHEMA.checked.get("event", 0) > 0 and SCHEMA.checked.get("request", 0) > 0
    print(f"schema: every line fits bt-assistant/protocol.schema.json ({counts})")
