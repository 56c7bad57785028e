//! The crate's error type. Every message names the bad value and where it came from.

use crate::params::ParamError;
use std::fmt;
use std::sync::Arc;
use thiserror::Error;

/// Where some input came from, for error messages.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Origin {
    /// Built in code.
    Code,
    /// Parsed from text that has no file, described in a few words (`"tree XML"`).
    Text(String),
    /// Read from a file.
    File(String),
}

impl fmt::Display for Origin {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Origin::Code => f.write_str("code"),
            Origin::Text(t) => f.write_str(t),
            Origin::File(p) => f.write_str(p),
        }
    }
}

/// The operating system's error behind [`CoreError::Io`], shared so that errors stay
/// `Clone`; two are equal when their kind and message are.
#[derive(Debug, Clone, Error)]
#[error(transparent)]
pub struct IoSource(pub Arc<std::io::Error>);

impl From<std::io::Error> for IoSource {
    fn from(e: std::io::Error) -> Self {
        IoSource(Arc::new(e))
    }
}

impl PartialEq for IoSource {
    fn eq(&self, other: &Self) -> bool {
        self.0.kind() == other.0.kind() && self.0.to_string() == other.0.to_string()
    }
}

/// Errors of bt-core.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum CoreError {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// What the OS said.
        #[source]
        source: IoSource,
    },
    /// Malformed input at a known line and column (1-based).
    #[error("{origin}:{line}:{column}: {message}")]
    Syntax {
        /// Where the text came from.
        origin: Origin,
        /// 1-based line.
        line: usize,
        /// 1-based column (in characters).
        column: usize,
        /// What is wrong, quoting the bad input.
        message: String,
    },
    /// Malformed input without a position (e.g. from the TOML parser, which reports its own).
    #[error("{origin}: {message}")]
    Parse {
        /// Where the text came from.
        origin: Origin,
        /// What is wrong.
        message: String,
    },
    /// A node library is inconsistent.
    #[error("node library ({origin}): {message}")]
    Library {
        /// Where the library came from.
        origin: Origin,
        /// What is wrong.
        message: String,
    },
    /// A tree breaks a rule of the tree model or of its node library.
    #[error("node {path}: {message}")]
    Invalid {
        /// The bad node: its id and label, e.g. `#4 (grasp)`.
        path: String,
        /// What is wrong, with the bad value.
        message: String,
    },
    /// An editing operation was refused; the tree is unchanged.
    #[error("edit refused: {0}")]
    Edit(String),
    /// The world could not execute a leaf (not a failing leaf: a broken world).
    #[error("world error at node {node} ({behavior}): {message}")]
    Leaf {
        /// The node.
        node: String,
        /// Its behaviour.
        behavior: String,
        /// The world's message.
        message: String,
    },
    /// A parameter was refused by a `check` ([`crate::params::ParamGuard`]).
    #[error(transparent)]
    Param(#[from] ParamError),
    /// A suggester was stepped or asked for its best before `init` gave it a seed.
    #[error("{method} was stepped before it was initialised with a seed")]
    NotInitialised {
        /// The suggester (`"GP"`, `"BO"`, ...).
        method: &'static str,
    },
    /// A method (the planner, a resolver, a language model) failed for a reason of its own.
    #[error("{method}: {message}")]
    Method {
        /// The method.
        method: &'static str,
        /// What went wrong.
        message: String,
    },
    /// A thread could not be started.
    #[error("cannot start {what}: {message}")]
    Thread {
        /// The thread's role.
        what: &'static str,
        /// What the OS said.
        message: String,
    },
}

impl CoreError {
    /// Attaches a file name to an error that only knew its text.
    pub fn in_file(self, path: &std::path::Path) -> Self {
        let file = Origin::File(path.display().to_string());
        match self {
            CoreError::Syntax {
                line,
                column,
                message,
                ..
            } => CoreError::Syntax {
                origin: file,
                line,
                column,
                message,
            },
            CoreError::Parse { message, .. } => CoreError::Parse {
                origin: file,
                message,
            },
            CoreError::Library { message, .. } => CoreError::Library {
                origin: file,
                message,
            },
            CoreError::Invalid { path: p, message } => CoreError::Invalid {
                path: format!("{p} in {}", path.display()),
                message,
            },
            other => other,
        }
    }
}
