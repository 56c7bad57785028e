//! BT.CPP's pre- and post-conditions (`_skipIf`, `_while`, `_onHalted`, ...) and its other
//! built-in nodes (`IfThenElse`, `WhileDoElse`, `ParallelAll`, `KeepRunningUntilFailure`,
//! `RunOnce`, `AlwaysSuccess`, `AlwaysFailure`): read and written in every format, ticked
//! as BT.CPP ticks them. The expected ticks of the `check` tables were measured by ticking
//! each tree's XML export in BT.CPP 4.8 (behaviortreepy 0.1.4).

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_core::blackboard::Value;
use bt_core::format::xml;
use bt_core::prelude::*;
use bt_core::testing::{ScriptedWorld, scripted_library};
use bt_core::tick::Executor;
use bt_core::tree::Hook;

fn tree(text: &str) -> BehaviorTree {
    import(text, &scripted_library(), Format::StringForm, &Origin::Code)
        .unwrap()
        .tree
}

/// Ticks `text` (its action `a!` at pre-order index `running` keeps running) and compares
/// each tick's `ROOT x= y= [calls]` with `expected`.
fn check(text: &str, running: Option<u32>, expected: &[&str]) {
    let t = tree(text);
    let mut exec = Executor::new(&t, &scripted_library()).unwrap();
    exec.blackboard_mut().set("x", Value::Int(0));
    exec.blackboard_mut().set("y", Value::Str(String::new()));
    let mut world = ScriptedWorld::new();
    if let Some(id) = running {
        world = world.script(NodeId(id), &[Status::Running; 8]);
    }
    let mut got = Vec::new();
    for _ in expected {
        let before = world.calls.len();
        let root = exec.tick(&mut world).unwrap().root.unwrap();
        let calls = world.calls_since(before);
        let bb = exec.blackboard();
        let (x, y) = (bb.get("x").unwrap(), bb.get("y").unwrap());
        got.push(format!(
            "{} x={x} y={y} [{}]",
            root.as_btcpp(),
            calls.join(", ")
        ));
    }
    assert_eq!(got, expected, "{text}");
}

#[test]
fn hooks_tick_as_btcpp_does() {
    // A control whose children were all skipped stays RUNNING, so the memory Sequence above
    // it halts it when it finishes, which runs its _onHalted.
    check(
        r#"sm( _onHalted "y := y .. 'a'" s( _skipIf "x < 1" script "x == 0"? ) script "x == 0"? )"#,
        None,
        &["SUCCESS x=0 y=a []", "SUCCESS x=0 y=aa []"],
    );
    // _failureIf is checked before _skipIf; a failure runs _onFailure, then _post.
    check(
        r#"_skipIf "x == 0" _failureIf "x == 0" _onFailure "y := 'f'" _post "y := y .. 'p'" script "x := 5"!"#,
        None,
        &["FAILURE x=0 y=fp []"],
    );
    // _while, false while the node runs, halts it (and its running action), runs
    // _onHalted and skips it; from IDLE a false _while just skips.
    check(
        r#"_while "x < 2" _onHalted "y := 'h'" s( script "x += 1"! a! )"#,
        Some(2),
        &[
            "RUNNING x=1 y= [start 2]",
            "RUNNING x=2 y= [resume 2]",
            "SKIPPED x=2 y=h [halt 2]",
            "SKIPPED x=2 y=h []",
        ],
    );
    // With a negative success threshold a skipped child counts as a success.
    check(
        r#"p( _skipIf "x == 0" a! script "x == 0"? )"#,
        Some(1),
        &["SUCCESS x=0 y= []"],
    );
    // Decorators pass a skip up; Repeat keeps its count.
    check(
        r#"repeat:3( _skipIf "x == 0" a! )"#,
        None,
        &["SKIPPED x=0 y= []", "SKIPPED x=0 y= []"],
    );
    check(
        r#"inverter( _skipIf "x == 0" a! )"#,
        None,
        &["SKIPPED x=0 y= []"],
    );
    // Pre-conditions other than _while are checked from IDLE only: a running node is not
    // stopped by its _successIf turning true.
    check(
        r#"s( _successIf "x > 1" _onSuccess "y := y .. 's'" s( script "x += 1"! a! ) )"#,
        Some(3),
        &[
            "RUNNING x=1 y= [start 3]",
            "RUNNING x=2 y= [resume 3]",
            "RUNNING x=3 y= [resume 3]",
        ],
    );
}

#[test]
fn builtin_nodes_tick_as_btcpp_does() {
    check(
        r#"if_then_else( script "x == 0"? script "x := 1"! script "x := 2"! )"#,
        None,
        &["SUCCESS x=1 y= []", "SUCCESS x=2 y= []"],
    );
    // WhileDoElse re-checks its condition every tick and halts the branch it leaves.
    check(
        r#"while_do_else( _post "x += 1" script "x < 2"? a! script "y := 'e'"! )"#,
        Some(2),
        &[
            "RUNNING x=1 y= [start 2]",
            "RUNNING x=2 y= [resume 2]",
            "SUCCESS x=3 y=e [halt 2]",
        ],
    );
    check(
        r#"parallel_all:2( always failure! script "x := 1"! )"#,
        None,
        &["SUCCESS x=1 y= []"],
    );
    check(
        "parallel_all( always failure! always success! )",
        None,
        &["FAILURE x=0 y= []"],
    );
    check(
        r#"keep_running_until_failure( script "x += 1"! )"#,
        None,
        &["RUNNING x=1 y= []", "RUNNING x=2 y= []"],
    );
    // A skipped child leaves KeepRunningUntilFailure at its own status: Running.
    check(
        r#"keep_running_until_failure( _skipIf "x == 0" always success! )"#,
        None,
        &["RUNNING x=0 y= []"],
    );
    check(
        r#"s( run_once( script "x += 1"! ) script "x < 5"? )"#,
        None,
        &["SUCCESS x=1 y= []", "SUCCESS x=1 y= []"],
    );
    check(
        "run_once:keep( always failure! )",
        None,
        &["FAILURE x=0 y= []", "FAILURE x=0 y= []"],
    );
    // BT.CPP throws "Something unexpected happened in IfThenElseNode"; we refuse the tick.
    let t = tree(r#"if_then_else( _skipIf "x == 0" always success! always success! )"#);
    let mut exec = Executor::new(&t, &scripted_library()).unwrap();
    exec.blackboard_mut().set("x", Value::Int(0));
    let e = exec
        .tick(&mut ScriptedWorld::new())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("node #0") && e.contains("condition was skipped"),
        "{e}"
    );
}

