//! GP and BO together (`bt_assistant::Together`) when GP's best leaves a goal unreached:
//! BO takes the goal subtrees GP dropped along, tunes them with its share of the time and
//! patience, and offers what it finds to GP.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

mod support;

use bt_assistant::{Together, TogetherParams};
use bt_core::params::ParamGuard;
use bt_core::prelude::*;
use bt_core::score::GoalStatus;
use std::collections::BTreeMap;
use support::*;

/// GP's best leaves goal b unreached and BO's own best climbs by clear steps far below it:
/// with `trailing_stalls` those gains lead nowhere and BO moves to GP's tree after
/// `patience` steps; without, or when GP's tree reaches every goal, they count and it stays.
#[test]
fn a_bo_trailing_a_best_that_misses_a_goal_counts_as_stalled() {
    let climbing: Vec<f64> = (0..200).map(|i| 1.0 + f64::from(i)).collect();
    // (goal b holds in GP's tree, trailing_stalls, BO moves to GP's tree)
    let cases = [
        (false, true, true),
        (false, false, false),
        (true, true, false),
    ];
    for (b_holds, trailing, moves) in cases {
        let gp_tree = tree("gp_tree");
        let gp = shaped_part(
            "gp",
            &[1000.0, 2000.0],
            (gp_tree.clone(), goals_a_and(b_holds)),
        );
        let params = TogetherParams::default().trailing_stalls(trailing);
        let moved = bo_moves_to(gp.0, &climbing, params, &gp_tree);
        assert_eq!(
            moved, moves,
            "b holds {b_holds}, trailing_stalls {trailing}"
        );
    }
}

/// After BO takes a dropped goal subtree along, it gets `kept_share` of the cost from its
/// move on, though GP's crumbs of gain give GP the credit; at `kept_share = floor` it gets
/// the floor's quarter.
#[test]
fn a_bo_tuning_a_subtree_it_took_along_gets_its_kept_share() {
    let goals = goals_a_and(false);
    // GP gains 0.01 a step after its first three; BO never gains after its first.
    let crumbs: Vec<f64> = (0..400).map(|i| 10.0 + 0.01 * f64::from(i)).collect();
    // (kept_share, least and most share of BO in the cost after its move)
    let cases = [(0.5, 0.45, 0.55), (0.25, 0.2, 0.3)];
    for (kept_share, least, most) in cases {
        let (g, _) = shaped_part("gp", &crumbs, (study_tree(DROPPED_B), goals.clone()));
        let (b, bo_told) = part("bo", &[5.0]);
        let params = TogetherParams::default()
            .patience(3)
            .kept_share(kept_share)
            .check()
            .unwrap();
        let mut t = Together::new(params, g, b);
        t.init(&study_tree(TWO_GOALS)).unwrap();
        let mut report = StepReport::default();
        while bo_told.lock().unwrap().inits.len() < 2 {
            report = t.step().unwrap();
        }
        let cost = |m: &BTreeMap<String, f64>| (m["gp_cost"], m["bo_cost"]);
        let (gp0, bo0) = cost(&report.metrics);
        for _ in 0..200 {
            report = t.step().unwrap();
        }
        let (gp1, bo1) = cost(&report.metrics);
        let share = (bo1 - bo0) / (gp1 - gp0 + bo1 - bo0);
        assert!(
            (least..=most).contains(&share),
            "kept_share {kept_share}: BO's share after its move {share:.2}"
        );
    }
}

/// The seed with goal subtrees a and b, and GP's shorter tree that dropped b's.
const TWO_GOALS: &str = "s( f( \"a\" in \"bowl\"? s( grasp \"a\"! place \"a\" in \"bowl\"! ) ) \
                         f( \"b\" in \"bowl\"? s( grasp \"b\"! place \"b\" in \"bowl\"! ) ) )";
const DROPPED_B: &str = "s( f( \"a\" in \"bowl\"? place \"a\" in \"bowl\"! ) )";

/// `steps` steps of GP gaining crumbs on a tree that leaves b unreached beside a BO of
/// `bo`'s scores (patience 3): what BO and GP were told.
fn beside_crumbs(bo: &[f64], params: TogetherParams, steps: usize) -> (Told, Told) {
    let crumbs: Vec<f64> = (0..1000).map(|i| 1e4 + 0.01 * f64::from(i)).collect();
    let (g, gp_told) = shaped_part("gp", &crumbs, (study_tree(DROPPED_B), goals_a_and(false)));
    let (b, bo_told) = part("bo", bo);
    let mut t = Together::new(params.patience(3).check().unwrap(), g, b);
    t.init(&study_tree(TWO_GOALS)).unwrap();
    for _ in 0..steps {
        t.step().unwrap();
    }
    let take =
        |told: &std::sync::Arc<std::sync::Mutex<Told>>| std::mem::take(&mut *told.lock().unwrap());
    (take(&bo_told), take(&gp_told))
}

/// A BO tuning the subtree it took along moves to GP's newer best only after
/// `kept_patience` steps without a gain of its own, not after `patience` (3 here): a
/// focused design would be cut off.
#[test]
fn a_bo_tuning_a_subtree_it_took_along_waits_kept_patience_before_it_moves_again() {
    // (kept_patience, least and most moves in 400 steps)
    let cases = [(600, 1, 1), (50, 2, 5), (3, 20, 400)];
    for (kept_patience, least, most) in cases {
        let params = TogetherParams::default().kept_patience(kept_patience);
        let (bo, _) = beside_crumbs(&[5.0], params, 400);
        let moves = bo.inits.len() - 1;
        assert!(
            (least..=most).contains(&moves),
            "kept_patience {kept_patience}: {moves} moves"
        );
    }
}

