//! BO on the study's tasks: it repairs perturbed parameters deterministically, keeps coarse
//! grids and restarts a collapsed region.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]
use bt_core::prelude::*;
use bt_sim::TaskSimulator;

#[test]
fn bo_repairs_a_perturbed_parameter_deterministically() {
    let sim = TaskSimulator::load("cubes_and_bowl").unwrap();
    let lib = NodeLibrary::study();
    // One subtask, its place offset pushed off the yellow cube.
    let good = r#"s( f( "red cube" at pos "yellow cube" (0.0, 0.0, 0.06) 0.0? s( f( grasped "red cube"? grasp "red cube"! ) f( robot near "yellow cube"? move to "yellow cube" (-0.5, 0.0) 0.0! ) place "red cube" at "yellow cube" (0.0, 0.0, 0.06) 0.0! ) ) )"#;
    let bad = good.replace(
        "move to \"yellow cube\" (-0.5, 0.0) 0.0!",
        "move to \"yellow cube\" (-0.9, 0.9) 3.0!",
    );
    let seed = import(&bad, &lib, Format::StringForm, &Origin::Code)
        .unwrap()
        .tree;
    let run = |s: u64| {
        let mut bo = bt_bo::Bo::new(
            bt_bo::BoParams::default().seed(s).check().unwrap(),
            lib.clone(),
            &sim,
            || sim.scorer(None),
        );
        let r = Driver::new(Budget::default().evaluations(25))
            .run(&mut bo, &seed)
            .unwrap();
        (r.best.unwrap().score.value, bo.variables().len())
    };
    let (a, d) = run(3);
    // The move's offset (x, y) and angle, the place's offset (x, y, z) and angle; the goal
    // condition is not a variable.
    assert_eq!(d, 7);
    assert_eq!(a.to_bits(), run(3).0.to_bits(), "same seed, same result");
    let start = sim.episode(&seed, &mut sim.scorer(None)).unwrap().value;
    assert!(a > start, "BO improves the perturbed tree: {start} -> {a}");
}

#[test]
fn bo_keeps_coarse_grids_and_rounds_the_rest() {
    let lib = NodeLibrary::study();
    let tree = import(
        r#"s( f( "red cube" in "bowl"? move to "bowl" (0.33, -0.4) 1.57! ) )"#,
        &lib,
        Format::StringForm,
        &Origin::Code,
    )
    .unwrap()
    .tree;
    let vars = bt_core::param_vector::variables(&tree, &lib);
    let grids: Vec<(String, usize, f64)> = vars
        .iter()
        .map(|v| (v.param.clone(), v.component, v.grid))
        .collect();
    // Offsets: 0.1 steps over 2 m (20 steps, continuous); the angle: 1.57 over 6.28 (4 steps).
    assert_eq!(
        grids,
        [
            ("offset".to_string(), 0, 0.0),
            ("offset".to_string(), 1, 0.0),
            ("angle".to_string(), 0, 1.57)
        ]
    );
    let out = bt_core::param_vector::decode(
        &tree,
        &vars,
        &[0.123, 0.5, 0.3],
        bt_core::param_vector::Decoding {
            decimals: Some(2),
            snap_coarse: true,
        },
        &lib,
    );
    assert_eq!(
        export(&out, &lib, Format::StringForm),
        r#"s( f( "red cube" in "bowl"? move to "bowl" (-0.75, 0.0) -1.57! ) )"#
    );
}

/// A scorer that gives every episode the same score: BO's trust region only fails.
struct Flat;

impl Scorer for Flat {
    fn observe(&mut self, _: &Observation<'_>) {}
    fn finish(&mut self) -> Score {
        Score::default()
    }
}

/// On a flat objective the trust region halves below the 2-decimal grid, where
/// every point rounds onto the best tree; the run then restarts the region instead of
/// ending (it used to end after 50 such repeats, 150-320 s into two_settings' 600 s runs).
#[test]
fn bo_restarts_its_collapsed_trust_region_and_spends_its_budget() {
    let sim = TaskSimulator::load("cubes_and_bowl").unwrap();
    let lib = NodeLibrary::study();
    // Eight places (32 variables: offsets within 0.4 m and 0.1 m, coarse angles) behind a
    // condition that fails at the first tick: cheap episodes, and a collapsed region whose
    // points all round onto the best tree.
    let places = r#"place "red cube" at "bowl" (0.0, 0.0, 0.05) 0.0! "#.repeat(8);
    let text = format!(r#"s( "red cube" in "bowl"? s( {places}) )"#);
    let seed = import(&text, &lib, Format::StringForm, &Origin::Code)
        .unwrap()
        .tree;
    let mut bo = bt_bo::Bo::new(
        bt_bo::BoParams::default().seed(0).check().unwrap(),
        lib,
        &sim,
        || Flat,
    );
    let run = Driver::new(Budget::default().evaluations(300))
        .run(&mut bo, &seed)
        .unwrap();
    assert_eq!(
        (run.reason, run.evaluations),
        (StopReason::Evaluations, 300),
        "BO stopped after {} steps",
        run.iterations
    );
}

/// The planned cubes_and_bowl tree, whose approach angles (0.23, -0.14 rad) lie off the
/// angles' 1.57 grid: BO improves on it. When every candidate snapped each angle it moved
/// onto the grid, no candidate kept them and BO returned the plan in 4 runs of 5 at 300
/// evaluations (bt-bo/README.md, "Values off the grid").
#[test]
fn bo_improves_a_planned_tree_whose_values_lie_off_the_grid() {
    let sim = TaskSimulator::load("cubes_and_bowl").unwrap();
    let lib = NodeLibrary::study();
    let plan = r#"s( f( "red cube" at pos "yellow cube" (0.0, 0.0, 0.06) 0.0? s( f( grasped "red cube"? s( robot near "red cube"? grasp "red cube"! ) ) move to "yellow cube" (-0.43, 0.0) 0.0! place "red cube" at "yellow cube" (0.0, 0.0, 0.06) 0.0! ) ) f( "green cube" in "bowl"? s( f( grasped "green cube"? s( move to "green cube" (-0.42, -0.1) 0.23! grasp "green cube"! ) ) move to "bowl" (-0.49, 0.07) -0.14! place "green cube" in "bowl"! ) ) f( "blue cube" at pos "red cube" (0.0, 0.0, 0.06) 0.0? s( f( grasped "blue cube"? s( move to "blue cube" (-0.42, -0.1) 0.23! grasp "blue cube"! ) ) robot near "red cube"? place "blue cube" at "red cube" (0.0, 0.0, 0.06) 0.0! ) ) )"#;
    let seed = import(plan, &lib, Format::StringForm, &Origin::Code)
        .unwrap()
        .tree;
    let start = sim.episode(&seed, &mut sim.scorer(None)).unwrap().value;
    let mut bo = bt_bo::Bo::new(
        bt_bo::BoParams::default().seed(0).check().unwrap(),
        lib,
        &sim,
        || sim.scorer(None),
    );
    let run = Driver::new(Budget::default().evaluations(120))
        .run(&mut bo, &seed)
        .unwrap();
    let best = run.best.unwrap().score.value;
    assert!(best > start + 1.0, "BO from the plan: {start} -> {best}");
    for bad in [-0.1, 1.5, f64::NAN] {
        let e = bt_bo::BoParams::default().snapped_share(bad).check();
        assert!(e.is_err(), "snapped_share {bad} is refused");
    }
}
