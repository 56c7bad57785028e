//! A session's replay written as BT.CPP logs it (`Session::replay_to_file`): a .btlog with
//! one frame a tick whose last shows how the replay ended, SQLite sessions appended, a
//! file that is no log refused naming it.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_assistant::{Settings, StudyTask};
use bt_core::prelude::*;
use bt_monitor::btlog::BtLog;
use bt_tests::solution;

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
