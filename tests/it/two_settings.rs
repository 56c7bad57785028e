//! The crowding task: two place settings on a narrow table, the white one boxed in
//! by chairs. The hand-written solution sets both; the planner alone sets only the green
//! one (its approach to the white plate lands on the bench, the free pose it takes instead
//! is out of reach); the anchors normalise the frozen best tree to 100 and the failing
//! tree to 0.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_assistant::{Domain, Event, StudyTask};
use bt_core::prelude::*;

fn tree(task: &StudyTask, text: &str) -> BehaviorTree {
    import(text, task.library(), Format::StringForm, &Origin::Code)
        .unwrap()
        .tree
}

fn score(task: &StudyTask, tree: &BehaviorTree) -> Score {
    task.simulator()
        .episode(tree, &mut task.scorer(None))
        .unwrap()
}

#[test]
fn the_planner_sets_one_place_and_the_reference_both() {
    let task = StudyTask::load("two_settings").unwrap();
    let reference = tree(
        &task,
        include_str!("../../bt-sim/tasks/solutions/two_settings.bt"),
    );
    assert!(score(&task, &reference).reaches_goals());

    let events = bt_tests::plan_task_sentence("two_settings");
    let goals = events.iter().find_map(|e| match e {
        Event::GoalsTranslated { goals, .. } => Some(goals.len()),
        _ => None,
    });
    assert_eq!(goals, Some(4), "the sentence names four goals");
    let planned = bt_tests::planned_tree(&events).unwrap();
    let reached = score(&task, &planned)
        .goals
        .iter()
        .filter(|g| g.holds)
        .count();
    assert_eq!(reached, 2, "the planned tree sets the green place only");

    let best = tree(
        &task,
        include_str!("../../bt-sim/tasks/solutions/two_settings.best.bt"),
    );
    let hundred = task.normalise(score(&task, &best).true_score()).unwrap();
    assert!((hundred - 100.0).abs() < 0.01, "{hundred}");
    let failing = tree(&task, r#"s( grasped "green fork"? )"#);
    let zero = task.normalise(score(&task, &failing).true_score()).unwrap();
    assert!(zero.abs() < 0.01, "{zero}");
}
