//! Goal preview, the tolerant answer parser and the offline resolver, as tables.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_core::goals::{PlanFailure, Resolver};
use bt_core::prelude::*;
use bt_llm::OfflineResolver;
use bt_llm::parse_answer;
use bt_sim::Scene;
use bt_sim::goal_preview;
use bt_sim::scene_info;

fn leaves(texts: &[&str]) -> Vec<Leaf> {
    let lib = NodeLibrary::study();
    texts
        .iter()
        .map(|t| {
            import(t, &lib, Format::StringForm, &Origin::Code)
                .unwrap()
                .tree
                .root()
                .as_leaf()
                .unwrap()
                .clone()
        })
        .collect()
}

#[test]
fn goal_preview_resolves_relative_goals_in_order() {
    let scene = Scene::task("cubes_and_bowl").unwrap();
    // Given out of order: blue on red comes first, but red must be placed before it.
    let goals = leaves(&[
        r#""blue cube" at pos "red cube" (0.0, 0.0, 0.06) 0.0?"#,
        r#""red cube" at pos "yellow cube" (0.0, 0.0, 0.06) 0.0?"#,
        r#""green cube" in "bowl"?"#,
    ]);
    let p = goal_preview(&scene, &goals).unwrap();
    let at = |n: &str| p.state.world.object(n).unwrap().position;
    let close = |a: [f64; 3], b: [f64; 3]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-9);
    assert!(
        close(at("red cube"), [2.0, 0.0, 0.09]),
        "{:?}",
        at("red cube")
    );
    assert!(
        close(at("blue cube"), [2.0, 0.0, 0.15]),
        "{:?}",
        at("blue cube")
    );
    assert!(
        close(at("green cube"), [2.0, -0.3, 0.04]),
        "{:?}",
        at("green cube")
    );
    assert_eq!(p.moved.len(), 3);
    assert!(p.svg.contains("goal preview"));
    // Grasped objects go to the gripper.
    let p = goal_preview(&scene, &leaves(&[r#"grasped "red cube"?"#])).unwrap();
    assert_eq!(p.state.world.held.as_deref(), Some("red cube"));
    // The tableware goals settle on the table and plate without colliding.
    let tw = Scene::task("tableware").unwrap();
    let truth: Vec<&str> = tw.goals.iter().map(String::as_str).collect();
    let p = goal_preview(&tw, &leaves(&truth)).unwrap();
    assert!(
        (p.state.world.object("glass").unwrap().position[2] - 0.38).abs() < 1e-9,
        "the glass stands on the plate"
    );
}

#[test]
fn goal_preview_refuses_with_the_reason() {
    let scene = Scene::task("cubes_and_bowl").unwrap();
    let cases: [(&[&str], &str); 3] = [
        (
            &[
                r#""red cube" at pos "blue cube" (0.0, 0.0, 0.06) 0.0?"#,
                r#""blue cube" at pos "red cube" (0.0, 0.0, 0.06) 0.0?"#,
            ],
            "circular reference: \"red cube\" -> \"blue cube\" -> \"red cube\"",
        ),
        (
            &[
                r#""red cube" in "bowl"?"#,
                r#""red cube" at pos "yellow cube" (0.0, 0.0, 0.06) 0.0?"#,
            ],
            "goals 1 and 2 both place \"red cube\"",
        ),
        (
            &[r#""red cube" at pos "yellow cube" (0.0, 0.02, 0.0) 0.0?"#],
            "collides with \"yellow cube\"",
        ),
    ];
    for (goals, needle) in cases {
        let e = goal_preview(&scene, &leaves(goals))
            .unwrap_err()
            .to_string();
        assert!(e.contains(needle), "{e} should contain {needle}");
    }
}

#[test]
fn the_answer_parser_tolerates_what_models_write() {
    let scene = scene_info(&Scene::task("cubes_and_bowl").unwrap());
    let lib = NodeLibrary::study();
    let cases: [(&str, usize, usize); 8] = [
        (
            "Reasoning: easy.\nConditions:\n\"red cube\" in \"bowl\"?",
            1,
            0,
        ),
        (
            "Conditions:\n1. \"red cube\" in \"bowl\"?\n2) \"green cube\" in \"bowl\"?",
            2,
            0,
        ),
        (
            "- \"red cube\"  at   pos \"yellow cube\" (0, 0, 0.06) 0?",
            1,
            0,
        ),
        ("* `\"red cube\" in \"bowl\"?`", 1, 0),
        ("\u{201c}red cube\u{201d} in \u{201c}bowl\u{201d}?", 1, 0),
        ("Conditions:\n~grasped \"red cube\"?", 1, 0),
        (
            "Conditions:\n\"red cube\" on \"bowl\"?\n\"purple cube\" in \"bowl\"?",
            0,
            2,
        ),
        ("", 0, 0),
    ];
    for (text, accepted, rejected) in cases {
        let p = parse_answer(text, &lib, &scene);
        assert_eq!(
            (p.conditions.len(), p.rejected.len()),
            (accepted, rejected),
            "{text:?}: {:?}",
            p.rejected
        );
    }
    let p = parse_answer(
        "Reasoning: because.\nConditions:\n\"red cube\" in \"bowl\"?",
        &lib,
        &scene,
    );
    assert_eq!(p.reasoning, "because.");
}

#[test]
fn the_offline_resolver_maps_each_message() {
    let scene = scene_info(&Scene::task("cubes_and_bowl").unwrap());
    let grasp = |o: &str| Leaf::action("grasp", [("target_object", ParamValue::Object(o.into()))]);
    let goals = vec![r#""green cube" in "bowl"?"#.to_string()];
    // (failing action, message, held object, goals, expected condition)
    type Case<'a> = (Leaf, &'a str, Option<&'a str>, Vec<String>, &'a str);
    let cases: Vec<Case> = vec![
        (
            grasp("blue cube"),
            "Object is blocked by green cube on top",
            None,
            goals.clone(),
            r#""green cube" in "bowl"?"#,
        ),
        (
            grasp("blue cube"),
            "Another object was already grasped",
            Some("green cube"),
            goals.clone(),
            r#""green cube" in "bowl"?"#,
        ),
        (
            grasp("blue cube"),
            "Another object was already grasped",
            Some("red cube"),
            goals.clone(),
            r#"~grasped "red cube"?"#,
        ),
        (
            grasp("blue cube"),
            "Could not move to approach position",
            None,
            vec![],
            r#"robot near "blue cube"?"#,
        ),
        (
            Leaf::action(
                "place in",
                [
                    ("target_object", ParamValue::Object("red cube".into())),
                    ("relative_object", ParamValue::Object("bowl".into())),
                ],
            ),
            "Object not grasped",
            None,
            vec![],
            r#"grasped "red cube"?"#,
        ),
    ];
    let lib = NodeLibrary::study();
    for (action, message, held, goals, want) in cases {
        let f = PlanFailure {
            action,
            message: message.into(),
            held: held.map(str::to_string),
            goals,
        };
        let p = OfflineResolver.resolve(&f, &scene).unwrap();
        let got: Vec<String> = p
            .conditions
            .iter()
            .map(|n| {
                export(
                    &BehaviorTree::new(n.clone()).unwrap(),
                    &lib,
                    Format::StringForm,
                )
            })
            .collect();
        assert_eq!(got, [want], "{message}");
    }
    // What it cannot handle, it says.
    for message in [
        "Object is blocked by red cube on top",
        "Base blocked by table",
        "Could not complete action in time",
    ] {
        let f = PlanFailure {
            action: grasp("blue cube"),
            message: message.into(),
            held: None,
            goals: vec![],
        };
        let p = OfflineResolver.resolve(&f, &scene).unwrap();
        assert!(
            p.conditions.is_empty() && p.rejected.len() == 1,
            "{message}: {p:?}"
        );
    }
}
