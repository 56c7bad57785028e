//! Editor features with a language model, over real HTTP to
//! a chat server on 127.0.0.1 that answers by what the prompt asks: the user's skills reach
//! every prompt, the model's completions must keep the user's tree, and the model reads
//! feedback, with the offline rules as the fallback.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_assistant::FeedbackRequest as Request;
use bt_assistant::{Domain, Event, Session, Settings, StudyTask};
use bt_core::prelude::*;
use bt_tests::until_finished;
use bt_tests::{ChatServer, study_tree as tree};

/// The kind of request a prompt makes (each prompt's own wording).
fn asks(prompt: &str) -> &'static str {
    if prompt.contains("Write one tree") {
        "tree"
    } else if prompt.contains("Propose up to three completed trees") {
        "complete"
    } else if prompt.contains("A person editing") {
        "feedback"
    } else if prompt.contains("goal, given in words") {
        "goals"
    } else {
        "resolve"
    }
}

fn session(server: &ChatServer) -> Session<StudyTask> {
    Session::builder(StudyTask::load("cubes_and_bowl").unwrap())
        .settings(Settings {
            budget: Budget::default().evaluations(20),
            ..Settings::default()
        })
        .language_model(server.client())
        .start()
        .unwrap()
}

fn warnings_from(events: &[Event], source: &str) -> Vec<String> {
    events
        .iter()
        .filter_map(|e| match e {
            Event::Warning {
                source: s, message, ..
            } if s == source => Some(message.clone()),
            _ => None,
        })
        .collect()
}

#[test]
fn the_enabled_skills_are_all_the_models_prompts_offer() {
    let server = ChatServer::start(|prompt| {
        match asks(prompt) {
        "goals" => "Conditions:\n\"green cube\" in \"bowl\"?".into(),
        "tree" => "Tree:\ns( f( \"green cube\" in \"bowl\"? s( grasp \"green cube\"! place \"green cube\" in \"bowl\"! ) ) )".into(),
        _ => "Conditions:\n".into(),
    }
    });
    let s = session(&server);
    let enabled = [
        "grasped",
        "in",
        "robot near",
        "grasp",
        "place in",
        "move to",
    ];
    s.set_skills(&enabled).unwrap();
    let t = s.set_goals_text("put the green cube in the bowl").unwrap();
    assert_eq!(t.translator, "llm");
    until_finished(&s, None);
    let prompts = server.prompts();
    let goals = prompts.iter().find(|p| asks(p) == "goals").unwrap();
    let written = prompts.iter().find(|p| asks(p) == "tree").unwrap();
    // The translator offers the enabled conditions only; the writer the enabled nodes only.
    assert!(
        goals.contains("<target_object> in <relative_object>?"),
        "{goals}"
    );
    assert!(!goals.contains("at pos"), "{goals}");
    assert!(
        written.contains("place <target_object> in <relative_object>!"),
        "{written}"
    );
    assert!(!written.contains("place <target_object> at"), "{written}");
    assert!(!written.contains("at pos"), "{written}");
    s.close();
}

#[test]
fn the_models_completions_keep_the_users_tree_or_are_refused() {
    let good = "s( f( \"green cube\" in \"bowl\"? s( grasp \"green cube\"! place \"green cube\" in \"bowl\"! ) ) )";
    let answer = format!(
        "Reasoning: grasp and place.\nTree 1: {good}\nTree 2: s( grasp \"green cube\"! )\nTree 3: s( fly \"bowl\"! )"
    );
    let server = ChatServer::start(move |prompt| match asks(prompt) {
        "complete" => answer.clone(),
        _ => "Conditions:\n".into(),
    });
    let s = session(&server);
    let mut user = tree("s( \"green cube\" in \"bowl\"? )");
    let cond = user.root().children()[0].id();
    user.set_locked(cond, true).unwrap();
    let out = s.complete(&user).unwrap();
    let methods: Vec<&str> = out.iter().map(|c| c.method.as_str()).collect();
    // The planner expands no locked condition, so only the model proposes here.
    assert_eq!(methods, ["llm"], "{out:?}");
    let model = &out[0];
    assert_eq!(
        model.expanded,
        ["grasp \"green cube\"!", "place \"green cube\" in \"bowl\"!"]
    );
    assert!(model.text.starts_with("s( f( \"green cube\" in \"bowl\"?"));
    // The user's locked condition is found and locked again.
    let locked: Vec<String> = model
        .tree
        .locked_nodes()
        .iter()
        .map(|id| model.tree.find(*id).unwrap().label())
        .collect();
    assert_eq!(locked, ["in"]);
    let asked = server
        .prompts()
        .into_iter()
        .find(|p| asks(p) == "complete")
        .unwrap();
    assert!(
        asked.contains("s( \"green cube\" in \"bowl\"? )"),
        "the user's tree is in the prompt"
    );
    let refused = warnings_from(&s.events(), "complete (llm)");
    assert_eq!(refused.len(), 2, "{refused:?}");
    assert!(refused[0].contains("fly"), "{refused:?}");
    assert!(refused[1].contains("drops or reorders"), "{refused:?}");
    s.close();
}

#[test]
fn the_model_reads_feedback_and_a_failing_one_leaves_it_to_the_rules() {
    let server = ChatServer::start(|prompt| match asks(prompt) {
        "feedback" if prompt.contains("prioritise") => {
            "{\"kind\": \"first\", \"object\": \"green cube\"}".into()
        }
        "feedback" => "I am not sure what you mean.".into(),
        _ => "Conditions:\n".into(),
    });
    let s = session(&server);
    let goals = tree(
        "s( \"red cube\" at pos \"yellow cube\" (0.0, 0.0, 0.06) 0.0? \"blue cube\" at pos \"red cube\" (0.0, 0.0, 0.06) 0.0? \"green cube\" in \"bowl\"? )",
    );
    s.set_goals(&goals).unwrap();
    until_finished(&s, None);
    // The offline rules do not read this sentence; the model does.
    let text = "prioritise the green cube, please";
    assert!(bt_assistant::parse_feedback(text, &s.domain().scene_info()).is_err());
    let f = s.feedback(text).unwrap();
    assert_eq!(
        f.request,
        Request::First {
            object: "green cube".into()
        }
    );
    assert!(f.changes[0].starts_with("goal order: s( \"green cube\" in \"bowl\"?"));
    let prompt = server
        .prompts()
        .into_iter()
        .find(|p| asks(p) == "feedback")
        .unwrap();
    assert!(
        prompt.contains("\"red cube\" at pos \"yellow cube\""),
        "the goals are in the prompt"
    );
    until_finished(&s, None);
    // A model answering garbage: an error event, and the rules read the sentence.
    let f = s.feedback("No, move the red cube first").unwrap();
    assert_eq!(
        f.request,
        Request::First {
            object: "red cube".into()
        }
    );
    let events = until_finished(&s, None);
    let errors = warnings_from(&events, "feedback (llm)");
    assert!(
        errors.len() == 1 && errors[0].contains("no JSON object"),
        "{errors:?}"
    );
    s.close();
}
