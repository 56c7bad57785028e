//! # bt-planner (skeleton)
//!
//! The back-chaining planner and the plan-resolve loop.
//!
//! **Nothing in this crate works yet.** It exists so the workspace has its final shape; the
//! work is tracked in issue #4 and the design in `shared/design/ALGORITHMS.md`. It exports no items on
//! purpose, so nobody can mistake it for a working implementation.
