//! What a session reports about a tree: how it does on the goals the user set, and, apart and
//! under its own name, on the ground-truth goals a task ships (the study's benchmark).
//!
//! The user's goals are the truth of a session: `score`, `success`, `goals_reached` and
//! `goals` of every report are about them. A study task also knows the goals its benchmark
//! scores; those figures (`true_score`, the 0-100 normalisation) go in a [`Benchmark`],
//! present only when the domain has such goals ([`crate::Domain::has_benchmark`]).

use crate::Domain;
use bt_core::prelude::*;
use bt_core::score::GoalStatus;
use serde::{Deserialize, Serialize};

/// A tree on the task's own ground-truth goals (the study's benchmark), beside the user's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Benchmark {
    /// The score against the ground-truth goals (the study's "true score").
    pub score: f64,
    /// That score on the study's 0-100 scale, for the study's tasks.
    pub normalised: Option<f64>,
    /// Whether every ground-truth goal holds at the end.
    pub success: bool,
    /// How many ground-truth goals hold at the end.
    pub goals_reached: usize,
    /// Per ground-truth goal (string form), whether it holds at the end.
    pub goals: Vec<GoalStatus>,
}

/// Whether every one of `goals` holds (false when there are none) and how many hold.
pub(crate) fn reached(goals: &[GoalStatus]) -> (bool, usize) {
    let n = goals.iter().filter(|g| g.holds).count();
    (!goals.is_empty() && n == goals.len(), n)
}

/// The benchmark side of `score` (an episode of `tree` scored against the user's goals, or
/// the domain's when `user_goals` is false): `None` for a domain without ground-truth goals.
/// A scorer that does not report the truth itself costs one more episode.
pub(crate) fn benchmark_of<D: Domain>(
    domain: &D,
    tree: &BehaviorTree,
    score: &Score,
    user_goals: bool,
) -> Result<Option<Benchmark>, CoreError> {
    if !domain.has_benchmark() {
        return Ok(None);
    }
    let (value, goals) = match &score.truth {
        Some(t) => (t.score, t.goals.clone()),
        None if !user_goals => (score.value, score.goals.clone()),
        None => {
            let s = domain.simulator().episode(tree, &mut domain.scorer(None))?;
            (s.value, s.goals)
        }
    };
    let (success, goals_reached) = reached(&goals);
    Ok(Some(Benchmark {
        score: value,
        normalised: domain.normalise(value),
        success,
        goals_reached,
        goals,
    }))
}
