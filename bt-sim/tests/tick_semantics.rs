//! Tick semantics as a table: each case is a tree in the string form over two scripted
//! behaviours (`c?` a condition, `a!` an action), the scripts of its leaves (one letter per
//! call: S success, F failure, R running; the last repeats), and the expected trace: per
//! tick the root status and the leaf calls (`cN` check, `sN` start, `rN` resume, `hN` halt,
//! N = pre-order index). Every expectation was cross-checked against BehaviorTree.CPP with
//! `.ci/btcpp_compare.py`.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]
use bt_core::prelude::*;
use bt_core::testing::{LeafCall, ScriptedWorld};

fn library() -> NodeLibrary {
    bt_core::testing::scripted_library()
}

fn status(ch: char) -> Status {
    match ch {
        'S' => Status::Success,
        'F' => Status::Failure,
        'R' => Status::Running,
        other => panic!("bad script letter {other}"),
    }
}

/// Runs `tree` with `scripts` (leaf index -> letters) and compares with `expected`: one
/// entry per tick, `"ROOT: calls..."`.
#[track_caller]
fn check(tree: &str, scripts: &[(u32, &str)], expected: &[&str]) {
    let lib = library();
    let t = import(tree, &lib, Format::StringForm, &Origin::Text("case".into()))
        .expect("case parses")
        .tree;
    let mut world = ScriptedWorld::new();
    for (id, s) in scripts {
        world = world.script(NodeId(*id), &s.chars().map(status).collect::<Vec<_>>());
    }
    let mut exec = Executor::new(&t, &lib).expect("case compiles");
    let mut got = Vec::new();
    for _ in expected {
        let before = world.calls.len();
        let root = exec
            .tick(&mut world)
            .expect("tick")
            .root
            .expect("root ticked");
        let calls: Vec<String> = world.calls[before..]
            .iter()
            .map(|c| {
                // c12, s3, r3, h3: the verb's first letter and the leaf.
                let (verb, id) = c.parts();
                format!("{}{}", &verb[..1], id.0)
            })
            .collect();
        let root = match root {
            Status::Success => "S",
            Status::Failure => "F",
            Status::Running => "R",
            Status::Skipped => "K",
        };
        got.push(
            format!("{root}: {}", calls.join(" "))
                .trim_end()
                .to_string(),
        );
    }
    assert_eq!(got, expected, "tree {tree}");
}

#[test]
fn reactive_sequence() {
    // Restart at child 0 every tick.
    check(
        "s( c? a! )",
        &[(1, "S"), (2, "RRS")],
        &["R: c1 s2", "R: c1 r2", "S: c1 r2"],
    );
    // A condition that turns false halts the running action.
    check(
        "s( c? a! )",
        &[(1, "SF"), (2, "R")],
        &["R: c1 s2", "F: c1 h2"],
    );
    // All children succeed in one tick.
    check("s( c? c? a! )", &[], &["S: c1 c2 s3", "S: c1 c2 s3"]);
    // A failing first child stops the sequence.
    check("s( c? a! )", &[(1, "F")], &["F: c1", "F: c1"]);
    // A failing action fails the sequence and is started afresh next tick.
    check("s( a! )", &[(1, "RFR")], &["R: s1", "F: r1", "R: s1"]);
    // A later child running halts an earlier running child (pre-emption within the sequence).
    check(
        "s( f( c? a! ) a! )",
        &[(2, "F"), (3, "RSR"), (4, "R")],
        &["R: c2 s3", "R: c2 r3 s4", "R: c2 s3 h4"],
    );
}

