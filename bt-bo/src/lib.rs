#![doc = include_str!("../README.md")]
//!
//! ## Modules
//!
//! - [`Bo`]: a [`bt_core::suggester::Suggester`], one step = one evaluation;
//!   [`Bo::random_search`] is the baseline on the same variables.
//! - the variables (which numbers are optimised, and how trees encode to points) are
//!   bt-core's [`bt_core::param_vector`], shared with every parameter optimiser.
//! - inside (private modules): `kernel` (Matern 5/2, isotropic or with a length scale per
//!   variable, ARD), `surrogate` (the model and the acquisition), `fit` (the surrogate's
//!   hyperparameter fit: friedrich's ADAM, on precomputed distances) and `trust_region`
//!   (where candidates are drawn, around the best sample).

mod algorithm;
mod fit;
mod kernel;
mod params;
mod surrogate;
mod trust_region;

pub use algorithm::Bo;
pub use params::{BoParams, BoValidParams};

/// The surrogate's parts, for this crate's benchmarks (`benches/step.rs` times the fit and
/// the acquisition alone). Not part of the API: hidden from the docs and the public-API
/// list, and free to change with any release.
#[doc(hidden)]
pub mod internals {
    pub use crate::fit::{CHOLESKY_EPSILON, fit_hyperparameters};
    pub use crate::kernel::Matern52;
    pub use crate::surrogate::{EiSearch, Fit, FitSettings, SampleLimits, Surrogate, maximise_ei};
}
