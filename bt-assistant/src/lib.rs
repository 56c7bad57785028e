//! # bt-assistant (skeleton)
//!
//! Composes the methods: sessions, variants, background optimisation and events.
//!
//! **Nothing in this crate works yet.** It exists so the workspace has its final shape; the
//! work is tracked in issue #6 and the design in `shared/design/ALGORITHMS.md`. It exports no items on
//! purpose, so nobody can mistake it for a working implementation.