/// While BO tunes the subtree it took along, its own clear gains, though far below GP's
/// best, go into GP's population (`offer_kept`); not when off, and not before a move.
#[test]
fn a_bo_tuning_a_subtree_it_took_along_offers_its_gains_to_gp() {
    let climbing: Vec<f64> = (0..400).map(|i| 1.0 + f64::from(i)).collect();
    // (keep_goals, offer_kept, GP is offered BO's trees)
    let cases = [
        (true, true, true),
        (true, false, false),
        (false, true, false),
    ];
    for (keep, offer, offered) in cases {
        let params = TogetherParams::default().keep_goals(keep).offer_kept(offer);
        let (bo, gp) = beside_crumbs(&climbing, params, 100);
        assert!(bo.inits.len() >= 2, "BO moved to GP's tree");
        let from_bo = gp.injected.iter().filter(|t| t.contains("bo_")).count();
        assert_eq!(
            from_bo > 0,
            offered,
            "keep_goals {keep}, offer_kept {offer}: {from_bo} offered"
        );
    }
}

/// BO, stalled, moves to a GP tree that dropped goal b's subtree while b is unreached: with
/// `keep_goals` it takes b's subtree from the seed along and tunes only it (`focus_kept`),
/// its unguarded `robot near` expanded when the run has an expansion (`guard_kept`);
/// without `keep_goals` it takes the tree as it is; a GP tree that reaches every goal it
/// takes as it is.
#[test]
fn a_stalled_bo_takes_the_goal_subtrees_gps_best_dropped_along() {
    let seed = "s( f( \"a\" in \"bowl\"? s( grasp \"a\"! place \"a\" in \"bowl\"! ) ) \
                f( \"b\" in \"bowl\"? s( robot near \"b\"? grasp \"b\"! place \"b\" in \"bowl\"! ) ) )";
    let short = DROPPED_B;
    let b = "f( \"b\" in \"bowl\"? s( robot near \"b\"? grasp \"b\"! place \"b\" in \"bowl\"! ) )";
    let guarded_b = "f( \"b\" in \"bowl\"? s( f( robot near \"b\"? move to \"b\" (0.0, 0.5) 0.0! ) \
                     grasp \"b\"! place \"b\" in \"bowl\"! ) )";
    let with = |sub: &str| format!("s( f( \"a\" in \"bowl\"? place \"a\" in \"bowl\"! ) {sub} )");
    // Drives to what a `robot near` names.
    let expand = |leaf: &Leaf| -> Option<Node> {
        let ParamValue::Object(o) = leaf.params.values().next()? else {
            return None;
        };
        let sub = format!("f( robot near \"{o}\"? move to \"{o}\" (0.0, 0.5) 0.0! )");
        (leaf.behavior == "robot near").then(|| study_tree(&sub).root().clone())
    };
    struct Case<'a> {
        keep: bool,
        b_holds: bool,
        guard: bool,
        focus: bool,
        want: String,
        want_focus: Vec<&'a str>,
    }
    let check = |c: Case| {
        let goal = |goal: &str, holds| GoalStatus {
            goal: goal.into(),
            holds,
        };
        let goals = vec![
            goal("\"a\" in \"bowl\"?", true),
            goal("\"b\" in \"bowl\"?", c.b_holds),
        ];
        let (g, _) = shaped_part("gp", &[1.0, 2.0, 10.0], (study_tree(short), goals));
        let (bo, bo_told) = part("bo", &[5.0]);
        let params = TogetherParams::default()
            .patience(3)
            .keep_goals(c.keep)
            .guard_kept(c.guard)
            .focus_kept(c.focus)
            .check()
            .unwrap();
        let mut t = Together::new(params, g, bo).with_goal_expansion(Box::new(expand));
        t.init(&study_tree(seed)).unwrap();
        for _ in 0..30 {
            t.step().unwrap();
        }
        let told = bo_told.lock().unwrap();
        let moved: Vec<String> = told.init_trees.iter().map(show).collect();
        let what = format!(
            "keep {} holds {} guard {} focus {}",
            c.keep, c.b_holds, c.guard, c.focus
        );
        assert_eq!(
            moved,
            [show(&study_tree(seed)), show(&study_tree(&c.want))],
            "{what}"
        );
        let focus: Vec<String> = c.want_focus.iter().map(|t| show(&study_tree(t))).collect();
        assert_eq!(told.focus, [vec![], focus], "{what}");
    };
    let case = |keep, b_holds, guard, focus, want: String, want_focus| Case {
        keep,
        b_holds,
        guard,
        focus,
        want,
        want_focus,
    };
    check(case(
        true,
        false,
        true,
        true,
        with(guarded_b),
        vec![guarded_b],
    ));
    check(case(true, false, false, true, with(b), vec![b]));
    check(case(true, false, true, false, with(guarded_b), vec![]));
    check(case(false, false, true, true, short.into(), vec![]));
    check(case(true, true, true, true, short.into(), vec![]));
}
