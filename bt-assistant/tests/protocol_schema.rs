//! The protocol's JSON Schema kept in the repo (`bt-assistant/protocol.schema.json`) is the
//! one the types generate; `BETR_BLESS=1 cargo test -p bt-assistant --test protocol_schema`
//! writes it anew after a change to the protocol's types.
#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]
#![cfg(all(
    feature = "study-tasks",
    feature = "planner",
    feature = "llm",
    feature = "gp",
    feature = "bo"
))]

use bt_assistant::protocol::{COMMANDS, Dispatcher, schema};
use serde_json::Value;

const FILE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/protocol.schema.json");

#[test]
fn the_schema_file_is_current() {
    let generated = serde_json::to_string_pretty(&schema()).expect("a schema serialises") + "\n";
    if std::env::var_os("BETR_BLESS").is_some() {
        std::fs::write(FILE, &generated).expect("the schema file is writable");
    }
    let kept = std::fs::read_to_string(FILE).unwrap_or_default();
    assert!(
        kept == generated,
        "bt-assistant/protocol.schema.json is not the schema the protocol's types generate; \
         run BETR_BLESS=1 cargo test -p bt-assistant --test protocol_schema"
    );
}

#[test]
fn every_command_has_a_reply_schema_and_a_request_variant() {
    let doc = schema();
    let defs = &doc["$defs"];
    let request = &defs["input"]["RequestLine"]["oneOf"];
    let tags: Vec<&str> = request
        .as_array()
        .expect("the request enum is a oneOf")
        .iter()
        .filter_map(|v| v["properties"]["cmd"]["const"].as_str())
        .collect();
    for cmd in COMMANDS {
        assert!(
            defs[format!("reply_{cmd}")].is_object(),
            "no reply schema for {cmd}"
        );
        assert!(
            tags.contains(&cmd),
            "no request variant for {cmd}: {tags:?}"
        );
    }
    assert_eq!(tags.len(), COMMANDS.len());
}

/// Ids come back byte for byte: a float, an integer past u64, a string with escapes.
#[test]
fn ids_are_echoed_verbatim() {
    let mut d = Dispatcher::study();
    for id in ["1.0", "18446744073709551616", r#""a\"b""#, "-0", "1e400"] {
        let line = d.handle(&format!(r#"{{"id": {id}, "cmd": "hello"}}"#));
        assert!(
            line.starts_with(&format!(r#"{{"reply":{id},"ok":true"#)),
            "{id}: {line}"
        );
    }
    for bad in ["[1]", "{}", "true"] {
        let line = d.handle(&format!(r#"{{"id": {bad}, "cmd": "hello"}}"#));
        let v: Value = serde_json::from_str(&line).expect("a reply is JSON");
        assert_eq!(v["error"]["kind"], "invalid_request", "{bad}: {line}");
        assert_eq!(v["reply"], Value::Null);
    }
}

/// The `json` block under `heading` in bt-assistant/README.md.
fn readme_block(heading: &str) -> Value {
    let readme = include_str!("../README.md");
    let after = readme
        .split(heading)
        .nth(1)
        .expect("the README has the heading");
    let block = after
        .split("```json\n")
        .nth(1)
        .expect("a json block follows the heading");
    let text = block.split("```").next().unwrap_or_default();
    serde_json::from_str(text).unwrap_or_else(|e| panic!("{heading}'s example: {e}"))
}

fn ask(d: &mut Dispatcher<impl bt_assistant::Domain>, request: Value) -> Value {
    let reply: Value = serde_json::from_str(&d.handle(&request.to_string())).expect("JSON");
    assert_eq!(reply["ok"], true, "{request}: {reply}");
    reply
}

/// The README's examples of the tree and scene formats are what the server reads.
#[test]
fn the_readme_examples_are_read_as_documented() {
    let tree = readme_block("### The JSON tree format");
    let scene = readme_block("### Scenes");
    let mut d = Dispatcher::study();
    ask(
        &mut d,
        serde_json::json!({"cmd": "start", "task": scene, "evaluations": 5}),
    );
    let text = ask(
        &mut d,
        serde_json::json!({"cmd": "export", "tree": tree, "format": "bt"}),
    );
    let expected = concat!(
        r#"s( f( "red ball" in "goal area"? s( grasp "red ball"! "#,
        r#"place "red ball" in "goal area"! ) ) )"#
    );
    assert_eq!(text["text"], expected);
    let sim = ask(&mut d, serde_json::json!({"cmd": "simulate", "tree": tree}));
    assert!(sim["ticks"].as_u64() > Some(0), "{sim}");
}

/// A Rust client reads and writes requests with the same types the server routes by.
#[test]
fn requests_round_trip_through_the_request_type() {
    use bt_assistant::protocol::request::RequestLine;
    let lines = [
        (r#"{"id": 1, "cmd": "hello"}"#, "hello"),
        (
            r#"{"cmd": "start", "task": "demo", "evaluations": 3}"#,
            "start",
        ),
        (
            r#"{"id": "a", "cmd": "goals_text", "text": "put the red ball in the goal area"}"#,
            "goals_text",
        ),
        (
            r#"{"id": 4, "cmd": "export", "tree": "s( idle! )", "format": "xml"}"#,
            "export",
        ),
        (
            r#"{"id": 5, "cmd": "replay", "tree": "s( idle! )"}"#,
            "replay",
        ),
    ];
    for (line, cmd) in lines {
        let parsed: RequestLine =
            serde_json::from_str(line).unwrap_or_else(|e| panic!("{line}: {e}"));
        assert_eq!(parsed.request.command(), cmd);
        let again: RequestLine =
            serde_json::from_str(&serde_json::to_string(&parsed).expect("serialises"))
                .expect("reads back");
        assert_eq!(again.request.command(), cmd);
    }
    for bad in [
        r#"{"cmd": "hello", "x": 1}"#,
        r#"{"cmd": "dance"}"#,
        r#"{"cmd": "send"}"#,
    ] {
        assert!(
            serde_json::from_str::<RequestLine>(bad).is_err(),
            "{bad} was read"
        );
    }
}
