//! FULL with GP and BO together (`[together] enabled`, the default) in a real session: both
//! methods take steps and are named in `improved.method` and `finished.metrics`, a budget is
//! kept exactly, and the run is the same on one thread and on two; off, GP runs alone; a
//! checkpoint taken after BO moved to GP's best restores.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_assistant::{Config, Event, Session, Settings, StudyTask, TogetherParams};
use bt_core::prelude::*;
use bt_tests::until_finished;
use std::collections::BTreeMap;

/// (improvements as (method, score bits), finished evaluations, finished metrics, best).
type Outcome = (Vec<(String, u64)>, u64, BTreeMap<String, f64>, String);

fn session(threads: usize, together: TogetherParams) -> Outcome {
    let config = Config {
        settings: Settings {
            budget: Budget::default().evaluations(400),
            seed: 3,
            threads,
            ..Settings::default()
        },
        together,
        ..Config::default()
    };
    let s = Session::builder(StudyTask::load("cubes_and_bowl").unwrap())
        .config(config)
        .start()
        .unwrap();
    let scene = s.domain().task_simulator().scene().clone();
    let run = s.set_goals_text(&scene.goal_text).unwrap().run;
    let events = until_finished(&s, Some(run));
    let best = s
        .best()
        .map(|c| export(&c.tree, &NodeLibrary::study(), Format::StringForm))
        .unwrap();
    s.close();
    let improved = events
        .iter()
        .filter_map(|e| match e {
            Event::Improved { method, score, .. } => Some((method.clone(), score.to_bits())),
            _ => None,
        })
        .collect();
    let (evaluations, metrics) = events
        .iter()
        .find_map(|e| match e {
            Event::Finished {
                evaluations,
                metrics,
                ..
            } => Some((*evaluations, metrics.clone())),
            _ => None,
        })
        .unwrap();
    (improved, evaluations, metrics, best)
}

#[test]
fn gp_and_bo_share_a_run_name_their_finds_and_do_not_depend_on_threads() {
    let one = session(1, TogetherParams::default());
    let (improved, evaluations, metrics, _) = &one;
    assert_eq!(
        *evaluations, 400,
        "the budget, the seed's evaluation included"
    );
    let parts = metrics["gp_evaluations"] + metrics["bo_evaluations"];
    // The seed's evaluation and its one other goal order's (the green cube first) come
    // before the parts'.
    assert_eq!(parts + 2.0, 400.0, "{metrics:?}");
    assert!(
        metrics["gp_steps"] >= 1.0 && metrics["bo_steps"] >= 1.0,
        "{metrics:?}"
    );
    assert!(metrics.contains_key("gp.generation") && metrics.contains_key("bo.samples"));
    let methods: Vec<&str> = improved.iter().map(|(m, _)| m.as_str()).collect();
    assert_eq!(methods.first(), Some(&"seed"), "{methods:?}");
    assert!(
        methods[1..].iter().all(|m| *m == "gp" || *m == "bo") && methods.len() > 1,
        "improvements come from either part: {methods:?}"
    );
    let two = session(2, TogetherParams::default());
    // Times (BO's `fit_ms`, `choose_ms`) are the only figures that may differ.
    let untimed = |o: &Outcome| {
        let mut o = o.clone();
        o.2.retain(|k, _| !k.ends_with("_ms"));
        o
    };
    assert_eq!(
        untimed(&one),
        untimed(&two),
        "the same run on one thread and on two"
    );
}

#[test]
fn off_it_is_gp_alone_and_the_example_file_holds_the_defaults() {
    let (improved, evaluations, metrics, _) = session(1, TogetherParams::default().enabled(false));
    assert_eq!(evaluations, 400);
    assert!(
        improved[1..].iter().all(|(m, _)| m == "gp") && improved.len() > 1,
        "{improved:?}"
    );
    assert!(!metrics.contains_key("bo_steps"), "{metrics:?}");
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/together.toml");
    let file = Config::load(std::path::Path::new(path)).unwrap();
    assert_eq!(file.together, TogetherParams::default(), "{path}");
}

