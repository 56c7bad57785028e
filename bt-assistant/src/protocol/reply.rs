//! The replies of the protocol as serde types: the envelope ([`OkReply`], [`ErrorReply`])
//! around each command's own reply struct, and the request [`Id`] they echo verbatim.

use super::{ErrorKind, ProtocolError};
use crate::config::Config;
use crate::events::RunId;
use crate::variant::Variant;
use crate::{Benchmark, Completion, Feedback, GoalPreview, Replay, Translation};
use bt_core::goals::SceneInfo;
use bt_core::prelude::*;
use bt_core::score::GoalStatus;
use schemars::{JsonSchema, Schema, SchemaGenerator, json_schema};
use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use serde_json::value::RawValue;
use std::borrow::Cow;
use std::collections::{BTreeMap, HashMap};

/// A request's `id`: `null`, a number or a string, kept as the client wrote it (`1.0`,
/// `18446744073709551616`) so that the reply echoes it byte for byte.
#[derive(Debug, Clone)]
pub struct Id(Box<RawValue>);

impl Id {
    /// The id of a request without one (or a line that is no request).
    pub fn null() -> Id {
        Id(RawValue::NULL.to_owned())
    }

    /// `raw` when it is a JSON null, number or string; else the message refusing it.
    pub fn new(raw: Box<RawValue>) -> Result<Id, String> {
        match raw.get().as_bytes().first() {
            Some(b'n' | b'"' | b'-' | b'0'..=b'9') => Ok(Id(raw)),
            _ => Err(format!(
                "id must be a number or a string, not {}",
                bt_core::text::clip(raw.get())
            )),
        }
    }

    /// The id's JSON text, as received.
    pub fn as_json(&self) -> &str {
        self.0.get()
    }
}

impl PartialEq for Id {
    fn eq(&self, other: &Id) -> bool {
        self.as_json() == other.as_json()
    }
}

impl Serialize for Id {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.0.serialize(s)
    }
}

impl<'de> Deserialize<'de> for Id {
    /// Through a `serde_json::Value` (so that it works inside flattened structs); the server
    /// reads ids from the raw line instead, keeping every digit.
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Id, D::Error> {
        let value = serde_json::Value::deserialize(d)?;
        let raw = RawValue::from_string(value.to_string()).map_err(D::Error::custom)?;
        Id::new(raw).map_err(D::Error::custom)
    }
}

impl JsonSchema for Id {
    fn schema_name() -> Cow<'static, str> {
        "Id".into()
    }

    fn json_schema(_: &mut SchemaGenerator) -> Schema {
        json_schema!({
            "description": "A request's id, echoed verbatim in its reply.",
            "type": ["number", "string", "null"]
        })
    }
}

/// A request's fields other than `id`, each as its raw JSON text.
pub(crate) type RawFields = HashMap<String, Box<RawValue>>;

/// A request line's id and its other fields, or the error reply's id and error.
pub(crate) fn split_line(line: &str) -> Result<(Id, RawFields), (Id, ProtocolError)> {
    let mut fields: RawFields = match serde_json::from_str(line) {
        Ok(f) => f,
        Err(e) => {
            let error = match serde_json::from_str::<serde_json::Value>(line) {
                Ok(value) => ProtocolError::new(
                    ErrorKind::InvalidRequest,
                    format!(
                        "a request is a JSON object, not {}",
                        bt_core::text::clip(&value.to_string())
                    ),
                ),
                Err(_) => ProtocolError::new(
                    ErrorKind::Parse,
                    format!("the line is not JSON ({e}): {}", bt_core::text::clip(line)),
                ),
            };
            return Err((Id::null(), error));
        }
    };
    let id = match fields.remove("id") {
        None => Id::null(),
        Some(raw) => Id::new(raw)
            .map_err(|m| (Id::null(), ProtocolError::new(ErrorKind::InvalidRequest, m)))?,
    };
    Ok((id, fields))
}

/// A successful reply: `{"reply": id, "ok": true, ...the command's fields}`.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[schemars(rename = "{T}Reply")]
pub struct OkReply<T> {
    /// The request's id.
    pub reply: Id,
    /// Always `true`.
    #[schemars(extend("const" = true))]
    pub ok: bool,
    /// The command's own fields.
    #[serde(flatten)]
    pub body: T,
}

/// A refused request: `{"reply": id, "ok": false, "error": {"kind", "message"}}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ErrorReply {
    /// The request's id (`null` when the line was no request).
    pub reply: Id,
    /// Always `false`.
    #[schemars(extend("const" = false))]
    pub ok: bool,
    /// What was wrong.
    pub error: ProtocolError,
}

