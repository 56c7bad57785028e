//! # bt-score (skeleton)
//!
//! The study's score: per-tick terms, extrapolation to 200 ticks, true and net score, breakdowns and normalisation.
//!
//! **Nothing in this crate works yet.** It exists so the workspace has its final shape; the
//! work is tracked in issue #3 and the design in `shared/design/SCORE.md`. It exports no items on
//! purpose, so nobody can mistake it for a working implementation.
