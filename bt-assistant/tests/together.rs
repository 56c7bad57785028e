//! GP and BO together (`bt_assistant::Together`) over scripted parts: which part steps, what
//! is shared between them, the settings' rules and a snapshot that continues the schedule.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_assistant::{Together, TogetherParams};
use bt_core::params::ParamGuard;
use bt_core::prelude::*;
use bt_core::score::GoalStatus;
use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};

/// What a scripted part was told from outside.
#[derive(Debug, Default)]
struct Told {
    inits: Vec<String>,
    init_trees: Vec<BehaviorTree>,
    /// The subtrees each init confined the part to (empty: the whole tree).
    focus: Vec<Vec<String>>,
    injected: Vec<String>,
}

/// A part whose best score after its k-th step is `scores[k]` (the last one repeated), its
/// tree a one-leaf Sequence naming its score.
struct Scripted {
    name: &'static str,
    scores: Vec<f64>,
    /// The work each step reports besides its one episode.
    work: f64,
    steps: usize,
    best: Option<Candidate>,
    told: Arc<Mutex<Told>>,
    /// The tree and goals of every best instead of a leaf naming the score.
    shape: Option<(BehaviorTree, Vec<GoalStatus>)>,
}

fn tree(label: &str) -> BehaviorTree {
    BehaviorTree::new(Node::sequence(vec![Node::leaf(Leaf::action(label, []))])).unwrap()
}

fn label(t: &BehaviorTree) -> String {
    format!("{t:?}")
}

impl Suggester for Scripted {
    fn init(&mut self, seed: &BehaviorTree) -> Result<(), CoreError> {
        let mut told = self.told.lock().unwrap();
        told.inits.push(label(seed));
        told.init_trees.push(seed.clone());
        told.focus.push(Vec::new());
        Ok(())
    }
    fn init_focused(&mut self, seed: &BehaviorTree, focus: &[NodeId]) -> Result<(), CoreError> {
        self.init(seed)?;
        let shown = focus
            .iter()
            .map(|id| show(&BehaviorTree::new(seed.find(*id).unwrap().clone()).unwrap()))
            .collect();
        *self.told.lock().unwrap().focus.last_mut().unwrap() = shown;
        Ok(())
    }
    fn step(&mut self) -> Result<StepReport, CoreError> {
        let score = self.scores[self.steps.min(self.scores.len() - 1)];
        self.steps += 1;
        if self.best.as_ref().is_none_or(|b| score > b.score.value) {
            let (tree, goals) = match &self.shape {
                Some((t, g)) => (t.clone(), g.clone()),
                None => (tree(&format!("{}_{score}", self.name)), vec![]),
            };
            let score = Score {
                value: score,
                goals,
                ..Score::default()
            };
            self.best = Some(Candidate { tree, score });
        }
        let mut report = StepReport {
            evaluations: 1,
            work: self.work,
            ..StepReport::default()
        };
        report.metrics.insert("step".into(), self.steps as f64);
        Ok(report)
    }
    fn best(&self) -> Option<&Candidate> {
        self.best.as_ref()
    }
    fn inject(&mut self, tree: &BehaviorTree) -> Result<bool, CoreError> {
        self.told.lock().unwrap().injected.push(label(tree));
        Ok(true)
    }
    fn snapshot(&self) -> Option<serde_json::Value> {
        Some(serde_json::json!({ "steps": self.steps }))
    }
    fn restore(&mut self, snapshot: &serde_json::Value) -> Result<(), CoreError> {
        self.steps = snapshot["steps"].as_u64().unwrap() as usize;
        Ok(())
    }
}

