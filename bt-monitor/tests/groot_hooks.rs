//! Groot2's debugging requests over a real ZeroMQ connection to a run ticking on its own
//! thread: a breakpoint pauses it until unlocked, the unlock's status replaces the node's
//! tick, a replace hook answers at once, a lost heartbeat or a dropped publisher lets a
//! paused run go on, the recording and the blackboard in BT.CPP's bytes, bad hooks refused
//! by name. `.ci/groot_check.py` runs the same requests against BT.CPP's own publisher.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_core::blackboard::Value;
use bt_core::prelude::*;
use bt_core::testing::{LeafCall, ScriptedWorld, scripted_library};
use bt_monitor::groot::Groot2Publisher;
use bt_monitor::groot::client::request;
use std::thread::JoinHandle;
use std::time::Duration;

fn free_port() -> u16 {
    let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    l.local_addr().unwrap().port()
}

/// A publisher on a free port. It binds that port and the next, and the next may be taken
/// (by another test's publisher: seen once in a workspace run), so it tries a few ports.
fn publisher_on_free_port(tree: &BehaviorTree, lib: &NodeLibrary) -> Groot2Publisher {
    let mut last = None;
    for _ in 0..10 {
        match Groot2Publisher::bind(tree, lib, free_port(), 3) {
            Ok(p) => return p,
            Err(e) => last = Some(e),
        }
    }
    panic!("no free pair of ports: {last:?}")
}

/// Sends a request of `kind` (with a second part if `body` is given); the reply's parts.
fn ask(port: u16, kind: u8, body: Option<&str>) -> Vec<Vec<u8>> {
    request(port, kind, body.map(str::as_bytes), Duration::from_secs(10)).unwrap()
}

fn hook(uid: u16, mode: u8, desired: &str) -> String {
    format!(
        r#"{{"enabled":true,"uid":{uid},"mode":{mode},"once":false,"desired_status":"{desired}","position":0}}"#
    )
}

/// `s( c? a! )` observed by a publisher; the condition's script is `condition`.
fn setup(condition: Status) -> (Groot2Publisher, Executor, ScriptedWorld) {
    let lib = scripted_library();
    let tree = import("s( c? a! )", &lib, Format::StringForm, &Origin::Code)
        .unwrap()
        .tree;
    let publisher = publisher_on_free_port(&tree, &lib);
    let mut exec = Executor::new(&tree, &lib).unwrap();
    exec.observe(Some(publisher.observer()));
    let world = ScriptedWorld::new().script(NodeId(1), &[condition]);
    (publisher, exec, world)
}

/// Ticks once on a thread of its own; the root status and the leaf calls.
fn tick_on_thread(
    mut exec: Executor,
    mut world: ScriptedWorld,
) -> JoinHandle<(Option<Status>, Vec<LeafCall>)> {
    std::thread::spawn(move || {
        let root = exec.tick(&mut world).unwrap().root;
        (root, world.calls)
    })
}

