//! The offline goal parser's readings beyond plain clauses: towers on a support and told
//! from the top, "as well" and "too", possessives, flips, headings; the ambiguities it
//! reports and the coverage check that keeps any word it did not read from passing
//! unseen.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_core::goals::{GoalTranslator, Proposal};
use bt_core::prelude::*;
use bt_llm::OfflineGoalParser;
use bt_sim::{Scene, scene_info};

fn translate(task: &str, text: &str) -> Proposal {
    let scene = Scene::task(task).unwrap();
    OfflineGoalParser
        .translate(text, &scene_info(&scene))
        .unwrap()
}

fn goals(p: &Proposal) -> Vec<String> {
    let lib = NodeLibrary::study();
    let mut out: Vec<String> = p
        .conditions
        .iter()
        .map(|c| {
            export(
                &BehaviorTree::new(c.clone()).unwrap(),
                &lib,
                Format::StringForm,
            )
        })
        .collect();
    out.sort();
    out
}

/// The task's own goals, sorted.
fn task_goals(task: &str) -> Vec<String> {
    let mut g = Scene::task(task).unwrap().goals;
    g.sort();
    g
}

/// What a case expects besides its goals: how many ambiguities, and whether something is
/// reported as not understood.
struct Expect {
    ambiguous: usize,
    unparsed: bool,
}

const CLEAN: Expect = Expect {
    ambiguous: 0,
    unparsed: false,
};

#[track_caller]
fn check(cases: &[(&str, &str, Option<&[&str]>, Expect)]) {
    for (task, text, want, expect) in cases {
        let p = translate(task, text);
        let want: Vec<String> = match want {
            Some(w) => {
                let mut w: Vec<String> = w.iter().map(|s| s.to_string()).collect();
                w.sort();
                w
            }
            None => task_goals(task),
        };
        assert_eq!(goals(&p), want, "{task}: {text:?}: {p:?}");
        assert!(p.rejected.is_empty(), "{task}: {text:?}: {:?}", p.rejected);
        assert_eq!(
            p.ambiguous.len(),
            expect.ambiguous,
            "{task}: {text:?}: {:?}",
            p.ambiguous
        );
        assert_eq!(
            !p.unparsed.is_empty(),
            expect.unparsed,
            "{task}: {text:?}: {:?}",
            p.unparsed
        );
    }
}

#[test]
fn towers_on_a_support_and_told_from_the_top() {
    check(&[
        (
            "tower",
            "build a tower on the pad: red, blue, green, yellow, white from the bottom up",
            None,
            CLEAN,
        ),
        (
            "tower",
            "stack the five cubes on the pad, red at the bottom, then blue, green, yellow and white",
            None,
            CLEAN,
        ),
        (
            "tower",
            "the white cube is highest, under it the yellow cube, under that the green cube, then \
             the blue cube, and the red cube at the base on the pad",
            None,
            CLEAN,
        ),
        (
            "tower",
            "from the top: white, yellow, green, blue, red; the red cube sits on the pad",
            None,
            CLEAN,
        ),
        (
            "cubes_and_bowl",
            "blue highest, red under it, yellow at the base; green cube in the bowl",
            None,
            CLEAN,
        ),
        (
            "cubes_and_bowl",
            "build a stack with the yellow cube as its base, red in the middle and blue highest; \
             the green cube into the bowl",
            None,
            CLEAN,
        ),
        // A list with no word of its order: built from the bottom, and said to be a reading.
        (
            "cubes_and_bowl",
            "a tower of yellow, red and blue, and the green cube in the bowl",
            None,
            Expect {
                ambiguous: 1,
                unparsed: false,
            },
        ),
    ]);
}

#[test]
fn as_well_too_so_does_and_lists_after_a_container() {
    check(&[
        (
            "lidded_bin",
            "throw the paper into the green bin, and the can as well",
            None,
            CLEAN,
        ),
        (
            "lidded_bin",
            "paper in the green bin; the can too",
            None,
            CLEAN,
        ),
        (
            "lidded_bin",
            "the paper goes in the green bin and so does the can",
            None,
            CLEAN,
        ),
        (
            "lidded_bin",
            "the green bin should contain the paper and the can",
            None,
            CLEAN,
        ),
        (
            "lidded_bin",
            "into the green bin: the paper and the can",
            None,
            CLEAN,
        ),
        (
            "lidded_bin",
            "get the paper and the can into the green bin; the mat stays where it is",
            None,
            CLEAN,
        ),
        // Two sentences: the names of the first do not share the second's bin.
        (
            "trashpicking",
            "the paper into the green bin, the can into the yellow bin. The banana into the blue bin",
            None,
            CLEAN,
        ),
    ]);
}

#[test]
fn possessives_flips_and_headings() {
    check(&[
        (
            "tableware",
            "set the fork on the plate's left and the knife on its right, both flipped, with the \
             glass behind the plate",
            None,
            CLEAN,
        ),
        (
            "tableware",
            "the plate is the centre: fork on its left, knife on its right, glass behind it. Turn \
             the fork and the knife around.",
            None,
            CLEAN,
        ),
        (
            "tableware",
            "put the glass behind the plate. Put the fork left of the plate and flip it. Put the \
             knife right of the plate and flip it too.",
            None,
            CLEAN,
        ),
        (
            "tableware",
            "fork left of the plate facing the other way, knife right of the plate facing the \
             other way, glass behind the plate",
            None,
            CLEAN,
        ),
        (
            "two_settings",
            "two place settings, all cutlery turned half a turn: green fork left of green plate, \
             green knife right of green plate, white fork left of white plate, white knife right \
             of white plate",
            None,
            CLEAN,
        ),
    ]);
}

#[test]
fn two_readings_are_reported_and_one_is_not() {
    let p = translate(
        "cubes_and_bowl",
        "put the green cube in the bowl and the blue cube next to it",
    );
    assert_eq!(p.ambiguous.len(), 1, "{p:?}");
    let a = &p.ambiguous[0];
    assert_eq!(a.line, "the blue cube next to it");
    assert!(
        a.chosen.contains("bowl") && a.alternatives[0].contains("green cube"),
        "{a:?}"
    );
    // Parallel relations and "in it" leave one reading.
    check(&[
        (
            "tableware",
            "the fork left of the plate, the knife right of it, both half a turn, the glass \
             behind the plate",
            None,
            CLEAN,
        ),
        (
            "lidded_bin",
            "put the can in the green bin. Put the paper in it too.",
            None,
            CLEAN,
        ),
    ]);
}

#[test]
fn words_not_read_are_reported_with_their_clause() {
    let green = Some(&[r#""green cube" in "bowl"?"#][..]);
    check(&[
        (
            "cubes_and_bowl",
            "put the green cube gently in the bowl",
            green,
            Expect {
                ambiguous: 0,
                unparsed: true,
            },
        ),
        (
            "cubes_and_bowl",
            "put the green cube in the bowl and sing a song",
            green,
            Expect {
                ambiguous: 0,
                unparsed: true,
            },
        ),
    ]);
    let p = translate("cubes_and_bowl", "put the green cube gently in the bowl");
    assert_eq!(p.unparsed[0].line, "put the green cube gently in the bowl");
    assert_eq!(p.unparsed[0].reason, r#"words not understood: "gently""#);
    // A negation is no goal to take at face value.
    let p = translate("cubes_and_bowl", "don't put the green cube in the bowl");
    assert!(
        p.unparsed.iter().any(|u| u.reason.contains("don't")),
        "{p:?}"
    );
}
