//! # bt-planner
//!
//! The back-chaining planner of docs/algorithms.md over any node library with pre- and
//! postconditions, with real conflict handling, and the plan-resolve loop.
//!
//! - `planner`: [`Planner`]: tick in a planning world, expand failing conditions into
//!   Fallback(condition, Sequence(preconditions, action)), collapse, remove redundant
//!   conditions.
//! - `conflicts`: move a goal subtree in front of a goal it would undo.
//! - `orders`: [`Planner::other_orders`], the plan's goals in other orders that still
//!   reach them, for the assistant to score in physics.
//! - `resolve_loop`: [`plan_and_resolve`] with any [`bt_core::goals::Resolver`].
//! - `suggester`: [`PlanSuggester`], the planner as a [`bt_core::suggester::Suggester`].
//! - `params`: [`PlannerParams`], checked once.

mod conflicts;
mod error;
mod orders;
mod params;
mod planner;
mod resolve_loop;
mod suggester;

pub use error::PlanError;
pub use params::{PlannerParams, PlannerValidParams};
pub use planner::{FailedAction, Plan, Planner, achiever, expansion, remove_redundant};
pub use resolve_loop::{Resolved, Round, plan_and_resolve};
pub use suggester::PlanSuggester;