/// Waits until the status buffer shows the Sequence RUNNING (the run reached a hook).
fn wait_running(port: u16) {
    for _ in 0..500 {
        if ask(port, b'S', None)[1][2] == 1 {
            return;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    panic!("the run never reached the breakpoint");
}

#[test]
fn a_breakpoint_pauses_the_run_and_the_unlock_status_replaces_the_tick() {
    let (publisher, exec, world) = setup(Status::Success);
    let port = publisher.port();
    assert_eq!(ask(port, b'I', Some(&hook(3, 0, "SKIPPED"))).len(), 1);
    let run = tick_on_thread(exec, world);
    wait_running(port);
    std::thread::sleep(Duration::from_millis(100));
    assert!(!run.is_finished(), "paused at the breakpoint on a!");
    let unlock = r#"{"uid":3,"desired_status":"FAILURE","position":0,"remove_when_done":true}"#;
    assert_eq!(ask(port, b'U', Some(unlock)).len(), 1);
    let (root, calls) = run.join().unwrap();
    assert_eq!(root, Some(Status::Failure));
    assert_eq!(calls, [LeafCall::Check(NodeId(1))], "a! never started");
    assert_eq!(ask(port, b'D', None)[1], b"[]", "removed when done");
}

#[test]
fn losing_the_heartbeat_lets_a_paused_run_go_on() {
    let (publisher, exec, world) = setup(Status::Success);
    publisher.set_max_heartbeat_delay(Duration::from_millis(200));
    ask(publisher.port(), b'I', Some(&hook(3, 0, "SKIPPED")));
    // No request comes while the run is paused: the hooks are disabled and a! ticks.
    let (root, calls) = tick_on_thread(exec, world).join().unwrap();
    assert_eq!(root, Some(Status::Success));
    assert_eq!(calls.last(), Some(&LeafCall::Start(NodeId(2))));
    // A request is a heartbeat: the hooks are enabled again (by the server's next round).
    ask(publisher.port(), b'S', None);
    std::thread::sleep(Duration::from_millis(100));
    let dump = String::from_utf8(ask(publisher.port(), b'D', None)[1].clone()).unwrap();
    assert!(dump.contains(r#""enabled":true"#), "{dump}");
}

#[test]
fn dropping_the_publisher_releases_a_paused_run() {
    let (publisher, exec, world) = setup(Status::Success);
    ask(publisher.port(), b'I', Some(&hook(2, 0, "SKIPPED")));
    let run = tick_on_thread(exec, world);
    wait_running(publisher.port());
    drop(publisher);
    assert_eq!(run.join().unwrap().0, Some(Status::Success));
}

#[test]
fn a_replace_hook_forces_a_status_and_is_recorded() {
    let (publisher, mut exec, mut world) = setup(Status::Failure);
    let port = publisher.port();
    ask(port, b'I', Some(&hook(2, 1, "SUCCESS")));
    let start = ask(port, b'r', Some("start"));
    assert!(
        String::from_utf8(start[1].clone())
            .unwrap()
            .parse::<u64>()
            .is_ok()
    );
    exec.blackboard_mut().set("x", Value::Int(1));
    let root = exec.tick(&mut world).unwrap().root;
    assert_eq!(
        root,
        Some(Status::Success),
        "c? answered SUCCESS for its FAILURE"
    );
    assert_eq!(world.calls, [LeafCall::Start(NodeId(2))]);
    // 9 bytes a transition: 6 of time, the UID, the status (IDLE 0).
    let t = &ask(port, b't', None)[1];
    let seen: Vec<(u16, u8)> = t
        .chunks(9)
        .map(|c| (u16::from_le_bytes([c[6], c[7]]), c[8]))
        .collect();
    // The Sequence resets its children before it returns, as BT.CPP's does.
    assert_eq!(
        seen,
        [(1, 1), (2, 2), (3, 2), (2, 0), (3, 0), (1, 2), (1, 0)]
    );
    assert!(ask(port, b't', None)[1].is_empty(), "taken once");
    // {"MainTree": {"x": 1}} as MessagePack.
    let mut expected = vec![0x81, 0xa8];
    expected.extend_from_slice(b"MainTree");
    expected.extend_from_slice(&[0x81, 0xa1, b'x', 0x01]);
    assert_eq!(ask(port, b'B', Some("MainTree;Other"))[1], expected);
}

#[test]
fn bad_hooks_are_refused_naming_what_is_wrong() {
    let (publisher, _exec, _world) = setup(Status::Success);
    let port = publisher.port();
    let text = |reply: Vec<Vec<u8>>| {
        reply
            .into_iter()
            .map(|p| String::from_utf8(p).unwrap())
            .collect::<Vec<_>>()
    };
    let cases: [(u8, Option<&str>, &str); 5] = [
        (b'I', Some(r#"{"uid": 2}"#), "missing field"),
        (
            b'I',
            Some(&hook(2, 1, "MAYBE")),
            r#"not a node status: "MAYBE""#,
        ),
        (b'I', Some("not json"), "hook JSON"),
        (b'U', Some(r#"{"uid":2}"#), "unlock JSON"),
        (b'I', None, "must be 2 parts message"),
    ];
    for (kind, body, says) in cases {
        let reply = text(ask(port, kind, body));
        assert_eq!(reply[0], "error", "{body:?}");
        assert!(reply[1].contains(says), "{body:?}: {}", reply[1]);
    }
    assert_eq!(ask(port, b'D', None)[1], b"[]", "nothing was kept");
}
