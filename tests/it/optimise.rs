//! GP and BO with the other crates: their parameter checks, BO against random search on a
//! perturbed tableware solution (the examples' perturbation), GP's evaluation budget inside
//! a session, and a language model's tree in GP's population (GP's and BO's own tests are
//! in their crates).

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_core::params::ParamError;
use bt_core::prelude::*;
use bt_gp::{Gp, GpParams, leaves_for};
use bt_sim::TaskSimulator;

/// GP with `params` over the study library, scored against the ground truth, its "add"
/// leaves from `seed`.
fn gp_with<'s>(
    sim: &'s TaskSimulator,
    seed: &BehaviorTree,
    params: GpParams,
) -> Gp<'s, TaskSimulator, impl Fn() -> bt_score::StudyScorer + Sync + 's> {
    let lib = NodeLibrary::study();
    let leaves = leaves_for(&lib, seed);
    Gp::new(
        params.check().unwrap(),
        lib,
        sim,
        || sim.scorer(None),
        leaves,
    )
}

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

/// An evaluation budget is met exactly, not overshot by the last
/// generation (400 used to make 413), through the driver and inside a session.
#[test]
fn gp_stops_at_its_evaluation_budget() {
    let sim = TaskSimulator::load("trashpicking").unwrap();
    let seed = bt_tests::solution("trashpicking");
    for budget in [1, 5, 37, 60] {
        let params = GpParams::study().seed(3).population(12).mutation_parents(5);
        let mut gp = gp_with(&sim, &seed, params);
        let run = Driver::new(Budget::default().evaluations(budget))
            .run(&mut gp, &seed)
            .unwrap();
        assert_eq!(run.evaluations, budget, "budget {budget}");
        assert_eq!(run.reason, StopReason::Evaluations);
        assert!(run.best.is_some());
    }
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

/// A language model's whole tree (a recorded answer, repaired: its last
/// parenthesis was missing) joins GP's population beside the seed and is counted.
#[test]
fn a_language_model_tree_joins_the_gp_population() {
    let sim = TaskSimulator::load("demo").unwrap();
    let lib = NodeLibrary::study();
    let answer = "Reasoning: grasp the ball, then place it in the area.\nTree:\n```\ns( f( \"red ball\" in \"goal area\"? s( grasp \"red ball\"! place \"red ball\" in \"goal area\"! ) )\n```";
    let written = bt_llm::parse_tree_answer(answer, &lib).unwrap();
    assert_eq!(written.repairs.len(), 2, "{:?}", written.repairs);
    let key = export(&written.tree, &lib, Format::StringForm);
    let seed = import(
        r#"s( "red ball" in "goal area"? )"#,
        &lib,
        Format::StringForm,
        &Origin::Code,
    )
    .unwrap()
    .tree;
    let params = GpParams::study().population(6).mutation_parents(2);
    let mut gp = gp_with(&sim, &seed, params);
    assert!(
        gp.inject(&written.tree).is_err(),
        "before init there is no seed"
    );
    gp.init(&seed).unwrap();
    assert!(gp.inject(&written.tree).unwrap());
    let report = gp.step().unwrap();
    assert!(
        gp.population().iter().any(|m| m.key == key),
        "in the population"
    );
    assert_eq!(
        report.evaluations as usize,
        gp.population().len(),
        "every member was evaluated once"
    );
    assert_eq!(report.metrics["injected"], 1.0, "and reported as injected");
    // Garbage is refused with the reason.
    for bad in ["I cannot help with that.", "Tree:\ns( fly \"red ball\"! )"] {
        let e = bt_llm::parse_tree_answer(bad, &lib).unwrap_err();
        assert!(e.contains("no tree") || e.contains("refused"), "{bad}: {e}");
    }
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
