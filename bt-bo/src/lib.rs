#![doc = include_str!("../README.md")]
//!
//! ## Modules
//!
//! - [`Bo`]: a [`bt_core::suggester::Suggester`], one step = one evaluation;
//!   [`Bo::random_search`] is the baseline on the same variables.
//! - the variables (which numbers are optimised, and how trees encode to points) are
//!   bt-core's [`bt_core::param_vector`], shared with every parameter optimiser.
//! - [`kernel`]: Matern 5/2, isotropic or with a length scale per variable (ARD).
//! - [`surrogate`]: the model and the acquisition.
//! - [`fit`]: the surrogate's hyperparameter fit (friedrich's ADAM, on precomputed distances).
//! - [`trust_region`]: where candidates are drawn (around the best sample).

pub mod algorithm;
pub mod fit;
pub mod kernel;
pub mod params;
pub mod surrogate;
pub mod trust_region;

pub use algorithm::Bo;
pub use bt_core::param_vector::{
    Decoding, Variable, decode, encode, goal_conditions, structure_key, variables,
};
pub use params::{BoParams, BoValidParams};
