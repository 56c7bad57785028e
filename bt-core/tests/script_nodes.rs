//! BT.CPP's `Script` and `ScriptCondition` leaves: built into every library, read and
//! written in every format, run by the executor over its own blackboard (never the world).

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_core::blackboard::Value;
use bt_core::format::xml;
use bt_core::prelude::*;
use bt_core::tick::Executor;

/// A world no script leaf may touch: every call is an error.
struct Untouched;

impl World for Untouched {
    fn check(&mut self, _: NodeId, c: &Leaf) -> Result<bool, WorldError> {
        Err(WorldError::new(format!("checked {}", c.behavior)))
    }
    fn start(&mut self, _: NodeId, a: &Leaf) -> Result<ActionOutcome, WorldError> {
        Err(WorldError::new(format!("started {}", a.behavior)))
    }
}

fn tree(text: &str) -> BehaviorTree {
    import(
        text,
        &NodeLibrary::study(),
        Format::StringForm,
        &Origin::Code,
    )
    .unwrap()
    .tree
}

#[test]
fn script_leaves_round_trip_through_every_format() {
    let lib = NodeLibrary::study();
    let text = r#"s( script "n := 0; label := 'start'"! script "n += 1"! f( script "n >= 2"? script "n := n * 10"! ) )"#;
    let t = tree(text);
    assert_eq!(export(&t, &lib, Format::StringForm), text);
    let xml_text = export(&t, &lib, Format::Xml);
    assert!(
        xml_text.contains(r#"<Script code="n := 0; label := &apos;start&apos;"/>"#),
        "{xml_text}"
    );
    assert!(
        xml_text.contains(r#"<ScriptCondition code="n &gt;= 2"/>"#),
        "{xml_text}"
    );
    // BT.CPP knows them: the node model does not list them.
    assert!(!xml_text.contains(r#"ID="Script""#), "{xml_text}");
    for format in [Format::Xml, Format::Json] {
        let back = import(&export(&t, &lib, format), &lib, format, &Origin::Code).unwrap();
        assert_eq!(back.tree, t, "{format:?}");
    }
    // As BT.CPP and Groot2 write them.
    let groot = r#"<root BTCPP_format="4"><BehaviorTree ID="M"><Sequence>
        <Script code="x := 1"/><ScriptCondition name="check" code="x == 1"/></Sequence></BehaviorTree></root>"#;
    let read = xml::from_str(groot, &lib, &Origin::Code).unwrap();
    assert_eq!(
        export(&read.tree, &lib, Format::StringForm),
        r#"sm( script "x := 1"! script "x == 1"? )"#
    );
}

#[test]
fn scripts_run_over_the_executors_blackboard() {
    let lib = NodeLibrary::study();
    let t = tree(
        r#"s( script "n := 0; label := 'start'"! script "n += 1"! f( script "n >= 2"? script "n := n * 10"! ) )"#,
    );
    let mut exec = Executor::new(&t, &lib).unwrap();
    let report = exec.tick(&mut Untouched).unwrap();
    assert_eq!(report.root, Some(Status::Success));
    assert_eq!(
        report.ticked,
        [1, 2, 4, 5],
        "the condition failed, the fallback ran on"
    );
    assert_eq!(exec.blackboard().get("n"), Some(&Value::Int(10)));
    assert_eq!(
        exec.blackboard().get("label"),
        Some(&Value::Str("start".into()))
    );
    exec.reset();
    assert!(exec.blackboard().is_empty());
    // Entries set before a tick are what the scripts read.
    exec.blackboard_mut().set("n", Value::Int(5));
    let t2 = tree(r#"script "n > 4"?"#);
    let mut check = Executor::new(&t2, &lib).unwrap();
    check.blackboard_mut().set("n", Value::Int(5));
    assert_eq!(
        check.tick(&mut Untouched).unwrap().root,
        Some(Status::Success)
    );
    check.blackboard_mut().set("n", Value::Int(3));
    assert_eq!(
        check.tick(&mut Untouched).unwrap().root,
        Some(Status::Failure)
    );
}

#[test]
fn a_bad_script_is_refused_with_its_node_and_column() {
    let lib = NodeLibrary::study();
    let e = import(
        r#"s( idle! script "n := "! )"#,
        &lib,
        Format::StringForm,
        &Origin::Code,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("node #2") && e.contains("column 6") && e.contains("expected an operand"),
        "{e}"
    );
    // A script that fails while it runs fails the tick, naming the node (BT.CPP throws).
    let t = tree(r#"s( script "n := 'a'"! script "n += 1"! )"#);
    let mut exec = Executor::new(&t, &lib).unwrap();
    let e = exec.tick(&mut Untouched).unwrap_err().to_string();
    assert!(e.contains("#2") && e.contains("needs a number"), "{e}");
    let t = tree(r#"script "2"?"#);
    let e = Executor::new(&t, &lib)
        .unwrap()
        .tick(&mut Untouched)
        .unwrap_err()
        .to_string();
    assert!(e.contains("not true or false"), "{e}");
}
