//! The missing-precondition task: the green bin has a lid. Placing into it fails with
//! "Container is covered by lid"; no condition of the library says a container is open, so
//! the offline resolver has nothing to insert and the planned tree reaches no goal. A
//! language model that knows lids answers with the lid moved onto the mat, and the plan
//! then fills the bin. The model's side is a recorded exchange
//! (`tests/data/lidded_bin.exchange.jsonl`), served over real HTTP on 127.0.0.1.
//!
//! The recording holds the exact requests; when a prompt changes, this test names the
//! request it has no answer for. Re-record with
//! `cargo test -p bt-tests --test lidded_bin -- --ignored` (the replies are kept).

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_assistant::{Domain, Event, Session, Settings, StudyTask};
use bt_core::prelude::*;
use bt_llm::{Exchange, LanguageModel, Recorder};
use bt_tests::{ChatServer, until_finished};

const RECORDING: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/data/lidded_bin.exchange.jsonl"
);

/// The model's replies, by the role its request asks for (what the recording holds).
const GOALS_REPLY: &str = "Reasoning: Both objects are to end up inside the green bin; the order does not matter.\nConditions:\n\"paper\" in \"green bin\"?\n\"can\" in \"green bin\"?\n";
const RESOLVE_REPLY: &str = "Reasoning: The bin is closed by its lid, so nothing can be put in until the lid is off. The mat beside the bin is a free place to put the lid down.\nConditions:\n\"lid\" at pos \"mat\" (0.0, 0.0, 0.01) 0.0?\n";

/// Whether a prompt asks for goal translation or resolution (the roles recorded).
fn recorded_role(prompt: &str) -> bool {
    prompt.contains("Failed action") || prompt.contains("into goal conditions")
}

/// A prompt as the chat server sees it: the messages' contents, joined.
fn prompt_of(e: &Exchange) -> String {
    e.request
        .messages
        .iter()
        .map(|m| m.content.as_str())
        .collect::<Vec<_>>()
        .join("\n")
}

fn recording() -> Vec<Exchange> {
    std::fs::read_to_string(RECORDING)
        .unwrap()
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

/// A server answering every request from the recording; a request it has no answer for
/// gets an empty reply (and fails the test below by name).
fn replaying_server() -> ChatServer {
    let exchanges = recording();
    ChatServer::start(move |prompt| {
        exchanges
            .iter()
            .find(|e| prompt_of(e) == prompt)
            .map(|e| e.reply.text.clone())
            .unwrap_or_default()
    })
}

/// A session on lidded_bin planning the task's sentence; the planned tree's events.
fn planned<M: LanguageModel + Send + 'static>(model: Option<M>) -> (Vec<Event>, StudyTask) {
    let task = StudyTask::load("lidded_bin").unwrap();
    let sentence = task.task_simulator().scene().goal_text.clone();
    let mut builder = Session::builder(StudyTask::load("lidded_bin").unwrap()).settings(Settings {
        budget: Budget::default().evaluations(1),
        ..Settings::default()
    });
    if let Some(m) = model {
        builder = builder.language_model(m);
    }
    let s = builder.start().unwrap();
    s.set_goals_text(&sentence).unwrap();
    let events = until_finished(&s, None);
    s.close();
    (events, task)
}

fn planned_tree(events: &[Event]) -> (BehaviorTree, Vec<(String, Vec<String>)>) {
    events
        .iter()
        .find_map(|e| match e {
            Event::Planned { tree, rounds, .. } => Some((
                tree.clone(),
                rounds
                    .iter()
                    .map(|r| (r.failure.clone(), r.added.clone()))
                    .collect(),
            )),
            _ => None,
        })
        .expect("a planned event")
}

fn goals_reached(task: &StudyTask, tree: &BehaviorTree) -> bool {
    task.simulator()
        .episode(tree, &mut task.scorer(None))
        .unwrap()
        .reaches_goals()
}

#[test]
fn the_reference_solution_fills_the_bin_and_the_offline_plan_cannot() {
    let task = StudyTask::load("lidded_bin").unwrap();
    let reference = import(
        include_str!("../../bt-sim/tasks/solutions/lidded_bin.bt"),
        task.library(),
        Format::StringForm,
        &Origin::Code,
    )
    .unwrap()
    .tree;
    assert!(
        goals_reached(&task, &reference),
        "the hand-written solution"
    );

    // Offline: the sentence parses to the task's goals, the plan fails on the lid and the
    // rule-based resolver has no condition for it.
    let (events, task) = planned::<bt_llm::Replayer>(None);
    let translated = events.iter().find_map(|e| match e {
        Event::GoalsTranslated { goals, .. } => Some(goals.clone()),
        _ => None,
    });
    assert_eq!(
        translated.unwrap(),
        ["\"paper\" in \"green bin\"?", "\"can\" in \"green bin\"?"]
    );
    let (tree, rounds) = planned_tree(&events);
    assert_eq!(rounds.len(), 1, "{rounds:?}");
    assert_eq!(rounds[0].0, "Container is covered by lid");
    assert!(rounds[0].1.is_empty(), "{rounds:?}");
    assert!(!goals_reached(&task, &tree));
}

#[test]
fn a_language_model_lifts_the_lid_from_a_recorded_exchange() {
    let server = replaying_server();
    let (events, task) = planned(Some(server.client()));
    let prompts = server.prompts();
    let recorded: Vec<String> = recording().iter().map(prompt_of).collect();
    for p in &prompts {
        // The tree writer for GP's population is not part of the recording.
        if recorded_role(p) {
            assert!(
                recorded.contains(p),
                "the recording has no answer for this request (re-record, see the top of this file):\n{p}"
            );
        }
    }
    let (tree, rounds) = planned_tree(&events);
    assert_eq!(rounds[0].0, "Container is covered by lid");
    assert_eq!(
        rounds[0].1,
        ["\"lid\" at pos \"mat\" (0.0, 0.0, 0.01) 0.0?"],
        "{rounds:?}"
    );
    let text = export(&tree, task.library(), Format::StringForm);
    assert!(text.contains("grasp \"lid\"!"), "{text}");
    assert!(
        goals_reached(&task, &tree),
        "the resolved plan fills the bin: {text}"
    );
}

/// Writes the recording: the same session against a server answering by role, through a
/// [`Recorder`]. Run by hand when a prompt changes.
#[test]
#[ignore = "writes tests/data/lidded_bin.exchange.jsonl"]
fn record_the_exchange() {
    let server = ChatServer::start(|prompt| {
        if prompt.contains("Failed action") {
            RESOLVE_REPLY.to_string()
        } else if prompt.contains("into goal conditions") {
            GOALS_REPLY.to_string()
        } else {
            String::new()
        }
    });
    let _ = std::fs::remove_file(RECORDING);
    let (events, task) = planned(Some(Recorder::new(server.client(), RECORDING.as_ref())));
    let (tree, rounds) = planned_tree(&events);
    let text = export(&tree, task.library(), Format::StringForm);
    assert!(goals_reached(&task, &tree), "{rounds:?}\n{text}");
    // Keep only the two roles the recording is for.
    let kept: Vec<String> = recording()
        .into_iter()
        .filter(|e| recorded_role(&prompt_of(e)))
        .map(|e| serde_json::to_string(&e).unwrap())
        .collect();
    std::fs::write(RECORDING, kept.join("\n") + "\n").unwrap();
}
