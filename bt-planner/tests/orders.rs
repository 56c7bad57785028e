//! Other goal orders of a plan: each still reaches every goal, and physics tells them apart.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]
use bt_core::prelude::*;
use bt_planner::{Planner, PlannerParams};
use bt_sim::{PlanningWorld, Scene, TaskSimulator, planned_defaults};
use std::sync::Arc;

/// The task's own goals planned, and the other orders found with `orders` allowed.
fn orders(task: &str, orders: usize) -> (BehaviorTree, Vec<BehaviorTree>) {
    let scene = Arc::new(Scene::task(task).unwrap());
    let lib = NodeLibrary::study();
    let defaults = planned_defaults(&scene);
    let params = PlannerParams::default().orders(orders).check().unwrap();
    let planner = Planner::new(&lib, params, &defaults);
    let goals = scene.goal_tree().unwrap();
    let world = &mut || PlanningWorld::new(scene.clone());
    let plan = planner.plan(&goals, world).unwrap().tree;
    let others = planner.other_orders(&plan, world).unwrap();
    (plan, others)
}

/// The goal conditions of the root's subtrees, in order.
fn goal_order(tree: &BehaviorTree) -> Vec<String> {
    let lib = NodeLibrary::study();
    tree.root()
        .children()
        .iter()
        .map(|c| match c.children().first().and_then(Node::as_leaf) {
            Some(goal) => bt_core::format::string::leaf_to_string(goal, &lib),
            None => c.label(),
        })
        .collect()
}

/// The study's true score in physics (higher is better), over the scenes the assistant
/// scores the task in (robust_cubes samples eight).
fn true_score(task: &str, tree: &BehaviorTree) -> f64 {
    let scene = Scene::task(task).unwrap();
    let scenes = TaskSimulator::sampled(&scene).unwrap();
    let one = TaskSimulator::new(scene);
    scenes
        .episode(tree, &mut one.scorer(None))
        .unwrap()
        .true_score()
}

#[test]
fn other_orders_reach_every_goal_and_each_is_new() {
    // (task, orders allowed, how many other orders come back)
    let cases = [
        ("trashpicking", 24, 5),
        ("trashpicking", 3, 2),
        ("trashpicking", 1, 0),
        // The green cube has to leave the blue one before the blue one moves.
        ("cubes_and_bowl", 24, 1),
        // The green cube into the bowl first, then the red and blue stack.
        ("robust_cubes", 24, 1),
        ("tableware", 24, 4),
        // A tower stacks in one order only; one goal has no other order.
        ("tower", 24, 0),
        ("demo", 24, 0),
        // The plan reaches no goal without the resolver's lid: nothing to reorder.
        ("lidded_bin", 24, 0),
    ];
    let check = |task: &str, allowed: usize, expected: usize| {
        let (plan, others) = orders(task, allowed);
        assert_eq!(others.len(), expected, "{task} with {allowed} orders");
        let mut planned = goal_order(&plan);
        planned.sort();
        let mut seen = vec![goal_order(&plan)];
        for other in &others {
            let order = goal_order(other);
            assert!(!seen.contains(&order), "{task}: {order:?} twice");
            let mut same = order.clone();
            same.sort();
            assert_eq!(same, planned, "{task}: the same goals");
            seen.push(order);
        }
    };
    for (task, allowed, expected) in cases {
        check(task, allowed, expected);
    }
}

#[test]
fn physics_ranks_the_orders_and_the_planned_one_is_not_always_the_fastest() {
    // (task, the best order's first goal, its least gain in true score over the plan)
    let cases = [
        // Can first, then banana, then paper: 121.1 normalised against the plan's 119.7.
        ("trashpicking", r#""can" in "yellow bin"?"#, 50.0),
        // Planned, the red cube is grasped where the robot starts, just near enough in the
        // nominal scene and too far in half the sampled ones (47.5); with the green cube in
        // the bowl first, the plan drives to the red cube, and every goal holds.
        ("robust_cubes", r#""green cube" in "bowl"?"#, 5000.0),
    ];
    let check = |task: &str, first: &str, gain: f64| {
        let (plan, others) = orders(task, 24);
        let planned = true_score(task, &plan);
        let best = others
            .iter()
            .map(|t| (true_score(task, t), goal_order(t)))
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .unwrap();
        assert!(
            best.0 > planned + gain,
            "{task}: {best:?} against the planned {planned}"
        );
        assert_eq!(best.1[0], first, "{task}: {best:?}");
    };
    for (task, first, gain) in cases {
        check(task, first, gain);
    }
}
