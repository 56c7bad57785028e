//! The requests of the protocol as serde types: [`Request`] is every command with its
//! arguments (unknown fields refused by name), the contract the JSON Schema
//! (`bt-assistant/protocol.schema.json`) is generated from.

use super::reply::Id;
use crate::config::Config;
use crate::variant::Variant;
use bt_core::prelude::*;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// One request line: an optional `id` echoed verbatim in the reply, and the command.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[schemars(extend("unevaluatedProperties" = false))]
pub struct RequestLine {
    /// Echoed as `reply` (a number or a string; absent: `null`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub id: Option<Id>,
    /// The command and its arguments.
    #[serde(flatten)]
    pub request: Request,
}

/// Every command of protocol version 1, tagged by `cmd`.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "cmd", rename_all = "snake_case")]
#[non_exhaustive]
pub enum Request {
    /// The server's protocol version, tasks, variants, features and commands.
    Hello(NoArgs),
    /// Opens a session (replacing the open one).
    Start(Box<Start>),
    /// Goal text to translate into goal conditions; starts a run.
    GoalsText(Text),
    /// Goal conditions as a tree (a sequence of conditions); starts a run.
    Goals(TreeArg),
    /// The user's tree, to evaluate and improve; starts a run.
    Send(TreeArg),
    /// Switches structure changes (planner + GP) on or off; starts a run.
    AllowStructure(Allow),
    /// Runs a tree for one episode against the user's goals.
    Simulate(TreeArg),
    /// Frames of an episode.
    Replay(Replay),
    /// An SVG of the scene at a tick of an episode.
    Picture(Picture),
    /// What the goals look like in the scene.
    Preview(NoArgs),
    /// Expands a condition into a subtree that achieves it (the planner).
    Expand(Expand),
    /// Suggestions completing a tree.
    Complete(TreeArg),
    /// The skills the assistant may use.
    Skills(Skills),
    /// A sentence of feedback on the goals or the result; starts a run.
    Feedback(Text),
    /// The session's best tree so far.
    Best(NoArgs),
    /// A tree in another format.
    Export(Export),
    /// Stops the running run.
    Cancel(NoArgs),
    /// Ends the session and the connection.
    Close(NoArgs),
}

impl Request {
    /// The command's name, as in `cmd`.
    pub fn command(&self) -> &'static str {
        match self {
            Request::Hello(_) => "hello",
            Request::Start(_) => "start",
            Request::GoalsText(_) => "goals_text",
            Request::Goals(_) => "goals",
            Request::Send(_) => "send",
            Request::AllowStructure(_) => "allow_structure",
            Request::Simulate(_) => "simulate",
            Request::Replay(_) => "replay",
            Request::Picture(_) => "picture",
            Request::Preview(_) => "preview",
            Request::Expand(_) => "expand",
            Request::Complete(_) => "complete",
            Request::Skills(_) => "skills",
            Request::Feedback(_) => "feedback",
            Request::Best(_) => "best",
            Request::Export(_) => "export",
            Request::Cancel(_) => "cancel",
            Request::Close(_) => "close",
        }
    }
}

/// A tree argument in any of the forms a client may send.
#[derive(JsonSchema)]
#[serde(untagged)]
#[expect(dead_code, reason = "only its schema is used")]
enum TreeForms {
    /// The JSON tree format.
    Json(BehaviorTree),
    /// The string form, or BT.CPP XML (a string starting with `<`).
    Text(String),
}

/// A `start` task: a shipped task's name or, for the study's domain, a scene object.
#[derive(JsonSchema)]
#[serde(untagged)]
#[expect(dead_code, reason = "only its schema is used")]
enum TaskForms {
    /// A task the server lists in `hello`.
    Name(String),
    /// A scene, as in the shipped scene files.
    #[cfg(feature = "study-tasks")]
    Scene(Box<bt_sim::Scene>),
    /// A scene object of the server's own domain.
    #[cfg(not(feature = "study-tasks"))]
    Scene(serde_json::Map<String, serde_json::Value>),
}

/// No arguments.
#[derive(Debug, Clone, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct NoArgs {}

/// The arguments of `start`; each setting given replaces the one in `config`.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Start {
    /// A shipped task's name, or a scene object.
    #[schemars(with = "TaskForms")]
    pub task: serde_json::Value,
    /// Which methods may run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub variant: Option<Variant>,
    /// Seed of every generator.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// Each run's wall-time budget in seconds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seconds: Option<f64>,
    /// Each run's evaluation budget (at least 1: the seed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = 1))]
    pub evaluations: Option<u64>,
    /// Whether structure changes (planner + GP) are allowed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub allow_structure: Option<bool>,
    /// The whole configuration (as `solve --config FILE`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub config: Option<Config>,
}

/// A text argument (goal text, feedback).
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Text {
    /// The sentence(s).
    pub text: String,
}

/// A tree argument alone.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TreeArg {
    /// The JSON tree, or a string in the string form or BT.CPP XML.
    #[schemars(with = "TreeForms")]
    pub tree: serde_json::Value,
}

/// The arguments of `replay`.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Replay {
    /// The tree to run.
    #[schemars(with = "TreeForms")]
    pub tree: serde_json::Value,
    /// Every how many ticks a frame is kept (1).
    #[serde(default = "one")]
    #[schemars(range(min = 1))]
    pub every: u64,
}

fn one() -> u64 {
    1
}

/// The arguments of `picture`.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Picture {
    /// The tree to run.
    #[schemars(with = "TreeForms")]
    pub tree: serde_json::Value,
    /// The tick to draw.
    pub tick: u64,
}

/// The arguments of `expand`.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Expand {
    /// The tree holding the condition.
    #[schemars(with = "TreeForms")]
    pub tree: serde_json::Value,
    /// The id of the condition to expand.
    pub node: NodeId,
}

/// The arguments of `skills`.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Skills {
    /// Behaviour names (at least one).
    #[schemars(length(min = 1))]
    pub enabled: Vec<String>,
}

/// The arguments of `allow_structure`.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Allow {
    /// Whether structure changes are allowed.
    pub allow: bool,
}

/// Export formats by their protocol names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ExportFormat {
    /// BehaviorTree.CPP XML (v4).
    Xml,
    /// The JSON tree format.
    Json,
    /// The string form.
    Bt,
    /// Graphviz DOT.
    Dot,
    /// An SVG picture of the tree.
    Svg,
}

impl From<ExportFormat> for Format {
    fn from(f: ExportFormat) -> Format {
        match f {
            ExportFormat::Xml => Format::Xml,
            ExportFormat::Json => Format::Json,
            ExportFormat::Bt => Format::StringForm,
            ExportFormat::Dot => Format::Dot,
            ExportFormat::Svg => Format::Svg,
        }
    }
}

/// The arguments of `export`.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Export {
    /// The tree.
    #[schemars(with = "TreeForms")]
    pub tree: serde_json::Value,
    /// The format wanted.
    pub format: ExportFormat,
}
