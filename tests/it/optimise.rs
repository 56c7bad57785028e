//! GP and BO with the other crates: their parameter checks, BO against random search on a
//! perturbed tableware solution (the examples' perturbation) and GP's evaluation budget
//! inside a session (GP's and BO's own tests are in their crates).

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_core::params::ParamError;
use bt_core::prelude::*;
use bt_gp::GpParams;
use bt_sim::TaskSimulator;

#[test]
fn bo_in_its_trust_region_beats_random_search_on_a_perturbed_tableware_solution() {
    // The repair benchmark at one seed (bt-bo/README.md has six): tableware's
    // reference solution, every continuous parameter moved one sigma, 150 evaluations.
    let sim = TaskSimulator::load("tableware").unwrap();
    let lib = NodeLibrary::study();
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../bt-sim/tasks/solutions/tableware.bt"
    ))
    .unwrap();
    let reference = import(&text, &lib, Format::StringForm, &Origin::Code)
        .unwrap()
        .tree;
    let perturbed = bt_examples::perturbed(&reference, &lib, 1000);
    let score = |t: &BehaviorTree| sim.episode(t, &mut sim.scorer(None)).unwrap().value;
    let (lost_from, lost_to) = (score(&perturbed), score(&reference));
    let recovered = |random: bool| {
        let params = bt_bo::BoParams::default().seed(0).check().unwrap();
        let make = || sim.scorer(None);
        let mut bo = if random {
            bt_bo::Bo::random_search(params, lib.clone(), &sim, make)
        } else {
            bt_bo::Bo::new(params, lib.clone(), &sim, make)
        };
        let r = Driver::new(Budget::default().evaluations(150))
            .run(&mut bo, &perturbed)
            .unwrap();
        (r.best.unwrap().score.value - lost_from) / (lost_to - lost_from)
    };
    let (bo, random) = (recovered(false), recovered(true));
    assert!(bo > 0.5, "BO recovers most of the lost score: {bo:.2}");
    assert!(
        bo > random + 0.1,
        "BO {bo:.2} beats random search {random:.2}"
    );
}

/// An evaluation budget is met exactly inside a session (GP's own tests check it through
/// the driver).
#[test]
fn a_sessions_evaluation_budget_is_met_exactly() {
    let sim = TaskSimulator::load("trashpicking").unwrap();
    let settings = bt_assistant::Settings {
        budget: Budget::default().evaluations(45),
        ..bt_assistant::Settings::default()
    };
    let session = bt_assistant::Session::start("trashpicking", settings).unwrap();
    session
        .set_goals_text(&sim.scene().goal_text.clone())
        .unwrap();
    let finished = loop {
        match session.next_event(std::time::Duration::from_secs(120)) {
            Some(bt_assistant::Event::Finished { evaluations, .. }) => break evaluations,
            Some(_) => {}
            None => panic!("no Finished event"),
        }
    };
    assert_eq!(finished, 45);
    session.close();
}

#[test]
fn bad_parameters_are_refused_with_the_value() {
    let cases: [(Result<bt_gp::GpValidParams, ParamError>, &str); 5] = [
        (GpParams::study().p_swap(1.5).check(), "p_swap = 1.5"),
        (GpParams::study().p_add(f64::NAN).check(), "p_add = NaN"),
        (GpParams::study().population(0).check(), "population = 0"),
        (GpParams::study().elites(40).check(), "elites = 40"),
        (
            GpParams::study().crossover_children(3).check(),
            "crossover_children = 3",
        ),
    ];
    for (r, needle) in cases {
        assert!(
            r.as_ref().is_err_and(|e| e.to_string().contains(needle)),
            "{r:?} should mention {needle}"
        );
    }
    assert!(
        bt_bo::BoParams::default()
            .xi(f64::NAN)
            .check()
            .is_err_and(|e| e.to_string().contains("xi = NaN"))
    );
    assert!(
        bt_bo::BoParams::default()
            .noise(0.0)
            .check()
            .is_err_and(|e| e.to_string().contains("noise = 0"))
    );
    assert!(
        bt_bo::BoParams::default()
            .random_candidates(0)
            .check()
            .is_err()
    );
    assert!(
        bt_bo::BoParams::default()
            .perturbed(f64::NAN)
            .check()
            .is_err_and(|e| e.to_string().contains("perturbed = NaN"))
    );
}
