//! The session's contracts for other programs: configuration files, a researcher's own
//! optimiser inside a session, and the JSON protocol (dispatcher and stdio transport).

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_assistant::protocol::{Dispatcher, serve};
use bt_assistant::{Config, Event, Role, Session, Settings, StudyTask, Variant};
use bt_core::prelude::*;
use bt_examples::one_plus_one::OnePlusOne;
use bt_tests::until_finished;
use serde_json::{Value, json};
use std::time::Duration;

#[test]
fn configs_round_trip_through_json_and_toml() {
    let mut c = Config::default();
    c.settings.variant = Variant::NoGp;
    c.settings.budget = Budget::default()
        .evaluations(40)
        .wall_time(Duration::from_millis(2500));
    c.gp = c.gp.population(8);
    c.bo = c.bo.xi(0.01);
    c.bo_preset = bt_assistant::BoPreset::Study;
    let json = c.to_json();
    assert_eq!(Config::from_json(&json, "json").unwrap(), c);
    let toml = toml::to_string(&c).unwrap();
    assert_eq!(Config::from_toml(&toml, "toml").unwrap(), c, "{toml}");
    assert!(json.contains("\"seconds\": 2.5"), "{json}");
    // The preset sets the two fields of the study's design.
    let bo = c.bo_params();
    assert_eq!(bo, bt_bo::BoParams::study().xi(0.01));
}

