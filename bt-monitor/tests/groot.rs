//! The Groot2 monitor server over a real ZeroMQ connection: the tree with its UIDs, the
//! status buffer after a tick (IDLE after a status as 10 plus it), refusals as BT.CPP words
//! them. `.ci/groot_check.py` asks BT.CPP's own publisher the same and compares.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_core::prelude::*;
use bt_core::testing::{ScriptedWorld, scripted_library};
use bt_monitor::groot::Groot2Publisher;
use bt_monitor::groot::client::request_parts;
use std::time::Duration;

fn free_port() -> u16 {
    let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    l.local_addr().unwrap().port()
}

/// Sends `parts` to the REP socket on `port`, returns the reply's parts.
fn ask(port: u16, parts: &[&[u8]]) -> Vec<Vec<u8>> {
    request_parts(port, parts, Duration::from_secs(10)).unwrap()
}

#[test]
fn groot2_reads_the_tree_and_the_statuses() {
    let lib = scripted_library();
    let tree = import("s( c? a! )", &lib, Format::StringForm, &Origin::Code)
        .unwrap()
        .tree;
    let port = free_port();
    let publisher = Groot2Publisher::bind(&tree, &lib, port, 7).unwrap();
    let mut exec = Executor::new(&tree, &lib).unwrap();
    exec.record_transitions(true);
    let mut world = ScriptedWorld::new().script(NodeId(2), &[Status::Running]);
    exec.tick(&mut world).unwrap();
    publisher.publish(&exec.take_transitions());

    let head = [2, b'T', 4, 3, 2, 1];
    let reply = ask(port, &[&head]);
    assert_eq!(reply.len(), 2);
    assert_eq!(&reply[0][..6], &head, "the header comes back");
    assert_eq!(reply[0].len(), 22, "with the tree's 16-byte UUID");
    let xml = String::from_utf8(reply[1].clone()).unwrap();
    assert!(xml.contains(r#"<C name="C" _uid="2"/>"#), "{xml}");

    // 3 bytes a node, UID then status: the Sequence and a! Running (1), c? IDLE after
    // Success (12: the reactive Sequence reset it once it held).
    let reply = ask(port, &[&[2, b'S', 0, 0, 0, 9]]);
    assert_eq!(reply[1], [1, 0, 1, 2, 0, 12, 3, 0, 1]);
    // Halting the tree turns the running nodes IDLE after Running (11).
    exec.halt(&mut world).unwrap();
    publisher.publish(&exec.take_transitions());
    let reply = ask(port, &[&[2, b'S', 0, 0, 0, 10]]);
    assert_eq!(reply[1], [1, 0, 11, 2, 0, 12, 3, 0, 11]);

    let refused = |parts: &[&[u8]]| {
        ask(port, parts)
            .into_iter()
            .map(|p| String::from_utf8(p).unwrap())
            .collect::<Vec<_>>()
    };
    assert_eq!(refused(&[&[2, b'T']]), ["error", "wrong request header"]);
    assert_eq!(
        refused(&[&[2, b'Z', 0, 0, 0, 1]]),
        ["error", "Request not recognized"]
    );
}

#[test]
fn a_port_in_use_is_an_error_naming_it() {
    let lib = scripted_library();
    let tree = import("a!", &lib, Format::StringForm, &Origin::Code)
        .unwrap()
        .tree;
    let taken = std::net::TcpListener::bind("0.0.0.0:0").unwrap();
    let port = taken.local_addr().unwrap().port();
    let err = Groot2Publisher::bind(&tree, &lib, port, 1).unwrap_err();
    assert!(err.to_string().contains(&format!("port {port}")), "{err}");
}

#[test]
fn a_publisher_that_never_answers_is_an_error_naming_its_port() {
    // A socket that takes the connection and says nothing (no ZeroMQ greeting).
    let silent = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = silent.local_addr().unwrap().port();
    let err = bt_monitor::groot::client::request(port, b'S', None, Duration::from_millis(300))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains(&format!("port {port}")) && err.contains("no reply within 300ms"),
        "{err}"
    );
}
