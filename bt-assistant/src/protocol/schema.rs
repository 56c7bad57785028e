//! The protocol's JSON Schema (draft 2020-12), generated from its serde types: what a client
//! may send (`$defs/input`, the deserialising contract: defaults may be left out) and what
//! the server writes (`$defs/output`, the serialising contract), with one entry point per
//! message in `$defs`: `request`, `event`, `error_reply` and `reply_<command>`.

use super::reply::{self, ErrorReply, OkReply};
use super::request::RequestLine;
use super::{COMMANDS, PROTOCOL_VERSION};
use crate::events::Event;
use schemars::generate::SchemaSettings;
use schemars::{JsonSchema, SchemaGenerator};
use serde_json::{Map, Value, json};

/// The schema document kept as `bt-assistant/protocol.schema.json`.
///
/// ```
/// let schema = bt_assistant::protocol::schema();
/// let defs = &schema["$defs"];
/// assert_eq!(defs["request"]["$ref"], "#/$defs/input/RequestLine");
/// for cmd in bt_assistant::protocol::COMMANDS {
///     assert!(defs[format!("reply_{cmd}")].is_object(), "{cmd}");
/// }
/// ```
pub fn schema() -> Value {
    let mut input = generator("/$defs/input", true);
    let mut output = generator("/$defs/output", false);
    let mut defs = Map::new();
    defs.insert("request".into(), entry::<RequestLine>(&mut input));
    defs.insert("event".into(), entry::<Event>(&mut output));
    defs.insert("error_reply".into(), entry::<ErrorReply>(&mut output));
    for cmd in COMMANDS {
        defs.insert(format!("reply_{cmd}"), reply_entry(cmd, &mut output));
    }
    defs.insert("input".into(), Value::Object(input.take_definitions(true)));
    defs.insert(
        "output".into(),
        Value::Object(output.take_definitions(true)),
    );
    json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": "https://github.com/betr/betr/bt-assistant/protocol.schema.json",
        "title": format!("betr assistant protocol, version {PROTOCOL_VERSION}"),
        "description": "Every message of the protocol (docs/protocol.md): a request line is \
            `$defs/request`; the reply to command C is `$defs/reply_C` or `$defs/error_reply`; \
            every other line the server writes is `$defs/event`.",
        "$defs": defs,
    })
}

fn generator(path: &'static str, deserialize: bool) -> SchemaGenerator {
    let settings = SchemaSettings::draft2020_12().with(|s| {
        s.definitions_path = path.into();
        s.meta_schema = None;
    });
    let settings = if deserialize {
        settings.for_deserialize()
    } else {
        settings.for_serialize()
    };
    settings.into_generator()
}

fn entry<T: JsonSchema>(g: &mut SchemaGenerator) -> Value {
    g.subschema_for::<T>().to_value()
}

/// The schema of command `cmd`'s successful reply.
fn reply_entry(cmd: &str, g: &mut SchemaGenerator) -> Value {
    match cmd {
        "hello" => entry::<OkReply<reply::Hello>>(g),
        "start" => entry::<OkReply<reply::Started>>(g),
        "goals_text" => entry::<OkReply<crate::Translation>>(g),
        "goals" | "send" | "allow_structure" => entry::<OkReply<reply::RunStarted>>(g),
        "simulate" => entry::<OkReply<reply::Simulated>>(g),
        "replay" => entry::<OkReply<crate::Replay>>(g),
        "picture" => entry::<OkReply<reply::Pictured>>(g),
        "preview" => entry::<OkReply<crate::GoalPreview>>(g),
        "expand" => entry::<OkReply<reply::Expanded>>(g),
        "complete" => entry::<OkReply<reply::Completions>>(g),
        "skills" => entry::<OkReply<reply::SkillsEnabled>>(g),
        "feedback" => entry::<OkReply<crate::Feedback>>(g),
        "best" => entry::<OkReply<reply::Best>>(g),
        "export" => entry::<OkReply<reply::Exported>>(g),
        _ => entry::<OkReply<reply::Done>>(g),
    }
}
