//! The assistant driven like an editor drives it: goals as text, improvements arrive, two
//! nodes locked, the seed sent again, locked nodes survive, cancel, and no thread is left.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_assistant::{Event, Settings, StudyTask, Variant};
use bt_core::prelude::*;
use std::time::Duration;

type Session = bt_assistant::Session<StudyTask>;

fn wait_for<F: Fn(&Event) -> bool>(s: &Session, what: &str, f: F) -> Vec<Event> {
    let mut seen = Vec::new();
    for _ in 0..600 {
        if let Some(e) = s.next_event(Duration::from_millis(100)) {
            let done = f(&e);
            seen.push(e);
            if done {
                return seen;
            }
        }
    }
    panic!("no {what} within 60 s; saw {seen:?}");
}

#[test]
fn an_editor_session() {
    let settings = Settings {
        evaluations: Some(96),
        seed: 3,
        ..Settings::default()
    };
    let s = Session::start("cubes_and_bowl", settings).unwrap();
    s.set_goals_text("put the red cube on the yellow cube, the blue cube on the red cube and the green cube in the bowl");
    let events = wait_for(&s, "end of the first run", |e| {
        matches!(e, Event::Finished { .. })
    });
    assert!(
        matches!(&events[0], Event::GoalsTranslated { goals, rejected, translator } if goals.len() == 3 && rejected.is_empty() && translator == "offline"),
        "{:?}",
        events[0]
    );
    assert!(events.iter().any(|e| matches!(e, Event::Planned { .. })));
    let improved: Vec<(f64, bool)> = events
        .iter()
        .filter_map(|e| {
            if let Event::Improved { score, success, .. } = e {
                Some((*score, *success))
            } else {
                None
            }
        })
        .collect();
    assert!(!improved.is_empty());
    assert!(
        improved.windows(2).all(|w| w[1].0 > w[0].0),
        "each improvement is better: {improved:?}"
    );
    assert!(
        improved.last().unwrap().1,
        "the best tree reaches the goals"
    );

    // The user loads the best tree, locks two nodes and sends it back.
    let mut tree = s.best().unwrap();
    let first = tree.root().children()[0].id();
    let last_leaf = tree
        .root()
        .preorder()
        .into_iter()
        .rev()
        .find(|n| n.as_leaf().is_some())
        .unwrap()
        .id();
    tree.set_locked(first, true).unwrap();
    tree.set_locked(last_leaf, true).unwrap();
    s.send_seed(&tree);
    let events = wait_for(&s, "end of the second run", |e| {
        matches!(e, Event::Finished { .. })
    });
    let grammar = bt_core::grammar::Grammar::default();
    for e in &events {
        if let Event::Improved { tree: t, .. } = e {
            assert!(
                bt_core::grammar::locks_kept(t, &tree),
                "locked nodes survive: {}",
                export(t, &NodeLibrary::study(), Format::StringForm)
            );
            assert!(grammar.is_valid(t, &tree));
        }
    }
    // Cancel a run in progress; the session stays usable; closing joins the thread.
    s.allow_structure_changes(false);
    s.cancel();
    let report = s.simulate(&s.best().unwrap()).unwrap();
    assert!(bt_assistant::reaches_goals(&report));
    let log = s.log_jsonl();
    for needle in [
        "\"goals_text\"",
        "\"seed\"",
        "\"locked\"",
        "\"allow_structure\"",
        "\"cancel\"",
        "\"simulate\"",
        "\"improved\"",
        "\"finished\"",
    ] {
        assert!(log.contains(needle), "the session log records {needle}");
    }
    assert!(
        log.lines()
            .all(|l| serde_json::from_str::<serde_json::Value>(l).is_ok())
    );
    s.close();
}

#[test]
fn sessions_are_deterministic_under_an_evaluation_budget() {
    let run = || {
        let s = Session::start(
            "trashpicking",
            Settings {
                evaluations: Some(64),
                seed: 5,
                ..Settings::default()
            },
        )
        .unwrap();
        s.set_goals_text("put the paper in the green bin, the can in the yellow bin and the banana in the blue bin");
        let events = wait_for(&s, "end", |e| matches!(e, Event::Finished { .. }));
        let best = s
            .best()
            .map(|t| export(&t, &NodeLibrary::study(), Format::StringForm));
        s.close();
        (events.len(), best)
    };
    assert_eq!(run(), run());
}

#[test]
fn variants_and_failures_are_reported_not_fatal() {
    // NO_LLM refuses text goals with an error event and keeps going.
    let s = Session::start(
        "demo",
        Settings {
            variant: Variant::NoLlm,
            evaluations: Some(32),
            ..Settings::default()
        },
    )
    .unwrap();
    s.set_goals_text("put the red ball in the goal area");
    let events = wait_for(&s, "an error", |e| matches!(e, Event::Error { .. }));
    assert!(
        matches!(events.last(), Some(Event::Error { method, .. }) if method == "goal translator")
    );
    // ... and works with goals as conditions.
    let goals = import(
        r#"s( "red ball" in "goal area"? )"#,
        &NodeLibrary::study(),
        Format::StringForm,
        &Origin::Code,
    )
    .unwrap()
    .tree;
    s.set_goals(&goals);
    let events = wait_for(&s, "end", |e| matches!(e, Event::Finished { .. }));
    assert!(
        events
            .iter()
            .any(|e| matches!(e, Event::Improved { success: true, .. }))
    );
    s.close();
    // MANUAL_ONLY only reports the seed.
    let s = Session::start(
        "demo",
        Settings {
            variant: Variant::ManualOnly,
            ..Settings::default()
        },
    )
    .unwrap();
    s.set_goals(&goals);
    let events = wait_for(&s, "end", |e| matches!(e, Event::Finished { .. }));
    assert!(
        matches!(events.last(), Some(Event::Finished { reason, evaluations: 0 }) if reason == "nothing to optimise")
    );
    s.close();
    assert_eq!("no-gp".parse::<Variant>(), Ok(Variant::NoGp));
    assert!("SOMETIMES".parse::<Variant>().is_err());
}
