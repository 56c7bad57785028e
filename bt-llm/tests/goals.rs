//! The offline goal parser: each task's goal as a person would type it, and paraphrases,
//! become the task's ground-truth goals.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_core::goals::GoalTranslator;
use bt_core::prelude::*;
use bt_llm::OfflineGoalParser;
use bt_sim::Scene;
use bt_sim::scene_info;

/// The ground truth as leaves, in the scene file's order.
fn truth(scene: &Scene) -> Vec<Node> {
    let lib = NodeLibrary::study();
    scene
        .goals
        .iter()
        .map(|g| {
            import(g, &lib, Format::StringForm, &Origin::Code)
                .unwrap()
                .tree
                .root()
                .clone()
        })
        .collect()
}

#[track_caller]
fn check(task: &str, sentences: &[&str]) {
    let scene = Scene::task(task).unwrap();
    let info = scene_info(&scene);
    let mut want = truth(&scene);
    want.sort_by_key(|n| format!("{n:?}"));
    for text in sentences {
        let p = OfflineGoalParser.translate(text, &info).unwrap();
        assert!(
            p.rejected.is_empty(),
            "{task}: {text:?}: rejected {:?}",
            p.rejected
        );
        let mut got = p.conditions.clone();
        got.sort_by_key(|n| format!("{n:?}"));
        let same =
            got.len() == want.len() && got.iter().zip(&want).all(|(a, b)| a.same_structure(b));
        assert!(same, "{task}: {text:?}\n got  {got:?}\n want {want:?}");
    }
}

#[test]
fn each_tasks_goal_and_five_paraphrases() {
    check(
        "demo",
        &[
            "put the red ball in the goal area",
            "move the small red ball into the goal area",
            "red ball in the goal area",
            "the red ball goes inside the goal area",
            "Please put the red ball in the goal area.",
            "drop the red ball into the goal area",
        ],
    );
    check(
        "cubes_and_bowl",
        &[
            "put the red cube on the yellow cube, the blue cube on the red cube and the green cube in the bowl",
            "stack red on yellow, then blue on red, and put green in the bowl",
            "Place the red cube onto the yellow cube. Place the blue cube on top of the red cube. Put the green cube into the bowl.",
            "green cube in the bowl; red cube on the yellow cube; blue cube on the red cube",
            "I want the red cube stacked on the yellow cube, the blue cube stacked on the red cube, and the green cube in the bowl",
            "build a tower: red on yellow, blue on red; green into the bowl",
        ],
    );
    check(
        "tableware",
        &[
            "set the table: the fork left of the plate, the knife right of the plate, both turned half a turn, and the glass behind the plate",
            "put the fork to the left of the plate and the knife to the right of the plate, both rotated 180 degrees; the glass goes behind the plate",
            "fork 20 cm left of the plate turned half a turn, knife 20 cm right of the plate turned half a turn, glass behind the plate",
            "place the fork on the left of the plate rotated 3.14 radians, the knife on the right of the plate rotated 3.14 radians and the glass on the far side of the plate",
            "The glass behind the plate. The fork left of the plate and the knife right of the plate, both turned half a turn.",
            "knife right of the plate and fork left of the plate, both upside down, then the glass behind the plate",
        ],
    );
    check(
        "trashpicking",
        &[
            "put the paper in the green bin, the can in the yellow bin and the banana in the blue bin",
            "paper into the green bin, can into the yellow bin, banana into the blue bin",
            "throw the banana in the blue bin, the can in the yellow bin and the paper in the green bin",
            "Put the paper in the green bin. Put the can in the yellow bin. Put the banana in the blue bin.",
            "the can goes in the yellow bin; the paper goes in the green bin; the banana goes in the blue bin",
            "sort the trash: paper in green, can in yellow, banana in blue",
        ],
    );
}

/// Towers described from the bottom up, pronouns, "get X to
/// Y", "the far side". Every sentence here parses to the ground truth (share 100 %).
#[test]
fn towers_pronouns_and_get_x_to_y() {
    check(
        "demo",
        &[
            "get the red ball to the goal area",
            "bring the red ball over to the goal area",
            "take the red ball to the goal area",
        ],
    );
    check(
        "cubes_and_bowl",
        &[
            "build a tower: yellow at the bottom, then red, then blue on top, and the green cube in the bowl",
            "make a stack with the yellow cube at the bottom, then the red cube, then the blue cube on top; the green cube goes into the bowl",
            "stack them: yellow at the bottom, red on it, blue on it, and green into the bowl",
        ],
    );
    check(
        "tableware",
        &[
            "the fork left of the plate and the knife right of it, both turned half a turn, and the glass on the far side of the plate",
            "put the glass behind the plate, the fork left of it and the knife right of it, both turned half a turn",
        ],
    );
    check(
        "trashpicking",
        &[
            "get the paper to the green bin, the can to the yellow bin and the banana to the blue bin",
            "take the banana over to the blue bin, the can to the yellow bin, the paper to the green bin",
        ],
    );
}

#[test]
fn says_what_it_could_not_parse() {
    let scene = Scene::task("cubes_and_bowl").unwrap();
    let p = OfflineGoalParser
        .translate(
            "make everything tidy and put the red cube in the bowl",
            &scene_info(&scene),
        )
        .unwrap();
    assert_eq!(p.conditions.len(), 1);
    assert!(p.rejected.is_empty());
    assert_eq!(p.unparsed.len(), 1);
    assert_eq!(p.unparsed[0].line, "make everything tidy");
    assert!(p.unparsed[0].reason.contains("names no object"));
    let p = OfflineGoalParser
        .translate("put the red cube in the yellow cube", &scene_info(&scene))
        .unwrap();
    assert!(
        p.rejected[0].reason.contains("is not a container"),
        "{:?}",
        p.rejected
    );
}
