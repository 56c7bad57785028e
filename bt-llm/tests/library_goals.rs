//! Goals in words against a node library of one's own: each condition's template gives the
//! phrases, its parameters' domains the objects that fit; what no template reads, and
//! what two read alike, is reported.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_core::goals::{GoalTranslator, Proposal, SceneInfo, SceneObject};
use bt_core::prelude::*;
use bt_llm::{LibraryGoalParser, offline_translator};

/// A gripper on a line: where it is, what it holds, what lies on what.
const GRIPPER: &str = r#"
version = 1
[[conditions]]
template = "at {place}"
params = [{ name = "place", type = { type = "object", domain = "any" } }]
[[conditions]]
template = "holding {item}"
params = [{ name = "item", type = { type = "object", domain = "movable" } }]
[[conditions]]
template = "{item} on {place}"
params = [{ name = "item", type = { type = "object", domain = "movable" } }, { name = "place", type = { type = "object", domain = "container" } }]
[[actions]]
template = "pick {item}"
params = [{ name = "item", type = { type = "object", domain = "movable" } }]
preconditions = ["at {item}"]
postconditions = ["holding {item}"]
[[actions]]
template = "drop {item} on {place}"
params = [{ name = "item", type = { type = "object", domain = "movable" } }, { name = "place", type = { type = "object", domain = "container" } }]
preconditions = ["holding {item}", "at {place}"]
postconditions = ["{item} on {place}", "not holding {item}"]
"#;

/// Two conditions whose words mean nearly the same: "next to" reads as either.
const NEIGHBOURS: &str = r#"
version = 1
[[conditions]]
template = "{item} near {place}"
params = [{ name = "item", type = { type = "object", domain = "any" } }, { name = "place", type = { type = "object", domain = "any" } }]
[[conditions]]
template = "{item} beside {place}"
params = [{ name = "item", type = { type = "object", domain = "any" } }, { name = "place", type = { type = "object", domain = "any" } }]
"#;

/// The apple and the shelf; `flagged` says which can move and which holds things.
fn scene(flagged: bool) -> SceneInfo {
    let object = |name: &str, movable: bool| SceneObject {
        name: name.into(),
        movable: flagged && movable,
        container: flagged && !movable,
        position: [0.0; 3],
        half_extents: [0.0; 3],
    };
    SceneInfo {
        objects: vec![object("apple", true), object("shelf", false)],
        ..SceneInfo::default()
    }
}

fn read(library: &str, text: &str, flagged: bool) -> (Proposal, Vec<String>) {
    let library = NodeLibrary::from_toml_str(library).unwrap();
    let p = LibraryGoalParser::new(library.clone())
        .translate(text, &scene(flagged))
        .unwrap();
    let goals = p
        .conditions
        .iter()
        .map(|c| {
            export(
                &BehaviorTree::new(c.clone()).unwrap(),
                &library,
                Format::StringForm,
            )
        })
        .collect();
    (p, goals)
}

#[test]
fn templates_read_sentences_and_report_what_they_do_not() {
    // (sentence, objects flagged, goals, something not understood)
    let cases: [(&str, bool, &[&str], bool); 10] = [
        (
            "put the apple on the shelf",
            false,
            &[r#""apple" on "shelf"?"#],
            false,
        ),
        (
            "the apple should end up on top of the shelf",
            true,
            &[r#""apple" on "shelf"?"#],
            false,
        ),
        (
            "put the apple onto the shelf",
            true,
            &[r#""apple" on "shelf"?"#],
            false,
        ),
        // Holding the apple is the way to put it there, not a goal of its own.
        (
            "pick up the apple and put it on the shelf",
            true,
            &[r#""apple" on "shelf"?"#],
            false,
        ),
        ("hold the apple", true, &[r#"holding "apple"?"#], false),
        ("go to the shelf", true, &[r#"at "shelf"?"#], false),
        (
            "put the apple on the shelf gently",
            true,
            &[r#""apple" on "shelf"?"#],
            true,
        ),
        // The shelf cannot move, the apple holds nothing: no template fits.
        ("put the shelf on the apple", true, &[], true),
        // Without flags the scene says nothing against it.
        (
            "put the shelf on the apple",
            false,
            &[r#""shelf" on "apple"?"#],
            false,
        ),
        ("sing a song", true, &[], true),
    ];
    for (text, flagged, want, unparsed) in cases {
        let (p, goals) = read(GRIPPER, text, flagged);
        assert_eq!(goals, want, "{text:?}: {p:?}");
        assert_eq!(
            !p.unparsed.is_empty(),
            unparsed,
            "{text:?}: {:?}",
            p.unparsed
        );
        assert!(p.ambiguous.is_empty(), "{text:?}: {:?}", p.ambiguous);
    }
    let (p, _) = read(GRIPPER, "put the apple on the shelf gently", true);
    assert_eq!(p.unparsed[0].reason, r#"words not understood: "gently""#);
}

#[test]
fn two_templates_reading_a_clause_alike_are_an_ambiguity() {
    let (p, goals) = read(NEIGHBOURS, "put the apple next to the shelf", false);
    assert_eq!(goals, [r#""apple" near "shelf"?"#]);
    assert_eq!(p.ambiguous.len(), 1, "{p:?}");
    assert_eq!(p.ambiguous[0].alternatives, [r#""beside""#]);
    // A template's own word settles it.
    let (p, goals) = read(NEIGHBOURS, "put the apple beside the shelf", false);
    assert_eq!(
        (goals.as_slice(), p.ambiguous.len()),
        ([r#""apple" beside "shelf"?"#.to_string()].as_slice(), 0)
    );
}

#[test]
fn the_study_library_keeps_the_study_parser() {
    let scene = SceneInfo {
        objects: vec![
            SceneObject {
                name: "green cube".into(),
                movable: true,
                container: false,
                position: [0.0; 3],
                half_extents: [0.03; 3],
            },
            SceneObject {
                name: "bowl".into(),
                movable: false,
                container: true,
                position: [0.0; 3],
                half_extents: [0.1; 3],
            },
        ],
        ..SceneInfo::default()
    };
    let mut study = offline_translator(&NodeLibrary::study());
    let p = study
        .translate("put the green cube in the bowl", &scene)
        .unwrap();
    assert_eq!(p.reasoning, "offline parser");
    let mut own = offline_translator(&NodeLibrary::from_toml_str(GRIPPER).unwrap());
    let p = own.translate("put the apple on the shelf", &scene).unwrap();
    assert!(p.reasoning.contains("templates"), "{p:?}");
}
