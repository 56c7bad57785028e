#![doc = include_str!("../README.md")]
//!
//! ## Modules
//!
//! - [`Gp`]: the run, a [`bt_core::suggester::Suggester`] (one step = one generation).
//! - [`GpParams`]: `GpParams::study()...check()?`, the study's values as defaults.
//! - `genome`: the token-list encoding; `operators`: mutations and crossover.

mod algorithm;
mod cache;
mod dropper;
mod genome;
mod operators;
mod params;

pub use algorithm::{Gp, Member, PlannedSubtree, leaves_for};
pub use genome::{Genome, Token};
pub use operators::{change_node, mutate_value};
pub use params::{GpParams, GpValidParams};
