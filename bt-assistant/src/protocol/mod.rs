//! The assistant protocol, version 1 (docs/protocol.md): a session driven with JSON messages
//! from any language. [`Dispatcher`] turns one request line into one reply line over a
//! [`Session`](crate::Session); [`serve`] is the stdio transport (JSON lines), writing the
//! session's events between replies.
//!
//! ```
//! use bt_assistant::protocol::Dispatcher;
//! let mut d = Dispatcher::study();
//! let hello: serde_json::Value = serde_json::from_str(&d.handle(r#"{"id": 1, "cmd": "hello"}"#))?;
//! assert_eq!((hello["reply"].as_i64(), hello["ok"].as_bool()), (Some(1), Some(true)));
//! assert_eq!(hello["protocol"], 1);
//! let bad: serde_json::Value = serde_json::from_str(&d.handle(r#"{"cmd": "dance"}"#))?;
//! assert_eq!(bad["error"]["kind"], "unknown_command");
//! # Ok::<(), serde_json::Error>(())
//! ```

mod args;
mod dispatch;
pub mod reply;
pub mod request;
mod schema;
mod stdio;
#[cfg(feature = "study-tasks")]
mod study;
mod transport;

pub use dispatch::{Dispatcher, Opener};
pub use request::Request;
pub use schema::schema;
pub use stdio::serve;
#[cfg(feature = "study-tasks")]
pub use study::{StudyOptions, scene_files};
pub use transport::{Canceller, Incoming, pump};

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// The protocol version in the `hello` reply; a later incompatible change raises it.
pub const PROTOCOL_VERSION: u32 = 1;

/// The longest request line accepted (1 MiB); longer lines are refused and skipped.
pub const MAX_LINE: usize = 1 << 20;

/// Every command of version 1.
pub const COMMANDS: [&str; 18] = [
    "hello",
    "start",
    "goals_text",
    "goals",
    "send",
    "allow_structure",
    "simulate",
    "replay",
    "picture",
    "preview",
    "expand",
    "skills",
    "complete",
    "feedback",
    "best",
    "export",
    "cancel",
    "close",
];

/// What kind of error a reply reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum ErrorKind {
    /// The line is not JSON (or not UTF-8).
    Parse,
    /// The line is JSON but not a request object (`cmd` missing, `id` of the wrong type).
    InvalidRequest,
    /// `cmd` names no command.
    UnknownCommand,
    /// An argument is missing, unknown or of the wrong type.
    InvalidArgument,
    /// A tree does not parse or does not fit the domain's node library.
    InvalidTree,
    /// The command needs a session: send `start` first.
    NoSession,
    /// The command is in the protocol but not in this build (`expand` and `complete`
    /// without the feature `planner`).
    NotImplemented,
    /// The line is longer than [`MAX_LINE`].
    LineTooLong,
    /// The session refused the call (bad goals, a failed simulation, ...).
    Session,
    /// The server holds as many sessions as its operator allows; try again later.
    Busy,
    /// A goal text or feedback over the session's limit (64 KiB).
    TextTooLong,
    /// No translator understood the goal text, or the feedback was not understood.
    NotUnderstood,
    /// The command needs goals: send `goals_text` or `goals` first.
    NoGoals,
    /// A goal needs a skill the user disabled (`skills`).
    SkillDisabled,
    /// The tree has no node of the id given.
    NoSuchNode,
    /// The node given is not a condition.
    NotACondition,
    /// The node given is locked, or inside a locked node.
    LockedNode,
    /// A tree names an object the scene does not have (the message names node, field and
    /// the scene's objects).
    UnknownObject,
    /// The goals cannot all hold at once (two places for one object, a circular reference).
    GoalsConflict,
}

/// An error reply's `error` object.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ProtocolError {
    /// What kind of error.
    pub kind: ErrorKind,
    /// What was wrong, naming the field and the value.
    pub message: String,
}

impl ProtocolError {
    pub(crate) fn new(kind: ErrorKind, message: impl Into<String>) -> Self {
        ProtocolError {
            kind,
            message: message.into(),
        }
    }
}

/// The reply to a line that never reached the dispatcher (too long, not UTF-8, binary):
/// `{"reply": null, "ok": false, "error": ...}`, for transports.
pub fn refusal(kind: ErrorKind, message: String) -> String {
    reply::line(&reply::Id::null(), Err(ProtocolError::new(kind, message)))
}