/// The reply line for `result`.
pub(crate) fn line(id: &Id, result: Result<Reply, ProtocolError>) -> String {
    let written = match result {
        Ok(body) => serde_json::to_string(&OkReply {
            reply: id.clone(),
            ok: true,
            body,
        }),
        Err(error) => serde_json::to_string(&ErrorReply {
            reply: id.clone(),
            ok: false,
            error,
        }),
    };
    written.unwrap_or_else(|e| {
        let error = ProtocolError::new(ErrorKind::Session, format!("the reply failed: {e}"));
        let reply = ErrorReply {
            reply: id.clone(),
            ok: false,
            error,
        };
        serde_json::to_string(&reply).unwrap_or_default()
    })
}

/// The reply of any command, as it is written (untagged: the fields of the one inside).
#[derive(Debug, Clone, Serialize)]
#[serde(untagged)]
pub(crate) enum Reply {
    Hello(Hello),
    Started(Box<Started>),
    Goals(Translation),
    Run(RunStarted),
    Simulated(Box<Simulated>),
    Best(Box<Best>),
    Text(Exported),
    Replay(Replay),
    Picture(Pictured),
    Feedback(Feedback),
    Skills(SkillsEnabled),
    Preview(GoalPreview),
    #[cfg(feature = "planner")]
    Tree(Expanded),
    Completions(Completions),
    Done(Done),
}

/// `hello`: what this server speaks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Hello {
    /// The protocol version.
    pub protocol: u32,
    /// The tasks `start` takes by name.
    pub tasks: Vec<String>,
    /// The variants `start` takes.
    pub variants: Vec<Variant>,
    /// The features this build has (`planner`, `llm`, ...).
    pub features: Vec<String>,
    /// Every command of the protocol version.
    pub commands: Vec<String>,
}

/// `start`: the session opened.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
pub struct Started {
    /// The session.
    pub session: SessionInfo,
}

/// What a session is about.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
pub struct SessionInfo {
    /// The domain's name.
    pub domain: String,
    /// The behaviours, with their parameters, pre- and postconditions.
    pub library: NodeLibrary,
    /// The scene's objects and words.
    pub objects: SceneInfo,
    /// Whether a language model is configured.
    pub language_model: bool,
    /// The configuration in force.
    pub config: Config,
}

/// `goals`, `send`, `allow_structure`: the run that command started.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RunStarted {
    /// Its events carry this id; it ends with one `finished`.
    pub run: RunId,
}

/// `simulate`: one episode of the tree, scored against the user's goals.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Simulated {
    /// The score against the user's goals.
    pub score: f64,
    /// Per goal the user set, whether it holds at the end.
    pub goals: Vec<GoalStatus>,
    /// How many of them hold.
    pub goals_reached: usize,
    /// Whether all of them hold.
    pub success: bool,
    /// Ticks the episode ran.
    pub ticks: u64,
    /// How the episode ended.
    pub end: Option<EpisodeEnd>,
    /// The score's terms, summing to `score`.
    pub breakdown: BTreeMap<String, f64>,
    /// The same tree on the task's ground-truth goals, where the task ships them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub benchmark: Option<Benchmark>,
}

/// `best`: the session's best tree, or `tree: null` before the first.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Best {
    /// The tree (`null`: none yet).
    pub tree: Option<BehaviorTree>,
    /// The same in the string form.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub text: Option<String>,
    /// Its score against the user's goals.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub score: Option<f64>,
    /// The same tree on the task's ground-truth goals, where the task ships them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub benchmark: Option<Benchmark>,
}

/// `export`: the tree in the format asked for.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Exported {
    /// The text (XML, JSON, string form, DOT or SVG).
    pub text: String,
}

/// `picture`: the scene at the tick asked for.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Pictured {
    /// An SVG document.
    pub svg: String,
}

/// `skills`: the skills now enabled.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SkillsEnabled {
    /// Behaviour names.
    pub enabled: Vec<String>,
}

/// `expand`: the tree with the condition expanded.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Expanded {
    /// The tree.
    pub tree: BehaviorTree,
    /// The same in the string form.
    pub text: String,
}

/// `complete`: additions proposed to the tree.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Completions {
    /// Best first.
    pub suggestions: Vec<Completion>,
}

/// `cancel`, `close`: nothing but `ok`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
pub struct Done {}
