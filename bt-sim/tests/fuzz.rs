//! Fuzzing every parser and the scene files, as a proptest suite: the
//! toolchain here is stable, so cargo-fuzz (nightly) is not available. Each target mutates
//! a corpus seeded from the shipped files (the reference solutions in all three tree
//! formats, the task scenes in JSON and TOML, the node library) with byte edits and
//! extreme numbers. Every input must give a tree, scene or library, or an error of
//! bounded length; never a panic or a hang. Trees that load are run for a whole episode
//! in physics and scenes that load run one, so the input reaches the tick loop and rapier.
//!
//! `BETR_FUZZ_CASES` sets the inputs per target (default 200); CI runs more in release.
//! `BETR_FUZZ_SEED` (default 1) seeds every target's inputs, so a finding can be replayed
//! with the same seed and count. Each target prints its seed, the inputs it tried and how
//! many loaded.

#![allow(
    clippy::panic,
    clippy::unwrap_used,
    clippy::print_stderr,
    reason = "a test reports its counts"
)]

use bt_core::prelude::*;
use bt_sim::{Scene, TaskSimulator};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::cell::Cell;

const EXTREMES: &[&str] = &[
    "1e308",
    "-1e308",
    "3.4e38",
    "NaN",
    "inf",
    "-0",
    "0",
    "-1",
    "4294967296",
    "1e-320",
    "\"",
    "<",
    "&",
    "\u{feff}",
    "((((",
    "))",
    "?",
    "!",
];

/// One edit: where (a fraction of the length), what, and a payload.
#[derive(Debug, Clone)]
enum Edit {
    Delete(f64, usize),
    Insert(f64, String),
    Extreme(f64, usize),
    Duplicate(f64, usize),
    Truncate(f64),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        1 => (0.0..1.0, 1usize..40).prop_map(|(p, n)| Edit::Delete(p, n)),
        1 => (0.0..1.0, "[ -~]{1,12}").prop_map(|(p, s)| Edit::Insert(p, s)),
        // Numbers swapped for extremes keep the file well-formed, so they reach the checks,
        // the tick loop and rapier: most edits are these.
        6 => (0.0..1.0, 0..EXTREMES.len()).prop_map(|(p, k)| Edit::Extreme(p, k)),
        1 => (0.0..1.0, 1usize..80).prop_map(|(p, n)| Edit::Duplicate(p, n)),
        1 => (0.0..1.0).prop_map(Edit::Truncate),
    ]
}

fn at(text: &str, p: f64) -> usize {
    let mut i = ((text.len() as f64) * p) as usize;
    while i > 0 && !text.is_char_boundary(i) {
        i -= 1;
    }
    i.min(text.len())
}

fn apply(mut text: String, edits: &[Edit]) -> String {
    for e in edits {
        match e {
            Edit::Delete(p, n) => {
                let a = at(&text, *p);
                let b = at(&text, ((a + n) as f64 / text.len().max(1) as f64).min(1.0)).max(a);
                text.replace_range(a..b, "");
            }
            Edit::Insert(p, s) => {
                let a = at(&text, *p);
                text.insert_str(a, s);
            }
            Edit::Extreme(p, k) => {
                // Replace the number at or after the place with an extreme value.
                let a = at(&text, *p);
                let start = text[a..]
                    .find(|c: char| c.is_ascii_digit())
                    .map_or(a, |i| a + i);
                let end = text[start..]
                    .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
                    .map_or(text.len(), |i| start + i);
                text.replace_range(start..end, EXTREMES[*k]);
            }
            Edit::Duplicate(p, n) => {
                let a = at(&text, *p);
                let b = at(&text, ((a + n) as f64 / text.len().max(1) as f64).min(1.0)).max(a);
                let span = text[a..b].to_string();
                text.insert_str(b, &span);
            }
            Edit::Truncate(p) => {
                let a = at(&text, *p);
                text.truncate(a);
            }
        }
    }
    text
}

