//! Every term of docs/score.md through one `check` helper: a single observed tick, extrapolated
//! to 200 ticks, against the expected breakdown entry.

#![allow(clippy::panic, reason = "tests fail by panicking")]
use bt_core::prelude::*;
use bt_score::{Footprint, Goal, StudyScorer, Tolerances, Weights};

fn world(base: [f64; 3], held: Option<&str>, objects: &[(&str, [f64; 3], f64)]) -> WorldState {
    WorldState {
        base: base.into(),
        objects: objects
            .iter()
            .map(|(n, p, y)| ObjectState {
                name: n.to_string(),
                position: *p,
                yaw: *y,
            })
            .collect(),
        held: held.map(str::to_string),
    }
}

struct Tick {
    root: Status,
    tick: u64,
    failed: usize,
    running: Option<usize>,
    previous: Option<usize>,
    tcp: f64,
    base: f64,
}

const RUN: Tick = Tick {
    root: Status::Running,
    tick: 1,
    failed: 0,
    running: None,
    previous: None,
    tcp: 0.0,
    base: 0.0,
};

/// One observed tick of `goals` (the user's and the true ones), scored with `weights`.
fn episode(goals: Vec<Goal>, weights: Weights, w: &WorldState, t: Tick) -> bt_score::StudyScore {
    let mut s = StudyScorer::new(goals.clone(), goals, weights, Tolerances::default());
    s.observe(&Observation {
        tick: t.tick,
        tick_limit: 100,
        root: t.root,
        size: 3,
        depth: 2,
        failed_actions: t.failed,
        running_action: t.running,
        previous_action: t.previous,
        tcp_travel: t.tcp,
        base_travel: t.base,
        world: w,
        end: None,
        checks: bt_core::world::Checks::none(),
    });
    s.finish_report()
}

#[track_caller]
fn check(goals: Vec<Goal>, w: &WorldState, t: Tick, term: &str, expected: f64) {
    let r = episode(goals, Weights::default(), w, t);
    let got = r.breakdown[term];
    assert!(
        (got - expected).abs() < 1e-9,
        "{term}: got {got}, expected {expected}"
    );
    let sum: f64 = r
        .breakdown
        .iter()
        .filter(|(k, _)| k.as_str() != "true_goals")
        .map(|(_, v)| v)
        .sum();
    assert!(
        (sum - r.score).abs() < 1e-9,
        "the breakdown sums to the score"
    );
    assert!((r.net_score - (r.score - r.breakdown["length"] - r.breakdown["depth"])).abs() < 1e-9);
}

#[test]
fn tree_and_world_terms() {
    let w = world([0.0; 3], None, &[]);
    let held = world([0.0; 3], Some("cube"), &[("cube", [0.0; 3], 0.0)]);
    check(vec![], &w, RUN, "length", -0.1 * 3.0 * 200.0);
    check(vec![], &w, RUN, "depth", -0.01 * 2.0 * 200.0);
    check(
        vec![],
        &w,
        Tick {
            root: Status::Failure,
            ..RUN
        },
        "failed",
        -20.0 * 200.0,
    );
    // The timeout counts on the tick that reaches the limit; extrapolated from there.
    check(
        vec![],
        &w,
        Tick { tick: 100, ..RUN },
        "timeout",
        -30.0 * 101.0,
    );
    check(
        vec![],
        &w,
        Tick { failed: 2, ..RUN },
        "action_failure",
        -20.0 * 200.0,
    );
    check(
        vec![],
        &w,
        Tick {
            running: Some(2),
            previous: Some(5),
            ..RUN
        },
        "running_left",
        -50.0 * 200.0,
    );
    check(
        vec![],
        &w,
        Tick {
            running: Some(5),
            previous: Some(2),
            ..RUN
        },
        "running_left",
        0.0,
    );
    check(vec![], &held, RUN, "hand_not_empty", -200.0);
    check(
        vec![],
        &w,
        Tick {
            tcp: 0.1,
            base: 0.2,
            ..RUN
        },
        "energy",
        -20.0 * (0.1 + 10.0 * 0.2) * 200.0,
    );
}

