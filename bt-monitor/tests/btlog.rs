//! `.btlog` files: a file BT.CPP 4.8.2's FileLogger2 wrote (tests/data, made by
//! `make_btcpp_log.py` with behaviortreepy 0.1.4) is read, and the same tree run by betr
//! with the same leaf outcomes logs the same UIDs and transitions; our files read back;
//! broken files are refused naming what is wrong.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_core::prelude::*;
use bt_core::testing::{ScriptedWorld, scripted_library};
use bt_monitor::MonitorError;
use bt_monitor::btlog::{BtLog, LogFrame, LoggedTransition, Recorder, status_code};

const BTCPP_LOG: &[u8] = include_bytes!("data/btcpp_subtree.btlog");
const TREE: &str = include_str!("data/subtree.xml");

/// The (uid, status code) pairs of a log.
fn pairs(log: &BtLog) -> Vec<(u16, u8)> {
    log.transitions
        .iter()
        .map(|t| (t.uid, status_code(t.status)))
        .collect()
}

/// The `_uid`s of a log's XML with the element each is on, in order.
fn uids(xml: &str) -> Vec<(String, String)> {
    xml.split('<')
        .filter_map(|el| {
            let tag = el.split([' ', '/', '>']).next()?;
            let uid = el.split("_uid=\"").nth(1)?.split('"').next()?;
            Some((uid.to_string(), tag.to_string()))
        })
        .collect()
}

#[test]
fn betr_logs_what_btcpp_logs() {
    let theirs = BtLog::from_bytes(BTCPP_LOG).unwrap();
    let lib = scripted_library();
    let tree = import(TREE, &lib, Format::Xml, &Origin::Code).unwrap().tree;
    let mut exec = Executor::new(&tree, &lib).unwrap();
    let mut log = Recorder::new(&tree, &lib, &mut exec, theirs.start_us);
    // BT.CPP's two A nodes answered from one list: RUNNING, SUCCESS, RUNNING, ...
    let (r, s) = (Status::Running, Status::Success);
    let mut world = ScriptedWorld::new()
        .script(NodeId(1), &[Status::Failure])
        .script(NodeId(3), &[r, s, r])
        .script(NodeId(5), &[r, s]);
    for tick in 0..4 {
        exec.tick(&mut world).unwrap();
        log.record(&mut exec, tick * 200_000);
    }
    let ours = log.finish();
    assert_eq!(uids(&ours.xml), uids(&theirs.xml));
    assert_eq!(pairs(&ours), pairs(&theirs));
    assert!(pairs(&theirs).len() > 20, "{:?}", pairs(&theirs));
}

#[test]
fn a_log_reads_back_as_written() {
    let log = BtLog {
        xml: "<root/>".into(),
        start_us: 1_766_000_000_000_000,
        transitions: vec![
            LoggedTransition {
                time_us: 0,
                uid: 1,
                status: Some(Status::Running),
            },
            LoggedTransition {
                time_us: (1 << 40) + 7,
                uid: 513,
                status: None,
            },
        ],
    };
    let bytes = log.to_bytes();
    assert_eq!(bytes.len(), 19 + 4 + 7 + 8 + 2 * 9);
    assert_eq!(BtLog::from_bytes(&bytes).unwrap(), log);
}

#[test]
fn broken_logs_are_refused_naming_what_is_wrong() {
    let good = BtLog::from_bytes(BTCPP_LOG).unwrap().to_bytes();
    let mut bad_status = good.clone();
    let last = bad_status.len() - 1;
    bad_status[last] = 9;
    let mut bad_protocol = good.clone();
    bad_protocol[18] = 2;
    let cases: [(&[u8], &str); 5] = [
        (
            b"BTCPP3-FileLogger",
            "does not start with BTCPP4-FileLogger2",
        ),
        (&good[..30], "inside the XML"),
        (&good[..good.len() - 4], "are not whole 9-byte records"),
        (&bad_status, "status 9 at byte"),
        (&bad_protocol, "protocol 2 is not 1"),
    ];
    for (bytes, message) in cases {
        match BtLog::from_bytes(bytes) {
            Err(MonitorError::BadLog(m)) => assert!(m.contains(message), "{message}: {m}"),
            other => panic!("{message}: {other:?}"),
        }
    }
}

#[test]
fn a_log_reads_back_as_frames_one_a_tick() {
    let lib = scripted_library();
    let tree = import(TREE, &lib, Format::Xml, &Origin::Code).unwrap().tree;
    let mut exec = Executor::new(&tree, &lib).unwrap();
    let mut log = Recorder::new(&tree, &lib, &mut exec, 0);
    let (r, s, f) = (Status::Running, Status::Success, Status::Failure);
    let mut world = ScriptedWorld::new()
        .script(NodeId(1), &[f])
        .script(NodeId(3), &[r, s])
        .script(NodeId(5), &[s]);
    for tick in 0..2 {
        exec.tick(&mut world).unwrap();
        log.record(&mut exec, tick * 200_000);
    }
    let frames = log.finish().frames();
    assert_eq!(
        frames,
        [
            // Tick 1: c failed, a1 runs.
            LogFrame {
                time_us: 0,
                statuses: vec![(1, r), (2, f), (3, r), (4, r)],
            },
            // Tick 2: a1 and a2 succeed; c, not ticked again by the Fallback with memory,
            // still holds its failure; every node shows how it ended, though reset.
            LogFrame {
                time_us: 200_000,
                statuses: vec![(1, s), (2, f), (3, s), (4, s), (5, s), (6, s)],
            },
        ]
    );
}

/// A tree's shape: each node's kind, name and hooks, in pre-order (not how it was written).
fn shape(n: &Node) -> Vec<String> {
    let mut out = vec![format!("{:?} {:?} {:?}", n.kind(), n.name(), n.hooks())];
    out.extend(n.children().iter().flat_map(shape));
    out
}

#[test]
fn a_logs_tree_reads_back_as_the_tree_that_ran() {
    let lib = scripted_library();
    let read = |text: &str| {
        let i = import(text, &lib, Format::Xml, &Origin::Code).unwrap();
        assert!(i.warnings.is_empty(), "{:?}", i.warnings);
        i.tree
    };
    // BT.CPP's own log: one <BehaviorTree> per SubTree instance, every node named.
    let theirs = BtLog::from_bytes(BTCPP_LOG).unwrap();
    assert_eq!(shape(read(&theirs.xml).root()), shape(read(TREE).root()));
    // Ours, with a SubTree used twice.
    let nested = r#"<root BTCPP_format="4" main_tree_to_execute="M">
      <BehaviorTree ID="M"><Sequence><SubTree ID="S"/><SubTree ID="S" name="two"/></Sequence></BehaviorTree>
      <BehaviorTree ID="S"><Fallback><C/><A name="a"/></Fallback></BehaviorTree></root>"#;
    let tree = read(nested);
    let opts = bt_core::format::xml::XmlOptions {
        uids: true,
        ..Default::default()
    };
    let xml = bt_core::format::xml::to_string(&tree, &lib, &opts);
    assert_eq!(xml.matches(r#"<BehaviorTree ID="S""#).count(), 2, "{xml}");
    assert_eq!(shape(read(&xml).root()), shape(tree.root()));
}
