//! Why a session refused a call, as a type: an editor (and the protocol, which gives each
//! its own error kind) can tell "set goals first" from "that node is locked" without
//! reading messages. Errors of the layers below (a tree that does not validate, a failed
//! simulation) stay [`CoreError`]s inside [`SessionError::Core`].

use crate::variant::Variant;
use bt_core::prelude::*;
use thiserror::Error;

/// Why a [`Session`](crate::Session) call was refused.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SessionError {
    /// A goal text or feedback over [`MAX_TEXT`](crate::session::MAX_TEXT) bytes.
    #[error(
        "{call}: a text of {bytes} bytes is over the limit of {limit}; say the goals in fewer words"
    )]
    TextTooLong {
        /// The call (`goal translator`, `feedback`).
        call: &'static str,
        /// The text's length.
        bytes: usize,
        /// The limit.
        limit: usize,
    },
    /// The variant takes goals as conditions only (NO_LLM).
    #[error("goal translator: variant {0} takes goals as conditions, not text")]
    NoTextGoals(Variant),
    /// No goal translator is built in or added.
    #[error("goal translator: no goal translator in this build (feature llm) or session")]
    NoTranslator,
    /// No translator understood the text (or feedback); why, for each.
    #[error("{call}: {why}")]
    NotUnderstood {
        /// The call (`goal translator`, `feedback`).
        call: &'static str,
        /// What was not understood, quoting at most 80 characters of the text.
        why: String,
    },
    /// The call needs goals and none are set.
    #[error("{call}: no goals yet: set goals first")]
    NoGoals {
        /// The call (`preview`, `feedback`).
        call: &'static str,
    },
    /// A goal needs a skill the user disabled.
    #[error("skills: goal {goal} needs {}, which is not enabled", needs.join(" or "))]
    SkillDisabled {
        /// The goal, in the string form.
        goal: String,
        /// The behaviours that would achieve it.
        needs: Vec<String>,
    },
    /// The tree has no node of this id.
    #[error("{call}: no node {node} in the tree")]
    NoSuchNode {
        /// The call.
        call: &'static str,
        /// The id asked for.
        node: NodeId,
    },
    /// The node is not a condition.
    #[error("{call}: node {node} ({label}) is not a condition")]
    NotACondition {
        /// The call.
        call: &'static str,
        /// The node.
        node: NodeId,
        /// What it is.
        label: String,
    },
    /// The node is locked, or inside a locked node.
    #[error("{call}: node {node} is locked or inside a locked node")]
    Locked {
        /// The call.
        call: &'static str,
        /// The node.
        node: NodeId,
    },
    /// A leaf names an object the domain's scene does not have.
    #[error("{call}: node {node} ({behavior}): {param} = {object:?} is no object of the scene; the objects are {}", known.join(", "))]
    UnknownObject {
        /// The call.
        call: &'static str,
        /// The leaf.
        node: NodeId,
        /// Its behaviour.
        behavior: String,
        /// The parameter.
        param: String,
        /// The name given.
        object: String,
        /// The scene's objects.
        known: Vec<String>,
    },
    /// The goals cannot all hold at once (two places for one object, a circular
    /// reference, colliding poses).
    #[error("{call}: the goals cannot all hold: {why}")]
    GoalsConflict {
        /// The call.
        call: &'static str,
        /// Why, from the domain's goal preview.
        why: String,
    },
    /// The call has nothing to do, or cannot do it here (a condition that holds already,
    /// a domain without pictures, a feedback that concerns no goal).
    #[error("{call}: {why}")]
    Refused {
        /// The call.
        call: &'static str,
        /// Why, naming the value.
        why: String,
    },
    /// An error of the layers below: a tree that does not validate, a failed simulation,
    /// a parameter out of range.
    #[error(transparent)]
    Core(#[from] CoreError),
}

/// Keeps `?` working where a caller collects [`CoreError`]s (a session call inside a
/// function of bt-core's error type): the refusal becomes [`CoreError::Method`].
impl From<SessionError> for CoreError {
    fn from(e: SessionError) -> Self {
        match e {
            SessionError::Core(c) => c,
            other => CoreError::Method {
                method: "session",
                message: other.to_string(),
            },
        }
    }
}