#[test]
fn goal_terms() {
    let at = |off: [f64; 3], yaw: f64| Goal::AtPos {
        target: "a".into(),
        relative: "b".into(),
        offset: off,
        yaw,
    };
    let w = world(
        [0.0; 3],
        None,
        &[("a", [1.0, 0.0, 0.0], 0.0), ("b", [0.0, 0.0, 0.0], 0.0)],
    );
    check(vec![at([1.0, 0.0, 0.0], 0.0)], &w, RUN, "goals", 0.0);
    check(
        vec![at([0.0, 0.0, 0.0], 0.0)],
        &w,
        RUN,
        "goals",
        -25.0 * 200.0,
    );
    check(
        vec![at([1.0, 0.0, 0.0], 1.0)],
        &w,
        RUN,
        "goals",
        -10.0 * 200.0,
    );
    check(vec![at([1.01, 0.0, 0.0], 0.0)], &w, RUN, "goals", 0.0); // within 0.02 m
    let bowl = Footprint::Round {
        radius: 0.1,
        height: 0.1,
    };
    let inside = Goal::In {
        target: "a".into(),
        container: "c".into(),
        footprint: bowl,
    };
    let w_in = world(
        [0.0; 3],
        None,
        &[("a", [2.0, 0.0, 0.03], 0.0), ("c", [2.0, 0.0, 0.0], 0.0)],
    );
    check(vec![inside.clone()], &w_in, RUN, "goals", 0.0);
    let w_out = world(
        [0.0; 3],
        None,
        &[("a", [2.0, 1.0, 0.0], 0.0), ("c", [2.0, 0.0, 0.0], 0.0)],
    );
    check(vec![inside.clone()], &w_out, RUN, "goals", -25.0 * 200.0);
    let w_held = world(
        [0.0; 3],
        Some("a"),
        &[("a", [2.0, 0.0, 0.03], 0.0), ("c", [2.0, 0.0, 0.0], 0.0)],
    );
    check(
        vec![inside],
        &w_held,
        RUN,
        "goals",
        -25.0 * 0.03f64.cbrt() * 200.0,
    );
    let near = Goal::RobotNear { target: "c".into() };
    check(
        vec![near.clone()],
        &world([0.0; 3], None, &[("c", [4.0, 0.0, 0.0], 0.0)]),
        RUN,
        "goals",
        -25.0 * 2.0 * 200.0,
    );
    check(
        vec![near],
        &world([3.2, 0.0, 0.0], None, &[("c", [4.0, 0.0, 0.0], 0.0)]),
        RUN,
        "goals",
        0.0,
    );
    let robot_at = Goal::RobotAt {
        target: "c".into(),
        offset: [-1.0, 0.0],
        yaw: 0.5,
    };
    check(
        vec![robot_at],
        &world([3.0, 0.0, 0.0], None, &[("c", [4.0, 0.0, 0.0], 0.0)]),
        RUN,
        "goals",
        -10.0 * 0.5 * 200.0,
    );
    let grasped = Goal::Grasped {
        target: "a".into(),
        negated: false,
    };
    check(vec![grasped.clone()], &w, RUN, "goals", -200.0);
    check(
        vec![grasped],
        &world([0.0; 3], Some("a"), &[("a", [0.0; 3], 0.0)]),
        RUN,
        "goals",
        0.0,
    );
}

#[test]
fn yaw_errors_are_circular() {
    for (a, b, e) in [
        (3.1, -3.1, 2.0 * std::f64::consts::PI - 6.2),
        (0.0, 1.0, 1.0),
        (-1.0, 1.0, 2.0),
        (0.5, 0.5, 0.0),
    ] {
        assert!((bt_score::yaw_error(a, b) - e).abs() < 1e-9, "{a} {b}");
    }
}

#[test]
fn a_task_that_scores_no_yaw_reaches_a_turned_goal() {
    let turned = world(
        [0.0; 3],
        None,
        &[("a", [0.0, 0.0, 0.06], 1.57), ("b", [0.0; 3], 0.0)],
    );
    let goal = Goal::AtPos {
        target: "a".into(),
        relative: "b".into(),
        offset: [0.0, 0.0, 0.06],
        yaw: 0.0,
    };
    // (angle weight, the goal's yaw error scored on each tick, reached at the end)
    for (angle, yaw_term, reached) in [(-10.0, -10.0 * 1.57 * 200.0, false), (0.0, 0.0, true)] {
        let weights = Weights {
            angle,
            ..Weights::default()
        };
        let done = Tick {
            root: Status::Success,
            ..RUN
        };
        let r = episode(vec![goal.clone()], weights, &turned, done);
        assert!(
            (r.breakdown["goals"] - yaw_term).abs() < 1e-9,
            "angle weight {angle}"
        );
        assert_eq!(r.goals[0].holds, reached, "angle weight {angle}");
        assert_eq!(r.success(), reached, "angle weight {angle}");
    }
}
