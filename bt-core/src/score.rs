//! The `Scorer` trait and what it returns.

use crate::observation::{EpisodeEnd, Observation};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Whether one goal holds at the end of an episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GoalStatus {
    /// The goal in the string form.
    pub goal: String,
    /// Whether it holds.
    pub holds: bool,
}

/// A score with its breakdown; higher is better.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Score {
    /// The value optimisers maximise.
    pub value: f64,
    /// Contribution of each term, summing to `value`.
    pub breakdown: BTreeMap<String, f64>,
    /// Other figures of the same episode (e.g. `true_score`, `net_score`).
    pub metrics: BTreeMap<String, f64>,
    /// Ticks run.
    pub ticks: u64,
    /// How the episode ended.
    pub end: Option<EpisodeEnd>,
    /// Per goal, whether it holds at the end.
    pub goals: Vec<GoalStatus>,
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
///     base_travel: 0.0, world: &world, end: None };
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