/// two_settings' planned tree (`plan --task two_settings`): two of its four goals hold.
const TWO_SETTINGS_PLAN: &str = r#"s( f( "green fork" at pos "green plate" (-0.2, 0.0, 0.0) 3.14? s( f( grasped "green fork"? s( robot near "green fork"? grasp "green fork"! ) ) move to "green plate" (-0.01, 0.57) -1.55! place "green fork" at "green plate" (-0.2, 0.0, 0.0) 3.14! ) ) f( "green knife" at pos "green plate" (0.2, 0.0, 0.0) 3.14? s( f( grasped "green knife"? s( robot near "green knife"? grasp "green knife"! ) ) robot near "green plate"? place "green knife" at "green plate" (0.2, 0.0, 0.0) 3.14! ) ) f( "white fork" at pos "white plate" (-0.2, 0.0, 0.0) 3.14? s( f( grasped "white fork"? s( robot near "white fork"? grasp "white fork"! ) ) move to "white plate" (-0.64, 0.66) -0.8! place "white fork" at "white plate" (-0.2, 0.0, 0.0) 3.14! ) ) f( "white knife" at pos "white plate" (0.2, 0.0, 0.0) 3.14? s( f( grasped "white knife"? s( move to "white knife" (-0.3, 0.4) -0.93! grasp "white knife"! ) ) move to "white plate" (-0.64, 0.66) -0.8! place "white knife" at "white plate" (0.2, 0.0, 0.0) 3.14! ) ) )"#;

/// Real GP and BO together on two_settings, BO quick to move to GP's best (patience 3):
/// a snapshot taken after BO moved, and so optimises another tree than the seed, restores
/// into parts started from the seed and goes on from the saved best.
#[test]
fn a_bo_that_moved_to_gps_best_continues_from_a_checkpoint() {
    let sim = bt_sim::TaskSimulator::load("two_settings").unwrap();
    let lib = NodeLibrary::study();
    let seed = import(TWO_SETTINGS_PLAN, &lib, Format::StringForm, &Origin::Code)
        .unwrap()
        .tree;
    let make = || {
        let gp = bt_gp::Gp::new(
            bt_gp::GpParams::default().seed(5).check().unwrap(),
            lib.clone(),
            &sim,
            || sim.scorer(None),
            bt_gp::leaves_for(&lib, &seed),
        );
        let bo = bt_bo::Bo::new(
            bt_bo::BoParams::default().seed(5).check().unwrap(),
            lib.clone(),
            &sim,
            || sim.scorer(None),
        );
        let params = TogetherParams::default().patience(3).check().unwrap();
        let parts = [
            ("gp", Box::new(gp) as Box<dyn Suggester>),
            ("bo", Box::new(bo)),
        ];
        let [g, b] = parts.map(|(n, p)| (n.to_string(), p));
        bt_assistant::Together::new(params, g, b)
    };
    let mut a = make();
    a.init(&seed).unwrap();
    let shown = export(&seed, &lib, Format::StringForm);
    let mut saved = None;
    for _ in 0..400 {
        a.step().unwrap();
        let s = a.snapshot().unwrap();
        let bo_seed: BehaviorTree = serde_json::from_value(s["parts"][1]["seed"].clone()).unwrap();
        if export(&bo_seed, &lib, Format::StringForm) != shown {
            saved = Some(s);
            break;
        }
    }
    let saved = saved.expect("BO moved to GP's best within 400 steps");
    let best = a.best().unwrap().score.value;
    let mut b = make();
    b.init(&seed).unwrap();
    b.restore(&saved).unwrap();
    for _ in 0..10 {
        b.step().unwrap();
    }
    assert!(b.best().unwrap().score.value >= best);
}

/// Every configuration the experiments name loads: a misspelt setting in one would be
/// refused by name, not measured as the default.
#[test]
fn every_experiment_config_loads() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../experiments/configs");
    let mut loaded = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            Config::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            loaded += 1;
        }
    }
    assert!(loaded >= 13, "{loaded} configs in {dir}");
}