fn seed() -> u64 {
    std::env::var("BETR_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1)
}

fn cases() -> u32 {
    std::env::var("BETR_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(200)
}

fn shipped(path: &str) -> String {
    std::fs::read_to_string(format!("{}/../{path}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

/// Runs `target` on `cases()` mutated inputs of `corpus`; it returns whether the input
/// loaded. Failures (a panic, an error message over 4 KB) are findings proptest shrinks.
fn fuzz(name: &str, corpus: Vec<String>, target: impl Fn(&str) -> Result<bool, String>) {
    let mut bytes = [0u8; 32];
    bytes[..8].copy_from_slice(&seed().to_le_bytes());
    let config = Config {
        cases: cases(),
        failure_persistence: None,
        rng_algorithm: RngAlgorithm::ChaCha,
        ..Config::default()
    };
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &bytes);
    let mut runner = TestRunner::new_with_rng(config, rng);
    let (tried, loaded) = (Cell::new(0u32), Cell::new(0u32));
    let strategy = (0..corpus.len(), proptest::collection::vec(edit(), 1..4));
    let result = runner.run(&strategy, |(k, edits)| {
        let input = apply(corpus[k].clone(), &edits);
        tried.set(tried.get() + 1);
        match target(&input) {
            Ok(true) => loaded.set(loaded.get() + 1),
            Ok(false) => {}
            Err(finding) => return Err(TestCaseError::fail(finding)),
        }
        Ok(())
    });
    eprintln!(
        "fuzz {name}: seed {}, {} inputs, {} loaded, findings: {}",
        seed(),
        tried.get(),
        loaded.get(),
        if result.is_ok() { "none" } else { "1" }
    );
    if let Err(e) = result {
        panic!(
            "fuzz {name} (BETR_FUZZ_SEED={} BETR_FUZZ_CASES={}): {e}",
            seed(),
            cases()
        );
    }
}

fn bounded(e: impl std::fmt::Display) -> Result<bool, String> {
    let m = e.to_string();
    if m.len() > 4096 {
        return Err(format!(
            "an error message of {} bytes: {}...",
            m.len(),
            &m[..200.min(m.len())]
        ));
    }
    Ok(false)
}

fn tree_corpus(format: Format) -> Vec<String> {
    let lib = NodeLibrary::study();
    ["cubes_and_bowl", "tableware", "trashpicking", "demo"]
        .iter()
        .map(|t| {
            let text = shipped(&format!("bt-sim/tasks/solutions/{t}.bt"));
            let tree = import(&text, &lib, Format::StringForm, &Origin::Code)
                .unwrap()
                .tree;
            export(&tree, &lib, format)
        })
        .collect()
}

fn tree_target(format: Format) -> impl Fn(&str) -> Result<bool, String> {
    let sim = TaskSimulator::load("cubes_and_bowl").unwrap();
    move |input| match import(input, sim.library(), format, &Origin::Text("fuzz".into())) {
        Ok(imported) => {
            // Objects of other tasks are refused by the episode, which is fine.
            if let Err(e) = sim.episode(&imported.tree, &mut sim.scorer(None)) {
                bounded(e)?;
            }
            Ok(true)
        }
        Err(e) => bounded(e),
    }
}

#[test]
fn fuzz_string_form() {
    fuzz(
        "string form",
        tree_corpus(Format::StringForm),
        tree_target(Format::StringForm),
    );
}

#[test]
fn fuzz_json_trees() {
    fuzz(
        "JSON trees",
        tree_corpus(Format::Json),
        tree_target(Format::Json),
    );
}

#[test]
fn fuzz_xml_trees() {
    fuzz(
        "BT.CPP XML",
        tree_corpus(Format::Xml),
        tree_target(Format::Xml),
    );
}

fn scene_corpus(toml: bool) -> Vec<String> {
    ["cubes_and_bowl", "tableware", "trashpicking", "demo"]
        .iter()
        .map(|t| {
            let scene = Scene::task(t).unwrap();
            if toml {
                toml::to_string(&scene).unwrap()
            } else {
                scene.to_json()
            }
        })
        .collect()
}

fn scene_target(input: Result<Scene, bt_sim::SimError>) -> Result<bool, String> {
    match input {
        Ok(mut scene) => {
            // One short episode in the scene: its numbers reach rapier.
            scene.tick_limit = scene.tick_limit.min(40);
            let sim = TaskSimulator::new(scene);
            let name = sim
                .scene()
                .objects
                .iter()
                .find(|o| o.movable)
                .map(|o| o.name.clone());
            if let Some(name) = name {
                let text = format!("s( grasp \"{name}\"! )");
                if let Ok(t) = import(&text, sim.library(), Format::StringForm, &Origin::Code)
                    && let Err(e) = sim.episode(&t.tree, &mut sim.scorer(None))
                {
                    bounded(e)?;
                }
            }
            Ok(true)
        }
        Err(e) => bounded(e),
    }
}

#[test]
fn fuzz_scene_json() {
    fuzz("scene JSON", scene_corpus(false), |s| {
        scene_target(Scene::from_json_str(s, "fuzz"))
    });
}

#[test]
fn fuzz_scene_toml() {
    let dir = std::env::temp_dir().join(format!("betr-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("scene.toml");
    fuzz("scene TOML", scene_corpus(true), |s| {
        std::fs::write(&path, s).unwrap();
        scene_target(Scene::load(path.to_str().unwrap()))
    });
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn fuzz_node_library() {
    let corpus = vec![bt_core::library::STUDY_LIBRARY_JSON.to_string()];
    fuzz(
        "node library JSON",
        corpus,
        |s| match NodeLibrary::from_json_str(s) {
            Ok(_) => Ok(true),
            Err(e) => bounded(e),
        },
    );
}
