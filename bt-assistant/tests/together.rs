//! GP and BO together (`bt_assistant::Together`) over scripted parts: which part steps, what
//! is shared between them, the settings' rules and a snapshot that continues the schedule.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

mod support;

use bt_assistant::{Together, TogetherParams};
use bt_core::params::ParamGuard;
use bt_core::prelude::*;
use std::collections::BTreeMap;
use support::*;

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
        (TogetherParams::default().kept_patience(0), "kept_patience"),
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
