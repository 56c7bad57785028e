//! Resumed episodes, case by case: a child that renumbers its nodes, asks other conditions,
//! runs past its parent's end or differs in its first action gets a whole episode's score
//! and end state, and replays what it shares with its parent.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]
use bt_core::prelude::*;
use bt_sim::{ResumeStats, TaskSimulator};

/// How much of the child should be replayed.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Expect {
    /// Every tick: no physics at all.
    All,
    /// Some ticks, then physics.
    Some,
    /// None: the first action differs.
    Nothing,
}

fn check(parent: &str, child: &str, expect: Expect) {
    let sim = TaskSimulator::load("cubes_and_bowl").unwrap();
    let tree = |t: &str| {
        import(t, sim.library(), Format::StringForm, &Origin::Code)
            .unwrap()
            .tree
    };
    let (parent_tree, child_tree) = (tree(parent), tree(child));
    let (_, trace, _) = sim
        .resumed_episode(&parent_tree, None, true, &mut sim.scorer(None))
        .unwrap();
    let (score, child_trace, stats) = sim
        .resumed_episode(&child_tree, trace.as_ref(), true, &mut sim.scorer(None))
        .unwrap();
    let whole = sim.episode(&child_tree, &mut sim.scorer(None)).unwrap();
    assert_eq!(format!("{score:?}"), format!("{whole:?}"), "{child}");
    let mut ep = sim.start(&child_tree).unwrap();
    while ep.end().is_none() {
        ep.tick().unwrap();
    }
    let end = TaskSimulator::recorded_end(child_trace.as_ref().unwrap());
    assert_eq!(
        end,
        Some(&ep.world().sim_state().world),
        "{child}: end state"
    );
    let ResumeStats {
        replayed,
        simulated,
        ..
    } = stats;
    assert_eq!(replayed + simulated, ep.ticks(), "{child}: {stats:?}");
    let got = match (replayed, simulated) {
        (_, 0) => Expect::All,
        (0, _) => Expect::Nothing,
        _ => Expect::Some,
    };
    assert_eq!(got, expect, "{child}: {stats:?}");
}

const GREEN_IN_BOWL: &str = r#"s( move to "green cube" (-0.5, 0.0) 0.0! grasp "green cube"! move to "bowl" (-0.5, 0.0) 0.0! place "green cube" in "bowl"! )"#;

#[test]
fn children_resume_as_far_as_they_match() {
    let cases = [
        // A wrapper before the first action renumbers every node; the calls stay the same.
        (
            GREEN_IN_BOWL,
            r#"s( f( "green cube" in "bowl"? move to "green cube" (-0.5, 0.0) 0.0! ) grasp "green cube"! move to "bowl" (-0.5, 0.0) 0.0! place "green cube" in "bowl"! )"#,
            Expect::All,
        ),
        // Another condition is answered from the recorded states: it holds after the grasp.
        (
            GREEN_IN_BOWL,
            r#"s( move to "green cube" (-0.5, 0.0) 0.0! grasp "green cube"! grasped "green cube"? move to "bowl" (-0.5, 0.0) 0.0! place "green cube" in "bowl"! )"#,
            Expect::All,
        ),
        // A condition that now fails ends the child in the tick its grasp ends, before the
        // parent's next move: that tick's state is not the parent's, so it is simulated
        // (from the last snapshot).
        (
            GREEN_IN_BOWL,
            r#"s( move to "green cube" (-0.5, 0.0) 0.0! grasp "green cube"! grasped "red cube"? move to "bowl" (-0.5, 0.0) 0.0! place "green cube" in "bowl"! )"#,
            Expect::Some,
        ),
        // A condition that fails at the end of the parent's last tick ends the child in the
        // replay.
        (
            GREEN_IN_BOWL,
            r#"s( move to "green cube" (-0.5, 0.0) 0.0! grasp "green cube"! move to "bowl" (-0.5, 0.0) 0.0! place "green cube" in "bowl"! grasped "green cube"? )"#,
            Expect::All,
        ),
        // Past the parent's end: the grasp replayed, the rest simulated from the end.
        (
            r#"s( move to "green cube" (-0.5, 0.0) 0.0! grasp "green cube"! grasped "green cube"? )"#,
            GREEN_IN_BOWL,
            Expect::Some,
        ),
        // The last action differs: the others replayed.
        (
            GREEN_IN_BOWL,
            r#"s( move to "green cube" (-0.5, 0.0) 0.0! grasp "green cube"! move to "bowl" (-0.5, 0.0) 0.0! place "green cube" at "yellow cube" (0.0, 0.0, 0.06) 0.0! )"#,
            Expect::Some,
        ),
        // The first action differs.
        (
            GREEN_IN_BOWL,
            r#"s( move to "red cube" (-0.5, 0.0) 0.0! grasp "red cube"! )"#,
            Expect::Nothing,
        ),
    ];
    for (parent, child, expect) in cases {
        check(parent, child, expect);
    }
}
