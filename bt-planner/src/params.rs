//! Planner parameters: a consuming builder, checked once.

use crate::error::PlanError;

/// Unchecked planner settings; build with [`PlannerParams::default`] and the setters, then
/// [`PlannerParams::check`].
#[derive(Debug, Clone, PartialEq)]
pub struct PlannerParams {
    iterations: usize,
    rounds: usize,
    resolve_conflicts: bool,
    remove_redundant: bool,
}

impl Default for PlannerParams {
    fn default() -> Self {
        PlannerParams {
            iterations: 30,
            rounds: 6,
            resolve_conflicts: true,
            remove_redundant: true,
        }
    }
}

/// Checked planner settings, the only kind the planner accepts.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckedParams {
    pub(crate) iterations: usize,
    pub(crate) rounds: usize,
    pub(crate) resolve_conflicts: bool,
    pub(crate) remove_redundant: bool,
}

impl PlannerParams {
    /// Tick-and-expand iterations per plan (default 30, the study's; 1 to 1000).
    pub fn iterations(mut self, n: usize) -> Self {
        self.iterations = n;
        self
    }
    /// Plan-resolve rounds (default 6, the study's; 0 to 100; 0 disables the resolver).
    pub fn rounds(mut self, n: usize) -> Self {
        self.rounds = n;
        self
    }
    /// Move subtrees that undo an earlier goal in front of it (default on; the study's code
    /// had no conflict handling).
    pub fn resolve_conflicts(mut self, on: bool) -> Self {
        self.resolve_conflicts = on;
        self
    }
    /// Drop a condition that is immediately followed by the action achieving it (default on).
    pub fn remove_redundant(mut self, on: bool) -> Self {
        self.remove_redundant = on;
        self
    }
    /// Checks the ranges.
    pub fn check(self) -> Result<CheckedParams, PlanError> {
        let bad = |name, value: usize, message: &str| PlanError::Param {
            name,
            value: value.to_string(),
            message: message.into(),
        };
        if !(1..=1000).contains(&self.iterations) {
            return Err(bad("iterations", self.iterations, "must be 1 to 1000"));
        }
        if self.rounds > 100 {
            return Err(bad("rounds", self.rounds, "must be 0 to 100"));
        }
        Ok(CheckedParams {
            iterations: self.iterations,
            rounds: self.rounds,
            resolve_conflicts: self.resolve_conflicts,
            remove_redundant: self.remove_redundant,
        })
    }
}
