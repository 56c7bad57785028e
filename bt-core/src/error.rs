//! The crate's error type. Every message names the bad value and where it came from.

use std::fmt;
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

/// Errors of bt-core.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum CoreError {
    /// A file could not be read or written.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// What the OS said.
        message: String,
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
        /// Path of the bad node from the root, e.g. `/0/2 (grasp)`.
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
    /// A parameter was refused by a checked builder.
    #[error("parameter {name} = {value}: {message}")]
    Param {
        /// The parameter.
        name: &'static str,
        /// The bad value as text.
        value: String,
        /// The allowed range.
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

/// 1-based line and column of a byte offset in `text`.
pub(crate) fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = text.get(..offset).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}
