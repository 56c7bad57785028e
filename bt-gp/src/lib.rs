//! # bt-gp (skeleton)
//!
//! Genetic programming over behaviour trees with the study's settings.
//!
//! **Nothing in this crate works yet.** It exists so the workspace has its final shape; the
//! work is tracked in issue #5 and the design in `shared/design/ALGORITHMS.md`. It exports no items on
//! purpose, so nobody can mistake it for a working implementation.
