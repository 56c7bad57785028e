//! BO confined to part of a tree (`Suggester::init_focused`): only the focused subtree's
//! parameters move, and the rest of the tree is simulated as it was given.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]
use bt_core::prelude::*;
use bt_sim::TaskSimulator;

/// The red cube's drive pushed off its approach (the focus), then a green-cube subtree
/// whose values BO must leave alone.
const TWO_SUBTREES: &str = r#"s( f( "red cube" at pos "yellow cube" (0.0, 0.0, 0.06) 0.0? s( f( grasped "red cube"? grasp "red cube"! ) f( robot near "yellow cube"? move to "yellow cube" (-0.9, 0.9) 3.0! ) place "red cube" at "yellow cube" (0.0, 0.0, 0.06) 0.0! ) ) f( "green cube" in "bowl"? s( grasp "green cube"! move to "bowl" (0.3, -0.4) 1.57! place "green cube" in "bowl"! ) ) )"#;

fn study_tree(text: &str) -> BehaviorTree {
    bt_core::format::string::from_str(text, &NodeLibrary::study(), &Origin::Code).unwrap()
}

#[test]
fn a_focused_bo_moves_only_the_focused_subtree() {
    let sim = TaskSimulator::load("cubes_and_bowl").unwrap();
    let lib = NodeLibrary::study();
    let seed = study_tree(TWO_SUBTREES);
    let [first, second] = [0, 1].map(|i| seed.root().children()[i].clone());
    let show = |n: &Node| {
        export(
            &BehaviorTree::new(n.clone()).unwrap(),
            &lib,
            Format::StringForm,
        )
    };
    let run = |focus: &[NodeId]| {
        let mut bo = bt_bo::Bo::new(
            bt_bo::BoParams::default().seed(1).check().unwrap(),
            lib.clone(),
            &sim,
            || sim.scorer(None),
        );
        bo.init_focused(&seed, focus).unwrap();
        let vars: Vec<NodeId> = bo.variables().iter().map(|v| v.node).collect();
        for _ in 0..25 {
            bo.step().unwrap();
        }
        (vars, bo.best().unwrap().clone())
    };
    let inside: Vec<NodeId> = first.preorder().iter().map(|n| n.id()).collect();
    let (vars, best) = run(&[first.id()]);
    // The drive's offset and angle, the place's offset and angle: 7, all in the focus.
    assert_eq!(vars.len(), 7);
    assert!(vars.iter().all(|v| inside.contains(v)), "{vars:?}");
    assert_eq!(show(&best.tree.root().children()[1]), show(&second));
    let start = sim.episode(&seed, &mut sim.scorer(None)).unwrap().value;
    assert!(best.score.value > start, "{start} -> {}", best.score.value);
    // No focus, or one that holds no variable: every parameter of the tree.
    let all = bt_core::param_vector::variables(&seed, &lib).len();
    assert!(all > 7);
    assert_eq!(run(&[]).0.len(), all);
    let goal = first.children()[0].id();
    assert_eq!(run(&[goal]).0.len(), all);
}

/// A focused run saved and restored into a BO started from another tree (the planned one,
/// where the run had moved since) goes on as if never stopped.
#[test]
fn a_focused_run_continues_from_its_snapshot_after_another_seed() {
    let sim = TaskSimulator::load("cubes_and_bowl").unwrap();
    let lib = NodeLibrary::study();
    let tree = study_tree(TWO_SUBTREES);
    let other = study_tree(
        r#"s( f( "green cube" in "bowl"? s( grasp "green cube"! place "green cube" in "bowl"! ) ) )"#,
    );
    let new_bo = || {
        bt_bo::Bo::new(
            bt_bo::BoParams::default().seed(2).check().unwrap(),
            lib.clone(),
            &sim,
            || sim.scorer(None),
        )
    };
    let mut a = new_bo();
    a.init_focused(&tree, &[tree.root().children()[0].id()])
        .unwrap();
    for _ in 0..12 {
        a.step().unwrap();
    }
    let saved = a.snapshot().unwrap();
    let mut b = new_bo();
    b.init(&other).unwrap();
    b.restore(&saved).unwrap();
    assert_eq!(
        b.variables().len(),
        7,
        "the focus came back with the snapshot"
    );
    // The restored run's first step simulates its best again; then both go on alike.
    b.step().unwrap();
    for _ in 0..6 {
        a.step().unwrap();
        b.step().unwrap();
    }
    let score = |bo: &bt_bo::Bo<'_, _, _>| bo.best().unwrap().score.value.to_bits();
    assert_eq!(score(&a), score(&b));
    assert_eq!(a.samples().1, b.samples().1);
}

