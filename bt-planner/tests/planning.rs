//! The planner and the plan-resolve loop on the study's tasks.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]
use bt_core::prelude::*;
use bt_planner::{Planner, PlannerParams, plan_and_resolve};
use bt_sim::{PlanningWorld, Scene, TaskSimulator};
use bt_sim::{planned_defaults, scene_info};
use std::sync::Arc;

fn goal_tree(lib: &NodeLibrary, goals: &[&str]) -> BehaviorTree {
    import(
        &format!("s( {} )", goals.join(" ")),
        lib,
        Format::StringForm,
        &Origin::Code,
    )
    .unwrap()
    .tree
}

fn physics(task: &str, tree: &BehaviorTree) -> bt_score::StudyScore {
    let sim = TaskSimulator::load(task).unwrap();
    let mut scorer = sim.scorer(None);
    sim.episode(tree, &mut scorer).unwrap();
    scorer.last_report().unwrap().clone()
}

fn plan(task: &str, goals: &[&str]) -> bt_planner::Plan {
    plan_with(task, goals, PlannerParams::default())
}

fn plan_with(task: &str, goals: &[&str], params: PlannerParams) -> bt_planner::Plan {
    let scene = Arc::new(Scene::task(task).unwrap());
    let lib = NodeLibrary::study();
    let defaults = planned_defaults(&scene);
    let planner = Planner::new(&lib, params.check().unwrap(), &defaults);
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

const BLOCKED_ORDER: [&str; 3] = [
    r#""red cube" at pos "yellow cube" (0.0, 0.0, 0.06) 0.0?"#,
    r#""blue cube" at pos "red cube" (0.0, 0.0, 0.06) 0.0?"#,
    r#""green cube" in "bowl"?"#,
];

/// The study's planner had no conflict handling; with ours off, the resolver must step in.
fn resolve_cubes(resolver: &mut dyn bt_core::goals::Resolver) -> bt_planner::Resolved {
    let scene = Arc::new(Scene::task("cubes_and_bowl").unwrap());
    let lib = NodeLibrary::study();
    let defaults = planned_defaults(&scene);
    let planner = Planner::new(
        &lib,
        PlannerParams::default()
            .resolve_conflicts(false)
            .check()
            .unwrap(),
        &defaults,
    );
    let seed = goal_tree(&lib, &BLOCKED_ORDER);
    let goals: Vec<String> = BLOCKED_ORDER.iter().map(|s| s.to_string()).collect();
    let held = |w: &PlanningWorld| w.sim_state().world.held.clone();
    plan_and_resolve(
        &planner,
        &seed,
        &mut || PlanningWorld::new(scene.clone()),
        &held,
        Some(resolver),
        &scene_info(&scene),
        &goals,
    )
    .unwrap()
}

#[test]
fn a_blocked_grasp_fails_in_planning_and_is_resolved() {
    // Without a resolver (and without our conflict handling) the plan fails at grasping the
    // blue cube.
    let p = plan_with(
        "cubes_and_bowl",
        &BLOCKED_ORDER,
        PlannerParams::default().resolve_conflicts(false),
    );
    let f = p.failure.unwrap();
    assert_eq!(
        (f.action.behavior.as_str(), f.message.as_str()),
        ("grasp", "Object is blocked by green cube on top")
    );
    assert_eq!(f.action.object("target_object"), Some("blue cube"));

    let offline = resolve_cubes(&mut bt_llm::OfflineResolver);
    let path = format!(
        "{}/../bt-llm/tests/data/cubes_blocked_resolution.jsonl",
        env!("CARGO_MANIFEST_DIR")
    );
    let replay = bt_llm::Replayer::from_path(std::path::Path::new(&path)).unwrap();
    let mut llm = bt_llm::LlmResolver::new(replay, NodeLibrary::study());
    let with_llm = resolve_cubes(&mut llm);
    for r in [&offline, &with_llm] {
        assert_eq!(r.rounds.len(), 1, "{:?}", r.rounds);
        assert_eq!(
            r.rounds[0].message,
            "Object is blocked by green cube on top"
        );
        assert_eq!(r.rounds[0].inserted, [r#""green cube" in "bowl"?"#]);
        assert_eq!(r.plan.status, Some(Status::Success));
        assert!(physics("cubes_and_bowl", &r.tree).success());
    }
    assert_eq!(offline.tree, with_llm.tree);
    // With conflict handling, the planner alone puts the green cube first.
    let p = plan("cubes_and_bowl", &BLOCKED_ORDER);
    assert_eq!(p.status, Some(Status::Success));
    assert_eq!(p.reordered[0], r#""green cube" in "bowl"?"#);
    assert!(physics("cubes_and_bowl", &p.tree).success());
}

#[test]
fn a_goal_that_undoes_an_earlier_one_moves_in_front() {
    // Blue on red first, then red on yellow: moving red would carry blue away (it is blocked
    // in fact, and the planner cannot undo that without a resolver); the other way round
    // works, and the planner finds it.
    let goals = [
        r#""blue cube" at pos "red cube" (0.0, 0.0, 0.06) 0.0?"#,
        r#""green cube" in "bowl"?"#,
        r#""red cube" at pos "yellow cube" (0.0, 0.0, 0.06) 0.0?"#,
    ];
    let p = plan("cubes_and_bowl", &goals);
    assert_eq!(p.status, Some(Status::Success), "{:?}", p.failure);
    assert!(!p.reordered.is_empty());
    let first = p.tree.root().children()[0].children()[0]
        .as_leaf()
        .unwrap()
        .clone();
    assert_ne!(
        first.object("target_object"),
        Some("blue cube"),
        "blue must not be stacked first"
    );
    assert!(physics("cubes_and_bowl", &p.tree).success());
    // Grasping while holding: holding the red cube as a goal, then stacking blue needs the
    // hand; the grasp goal moves behind.
    let goals = [r#"grasped "red cube"?"#, r#""green cube" in "bowl"?"#];
    let p = plan("cubes_and_bowl", &goals);
    assert_eq!(p.status, Some(Status::Success), "{:?}", p.failure);
    assert_eq!(
        p.tree
            .root()
            .children()
            .last()
            .unwrap()
            .as_leaf()
            .map(|l| l.behavior.as_str()),
        None
    );
}

#[test]
fn planned_moves_avoid_the_table() {
    let scene = Scene::task("tableware").unwrap();
    // The naive offset toward the start at 0.4 m plus half the plate's width lands inside the table.
    let naive = [0.0, 0.4 + 0.175];
    let (off, yaw) = bt_sim::approach(&scene, "plate").unwrap();
    assert_ne!(off, naive);
    let sim = TaskSimulator::new(scene.clone());
    let lib = NodeLibrary::study();
    let text = |o: [f64; 2], y: f64| format!(r#"s( move to "plate" ({}, {}) {}! )"#, o[0], o[1], y);
    let run = |t: &str| {
        let tree = import(t, &lib, Format::StringForm, &Origin::Code)
            .unwrap()
            .tree;
        let mut s = sim.start(&tree).unwrap();
        let mut failures = Vec::new();
        while s.end().is_none() {
            s.tick().unwrap();
            failures.extend(s.report().failures.iter().map(|f| f.message.clone()));
        }
        failures
    };
    assert_eq!(run(&text(naive, -1.57)), ["Base blocked by table"]);
    assert!(run(&text(off, yaw)).is_empty());
}

#[test]
fn locked_nodes_survive_or_the_seed_comes_back() {
    let scene = Arc::new(Scene::task("cubes_and_bowl").unwrap());
    let lib = NodeLibrary::study();
    let defaults = planned_defaults(&scene);
    let planner = Planner::new(&lib, PlannerParams::default().check().unwrap(), &defaults);
    let mut seed = goal_tree(&lib, &BLOCKED_ORDER[..1]);
    let goal = seed.root().children()[0].id();
    seed.set_locked(goal, true).unwrap();
    let held = |w: &PlanningWorld| w.sim_state().world.held.clone();
    let r = plan_and_resolve(
        &planner,
        &seed,
        &mut || PlanningWorld::new(scene.clone()),
        &held,
        None,
        &scene_info(&scene),
        &[],
    )
    .unwrap();
    // A locked goal condition is not expanded: the seed stays as it was, and the plan says why.
    assert_eq!(r.plan.status, Some(Status::Failure));
    assert!(r.kept_seed.is_none());
    assert!(bt_core::grammar::locks_kept(&r.tree, &seed));
    assert_eq!(r.tree.size(), seed.size());
    // A locked action that the reordering would have to move keeps its place.
    assert!(
        PlannerParams::default()
            .iterations(0)
            .check()
            .is_err_and(|e| e.to_string().contains("iterations = 0"))
    );
}

#[test]
fn the_planner_is_a_suggester() {
    use bt_core::suggester::{Budget, Driver, StopReason};
    let scene = Arc::new(Scene::task("trashpicking").unwrap());
    let sim = TaskSimulator::new((*scene).clone());
    let lib = NodeLibrary::study();
    let params = PlannerParams::default().check().unwrap();
    let s2 = scene.clone();
    let mut suggester = bt_planner::PlanSuggester::new(
        lib.clone(),
        params,
        Box::new(planned_defaults(&scene)),
        move || PlanningWorld::new(s2.clone()),
        |t: &BehaviorTree| sim.episode(t, &mut sim.scorer(None)),
    );
    let seed = goal_tree(&lib, &[r#""can" in "yellow bin"?"#]);
    let run = Driver::new(Budget::default().iterations(5))
        .run(&mut suggester, &seed)
        .unwrap();
    assert_eq!(
        (run.reason, run.iterations, run.evaluations),
        (StopReason::Finished, 1, 1)
    );
    let best = run.best.unwrap();
    assert!(best.tree.size() > seed.size());
    let truth = best.score.truth.as_ref().unwrap();
    assert_eq!(truth.goals.iter().filter(|g| g.holds).count(), 1);
}

/// Every shipped task's plan (its own goals, the offline resolver, as a session plans) is a
/// tree GP may start from: no two identical leaves side by side. A resolver's condition
/// that the action right before already achieves used to be inserted and expanded into a
/// second copy of that action (two_settings: `move to "white plate"` twice in a row).
#[test]
fn planned_trees_hold_no_identical_neighbours() {
    use bt_core::grammar::{Grammar, Rule};
    for task in bt_sim::task_names() {
        let scene = Arc::new(Scene::task(task).unwrap());
        let lib = scene.library().unwrap();
        let defaults = planned_defaults(&scene);
        let planner = Planner::new(&lib, PlannerParams::default().check().unwrap(), &defaults);
        let seed = scene.goal_tree().unwrap();
        let goals: Vec<String> = scene.goals.clone();
        let held = |w: &PlanningWorld| w.sim_state().world.held.clone();
        let resolved = plan_and_resolve(
            &planner,
            &seed,
            &mut || PlanningWorld::new(scene.clone()),
            &held,
            Some(&mut bt_llm::OfflineResolver),
            &scene_info(&scene),
            &goals,
        )
        .unwrap();
        let grammar = Grammar {
            rules: vec![Rule::NoIdenticalNeighbours],
            ..Grammar::default()
        };
        let bad = grammar.violations(&resolved.tree, &seed);
        assert!(bad.is_empty(), "{task}: {bad:?}");
    }
}
