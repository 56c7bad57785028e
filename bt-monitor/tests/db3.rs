//! BT.CPP's SQLite logger files: node paths as BT.CPP 4.8.2 names them (tests/data,
//! made by `make_btcpp_paths.py`), a log BT.CPP wrote stored as a session and read back
//! with durations, sessions appended or replaced, the tables BT.CPP's logger makes, bad
//! files refused naming the file.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_core::format::xml::{XmlOptions, node_paths};
use bt_core::prelude::*;
use bt_core::testing::scripted_library;
use bt_monitor::btlog::{BtLog, status_code};
use bt_monitor::db3::{read_db3, write_db3};

const BTCPP_LOG: &[u8] = include_bytes!("data/btcpp_subtree.btlog");

fn tree(text: &str) -> (BehaviorTree, NodeLibrary) {
    let lib = scripted_library();
    let tree = import(text, &lib, Format::Xml, &Origin::Code).unwrap().tree;
    (tree, lib)
}

#[test]
fn node_paths_are_btcpps() {
    let (tree, lib) = tree(include_str!("data/paths.xml"));
    let paths = node_paths(&tree, &lib, &XmlOptions::default());
    let theirs: Vec<(usize, String)> =
        serde_json::from_str(include_str!("data/btcpp_paths.json")).unwrap();
    assert_eq!(theirs.len(), 8);
    for (uid, path) in theirs {
        assert_eq!(paths[uid - 1], path, "UID {uid}");
    }
    assert_eq!(paths[4], "Inner::4/inner steps");
}

#[test]
fn a_btcpp_log_is_stored_and_read_back_with_durations() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.db3");
    let log = BtLog::from_bytes(BTCPP_LOG).unwrap();
    let (tree, lib) = tree(include_str!("data/subtree.xml"));
    assert_eq!(write_db3(&path, &log, &tree, &lib, false).unwrap(), 1);
    let sessions = read_db3(&path).unwrap();
    assert_eq!(sessions.len(), 1);
    let s = &sessions[0];
    assert_eq!(s.log.xml, log.xml);
    let pairs = |l: &BtLog| -> Vec<(u16, u8)> {
        l.transitions
            .iter()
            .map(|t| (t.uid, status_code(t.status)))
            .collect()
    };
    assert_eq!(pairs(&s.log), pairs(&log));
    let times: Vec<u64> = s.log.transitions.iter().map(|t| t.time_us).collect();
    assert!(times.windows(2).all(|w| w[0] < w[1]), "{times:?}");
    // The Nodes table lists each instance's nodes: the main tree's, then S's.
    let uids: Vec<u16> = s.nodes.iter().map(|n| n.0).collect();
    assert_eq!(uids, [1, 2, 3, 4, 5, 6]);
    assert_eq!(s.nodes[5].1, "S::5/a2");
    // A node that stopped running has run since it went RUNNING; others 0.
    for (k, t) in s.log.transitions.iter().enumerate() {
        let was_running = s.log.transitions[..k]
            .iter()
            .rev()
            .find(|p| p.uid == t.uid)
            .is_some_and(|p| p.status == Some(Status::Running));
        let stops = was_running && t.status != Some(Status::Running);
        assert_eq!(s.durations[k] > 0, stops, "transition {k}: {t:?}");
    }
}

#[test]
fn sessions_are_appended_or_replaced() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("runs.btdb");
    let log = BtLog::from_bytes(BTCPP_LOG).unwrap();
    let (tree, lib) = tree(include_str!("data/subtree.xml"));
    write_db3(&path, &log, &tree, &lib, false).unwrap();
    assert_eq!(write_db3(&path, &log, &tree, &lib, true).unwrap(), 2);
    let two = read_db3(&path).unwrap();
    assert_eq!(two.len(), 2);
    assert_eq!(two[0].log.transitions.len(), two[1].log.transitions.len());
    // The second session's timestamps come after the first's (they are the table's key).
    assert!(two[1].log.start_us > two[0].log.start_us);
    write_db3(&path, &log, &tree, &lib, false).unwrap();
    assert_eq!(read_db3(&path).unwrap().len(), 1);
}

#[test]
fn the_tables_are_btcpps() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.db3");
    let (tree, lib) = tree(include_str!("data/subtree.xml"));
    let log = BtLog::from_bytes(BTCPP_LOG).unwrap();
    write_db3(&path, &log, &tree, &lib, false).unwrap();
    let db = rusqlite::Connection::open(&path).unwrap();
    let columns = |table: &str| -> Vec<String> {
        let mut q = db
            .prepare(&format!("SELECT name FROM pragma_table_info('{table}')"))
            .unwrap();
        q.query_map([], |r| r.get(0))
            .unwrap()
            .map(Result::unwrap)
            .collect()
    };
    let check = |table: &str, expected: &[&str]| assert_eq!(columns(table), expected, "{table}");
    check(
        "Transitions",
        &[
            "timestamp",
            "session_id",
            "node_uid",
            "duration",
            "state",
            "extra_data",
        ],
    );
    check("Nodes", &["session_id", "fullpath", "node_uid"]);
    check("Definitions", &["session_id", "date", "xml_tree"]);
}

#[test]
fn bad_files_are_refused_naming_them() {
    let dir = tempfile::tempdir().unwrap();
    let (tree, lib) = tree(include_str!("data/subtree.xml"));
    let log = BtLog::from_bytes(BTCPP_LOG).unwrap();
    let wrong = dir.path().join("run.sqlite");
    let err = write_db3(&wrong, &log, &tree, &lib, false).unwrap_err();
    assert!(err.to_string().contains("run.sqlite"), "{err}");
    let missing = dir.path().join("none.db3");
    assert!(
        read_db3(&missing)
            .unwrap_err()
            .to_string()
            .contains("no such file")
    );
    let garbage = dir.path().join("garbage.db3");
    std::fs::write(&garbage, b"not a database at all, not at all").unwrap();
    let err = read_db3(&garbage).unwrap_err();
    assert!(err.to_string().contains("garbage.db3"), "{err}");
    // A log naming a node the tree lacks.
    let (small, lib) =
        self::tree(r#"<root BTCPP_format="4"><BehaviorTree ID="M"><A/></BehaviorTree></root>"#);
    let err = write_db3(&dir.path().join("x.db3"), &log, &small, &lib, false).unwrap_err();
    assert!(err.to_string().contains("UID"), "{err}");
}