/// A focused run moved to the same tree with other values in its focus goes on with its
/// samples; moved to one whose values outside the focus changed, it starts again, since
/// its samples scored the rest of the tree at the old values.
#[test]
fn a_focused_run_starts_again_when_the_rest_of_the_tree_moved() {
    let sim = TaskSimulator::load("cubes_and_bowl").unwrap();
    let lib = NodeLibrary::study();
    let tree = study_tree(TWO_SUBTREES);
    // (the tree moved to, samples kept)
    let cases = [
        (
            TWO_SUBTREES.replace("(-0.9, 0.9) 3.0", "(-0.5, 0.8) 3.0"),
            true,
        ),
        (
            TWO_SUBTREES.replace("(0.3, -0.4) 1.57", "(0.3, -0.5) 1.57"),
            false,
        ),
    ];
    for (moved, kept) in cases {
        let mut bo = bt_bo::Bo::new(
            bt_bo::BoParams::default().seed(3).check().unwrap(),
            lib.clone(),
            &sim,
            || sim.scorer(None),
        );
        bo.init_focused(&tree, &[tree.root().children()[0].id()])
            .unwrap();
        for _ in 0..8 {
            bo.step().unwrap();
        }
        let before = bo.samples().1.len();
        assert!(before >= 6, "{before} samples");
        let next = study_tree(&moved);
        bo.init_focused(&next, &[next.root().children()[0].id()])
            .unwrap();
        let after = bo.samples().1.len();
        assert_eq!(
            after == before,
            kept,
            "{moved}: {before} then {after} samples"
        );
        assert_eq!(after == 0, !kept, "{moved}");
    }
}

/// A focused run's first points after its given values are uniform over the focus
/// (`focused_design`): the same whatever values the subtree came with, and spread over
/// each variable's range; without the design they are drawn around the given values.
#[test]
fn a_focused_run_starts_with_uniform_points_whatever_values_it_was_given() {
    let sim = TaskSimulator::load("cubes_and_bowl").unwrap();
    let lib = NodeLibrary::study();
    let elsewhere = TWO_SUBTREES.replace("(-0.9, 0.9) 3.0", "(0.5, -0.5) 3.0");
    let points = |text: &str, design: usize| {
        let tree = study_tree(text);
        let params = bt_bo::BoParams::default()
            .seed(4)
            .focused_design(design)
            .focused_uniform(1.0);
        let mut bo = bt_bo::Bo::new(params.check().unwrap(), lib.clone(), &sim, || {
            sim.scorer(None)
        });
        bo.init_focused(&tree, &[tree.root().children()[0].id()])
            .unwrap();
        for _ in 0..40 {
            bo.step().unwrap();
        }
        // The first sample is the given values.
        bo.samples().0[1..].to_vec()
    };
    // (focused_design, the same points from either values)
    for (design, same) in [(300, true), (0, false)] {
        let (a, b) = (points(TWO_SUBTREES, design), points(&elsewhere, design));
        assert_eq!(a.len(), 39, "design {design}: one new sample a step");
        assert_eq!(a == b, same, "design {design}");
        if same {
            for k in 0..a[0].len() {
                let (lo, hi) = a
                    .iter()
                    .map(|x| x[k])
                    .fold((1.0_f64, 0.0_f64), |(l, h), v| (l.min(v), h.max(v)));
                assert!(
                    lo < 0.1 && hi > 0.9,
                    "variable {k} spans {lo:.2} to {hi:.2}"
                );
            }
        }
    }
}
