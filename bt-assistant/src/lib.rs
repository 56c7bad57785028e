//! # bt-assistant
//!
//! An assistant session an editor can embed (ALGORITHMS.md, "Flow"): goals as text
//! (translated offline, or by a language model) or as a tree; the planner expands them; GP
//! (structure changes allowed) or BO (parameters only) optimise on a background thread;
//! progress arrives as [`Event`]s; the caller can send a new seed with locked nodes, switch
//! structure changes, cancel, or run a tree on demand at any moment. Every call and event is
//! kept in a session log (JSON lines with timestamps).
//!
//! **Status: partial (issue #6).** Sessions, variants, events, cancellation, new seeds and
//! the log work and are tested, and drive the `solve`, `experiment` and `groot` examples;
//! the methods are not yet behind cargo features, sessions translate goals and resolve
//! plans offline only, and the `custom_robot` example is still to come.

pub mod session;
pub mod variant;

pub use session::{Event, Session, Settings};
pub use variant::Variant;