#[test]
fn reactive_fallback() {
    check(
        "f( c? a! )",
        &[(1, "F"), (2, "RS")],
        &["R: c1 s2", "S: c1 r2", "S: c1 s2"],
    );
    // The condition becomes true: the running action is pre-empted and halted.
    check(
        "f( c? a! )",
        &[(1, "FS"), (2, "R")],
        &["R: c1 s2", "S: c1 h2"],
    );
    check("f( c? c? )", &[(1, "F"), (2, "F")], &["F: c1 c2"]);
    check("f( c? a! )", &[(1, "S")], &["S: c1", "S: c1"]);
    // The action fails: the fallback fails.
    check("f( c? a! )", &[(1, "F"), (2, "F")], &["F: c1 s2"]);
    // The study's pattern: goal condition, else the subtree that achieves it.
    check(
        "f( c? s( c? a! ) )",
        &[(1, "FFS"), (3, "S"), (4, "R")],
        &["R: c1 c3 s4", "R: c1 c3 r4", "S: c1 h4"],
    );
}

#[test]
fn sequence_with_memory_resumes() {
    // BT.CPP `Sequence`: does not re-check earlier children while one runs.
    check(
        "sm( c? a! )",
        &[(2, "RRSR")],
        &["R: c1 s2", "R: r2", "S: r2", "R: c1 s2"],
    );
    // After a failure it restarts from child 0.
    check(
        "sm( c? a! a! )",
        &[(2, "S"), (3, "RFR")],
        &["R: c1 s2 s3", "F: r3", "R: c1 s2 s3"],
    );
    // Halting resets it: after an outer reactive sequence halts it, it starts at child 0.
    check(
        "s( c? sm( c? a! ) )",
        &[(1, "SFS"), (4, "R")],
        &["R: c1 c3 s4", "F: c1 h4", "R: c1 c3 s4"],
    );
}

#[test]
fn sequence_star_keeps_place_after_failure() {
    // BT.CPP `SequenceWithMemory`: a failed child is retried next tick, earlier ones are not.
    check(
        "ss( c? c? )",
        &[(1, "S"), (2, "FS")],
        &["F: c1 c2", "S: c2", "S: c1 c2"],
    );
    // It yields after a child that completed within the tick (BT.CPP wakes it up at once).
    check("ss( c? a! )", &[(2, "R")], &["R: c1 s2", "R: r2"]);
    // Halted, it keeps its place too.
    check(
        "s( c? ss( a! a! ) )",
        &[(1, "SSFS"), (3, "S"), (4, "R")],
        &["R: c1 s3 c1 s4", "F: c1 h4", "R: c1 s4", "R: c1 r4"],
    );
}

#[test]
fn fallback_with_memory() {
    check(
        "fm( c? a! )",
        &[(1, "FS"), (2, "RS")],
        &["R: c1 s2", "S: r2", "S: c1"],
    );
    check(
        "fm( c? c? )",
        &[(1, "F"), (2, "F")],
        &["F: c1 c2", "F: c1 c2"],
    );
    check("fm( a! c? )", &[(1, "F"), (2, "S")], &["S: s1 c2"]);
}

#[test]
fn parallel_thresholds() {
    // Default (all must succeed, one failure fails).
    check(
        "p( a! a! )",
        &[(1, "RS"), (2, "RRS")],
        &["R: s1 s2", "R: r1 r2", "S: r2"],
    );
    check("p( a! a! )", &[(1, "R"), (2, "F")], &["F: s1 s2 h1"]);
    // One success is enough: the other child is halted.
    check(
        "p:1:2( a! a! )",
        &[(1, "RS"), (2, "R")],
        &["R: s1 s2", "S: r1 h2"],
    );
    // Two failures needed to fail.
    check(
        "p:2:2( a! a! a! )",
        &[(1, "F"), (2, "R"), (3, "F")],
        &["F: s1 s2 s3 h2"],
    );
    // Success impossible: fails before the failure threshold.
    check(
        "p:2:3( a! a! a! )",
        &[(1, "F"), (2, "R"), (3, "F")],
        &["F: s1 s2 s3 h2"],
    );
    // Completed children are not ticked again.
    check("p( c? a! )", &[(2, "RRS")], &["R: c1 s2", "R: r2", "S: r2"]);
}

