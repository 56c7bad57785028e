#![doc = include_str!("../README.md")]
//!
//! ## Modules
//!
//! - [`Gp`]: the run, a [`bt_core::suggester::Suggester`] (one step = one generation).
//! - [`GpParams`]: `GpParams::study()...check()?`, the study's values as defaults.
//! - [`genome`]: the token-list encoding; [`operators`]: mutations and crossover.

pub mod algorithm;
mod cache;
pub mod genome;
pub mod operators;
pub mod params;

pub use algorithm::{Gp, Member, PlannedSubtree, leaves_for};
pub use genome::{Genome, Token};
pub use params::{GpParams, GpValidParams};