type Parts = (bt_assistant::Part<'static>, Arc<Mutex<Told>>);

fn part(name: &'static str, scores: &[f64]) -> Parts {
    costly_part(name, scores, 0.0)
}

/// A part whose every step also reports `work` episodes' worth of computing.
fn costly_part(name: &'static str, scores: &[f64], work: f64) -> Parts {
    scripted(name, scores, work, None)
}

/// A part whose every best is `shape`'s tree and goals (with its own score).
fn shaped_part(
    name: &'static str,
    scores: &[f64],
    shape: (BehaviorTree, Vec<GoalStatus>),
) -> Parts {
    scripted(name, scores, 0.0, Some(shape))
}

fn scripted(
    name: &'static str,
    scores: &[f64],
    work: f64,
    shape: Option<(BehaviorTree, Vec<GoalStatus>)>,
) -> Parts {
    let told = Arc::new(Mutex::new(Told::default()));
    let s = Scripted {
        name,
        scores: scores.to_vec(),
        work,
        steps: 0,
        best: None,
        told: told.clone(),
        shape,
    };
    ((name.to_string(), Box::new(s)), told)
}

/// Runs `steps` steps; the part of each.
fn run(t: &mut Together<'_>, steps: usize) -> Vec<String> {
    t.init(&tree("seed")).unwrap();
    (0..steps)
        .map(|_| {
            t.step().unwrap();
            t.last_part().unwrap().to_string()
        })
        .collect()
}

fn count(by: &[String], name: &str) -> usize {
    by.iter().filter(|p| *p == name).count()
}

#[test]
fn the_part_that_improves_takes_the_steps_and_the_floor_keeps_the_other() {
    // (structure scores, parameter scores, least gp steps of 40, least bo steps of 40)
    let climbing: Vec<f64> = (0..100).map(f64::from).collect();
    let flat = [0.0];
    let cases: [(&[f64], &[f64], usize, usize); 3] = [
        (&climbing, &flat, 28, 10),
        (&flat, &climbing, 10, 28),
        (&flat, &flat, 20, 20),
    ];
    for (i, (gp, bo, least_gp, least_bo)) in cases.into_iter().enumerate() {
        let (g, _) = part("gp", gp);
        let (b, _) = part("bo", bo);
        let mut t = Together::new(TogetherParams::default().check().unwrap(), g, b);
        let by = run(&mut t, 40);
        let (n_gp, n_bo) = (count(&by, "gp"), count(&by, "bo"));
        assert!(
            n_gp >= least_gp && n_bo >= least_bo,
            "case {i}: gp {n_gp}, bo {n_bo} steps"
        );
        assert_eq!(n_gp + n_bo, 40);
    }
}

#[test]
fn the_schedule_shares_cost_not_steps_when_one_part_reports_work() {
    // BO's steps cost 10 (one episode and 9 of work), GP's 1. (gp scores, bo scores, least
    // gp steps, most bo steps, least bo cost share) over 110 steps.
    let climbing: Vec<f64> = (0..200).map(f64::from).collect();
    let flat = [0.0];
    type Case<'a> = (&'a [f64], &'a [f64], usize, usize, f64);
    let cases: [Case<'_>; 3] = [
        // Neither gains: the cost is split evenly, so GP takes ten steps to BO's one.
        (&flat, &flat, 95, 15, 0.4),
        // GP gains every step: BO is held at its floor, a quarter of the cost (one BO step
        // more or less moves the share by about 0.07).
        (&climbing, &flat, 100, 6, 0.15),
        // BO gains every step: it takes the cost but for GP's floor, about 3 GP steps to
        // each of its own.
        (&flat, &climbing, 75, 35, 0.65),
    ];
    for (i, (gp, bo, least_gp, most_bo, least_share)) in cases.into_iter().enumerate() {
        let m = metrics_after(gp, (bo, 9.0), 110);
        let (n_gp, n_bo) = (m["gp_steps"] as usize, m["bo_steps"] as usize);
        let share = m["bo_cost"] / (m["bo_cost"] + m["gp_cost"]);
        assert!(
            n_gp >= least_gp && n_bo <= most_bo && share >= least_share,
            "case {i}: gp {n_gp} steps, bo {n_bo} steps, bo's share of the cost {share:.2}"
        );
        assert_eq!(m["bo_cost"], 10.0 * n_bo as f64, "case {i}");
        assert_eq!(m["gp_cost"], n_gp as f64, "case {i}");
    }
    // Work that is no finite number >= 0 counts as none: each step costs its one episode.
    for bad in [f64::NAN, f64::INFINITY, -5.0] {
        let m = metrics_after(&flat, (&flat, bad), 20);
        assert_eq!((m["bo_cost"], m["bo_steps"]), (10.0, 10.0), "work {bad}");
    }
}

/// The metrics of `Together` after `steps` steps of a plain GP part and a BO part whose
/// steps report `work`; each step's own report passes on the work as counted.
fn metrics_after(gp: &[f64], (bo, work): (&[f64], f64), steps: usize) -> BTreeMap<String, f64> {
    let (g, _) = part("gp", gp);
    let (b, _) = costly_part("bo", bo, work);
    let mut t = Together::new(TogetherParams::default().check().unwrap(), g, b);
    t.init(&tree("seed")).unwrap();
    let mut report = StepReport::default();
    for _ in 0..steps {
        report = t.step().unwrap();
        let counted = if t.last_part() == Some("bo") && work.is_finite() && work > 0.0 {
            work
        } else {
            0.0
        };
        assert_eq!(report.work, counted, "work {work}");
    }
    report.metrics
}

#[test]
fn a_parameter_gain_joins_the_structure_population_and_a_stalled_bo_moves_to_gps_best() {
    // BO gains once (to 5), then stalls; GP climbs past it at its third step.
    let (g, gp_told) = part("gp", &[1.0, 2.0, 10.0, 11.0]);
    let (b, bo_told) = part("bo", &[5.0]);
    let params = TogetherParams::default().patience(3).check().unwrap();
    let mut t = Together::new(params, g, b);
    run(&mut t, 30);
    let injected = gp_told.lock().unwrap().injected.clone();
    assert_eq!(
        injected,
        [label(&tree("bo_5"))],
        "BO's one gain, offered to GP"
    );
    let inits = bo_told.lock().unwrap().inits.clone();
    assert_eq!(inits[0], label(&tree("seed")));
    assert!(
        inits.contains(&label(&tree("gp_11"))),
        "a stalled BO continues from GP's best: {inits:?}"
    );
    assert_eq!(t.best().unwrap().score.value, 11.0);

    // Without sharing the same two parts search side by side: nothing is handed over, and
    // the run's best is still the better of theirs.
    let (g, gp_told) = part("gp", &[1.0, 2.0, 10.0, 11.0]);
    let (b, bo_told) = part("bo", &[5.0]);
    let params = TogetherParams::default()
        .patience(3)
        .share(false)
        .check()
        .unwrap();
    let mut t = Together::new(params, g, b);
    run(&mut t, 30);
    assert!(gp_told.lock().unwrap().injected.is_empty());
    assert_eq!(bo_told.lock().unwrap().inits, [label(&tree("seed"))]);
    assert_eq!(t.best().unwrap().score.value, 11.0);
}

#[test]
fn a_bo_that_gains_only_crumbs_counts_as_stalled() {
    // BO's own best rises by 0.01 a step (1e-5 of it), far below GP's best: with the
    // default `clear_gain` (0.001 of the best) that is no gain and BO moves to GP's tree;
    // counting any gain, it never stalls.
    let crumbs: Vec<f64> = (0..200).map(|i| -1000.0 + 0.01 * f64::from(i)).collect();
    let cases = [(0.001, true), (0.0, false)];
    for (clear_gain, moves) in cases {
        let gp = part("gp", &[-900.0, -800.0]);
        let params = TogetherParams::default().clear_gain(clear_gain);
        let moved = bo_moves_to(gp.0, &crumbs, params, &tree("gp_-800"));
        assert_eq!(moved, moves, "clear_gain {clear_gain}");
    }
}

/// Whether a BO of `bo`'s scores, patience 3, moves to `wanted` within 60 steps beside `gp`.
fn bo_moves_to(
    gp: bt_assistant::Part<'static>,
    bo: &[f64],
    params: TogetherParams,
    wanted: &BehaviorTree,
) -> bool {
    let (b, bo_told) = part("bo", bo);
    let mut t = Together::new(params.patience(3).check().unwrap(), gp, b);
    run(&mut t, 60);
    let inits = bo_told.lock().unwrap().inits.clone();
    inits.contains(&label(wanted))
}

/// Goal a holds, goal b as given.
fn goals_a_and(b_holds: bool) -> Vec<GoalStatus> {
    let goal = |goal: &str, holds| GoalStatus {
        goal: goal.into(),
        holds,
    };
    vec![
        goal("\"a\" in \"bowl\"?", true),
        goal("\"b\" in \"bowl\"?", b_holds),
    ]
}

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
    let seed = "s( f( \"a\" in \"bowl\"? s( grasp \"a\"! place \"a\" in \"bowl\"! ) ) \
                f( \"b\" in \"bowl\"? s( grasp \"b\"! place \"b\" in \"bowl\"! ) ) )";
    let short = "s( f( \"a\" in \"bowl\"? place \"a\" in \"bowl\"! ) )";
    let goals = goals_a_and(false);
    // GP gains 0.01 a step after its first three; BO never gains after its first.
    let crumbs: Vec<f64> = (0..400).map(|i| 10.0 + 0.01 * f64::from(i)).collect();
    // (kept_share, least and most share of BO in the cost after its move)
    let cases = [(0.5, 0.45, 0.55), (0.25, 0.2, 0.3)];
    for (kept_share, least, most) in cases {
        let (g, _) = shaped_part("gp", &crumbs, (study_tree(short), goals.clone()));
        let (b, bo_told) = part("bo", &[5.0]);
        let params = TogetherParams::default()
            .patience(3)
            .kept_share(kept_share)
            .check()
            .unwrap();
        let mut t = Together::new(params, g, b);
        t.init(&study_tree(seed)).unwrap();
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

fn study_tree(text: &str) -> BehaviorTree {
    let origin = Origin::Text("the test".into());
    bt_core::format::string::from_str(text, &NodeLibrary::study(), &origin).unwrap()
}

fn show(t: &BehaviorTree) -> String {
    bt_core::format::string::to_string(t, &NodeLibrary::study())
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
    let short = "s( f( \"a\" in \"bowl\"? place \"a\" in \"bowl\"! ) )";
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

#[test]
fn metrics_name_each_part_and_the_run_ends_when_both_are_done() {
    let (g, _) = part("gp", &[1.0, 2.0]);
    let (b, _) = part("bo", &[3.0]);
    let mut t = Together::new(TogetherParams::default().check().unwrap(), g, b);
    t.init(&tree("seed")).unwrap();
    let mut report = StepReport::default();
    for _ in 0..6 {
        report = t.step().unwrap();
    }
    for key in [
        "gp_steps",
        "bo_steps",
        "gp_evaluations",
        "bo_evaluations",
        "gp_cost",
        "bo_cost",
        "gp_improvements",
        "bo_improvements",
        "gp.step",
        "bo.step",
    ] {
        assert!(
            report.metrics.contains_key(key),
            "{key} in {:?}",
            report.metrics
        );
    }
    assert_eq!(report.metrics["gp_steps"] + report.metrics["bo_steps"], 6.0);
    assert!(!report.finished);
}

#[test]
fn bad_settings_are_refused_by_name() {
    let cases = [
        (TogetherParams::default().floor(0.6), "floor"),
        (TogetherParams::default().floor(f64::NAN), "floor"),
        (TogetherParams::default().decay(1.0), "decay"),
        (TogetherParams::default().patience(0), "patience"),
        (TogetherParams::default().clear_gain(1.0), "clear_gain"),
        (TogetherParams::default().clear_gain(f64::NAN), "clear_gain"),
        (TogetherParams::default().kept_share(0.2), "kept_share"),
        (TogetherParams::default().kept_share(1.5), "kept_share"),
        (TogetherParams::default().kept_share(f64::NAN), "kept_share"),
    ];
    for (params, name) in cases {
        let e = params.check().unwrap_err().to_string();
        assert!(e.contains(name), "{e}");
    }
    let c = bt_assistant::Config::from_toml("[together]\nflor = 0.3\n", "demo").unwrap_err();
    assert!(c.to_string().contains("flor"), "{c}");
}

#[test]
fn a_snapshot_continues_the_schedule_where_it_was() {
    let climbing: Vec<f64> = (0..100).map(|i| f64::from(i % 7 + i / 3)).collect();
    let make = || {
        let (g, _) = part("gp", &climbing);
        let (b, _) = part("bo", &climbing[3..]);
        Together::new(TogetherParams::default().check().unwrap(), g, b)
    };
    let mut whole = make();
    let by = run(&mut whole, 30);
    let mut first = make();
    run(&mut first, 12);
    let saved = first.snapshot().unwrap();
    let mut second = make();
    second.init(&tree("seed")).unwrap();
    second.restore(&saved).unwrap();
    let rest: Vec<String> = (0..18)
        .map(|_| {
            second.step().unwrap();
            second.last_part().unwrap().to_string()
        })
        .collect();
    assert_eq!(rest, by[12..], "the same parts after the restore");
    let bad = second
        .restore(&serde_json::json!({"parts": 3}))
        .unwrap_err();
    assert!(bad.to_string().contains("GP and BO together"), "{bad}");
}