#[test]
fn unknown_or_bad_config_fields_are_refused_by_name() {
    let check = |text: &str, needles: &[&str]| {
        let e = Config::from_json(text, "config.json")
            .unwrap_err()
            .to_string();
        for n in needles {
            assert!(e.contains(n), "{text}: {e}");
        }
    };
    check(
        r#"{"settings": {"varient": "FULL"}}"#,
        &["settings", "varient"],
    );
    check(r#"{"gp": {"populaton": 8}}"#, &["gp", "populaton"]);
    check(r#"{"bo": {"xi": "small"}}"#, &["bo.xi"]);
    // The field, its position and what it may be; never the file's value itself.
    check(
        r#"{"settings": {"variant": "MOSTLY"}}"#,
        &[
            "settings.variant",
            "1:33",
            "unknown variant, expected one of `FULL`",
        ],
    );
    check(
        r#"{"settings": {"budget": {"seconds": -1}}}"#,
        &["settings.budget", "-1"],
    );
    check(
        r#"{"planner": {"rounds": 2, "more": 1}}"#,
        &["planner", "more"],
    );
    let e = Config::from_toml("[bo]\nard = 3\n", "config.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("ard"), "{e}");
    // Values that parse but break a rule are refused when the session starts.
    let mut bad = Config::default();
    bad.gp = bad.gp.population(0);
    let e = Session::start_with("demo", bad).unwrap_err().to_string();
    assert!(e.contains("population"), "{e}");
}

#[test]
fn a_custom_suggester_runs_inside_a_session_and_improves_the_planned_tree() {
    let s = Session::builder(StudyTask::load("cubes_and_bowl").unwrap())
        .settings(Settings {
            budget: Budget::default().evaluations(150),
            ..Settings::default()
        })
        .optimiser("es", Role::Both, |context| {
            Ok(Box::new(OnePlusOne::new(context)))
        })
        .start()
        .unwrap();
    let goals = s.domain().scene().goal_tree().unwrap();
    let run = s.send(&goals).unwrap();
    let events = until_finished(&s, Some(run));
    let scores: Vec<(String, f64)> = events
        .iter()
        .filter_map(|e| match e {
            Event::Improved { method, score, .. } => Some((method.clone(), *score)),
            _ => None,
        })
        .collect();
    assert_eq!(scores[0].0, "seed", "{scores:?}");
    let es: Vec<f64> = scores.iter().filter(|m| m.0 == "es").map(|m| m.1).collect();
    assert!(
        !es.is_empty() && es.iter().all(|x| *x > scores[0].1),
        "{scores:?}"
    );
    assert!(events.iter().any(|e| matches!(e, Event::Planned { .. })));
    assert!(matches!(
        events.last(),
        Some(Event::Finished {
            reason: StopReason::Evaluations,
            evaluations: 150,
            ..
        })
    ));
    // The same optimiser in the parameter role, with structure changes off; cancelled.
    let run = s.allow_structure_changes(false);
    s.cancel();
    let events = until_finished(&s, Some(run));
    assert!(matches!(
        events.last(),
        Some(Event::Finished {
            reason: StopReason::Cancelled | StopReason::Evaluations,
            ..
        })
    ));
    s.close();
}

fn call(d: &mut Dispatcher<StudyTask>, request: Value) -> Value {
    serde_json::from_str(&d.handle(&request.to_string())).unwrap()
}

#[test]
fn the_dispatcher_answers_each_request_once_and_streams_events() {
    let mut d = Dispatcher::study();
    let hello = call(&mut d, json!({"id": "h", "cmd": "hello"}));
    assert_eq!(
        (hello["reply"].as_str(), hello["protocol"].as_u64()),
        (Some("h"), Some(1))
    );
    let start = call(
        &mut d,
        json!({"id": 1, "cmd": "start", "task": "demo", "evaluations": 20}),
    );
    assert_eq!(start["ok"], true, "{start}");
    assert_eq!(
        start["session"]["config"]["settings"]["budget"]["evaluations"],
        20
    );
    let goals = call(
        &mut d,
        json!({"id": 2, "cmd": "goals_text", "text": "put the red ball in the goal area, then tidy up"}),
    );
    assert_eq!(
        goals["goals"],
        json!([r#""red ball" in "goal area"?"#]),
        "{goals}"
    );
    // What the parser did not understand comes back, to rephrase.
    assert_eq!(goals["unparsed"][0]["line"], "tidy up", "{goals}");
    let run = goals["run"].clone();
    let mut events: Vec<Value> = Vec::new();
    while !events
        .iter()
        .any(|e| e["event"] == "finished" && e["run"] == run)
    {
        let line = d.wait_event(Duration::from_secs(60)).expect("an event");
        events.push(serde_json::from_str(&line).unwrap());
    }
    let kinds: Vec<&str> = events.iter().filter_map(|e| e["event"].as_str()).collect();
    assert_eq!(kinds[..2], ["goals_translated", "planned"], "{kinds:?}");
    // Events are `Event`s: each reads back.
    for e in &events {
        let _: Event = serde_json::from_value(e.clone()).unwrap();
    }
    let best = call(&mut d, json!({"id": 3, "cmd": "best"}));
    let tree = best["tree"].clone();
    for format in ["xml", "json", "bt", "dot", "svg"] {
        let out = call(
            &mut d,
            json!({"id": 4, "cmd": "export", "tree": tree, "format": format}),
        );
        assert!(
            out["text"].as_str().is_some_and(|t| !t.is_empty()),
            "{format}: {out}"
        );
    }
    let sim = call(
        &mut d,
        json!({"id": 5, "cmd": "simulate", "tree": best["text"]}),
    );
    assert_eq!(sim["success"], true, "{sim}");
    let closed = call(&mut d, json!({"id": 6, "cmd": "close"}));
    assert_eq!(closed["ok"], true);
    assert!(d.is_closed());
}

#[test]
fn a_reading_chosen_over_another_comes_back_in_the_reply_and_the_event() {
    let mut d = Dispatcher::study();
    let start = call(
        &mut d,
        json!({"id": 1, "cmd": "start", "task": "cubes_and_bowl", "evaluations": 1}),
    );
    assert_eq!(start["ok"], true, "{start}");
    let text = "put the green cube in the bowl and the blue cube next to it";
    let reply = call(&mut d, json!({"id": 2, "cmd": "goals_text", "text": text}));
    let want = json!([{
        "line": "the blue cube next to it",
        "chosen": r#""it" as "bowl""#,
        "alternatives": [r#""it" as "green cube""#],
    }]);
    assert_eq!(reply["ambiguous"], want, "{reply}");
    let event = loop {
        let line = d.wait_event(Duration::from_secs(60)).expect("an event");
        let e: Value = serde_json::from_str(&line).unwrap();
        if e["event"] == "goals_translated" {
            break e;
        }
    };
    assert_eq!(event["ambiguous"], want, "{event}");
    call(&mut d, json!({"id": 3, "cmd": "close"}));
}

#[test]
fn the_stdio_transport_serves_until_close_and_survives_garbage() {
    let input = [
        "not json".to_string(),
        json!({"id": 1, "cmd": "start", "task": "demo", "evaluations": 8, "variant": "NO_GP"}).to_string(),
        json!({"id": 2, "cmd": "send", "tree": {"version": 1, "root": {"id": 0, "control": "sequence"}}}).to_string(),
        json!({"id": 3, "cmd": "goals", "tree": r#"s( "red ball" in "goal area"? )"#}).to_string(),
        format!(r#"{{"id": 4, "cmd": "hello", "pad": "{}"}}"#, "x".repeat(bt_assistant::protocol::MAX_LINE)),
        json!({"id": 5, "cmd": "feedback", "text": "no"}).to_string(),
        json!({"id": 6, "cmd": "close"}).to_string(),
        json!({"id": 7, "cmd": "hello"}).to_string(),
    ]
    .join("\n");
    let mut out = Vec::new();
    serve(
        Dispatcher::study(),
        std::io::Cursor::new(input.into_bytes()),
        &mut out,
    )
    .unwrap();
    let lines: Vec<Value> = String::from_utf8(out)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let replies: Vec<(Value, Value, Value)> = lines
        .iter()
        .filter(|l| l.get("reply").is_some())
        .map(|l| {
            (
                l["reply"].clone(),
                l["ok"].clone(),
                l["error"]["kind"].clone(),
            )
        })
        .collect();
    assert_eq!(
        replies,
        [
            (Value::Null, json!(false), json!("parse")),
            (json!(1), json!(true), Value::Null),
            (json!(2), json!(false), json!("invalid_tree")),
            (json!(3), json!(true), Value::Null),
            (Value::Null, json!(false), json!("line_too_long")),
            (json!(5), json!(false), json!("not_understood")),
            (json!(6), json!(true), Value::Null),
        ],
        "one reply per line up to close, nothing after"
    );
    // The goals' run ended with exactly one finished event before the server stopped.
    let finished = lines.iter().filter(|l| l["event"] == "finished").count();
    assert_eq!(finished, 1, "{lines:?}");
}
