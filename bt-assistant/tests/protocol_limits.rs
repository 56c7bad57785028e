//! What a protocol client may not do: name a file, ask for more threads than the machine
//! has, or hold up `cancel` behind a slow command (stdio transport).

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_assistant::protocol::{Dispatcher, serve};
use bt_assistant::{Config, Session, StudyTask};
use bt_core::goals::{GoalTranslator, Proposal, SceneInfo};
use bt_core::prelude::*;
use serde_json::{Value, json};
use std::io::Write;
use std::sync::mpsc::{self, Receiver, Sender};
use std::sync::{Arc, Mutex};
use std::time::Duration;

fn call(d: &mut Dispatcher<StudyTask>, request: Value) -> Value {
    serde_json::from_str(&d.handle(&request.to_string())).unwrap()
}

#[test]
fn a_task_names_a_shipped_task_never_a_path() {
    let mut d = Dispatcher::study();
    let demo = concat!(env!("CARGO_MANIFEST_DIR"), "/../bt-sim/tasks/demo.json");
    let mut messages = Vec::new();
    // A scene file that exists and loads, a secret's file, a missing one: one message.
    for path in [demo, "/etc/passwd", "/no/such/scene.json"] {
        let r = call(&mut d, json!({"id": 1, "cmd": "start", "task": path}));
        assert_eq!(r["ok"], false, "{path}: {r}");
        messages.push(
            r["error"]["message"]
                .as_str()
                .unwrap()
                .replace(path, "PATH"),
        );
    }
    assert!(messages.windows(2).all(|w| w[0] == w[1]), "{messages:#?}");
    // Every shipped task is named, as hello lists them.
    let hello = call(&mut d, json!({"cmd": "hello"}));
    for task in hello["tasks"].as_array().unwrap() {
        assert!(
            messages[0].contains(task.as_str().unwrap()),
            "{}",
            messages[0]
        );
    }
    let ok = call(&mut d, json!({"cmd": "start", "task": "demo"}));
    assert_eq!(ok["ok"], true, "{ok}");
    assert_eq!(
        ok["session"]["language_model"], false,
        "no model unless asked for"
    );
    // A refused start leaves the open session as it was.
    let refused = call(&mut d, json!({"cmd": "start", "task": "/etc/passwd"}));
    assert_eq!(refused["ok"], false);
    let best = call(&mut d, json!({"cmd": "best"}));
    assert_eq!(best["ok"], true, "the session survived: {best}");
}

#[test]
fn threads_beyond_the_servers_cores_are_refused() {
    let mut d = Dispatcher::study().max_threads(2);
    let start = |threads: u64| json!({"cmd": "start", "task": "demo", "config": {"settings": {"threads": threads}}});
    let r = call(&mut d, start(400));
    assert_eq!(r["error"]["kind"], "invalid_argument", "{r}");
    let m = r["error"]["message"].as_str().unwrap();
    assert!(m.contains("threads: 400") && m.contains("(2,"), "{m}");
    assert_eq!(call(&mut d, start(2))["ok"], true);
}

/// A translator that waits, inside `translate`, until the test lets it go.
struct Blocking {
    entered: Sender<()>,
    release: Arc<Mutex<Receiver<()>>>,
}

impl GoalTranslator for Blocking {
    fn translate(&mut self, _: &str, _: &SceneInfo) -> Result<Proposal, CoreError> {
        let _ = self.entered.send(());
        let _ = self.release.lock().unwrap().recv();
        Err(CoreError::Method {
            method: "blocking",
            message: "released".into(),
        })
    }
}

/// Output lines, one per message.
struct Lines(Sender<String>, Vec<u8>);

