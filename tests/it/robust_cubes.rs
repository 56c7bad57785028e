//! The robustness task: cubes_and_bowl scored over 8 sampled scenes, the red cube
//! starting just within `robot near` of the robot. A plan made in the task's own scene
//! grasps it without driving; in every sampled scene where the noise puts it out of
//! `robot near`, that plan fails at once, and only there.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_assistant::{Domain, StudyTask};
use bt_core::prelude::*;
use bt_sim::TaskSimulator;

/// `robot near`'s radius (docs/tasks.md).
const NEAR: f64 = 0.9;

fn planned_tree() -> BehaviorTree {
    bt_tests::planned_tree(&bt_tests::plan_task_sentence("robust_cubes")).unwrap()
}

fn goals_reached(sim: &TaskSimulator, tree: &BehaviorTree) -> usize {
    let s = sim.episode(tree, &mut sim.scorer(None)).unwrap();
    s.goals.iter().filter(|g| g.holds).count()
}

#[test]
fn the_plan_holds_where_the_red_cube_is_near_and_fails_where_it_is_not() {
    let task = StudyTask::load("robust_cubes").unwrap();
    let scene = task.task_simulator().scene().clone();
    let tree = planned_tree();
    // In the scene it was planned in, every goal.
    assert_eq!(goals_reached(&TaskSimulator::new(scene.clone()), &tree), 3);
    let start = scene.base_start;
    let mut far = 0;
    for sample in scene.samples().unwrap() {
        let red = sample.object("red cube").unwrap().position;
        let near = (red[0] - start[0]).hypot(red[1] - start[1]) <= NEAR;
        far += usize::from(!near);
        let expected = if near { 3 } else { 0 };
        let got = goals_reached(&TaskSimulator::new(sample.clone()), &tree);
        assert_eq!(got, expected, "{}: red cube at {red:?}", sample.name);
    }
    assert!(
        far >= 2,
        "the noise moves the red cube away in {far} of 8 scenes"
    );
    // Over the 8 scenes, the mean the assistant optimises: about half of the way to 100.
    let s = task
        .simulator()
        .episode(&tree, &mut task.scorer(None))
        .unwrap();
    let normalised = task.normalise(s.true_score()).unwrap();
    assert!(!s.reaches_goals());
    assert!((20.0..80.0).contains(&normalised), "{normalised}");
}
