//! Goals in words against a node library of one's own: each condition's template gives the
//! phrases, its parameters' domains the objects that fit; what no template reads, and
//! what two read alike, is reported.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_core::goals::{GoalTranslator, Proposal, SceneInfo, SceneObject};
use bt_core::prelude::*;
use bt_llm::{LibraryGoalParser, offline_translator};

/// A kitchen robot: where it is, what it carries, which dish is in which cupboard.
const KITCHEN: &str = r#"
version = 1
[[conditions]]
template = "near {place}"
params = [{ name = "place", type = { type = "object", domain = "any" } }]
[[conditions]]
template = "carrying {dish}"
params = [{ name = "dish", type = { type = "object", domain = "movable" } }]
[[conditions]]
template = "{dish} in {cupboard}"
params = [
  { name = "dish", type = { type = "object", domain = "movable" } },
  { name = "cupboard", type = { type = "object", domain = "container" } },
]
[[actions]]
template = "take {dish}"
params = [{ name = "dish", type = { type = "object", domain = "movable" } }]
preconditions = ["near {dish}"]
postconditions = ["carrying {dish}"]
[[actions]]
template = "store {dish} in {cupboard}"
params = [
  { name = "dish", type = { type = "object", domain = "movable" } },
  { name = "cupboard", type = { type = "object", domain = "container" } },
]
preconditions = ["carrying {dish}", "near {cupboard}"]
postconditions = ["{dish} in {cupboard}", "not carrying {dish}"]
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

/// The cup and the cupboard; `flagged` says which can move and which holds things.
fn scene(flagged: bool) -> SceneInfo {
    let object = |name: &str, movable: bool| SceneObject {
        name: name.into(),
        movable: flagged && movable,
        container: flagged && !movable,
        position: [0.0; 3],
        half_extents: [0.0; 3],
    };
    SceneInfo {
        objects: vec![object("cup", true), object("cupboard", false)],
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
            "put the cup in the cupboard",
            false,
            &[r#""cup" in "cupboard"?"#],
            false,
        ),
        (
            "the cup should end up inside the cupboard",
            true,
            &[r#""cup" in "cupboard"?"#],
            false,
        ),
        (
            "store the cup into the cupboard",
            true,
            &[r#""cup" in "cupboard"?"#],
            false,
        ),
        // Carrying the cup is the way to store it, not a goal of its own.
        (
            "pick up the cup and put it in the cupboard",
            true,
            &[r#""cup" in "cupboard"?"#],
            false,
        ),
        ("carry the cup", true, &[r#"carrying "cup"?"#], false),
        ("go to the cupboard", true, &[r#"near "cupboard"?"#], false),
        (
            "put the cup in the cupboard gently",
            true,
            &[r#""cup" in "cupboard"?"#],
            true,
        ),
        // The cupboard cannot move, the cup holds nothing: no template fits.
        ("put the cupboard in the cup", true, &[], true),
        // Without flags the scene says nothing against it.
        (
            "put the cupboard in the cup",
            false,
            &[r#""cupboard" in "cup"?"#],
            false,
        ),
        ("sing a song", true, &[], true),
    ];
    for (text, flagged, want, unparsed) in cases {
        let (p, goals) = read(KITCHEN, text, flagged);
        assert_eq!(goals, want, "{text:?}: {p:?}");
        assert_eq!(
            !p.unparsed.is_empty(),
            unparsed,
            "{text:?}: {:?}",
            p.unparsed
        );
        assert!(p.ambiguous.is_empty(), "{text:?}: {:?}", p.ambiguous);
    }
    let (p, _) = read(KITCHEN, "put the cup in the cupboard gently", true);
    assert_eq!(p.unparsed[0].reason, r#"words not understood: "gently""#);
}

#[test]
fn two_templates_reading_a_clause_alike_are_an_ambiguity() {
    let (p, goals) = read(NEIGHBOURS, "put the cup next to the cupboard", false);
    assert_eq!(goals, [r#""cup" near "cupboard"?"#]);
    assert_eq!(p.ambiguous.len(), 1, "{p:?}");
    assert_eq!(p.ambiguous[0].alternatives, [r#""beside""#]);
    // A template's own word settles it.
    let (p, goals) = read(NEIGHBOURS, "put the cup beside the cupboard", false);
    assert_eq!(goals, [r#""cup" beside "cupboard"?"#]);
    assert!(p.ambiguous.is_empty(), "{p:?}");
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
    let mut own = offline_translator(&NodeLibrary::from_toml_str(KITCHEN).unwrap());
    let p = own
        .translate("put the cup in the cupboard", &scene)
        .unwrap();
    assert!(p.reasoning.contains("templates"), "{p:?}");
}