#[test]
fn decorators() {
    check("inverter( c? )", &[(1, "SF")], &["F: c1", "S: c1"]);
    check("~c?", &[(1, "F")], &["S: c1"]);
    check("inverter( a! )", &[(1, "RS")], &["R: s1", "F: r1"]);
    check("force_success( a! )", &[(1, "RF")], &["R: s1", "S: r1"]);
    check("force_failure( c? )", &[(1, "S")], &["F: c1"]);
    // Repeat: one cycle per wake-up, all within one tick for instant children.
    check("repeat:3( c? )", &[], &["S: c1 c1 c1"]);
    check("repeat:3( c? )", &[(1, "SF")], &["F: c1 c1"]);
    check(
        "repeat:2( a! )",
        &[(1, "RSRS")],
        &["R: s1", "R: r1 s1", "S: r1"],
    );
    // Retry: up to N attempts.
    check("retry:3( c? )", &[(1, "FFS")], &["S: c1 c1 c1"]);
    check("retry:2( c? )", &[(1, "F")], &["F: c1 c1"]);
    check(
        "retry:2( a! )",
        &[(1, "RFRS")],
        &["R: s1", "R: r1 s1", "S: r1"],
    );
    // Timeout counts ticks: a child still running after 2 ticks is halted and fails.
    check(
        "timeout:2( a! )",
        &[(1, "R")],
        &["R: s1", "R: r1", "F: h1", "R: s1"],
    );
    check("timeout:3( a! )", &[(1, "RS")], &["R: s1", "S: r1"]);
}

#[test]
fn halting_inside_decorators_and_nesting() {
    // A pre-empted decorator halts its running child.
    check(
        "f( c? repeat:5( a! ) )",
        &[(1, "FS"), (3, "R")],
        &["R: c1 s3", "S: c1 h3"],
    );
    check(
        "f( c? timeout:9( a! ) )",
        &[(1, "FS"), (3, "R")],
        &["R: c1 s3", "S: c1 h3"],
    );
    // A running parallel inside a reactive sequence is halted as a whole.
    check(
        "s( c? p( a! a! ) )",
        &[(1, "SF"), (3, "R"), (4, "R")],
        &["R: c1 s3 s4", "F: c1 h3 h4"],
    );
}

/// An action whose postcondition already holds succeeds without being started.
#[test]
fn actions_check_their_postcondition_first() {
    let lib = NodeLibrary::study();
    let tree = import(
        r#"s( grasp "red cube"! )"#,
        &lib,
        Format::StringForm,
        &Origin::Code,
    )
    .expect("parses")
    .tree;
    let mut world = ScriptedWorld::for_tree(&tree).postcondition(NodeId(1), true);
    let mut exec = Executor::new(&tree, &lib).expect("compiles");
    assert_eq!(
        exec.tick(&mut world).expect("tick").root,
        Some(Status::Success)
    );
    assert!(
        world.calls.is_empty(),
        "grasp must not start: {:?}",
        world.calls
    );

    // Running, then the postcondition comes to hold: success, and the action is halted.
    let mut world = ScriptedWorld::for_tree(&tree).script(NodeId(1), &[Status::Running]);
    let mut exec = Executor::new(&tree, &lib).expect("compiles");
    assert_eq!(
        exec.tick(&mut world).expect("tick").root,
        Some(Status::Running)
    );
    let mut world = world.postcondition(NodeId(1), true);
    let report = exec.tick(&mut world).expect("tick");
    assert_eq!(report.root, Some(Status::Success));
    assert_eq!(report.halted, vec![1]);
    assert_eq!(
        world.calls,
        vec![LeafCall::Start(NodeId(1)), LeafCall::Halt(NodeId(1))]
    );
}