impl Write for Lines {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.1.extend_from_slice(buf);
        while let Some(i) = self.1.iter().position(|b| *b == b'\n') {
            let line: Vec<u8> = self.1.drain(..=i).collect();
            let _ = self
                .0
                .send(String::from_utf8_lossy(&line).trim().to_string());
        }
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

fn reply_to(lines: &Receiver<String>, id: u64, seen: &mut Vec<Value>) -> Value {
    loop {
        let line = lines.recv_timeout(Duration::from_secs(60)).unwrap();
        let v: Value = serde_json::from_str(&line).unwrap();
        if v["reply"] == json!(id) {
            return v;
        }
        seen.push(v);
    }
}

#[test]
fn cancel_is_answered_while_another_command_is_still_running() {
    let (entered_tx, entered) = mpsc::channel();
    let (release, release_rx) = mpsc::channel::<()>();
    let release_rx = Arc::new(Mutex::new(release_rx));
    let dispatcher = Dispatcher::new(
        vec!["demo".into()],
        Box::new(move |_: &Value, config: Config| {
            let blocking = Blocking {
                entered: entered_tx.clone(),
                release: release_rx.clone(),
            };
            Session::builder(StudyTask::load("demo")?)
                .config(config)
                .translator("blocking", Box::new(blocking))
                .start()
        }),
    );
    let (reader, mut writer) = std::io::pipe().unwrap();
    let (out, lines) = mpsc::channel();
    let server = std::thread::spawn(move || {
        serve(
            dispatcher,
            std::io::BufReader::new(reader),
            Lines(out, Vec::new()),
        )
    });
    let mut send = |v: Value| writeln!(writer, "{v}").unwrap();
    let mut seen = Vec::new();
    send(json!({"id": 1, "cmd": "start", "task": "demo", "evaluations": 10}));
    assert_eq!(reply_to(&lines, 1, &mut seen)["ok"], true);
    send(json!({"id": 2, "cmd": "goals_text", "text": "put the red ball in the goal area"}));
    entered.recv_timeout(Duration::from_secs(60)).unwrap();
    // The translator holds the session's thread; cancel is answered all the same.
    send(json!({"id": 3, "cmd": "cancel"}));
    let cancel = reply_to(&lines, 3, &mut seen);
    assert_eq!(cancel["ok"], true, "{cancel}");
    assert!(
        !seen.iter().any(|v| v["reply"] == 2),
        "goals_text cannot have been answered yet: {seen:?}"
    );
    release.send(()).unwrap();
    // The offline parser after it reads the goals; the run then plans them.
    let goals = reply_to(&lines, 2, &mut seen);
    assert_eq!(goals["ok"], true, "{goals}");
    send(json!({"id": 4, "cmd": "close"}));
    assert_eq!(reply_to(&lines, 4, &mut seen)["ok"], true);
    drop(writer);
    server.join().unwrap().unwrap();
}

#[test]
fn each_refusal_has_its_own_type_and_protocol_kind() {
    // The Rust API: an editor matches on the refusal, not on its words.
    let s = Session::start("cubes_and_bowl", bt_assistant::Settings::default()).unwrap();
    assert!(matches!(
        s.preview(),
        Err(bt_assistant::SessionError::NoGoals { call: "preview" })
    ));
    let long = "x".repeat(bt_assistant::MAX_TEXT + 1);
    assert!(matches!(
        s.set_goals_text(&long),
        Err(bt_assistant::SessionError::TextTooLong { .. })
    ));
    s.close();
    // The protocol: one kind per refusal.
    let mut d = Dispatcher::study();
    let r = call(
        &mut d,
        json!({"cmd": "start", "task": "cubes_and_bowl", "evaluations": 5}),
    );
    assert_eq!(r["ok"], true, "{r}");
    let tree = r#"s( "red cube" at pos "yellow cube" (0.0, 0.0, 0.06) 0.0? idle! )"#;
    let locked = json!({"version": 1, "root": {"id": 0, "control": "sequence", "children": [
        {"id": 1, "locked": true, "leaf": {"behavior": "at pos", "kind": "condition", "params": {
            "target_object": {"object": "red cube"}, "relative_object": {"object": "yellow cube"},
            "offset": {"vec3": [0.0, 0.0, 0.06]}, "angle": {"angle": 0.0}}}},
        {"id": 2, "leaf": {"behavior": "idle", "kind": "action", "params": {}}}]}});
    let cases = [
        (json!({"cmd": "preview"}), "no_goals"),
        (
            json!({"cmd": "feedback", "text": "move the red cube first"}),
            "no_goals",
        ),
        (
            json!({"cmd": "goals_text", "text": "make the robot dance"}),
            "not_understood",
        ),
        (json!({"cmd": "goals_text", "text": long}), "text_too_long"),
        (
            json!({"cmd": "expand", "tree": tree, "node": 9}),
            "no_such_node",
        ),
        (
            json!({"cmd": "expand", "tree": tree, "node": 2}),
            "not_a_condition",
        ),
        (
            json!({"cmd": "expand", "tree": locked, "node": 1}),
            "locked_node",
        ),
    ];
    for (request, kind) in cases {
        let r = call(&mut d, request.clone());
        assert_eq!(r["error"]["kind"], kind, "{request}: {r}");
    }
    let enabled = [
        "at pos",
        "grasped",
        "robot near",
        "grasp",
        "place",
        "move to",
    ];
    assert_eq!(
        call(&mut d, json!({"cmd": "skills", "enabled": enabled}))["ok"],
        true
    );
    let r = call(
        &mut d,
        json!({"cmd": "goals_text", "text": "put the green cube in the bowl"}),
    );
    assert_eq!(r["error"]["kind"], "skill_disabled", "{r}");
}
