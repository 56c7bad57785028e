//! Errors of bt-planner.

use thiserror::Error;

/// Errors of the planner and the plan-resolve loop.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum PlanError {
    /// A tree or the world failed (invalid tree, unknown object, broken world).
    #[error(transparent)]
    Core(#[from] bt_core::CoreError),
    /// A parameter was refused by `PlannerParams::check`.
    #[error(transparent)]
    Param(#[from] bt_core::params::ParamError),
    /// The resolver failed (an LLM that timed out, say).
    #[error("resolver failed in round {round}: {message}")]
    Resolver {
        /// The round.
        round: usize,
        /// What it said.
        message: String,
    },
}
