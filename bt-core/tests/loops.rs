//! BT.CPP's loops (`LoopInt`, `LoopDouble`, `LoopString`, `LoopBool`) and update checks
//! (`WasEntryUpdated`, `SkipUnlessUpdated`, `WaitValueUpdate`), read from XML and ticked as
//! BT.CPP 4.8 ticks them. Each expected row was measured by ticking the same XML in
//! behaviortreepy 0.1.4 (`.ci/btcpp_check` compares hundreds of random trees with them).

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_core::blackboard::Value;
use bt_core::prelude::*;
use bt_core::testing::{ScriptedWorld, scripted_library};
use bt_core::tick::Executor;

/// Ticks `body` (inside a `<BehaviorTree>`) over `x = 0`, `y = ""`, and compares each
/// tick's `ROOT key=value ...` (entries other than the queue `q`) with `expected`.
fn check(body: &str, expected: &[&str]) {
    let xml =
        format!(r#"<root BTCPP_format="4"><BehaviorTree ID="M">{body}</BehaviorTree></root>"#);
    let lib = scripted_library();
    let tree = import(&xml, &lib, Format::Xml, &Origin::Code).unwrap().tree;
    let mut exec = Executor::new(&tree, &lib).unwrap();
    exec.blackboard_mut().set("x", Value::Int(0));
    exec.blackboard_mut().set("y", Value::Str(String::new()));
    let mut world = ScriptedWorld::new();
    let mut got = Vec::new();
    for _ in expected {
        let root = exec.tick(&mut world).unwrap().root.unwrap();
        let entries: Vec<String> = exec
            .blackboard()
            .entries()
            .filter(|(k, _)| *k != "q")
            .map(|(k, v)| format!("{k}={v}"))
            .collect();
        got.push(format!("{} {}", root.as_btcpp(), entries.join(" ")));
    }
    assert_eq!(got, expected, "{body}");
}

#[test]
fn a_loop_pops_one_item_a_tick_then_returns_if_empty() {
    // One item a tick, Running meanwhile; the empty queue ends it, and the next tick
    // starts over from the literal queue.
    check(
        r#"<LoopInt queue="7;-2" value="{w}"><Script code="x := x + 1"/></LoopInt>"#,
        &[
            "RUNNING w=7 x=1 y=",
            "RUNNING w=-2 x=2 y=",
            "SUCCESS w=-2 x=2 y=",
            "RUNNING w=7 x=3 y=",
        ],
    );
    // Booleans are 1 and 0; a trailing ';' adds no item, an inner empty one is kept.
    check(
        r#"<Sequence><LoopBool queue="1;false" value="{b}"><Script code="x := b"/></LoopBool>
           <LoopString queue="p;;q;" value="{s}"><Script code="y := y .. s"/></LoopString></Sequence>"#,
        &[
            "RUNNING b=1 x=1 y=",
            "RUNNING b=0 x=0 y=",
            "RUNNING b=0 s=p x=0 y=p",
            "RUNNING b=0 s= x=0 y=p",
            "RUNNING b=0 s=q x=0 y=pq",
            "SUCCESS b=0 s=q x=0 y=pq",
        ],
    );
    // An empty queue returns if_empty at once; a failing child fails the loop, which then
    // starts over.
    check(
        r#"<Sequence><LoopDouble queue="" if_empty="SUCCESS"><AlwaysFailure/></LoopDouble>
           <LoopInt queue="1;2" value="{x}"><AlwaysFailure/></LoopInt></Sequence>"#,
        &["FAILURE x=1 y=", "FAILURE x=1 y="],
    );
}

#[test]
fn a_loop_over_an_entry_pops_it_in_place() {
    // The script fills q once per run of the sequence; the loop consumes it.
    check(
        r#"<Sequence><Script code="q := '4;5'"/>
           <LoopInt queue="{q}" value="{v}"><Script code="x := x + v"/></LoopInt></Sequence>"#,
        &[
            "RUNNING v=4 x=4 y=",
            "RUNNING v=5 x=9 y=",
            "SUCCESS v=5 x=9 y=",
            "RUNNING v=4 x=13 y=",
        ],
    );
}

#[test]
fn update_checks_see_writes_since_they_last_looked() {
    // WasEntryUpdated: the first look sees the write that created x; the next sees none
    // unless the script wrote it again (same value or not).
    check(
        r#"<Sequence><WasEntryUpdated entry="x"/><Script code="y := 'a'"/></Sequence>"#,
        &["SUCCESS x=0 y=a", "FAILURE x=0 y=a"],
    );
    check(
        r#"<Sequence><Script code="x = 0"/><WasEntryUpdated entry="{x}"/></Sequence>"#,
        &["SUCCESS x=0 y=", "SUCCESS x=0 y="],
    );
    // SkipUnlessUpdated skips its child until y is written; WaitValueUpdate waits Running.
    check(
        r#"<Sequence><SkipUnlessUpdated entry="{y}"><Script code="x := x + 1"/></SkipUnlessUpdated>
           <WaitValueUpdate entry="{x}"><Script code="y := 'b'"/></WaitValueUpdate></Sequence>"#,
        &["SUCCESS x=1 y=b", "SUCCESS x=2 y=b", "SUCCESS x=3 y=b"],
    );
    check(
        r#"<Sequence><WaitValueUpdate entry="{x}"><AlwaysSuccess/></WaitValueUpdate>
           <WaitValueUpdate entry="{x}"><AlwaysSuccess/></WaitValueUpdate></Sequence>"#,
        &["SUCCESS x=0 y=", "RUNNING x=0 y="],
    );
}

#[test]
fn bad_queues_and_missing_entries_are_refused_by_name() {
    let lib = scripted_library();
    let cases = [
        (
            r#"<LoopInt queue="1;x"><AlwaysSuccess/></LoopInt>"#,
            "queue=\"1;x\" of <LoopInt>: item [x] is not an integer",
        ),
        (
            r#"<LoopDouble queue="1" if_empty="DONE"><AlwaysSuccess/></LoopDouble>"#,
            "if_empty=\"DONE\" of <LoopDouble> is not a status",
        ),
        (
            r#"<SkipUnlessUpdated><AlwaysSuccess/></SkipUnlessUpdated>"#,
            "<SkipUnlessUpdated> needs the port entry",
        ),
    ];
    for (body, message) in cases {
        let xml =
            format!(r#"<root BTCPP_format="4"><BehaviorTree ID="M">{body}</BehaviorTree></root>"#);
        let tree = import(&xml, &lib, Format::Xml, &Origin::Code).unwrap().tree;
        let err = Executor::new(&tree, &lib).unwrap_err().to_string();
        assert!(err.contains(message), "{body}: {err}");
    }
    // A queue entry nobody wrote fails the tick, naming it (BT.CPP throws there too).
    let xml = r#"<root BTCPP_format="4"><BehaviorTree ID="M">
      <LoopString queue="{todo}"><AlwaysSuccess/></LoopString></BehaviorTree></root>"#;
    let tree = import(xml, &lib, Format::Xml, &Origin::Code).unwrap().tree;
    let mut exec = Executor::new(&tree, &lib).unwrap();
    let err = exec
        .tick(&mut ScriptedWorld::new())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("queue=\"{todo}\": the entry todo holds no queue"),
        "{err}"
    );
}

#[test]
fn loops_and_update_checks_keep_their_form_in_every_format() {
    let lib = scripted_library();
    let xml = r#"<root BTCPP_format="4"><BehaviorTree ID="M"><Sequence>
      <LoopDouble queue="0.5;2" if_empty="FAILURE" value="{d}"><WasEntryUpdated entry="{d}"/></LoopDouble>
      <WaitValueUpdate entry="{d}"><AlwaysSuccess/></WaitValueUpdate>
    </Sequence></BehaviorTree></root>"#;
    let tree = import(xml, &lib, Format::Xml, &Origin::Code).unwrap().tree;
    for format in [Format::Xml, Format::StringForm, Format::Json] {
        let text = export(&tree, &lib, format);
        let back = import(&text, &lib, format, &Origin::Code).unwrap().tree;
        assert_eq!(back, tree, "{format:?}: {text}");
    }
    let text = export(&tree, &lib, Format::Xml);
    assert!(
        text.contains(r#"<LoopDouble queue="0.5;2" if_empty="FAILURE" value="{d}">"#),
        "{text}"
    );
}
