//! Leaves answered by a script over the blackboard (`World::answer_script`, what the dry
//! run's leaves file offers): the script runs in the leaf's scope, its value is the
//! status, the calls are recorded as any other, and a bad answer is an error naming the
//! leaf and the value.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_core::prelude::*;
use bt_core::script::Script;
use bt_core::testing::{ScriptedWorld, scripted_library};
use bt_core::tick::Executor;

/// The string form `text` ready to tick over `n = 0`, leaf `id` answered by `code`.
fn answered(text: &str, id: u32, code: &str) -> (Executor, ScriptedWorld) {
    let lib = scripted_library();
    let tree = import(text, &lib, Format::StringForm, &Origin::Code)
        .unwrap()
        .tree;
    let mut exec = Executor::new(&tree, &lib).unwrap();
    exec.blackboard_mut()
        .set("n", bt_core::blackboard::Value::Int(0));
    let world = ScriptedWorld::new().answer(NodeId(id), Script::parse(code).unwrap());
    (exec, world)
}

/// Ticks the string form `text` with leaf 1 answered by `code`, and compares each tick's
/// `ROOT [calls] n=...` with `expected`.
fn check(text: &str, code: &str, expected: &[&str]) {
    let (mut exec, mut world) = answered(text, 1, code);
    let mut got = Vec::new();
    for _ in expected {
        let before = world.calls.len();
        let root = exec.tick(&mut world).unwrap().root.unwrap();
        let n = exec.blackboard().get("n").unwrap().to_string();
        got.push(format!(
            "{} [{}] n={n}",
            root.as_btcpp(),
            world.calls_since(before).join(", ")
        ));
    }
    assert_eq!(got, expected, "{text} with {code}");
}

#[test]
fn a_script_answers_each_call_of_its_leaf() {
    let cases: [(&str, &str, &[&str]); 3] = [
        // An action: Running until its script says otherwise, resumed meanwhile.
        (
            "s( a! a! )",
            "n += 1; n < 3 ? 'RUNNING' : 'SUCCESS'",
            &[
                "RUNNING [start 1] n=1",
                "RUNNING [resume 1] n=2",
                "SUCCESS [resume 1, start 2] n=3",
                "SUCCESS [start 1, start 2] n=4",
            ],
        ),
        // A condition: true or false.
        (
            "f( c? a! )",
            "n += 1; n == 2",
            &["SUCCESS [check 1, start 2] n=1", "SUCCESS [check 1] n=2"],
        ),
        // 'FAILURE' fails an action like a world's failure.
        (
            "s( a! c? )",
            "n := n + 10; 'FAILURE'",
            &["FAILURE [start 1] n=10"],
        ),
    ];
    for (text, code, expected) in cases {
        check(text, code, expected);
    }
}

#[test]
fn a_bad_answer_is_an_error_naming_the_leaf_and_the_value() {
    let cases = [
        (
            "c?",
            "'RUNNING'",
            r#"gave the value "RUNNING", not true or false"#,
        ),
        (
            "a!",
            "'SUCCESS' .. 'ES'",
            r#"gave the value "SUCCESSES", not true, false or"#,
        ),
        ("a!", "'DONE'", r#"gave the value "DONE""#),
        ("a!", "missing + 1", "its answering script failed"),
    ];
    for (text, code, message) in cases {
        let (mut exec, mut world) = answered(text, 0, code);
        let Err(err) = exec.tick(&mut world).map(|r| r.root) else {
            panic!("{code} was taken");
        };
        let err = err.to_string();
        assert!(err.contains(message) && err.contains("#0"), "{code}: {err}");
    }
}
