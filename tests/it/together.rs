//! FULL with GP and BO together (`[together] enabled`, the default) in a real session: both
//! methods take steps and are named in `improved.method` and `finished.metrics`, a budget is
//! kept exactly, and the run is the same on one thread and on two; off, GP runs alone.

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