#[test]
fn builtin_nodes_round_trip_and_are_checked() {
    let lib = scripted_library();
    let text = "parallel_all:-1( if_then_else( c? a! ) while_do_else( c? a! always failure! ) keep_running_until_failure( a! ) run_once( a! ) run_once:keep( always success! ) )";
    let t = tree(text);
    assert_eq!(export(&t, &lib, Format::StringForm), text);
    let xml = export(&t, &lib, Format::Xml);
    for element in [
        r#"<ParallelAll max_failures="-1">"#,
        "<IfThenElse>",
        "<WhileDoElse>",
        "<KeepRunningUntilFailure>",
        r#"<RunOnce then_skip="true">"#,
        r#"<RunOnce then_skip="false">"#,
        "<AlwaysSuccess/>",
        "<AlwaysFailure/>",
    ] {
        assert!(xml.contains(element), "{element} in {xml}");
    }
    // BT.CPP knows its built-ins: the node model lists only the library's own leaves.
    assert!(!xml.contains(r#"ID="AlwaysSuccess""#), "{xml}");
    for format in [Format::Xml, Format::Json] {
        let back = import(&export(&t, &lib, format), &lib, format, &Origin::Code).unwrap();
        assert_eq!(back.tree, t, "{format:?}");
    }
    let refused = |text: &str| {
        import(text, &lib, Format::StringForm, &Origin::Code)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default()
    };
    let e = refused("if_then_else( c? )");
    assert!(e.contains("IfThenElse has 1 children, needs 2 or 3"), "{e}");
    let e = refused("parallel_all:3( a! a! )");
    assert!(e.contains("max_failures 3 does not fit 2 children"), "{e}");
    let e = xml::from_str(
        r#"<root BTCPP_format="4"><BehaviorTree ID="M"><RunOnce then_skip="maybe"><A/></RunOnce></BehaviorTree></root>"#,
        &lib,
        &Origin::Code,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains(r#"then_skip="maybe" on <RunOnce> is not true or false"#),
        "{e}"
    );
}

#[test]
fn hooks_round_trip_through_every_format() {
    let lib = scripted_library();
    let text = r#"_while "x < 2" _onHalted "y := 'h'" s( _skipIf "y == 'b'" a! _successIf "x > 1" ~c? _failureIf "x > 3" inverter( _post "x += 1" c? ) )"#;
    let t = tree(text);
    assert_eq!(export(&t, &lib, Format::StringForm), text);
    let xml = export(&t, &lib, Format::Xml);
    assert!(
        xml.contains(r#"<ReactiveSequence _while="x &lt; 2" _onHalted="y := &apos;h&apos;">"#),
        "{xml}"
    );
    assert!(
        xml.contains(r#"<A _skipIf="y == &apos;b&apos;"/>"#),
        "{xml}"
    );
    let json = export(&t, &lib, Format::Json);
    assert!(json.contains(r#""_while": "x < 2""#), "{json}");
    for format in [Format::Xml, Format::Json] {
        let back = import(&export(&t, &lib, format), &lib, format, &Origin::Code).unwrap();
        assert_eq!(back.tree, t, "{format:?}");
    }
    let root = t.root();
    assert_eq!(
        root.hooks().keys().copied().collect::<Vec<_>>(),
        [Hook::While, Hook::OnHalted]
    );
}

#[test]
fn a_bad_hook_is_refused_with_its_node_and_attribute() {
    let lib = scripted_library();
    let refused = |text: &str| {
        import(text, &lib, Format::StringForm, &Origin::Code)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default()
    };
    let e = refused(r#"s( _skipIf "x ==" a! )"#);
    assert!(
        e.contains("#1") && e.contains("_skipIf") && e.contains("column"),
        "{e}"
    );
    let e = refused(r#"s( _skipIf "x" _skipIf "y" a! )"#);
    assert!(e.contains("_skipIf given twice"), "{e}");
    let e = refused(r#"s( _skipIf x a! )"#);
    assert!(
        e.contains("_skipIf needs its script in double quotes"),
        "{e}"
    );
    // A value that is not a boolean fails the tick, naming the node and the hook.
    let t = tree(r#"s( _skipIf "'maybe'" a! )"#);
    let mut exec = Executor::new(&t, &lib).unwrap();
    let e = exec
        .tick(&mut ScriptedWorld::new())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("#1") && e.contains("_skipIf") && e.contains("maybe"),
        "{e}"
    );
    // So does a script that reads an entry nobody wrote.
    let t = tree(r#"s( _onSuccess "z += 1" a! )"#);
    let mut exec = Executor::new(&t, &lib).unwrap();
    let e = exec
        .tick(&mut ScriptedWorld::new())
        .unwrap_err()
        .to_string();
    assert!(e.contains("_onSuccess") && e.contains('z'), "{e}");
}
