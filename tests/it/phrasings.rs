//! Goal sentences as people type them (tests/data/phrasings/, at least 30
//! per task), translated offline, against each task's ground-truth goals; then each
//! distinct translation planned in a session, as `solve --goals` does, and the planned
//! tree checked to reach every goal.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_assistant::{Event, Session, Settings};
use bt_core::goals::GoalTranslator;
use bt_core::prelude::*;
use bt_llm::OfflineGoalParser;
use bt_sim::Scene;
use bt_sim::scene_info;
use std::time::Duration;

const FILES: [(&str, &str); 4] = [
    ("demo", include_str!("../data/phrasings/demo.txt")),
    (
        "cubes_and_bowl",
        include_str!("../data/phrasings/cubes_and_bowl.txt"),
    ),
    ("tableware", include_str!("../data/phrasings/tableware.txt")),
    (
        "trashpicking",
        include_str!("../data/phrasings/trashpicking.txt"),
    ),
];

/// A sentence, and why the parser is known to miss it.
fn sentences(file: &str) -> Vec<(&str, Option<&str>)> {
    file.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| match l.split_once(" # miss: ") {
            Some((text, why)) => (text.trim(), Some(why)),
            None => (l.trim(), None),
        })
        .collect()
}

fn key(n: &Node) -> String {
    format!("{n:?}")
}

/// The translation of `text`, or why it is not the task's goals.
fn translated(text: &str, scene: &Scene) -> Result<Vec<Node>, String> {
    let lib = NodeLibrary::study();
    let mut want: Vec<Node> = scene
        .goals
        .iter()
        .map(|g| {
            let t = import(g, &lib, Format::StringForm, &Origin::Code).unwrap();
            t.tree.root().clone()
        })
        .collect();
    let p = OfflineGoalParser
        .translate(text, &scene_info(scene))
        .unwrap();
    if !p.rejected.is_empty() {
        return Err(format!("rejected {:?}", p.rejected));
    }
    let mut got = p.conditions.clone();
    got.sort_by_key(key);
    want.sort_by_key(key);
    let same = got.len() == want.len() && got.iter().zip(&want).all(|(a, b)| a.same_structure(b));
    if same {
        Ok(p.conditions)
    } else {
        Err(format!(
            "got {:?}, unparsed {:?}",
            p.conditions
                .iter()
                .map(|c| export(
                    &BehaviorTree::new(c.clone()).unwrap(),
                    &lib,
                    Format::StringForm
                ))
                .collect::<Vec<_>>(),
            p.unparsed
        ))
    }
}

#[test]
fn thirty_new_sentences_per_task_parse_to_its_goals() {
    let (mut parsed, mut total) = (0, 0);
    for (task, file) in FILES {
        let scene = Scene::task(task).unwrap();
        let lines = sentences(file);
        let expected = lines.iter().filter(|(_, miss)| miss.is_none()).count();
        assert!(expected >= 30, "{task}: {expected} sentences");
        for (text, miss) in lines {
            total += 1;
            match (translated(text, &scene), miss) {
                (Ok(_), None) => parsed += 1,
                (Err(why), None) => panic!("{task}: {text:?}: {why}"),
                (Ok(_), Some(why)) => {
                    panic!("{task}: {text:?} parses now; drop its '# miss: {why}'")
                }
                (Err(_), Some(_)) => {}
            }
        }
    }
    // The share reported in the note: parsed / written.
    assert_eq!((parsed, total), (125, 129));
}

/// What each distinct translation plans to, as `solve --goals` does: the session's planned
/// tree, simulated, reaches every goal.
#[test]
fn every_parsed_sentence_plans_a_tree_that_reaches_every_goal() {
    for (task, file) in FILES {
        let scene = Scene::task(task).unwrap();
        let mut seen: Vec<(Vec<String>, &str)> = Vec::new();
        for (text, miss) in sentences(file) {
            if miss.is_some() {
                continue;
            }
            let goals: Vec<String> = translated(text, &scene).unwrap().iter().map(key).collect();
            if !seen.iter().any(|(g, _)| *g == goals) {
                seen.push((goals, text));
            }
        }
        for (_, text) in seen {
            let settings = Settings {
                budget: Budget::default().evaluations(1),
                ..Settings::default()
            };
            let s = Session::start(task, settings).unwrap();
            s.set_goals_text(text).unwrap();
            let planned = loop {
                match s.next_event(Duration::from_secs(60)) {
                    Some(Event::Planned { tree, .. }) => break tree,
                    Some(_) => {}
                    None => panic!("{task}: {text:?}: no plan"),
                }
            };
            let score = s.simulate(&planned).unwrap();
            assert!(score.reaches_goals(), "{task}: {text:?}: {score:?}");
            s.close();
        }
    }
}

const FRESH: [(&str, &str); 8] = [
    ("demo", include_str!("../data/phrasings/fresh/demo.txt")),
    (
        "cubes_and_bowl",
        include_str!("../data/phrasings/fresh/cubes_and_bowl.txt"),
    ),
    (
        "robust_cubes",
        include_str!("../data/phrasings/fresh/robust_cubes.txt"),
    ),
    (
        "tableware",
        include_str!("../data/phrasings/fresh/tableware.txt"),
    ),
    (
        "trashpicking",
        include_str!("../data/phrasings/fresh/trashpicking.txt"),
    ),
    (
        "lidded_bin",
        include_str!("../data/phrasings/fresh/lidded_bin.txt"),
    ),
    ("tower", include_str!("../data/phrasings/fresh/tower.txt")),
    (
        "two_settings",
        include_str!("../data/phrasings/fresh/two_settings.txt"),
    ),
];

/// Whether the translation of `text` reports anything it did not take at face value.
fn reported(text: &str, scene: &Scene) -> bool {
    let p = OfflineGoalParser
        .translate(text, &scene_info(scene))
        .unwrap();
    !(p.unparsed.is_empty() && p.rejected.is_empty() && p.ambiguous.is_empty())
}

/// Sentences written after the parser, ten per task in styles its own tests did not use
/// (tests/data/phrasings/fresh/): the share translated exactly, and none wrong in silence.
#[test]
fn fresh_sentences_translate_exactly_or_say_what_they_missed() {
    let (mut exact, mut total) = (0, 0);
    let (mut silent, mut unexpected) = (Vec::new(), Vec::new());
    for (task, file) in FRESH {
        let scene = Scene::task(task).unwrap();
        for (text, miss) in sentences(file) {
            total += 1;
            match (translated(text, &scene), miss) {
                (Ok(_), None) => exact += 1,
                (Ok(_), Some(why)) => {
                    unexpected.push(format!("{task}: {text:?} parses now; drop '# miss: {why}'"))
                }
                (Err(why), _) if !reported(text, &scene) => {
                    silent.push(format!("{task}: {text:?}: {why}"))
                }
                (Err(why), None) => unexpected.push(format!("{task}: {text:?}: {why}")),
                (Err(_), Some(_)) => {}
            }
        }
    }
    assert!(
        silent.is_empty() && unexpected.is_empty(),
        "wrong with nothing reported:\n{}\n\nmissed, reported:\n{}",
        silent.join("\n"),
        unexpected.join("\n")
    );
    // The share reported in the README: exact / written.
    assert_eq!((exact, total), (78, 80));
}
