//! # bt-llm (skeleton)
//!
//! Language-model client, prompts, answer parsing, goal translator and resolver (LLM and offline).
//!
//! **Nothing in this crate works yet.** It exists so the workspace has its final shape; the
//! work is tracked in issue #4 and the design in `shared/design/ALGORITHMS.md`. It exports no items on
//! purpose, so nobody can mistake it for a working implementation.
