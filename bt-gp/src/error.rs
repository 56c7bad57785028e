//! Errors of bt-gp.

use thiserror::Error;

/// Errors of genetic programming.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum GpError {
    /// A parameter was refused by `GpParams::check`.
    #[error("GP parameter {name} = {value}: {message}")]
    Param {
        /// The parameter.
        name: &'static str,
        /// Its value.
        value: String,
        /// The allowed range.
        message: String,
    },
    /// The seed cannot start a run (invalid for the grammar, say).
    #[error("GP seed: {0}")]
    Seed(String),
}
