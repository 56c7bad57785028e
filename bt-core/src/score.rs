//! The `Scorer` trait and what it returns.

use crate::observation::{EpisodeEnd, Observation};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Whether one goal holds at the end of an episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct GoalStatus {
    /// The goal condition in the string form (importable), e.g. `"red cube" in "bowl"?`.
    pub goal: String,
    /// Whether it holds.
    pub holds: bool,
}

/// The domain's own side of a score: how the episode does against the task's ground-truth
/// goals, when the scorer knows them (bt-score's does) and the user's goals differ.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Truth {
    /// The score against the ground-truth goals (the study's "true score").
    pub score: f64,
    /// Per ground-truth goal, whether it holds at the end.
    pub goals: Vec<GoalStatus>,
}

/// A score with its breakdown; higher is better.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Score {
    /// The value optimisers maximise.
    pub value: f64,
    /// Contribution of each term, summing to `value`.
    pub breakdown: BTreeMap<String, f64>,
    /// Other figures of the same episode (e.g. `net_score`).
    pub metrics: BTreeMap<String, f64>,
    /// Ticks run.
    pub ticks: u64,
    /// How the episode ended.
    pub end: Option<EpisodeEnd>,
    /// Per goal the scorer was given, whether it holds at the end.
    pub goals: Vec<GoalStatus>,
    /// Against the task's ground-truth goals, when the scorer knows them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub truth: Option<Truth>,
    /// The first action that failed in the episode, with the world's message: filled in by
    /// [`crate::simulator::run_episode`] (scorers leave it empty).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub first_failure: Option<crate::tick::ActionFailure>,
}

impl Score {
    /// The true score: [`Truth::score`] when there is a truth, else [`Score::value`].
    pub fn true_score(&self) -> f64 {
        self.truth.as_ref().map_or(self.value, |t| t.score)
    }

    /// Whether every ground-truth goal holds (every scored goal when there is no truth);
    /// false when there are no goals at all.
    pub fn reaches_goals(&self) -> bool {
        let goals = self.truth.as_ref().map_or(&self.goals, |t| &t.goals);
        !goals.is_empty() && goals.iter().all(|g| g.holds)
    }
}

/// Turns the observations of an episode into a score, one tick at a time, so nobody stores
/// every tick of every episode.
///
/// ```
/// use bt_core::prelude::*;
/// /// Rewards short episodes: -1 per tick.
/// #[derive(Default)]
/// struct TickCost { ticks: u64 }
/// impl Scorer for TickCost {
///     fn observe(&mut self, obs: &Observation<'_>) { self.ticks = obs.tick; }
///     fn finish(&mut self) -> Score {
///         let ticks = std::mem::take(&mut self.ticks);
///         Score { value: -(ticks as f64), ticks, ..Score::default() }
///     }
/// }
/// let mut s = TickCost::default();
/// let world = WorldState::default();
/// let obs = Observation { tick: 3, tick_limit: 100, root: Status::Running, size: 1, depth: 0,
///     failed_actions: 0, running_action: None, previous_action: None, tcp_travel: 0.0,
///     base_travel: 0.0, world: &world, end: None, checks: bt_core::world::Checks::none() };
/// s.observe(&obs);
/// assert_eq!(s.finish().value, -3.0);
/// ```
pub trait Scorer {
    /// Takes the observation of one tick.
    fn observe(&mut self, obs: &Observation<'_>);

    /// The episode's score; the scorer is then ready for the next episode.
    fn finish(&mut self) -> Score;
}

impl<S: Scorer + ?Sized> Scorer for &mut S {
    fn observe(&mut self, obs: &Observation<'_>) {
        (**self).observe(obs)
    }
    fn finish(&mut self) -> Score {
        (**self).finish()
    }
}

impl<S: Scorer + ?Sized> Scorer for Box<S> {
    fn observe(&mut self, obs: &Observation<'_>) {
        (**self).observe(obs)
    }
    fn finish(&mut self) -> Score {
        (**self).finish()
    }
}