/// Every node's status of this tick is readable; nodes not ticked are `None`.
#[test]
fn statuses_of_the_tick() {
    let lib = library();
    let t = import("f( c? a! c? )", &lib, Format::StringForm, &Origin::Code)
        .expect("parses")
        .tree;
    let mut world = ScriptedWorld::new()
        .script(NodeId(1), &[Status::Failure])
        .script(NodeId(2), &[Status::Running]);
    let mut exec = Executor::new(&t, &lib).expect("compiles");
    let r = exec.tick(&mut world).expect("tick");
    assert_eq!(
        r.statuses,
        vec![
            Some(Status::Running),
            Some(Status::Failure),
            Some(Status::Running),
            None
        ]
    );
    assert_eq!(r.running_action, Some(2));
}

/// Decorators that cycle within a tick for ever (`retry:-1` over a failing
/// condition, `repeat:-1` over a succeeding one, two billion cycles) used to hang inside
/// one tick. Now a tick re-ticks at most `MAX_WAKE_UPS` times, yields Running and the next
/// tick goes on where it stopped.
#[test]
fn endless_decorator_cycles_yield_to_the_next_tick() {
    use bt_core::tick::MAX_WAKE_UPS;
    let lib = library();
    let per_tick = MAX_WAKE_UPS as usize + 1;
    for (tree, script) in [
        ("retry:-1( c? )", "F"),
        ("repeat:-1( c? )", "S"),
        ("repeat:2000000000( c? )", "S"),
        ("s( repeat:-1( c? ) a! )", "S"),
    ] {
        let t = import(tree, &lib, Format::StringForm, &Origin::Code)
            .unwrap()
            .tree;
        let world = ScriptedWorld::new().script(
            NodeId(1 + tree.starts_with("s(") as u32),
            &[status(script.chars().next().unwrap())],
        );
        let mut world = world;
        let mut exec = Executor::new(&t, &lib).unwrap();
        for tick in 1..=3 {
            let before = world.calls.len();
            let root = exec.tick(&mut world).unwrap().root;
            assert_eq!(root, Some(Status::Running), "{tree} tick {tick}");
            assert_eq!(world.calls.len() - before, per_tick, "{tree} tick {tick}");
        }
    }
    // The same through BT.CPP XML: RetryUntilSuccessful num_attempts="-1".
    let xml = r#"<root BTCPP_format="4"><BehaviorTree ID="T"><RetryUntilSuccessful num_attempts="-1"><C/></RetryUntilSuccessful></BehaviorTree></root>"#;
    let t = import(xml, &lib, Format::Xml, &Origin::Code).unwrap().tree;
    let mut world = ScriptedWorld::new().script(NodeId(1), &[Status::Failure]);
    let mut exec = Executor::new(&t, &lib).unwrap();
    assert_eq!(exec.tick(&mut world).unwrap().root, Some(Status::Running));
    assert_eq!(world.calls.len(), per_tick);
    // A repeat that ends within the bound still completes in its tick, as in BT.CPP.
    check("repeat:3( c? )", &[], &["S: c1 c1 c1"]);
    // One that needs more cycles than the bound completes a tick later.
    let t = import("repeat:100( c? )", &lib, Format::StringForm, &Origin::Code)
        .unwrap()
        .tree;
    let mut world = ScriptedWorld::new();
    let mut exec = Executor::new(&t, &lib).unwrap();
    assert_eq!(exec.tick(&mut world).unwrap().root, Some(Status::Running));
    assert_eq!(exec.tick(&mut world).unwrap().root, Some(Status::Success));
    assert_eq!(world.calls.len(), 100);
}

/// The same in physics: an episode of an endless retry ends at the tick limit.
#[test]
fn an_endless_retry_times_out_in_physics() {
    let sim = bt_sim::TaskSimulator::load("cubes_and_bowl").unwrap();
    for text in [
        r#"retry:-1( grasped "red cube"? )"#,
        r#"repeat:-1( ~grasped "red cube"? )"#,
    ] {
        let t = import(text, sim.library(), Format::StringForm, &Origin::Code)
            .unwrap()
            .tree;
        let score = sim.episode(&t, &mut sim.scorer(None)).unwrap();
        assert_eq!(score.end, Some(EpisodeEnd::Timeout), "{text}");
    }
}
