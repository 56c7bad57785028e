//! Errors of bt-bo.

use thiserror::Error;

/// Errors of Bayesian optimisation.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum BoError {
    /// A parameter was refused by `BoParams::check`.
    #[error("BO parameter {name} = {value}: {message}")]
    Param {
        /// The parameter.
        name: &'static str,
        /// Its value.
        value: String,
        /// The allowed range.
        message: String,
    },
}
