//! A session's replay written as BT.CPP logs it (`Session::replay_to_file`): a .btlog with
//! one frame a tick whose last shows how the replay ended, SQLite sessions appended, a
//! file that is no log refused naming it; served live to Groot2
//! (`Session::replay_to_groot`): its hooks act on the replay, its statuses are the replay's.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_assistant::{Domain, Settings, StudyTask};
use bt_core::prelude::*;
use bt_monitor::btlog::BtLog;
use bt_monitor::groot::Groot2Publisher;
use bt_monitor::groot::client::request;
use bt_tests::solution;
use std::time::Duration;

type Session = bt_assistant::Session<StudyTask>;

#[test]
fn a_replay_is_written_as_btcpp_logs_it() {
    let s = Session::start("cubes_and_bowl", Settings::default()).unwrap();
    let t = solution("cubes_and_bowl");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cubes.btlog");
    let replay = s.replay_to_file(&t, 1, &path).unwrap();
    assert_eq!(
        replay,
        s.replay(&t, 1).unwrap(),
        "the same replay as without a log"
    );
    let log = BtLog::from_bytes(&std::fs::read(&path).unwrap()).unwrap();
    let frames = log.frames();
    assert_eq!(frames.len(), replay.frames.len(), "one frame a tick");
    for (k, (f, r)) in frames.iter().zip(&replay.frames).enumerate() {
        assert_eq!(f.time_us, k as u64 * 200_000);
        // The root (UID 1) as the replay saw it at that tick.
        let root = f.statuses.iter().find(|(uid, _)| *uid == 1).map(|s| s.1);
        assert_eq!(root, r.root, "tick {}", r.tick);
    }
    assert_eq!(replay.frames.last().unwrap().root, Some(Status::Success));

    let db = dir.path().join("runs.db3");
    s.replay_to_file(&t, 5, &db).unwrap();
    s.replay_to_file(&t, 5, &db).unwrap();
    let sessions = bt_monitor::db3::read_db3(&db).unwrap();
    assert_eq!(sessions.len(), 2);
    assert_eq!(sessions[1].log.transitions.len(), log.transitions.len());

    let wrong = dir.path().join("cubes.txt");
    let err = s.replay_to_file(&t, 1, &wrong).unwrap_err().to_string();
    assert!(err.contains("cubes.txt") && err.contains(".btlog"), "{err}");
    assert!(!wrong.exists());
}

/// One request of BT.CPP's monitor protocol (`kind`, an optional body); the reply's parts.
fn ask(port: u16, kind: u8, body: Option<&str>) -> Vec<Vec<u8>> {
    request(port, kind, body.map(str::as_bytes), Duration::from_secs(10)).unwrap()
}

#[test]
fn a_replay_served_to_groot_obeys_its_hooks() {
    let s = Session::start("cubes_and_bowl", Settings::default()).unwrap();
    let t = solution("cubes_and_bowl");
    let lib = s.domain().library();
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let publisher = Groot2Publisher::bind(&t, lib, port, 2).unwrap();
    let pace = Duration::ZERO;
    // Without hooks: the replay Session::replay makes, its last statuses served.
    let plain = s.replay_to_groot(&t, 1, &publisher, pace).unwrap();
    assert_eq!(plain, s.replay(&t, 1).unwrap());
    let status = &ask(port, b'S', None)[1];
    // UID 1, the root: IDLE after SUCCESS, as BT.CPP codes a reset node (10 + SUCCESS).
    assert_eq!(status[..3], [1, 0, 12]);

    // The first action (UID 10: `move to "green cube"`) forced to FAILURE: the run fails
    // on its first tick.
    let first_action = t
        .root()
        .preorder()
        .iter()
        .position(|n| n.as_leaf().is_some_and(|l| l.kind == LeafKind::Action));
    assert_eq!(first_action, Some(9));
    let hook = r#"{"enabled":true,"uid":10,"mode":1,"once":false,"desired_status":"FAILURE","position":0}"#;
    assert_eq!(ask(port, b'I', Some(hook)).len(), 1);
    let forced = s.replay_to_groot(&t, 1, &publisher, pace).unwrap();
    assert_eq!(forced.frames.len(), 1);
    assert_eq!(forced.frames[0].root, Some(Status::Failure));
    let moved = forced.frames[0]
        .statuses
        .iter()
        .find(|n| n.node == NodeId(9));
    assert_eq!(moved.map(|n| n.status), Some(Status::Failure));

    let other = import(
        r#"s( "green cube" in "bowl"? )"#,
        lib,
        Format::StringForm,
        &Origin::Code,
    )
    .unwrap()
    .tree;
    let err = s
        .replay_to_groot(&other, 1, &publisher, pace)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains(&format!("port {port}")) && err.contains("another tree"),
        "{err}"
    );
}
