//! The planner and the plan-resolve loop on the study's tasks.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_core::prelude::*;
use bt_planner::{Planner, PlannerParams, plan_and_resolve};
use bt_sim::planning::{planned_defaults, scene_info};
use bt_sim::{PlanningWorld, Scene, TaskSimulator};
use std::sync::Arc;

fn goal_tree(lib: &NodeLibrary, goals: &[&str]) -> BehaviorTree {
    import(
        &format!("s( {} )", goals.join(" ")),
        lib,
        Format::StringForm,
        &Origin::Code,
    )
    .unwrap()
}

fn physics(task: &str, tree: &BehaviorTree) -> bt_score::StudyScore {
    let sim = TaskSimulator::load(task).unwrap();
    let mut scorer = sim.scorer(None);
    sim.episode(tree, &mut scorer).unwrap();
    scorer.last_report().unwrap().clone()
}

fn plan(task: &str, goals: &[&str]) -> bt_planner::Plan {
    let scene = Arc::new(Scene::task(task).unwrap());
    let lib = NodeLibrary::study();
    let defaults = planned_defaults(&scene);
    let planner = Planner::new(&lib, PlannerParams::default().check().unwrap(), &defaults);
    let seed = goal_tree(&lib, goals);
    planner
        .plan(&seed, &mut || PlanningWorld::new(scene.clone()))
        .unwrap()
}

#[test]
fn ground_truth_goals_in_a_good_order_plan_to_solutions() {
    let cases: [(&str, &[&str]); 4] = [
        ("demo", &[r#""red ball" in "goal area"?"#]),
        (
            "cubes_and_bowl",
            &[
                r#""green cube" in "bowl"?"#,
                r#""red cube" at pos "yellow cube" (0.0, 0.0, 0.06) 0.0?"#,
                r#""blue cube" at pos "red cube" (0.0, 0.0, 0.06) 0.0?"#,
            ],
        ),
        (
            "tableware",
            &[
                r#""fork" at pos "plate" (-0.2, 0.0, 0.0) 3.14?"#,
                r#""knife" at pos "plate" (0.2, 0.0, 0.0) 3.14?"#,
                r#""glass" at pos "plate" (0.0, 0.2, 0.0) 0.0?"#,
            ],
        ),
        (
            "trashpicking",
            &[
                r#""paper" in "green bin"?"#,
                r#""can" in "yellow bin"?"#,
                r#""banana" in "blue bin"?"#,
            ],
        ),
    ];
    for (task, goals) in cases {
        let p = plan(task, goals);
        let lib = NodeLibrary::study();
        let text = export(&p.tree, &lib, Format::StringForm);
        assert_eq!(
            p.status,
            Some(Status::Success),
            "{task}: {:?}\n{text}",
            p.failure
        );
        let r = physics(task, &p.tree);
        assert!(r.success(), "{task}: {:?}\n{text}", r.true_goals);
    }
}
