//! The study's scorer: per-tick terms streamed from observations, extrapolated to the horizon.

use crate::goal::{Goal, Tolerances};
use crate::weights::Weights;
use bt_core::observation::{EpisodeEnd, Observation};
use bt_core::score::{GoalStatus, Score, Scorer, Truth};
use bt_core::status::Status;
use std::collections::BTreeMap;

/// The names of the tree and world terms, in breakdown order.
pub const TERMS: [&str; 8] = [
    "length",
    "depth",
    "failed",
    "timeout",
    "action_failure",
    "running_left",
    "hand_not_empty",
    "energy",
];

/// Everything the study reports for one episode.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StudyScore {
    /// Against the user's goals.
    pub score: f64,
    /// Against the task's ground-truth goals.
    pub true_score: f64,
    /// The score without the length and depth terms.
    pub net_score: f64,
    /// The score by term; `goals` is the sum of the user's goal terms, `true_goals` the
    /// ground truth's (not part of `score`).
    pub breakdown: BTreeMap<String, f64>,
    /// Ticks run.
    pub ticks: u64,
    /// How the episode ended.
    pub end: Option<EpisodeEnd>,
    /// User goals at the end.
    pub goals: Vec<GoalStatus>,
    /// Ground-truth goals at the end.
    pub true_goals: Vec<GoalStatus>,
}

impl StudyScore {
    /// Whether every ground-truth goal holds at the end.
    pub fn success(&self) -> bool {
        !self.true_goals.is_empty() && self.true_goals.iter().all(|g| g.holds)
    }
}

impl From<StudyScore> for Score {
    fn from(s: StudyScore) -> Score {
        let mut metrics = BTreeMap::new();
        metrics.insert("net_score".to_string(), s.net_score);
        Score {
            value: s.score,
            breakdown: s.breakdown,
            metrics,
            ticks: s.ticks,
            end: s.end,
            goals: s.goals,
            truth: Some(Truth {
                score: s.true_score,
                goals: s.true_goals,
            }),
            first_failure: None,
        }
    }
}

/// A task that scores no yaw (angle weight 0: cubes_and_bowl, robust_cubes, tower) says yaw
/// does not matter, so a goal reached turned (a cube placed a quarter turn round) is reached;
/// the condition nodes in a tree still check their yaw.
fn reach_tolerances(tolerances: &Tolerances, weights: &Weights) -> Tolerances {
    if weights.angle == 0.0 {
        Tolerances {
            angle: f64::INFINITY,
            robot_angle: f64::INFINITY,
            ..*tolerances
        }
    } else {
        *tolerances
    }
}

/// Scores episodes as the study did, one tick at a time (docs/score.md).
#[derive(Debug, Clone)]
pub struct StudyScorer {
    weights: Weights,
    tolerances: Tolerances,
    /// The tolerances a goal is reached within at the end (see `reach_tolerances`).
    reach: Tolerances,
    goals: Vec<Goal>,
    true_goals: Vec<Goal>,
    /// `goals == true_goals`.
    same_goals: bool,
    sums: [f64; TERMS.len()],
    last: [f64; TERMS.len()],
    goal_sum: f64,
    goal_last: f64,
    true_sum: f64,
    true_last: f64,
    ticks: u64,
    end: Option<EpisodeEnd>,
    held_goals: Vec<bool>,
    held_true: Vec<bool>,
    last_report: Option<StudyScore>,
}

impl StudyScorer {
    /// A scorer for `goals` (the user's) and `true_goals` (the task's ground truth).
    pub fn new(
        goals: Vec<Goal>,
        true_goals: Vec<Goal>,
        weights: Weights,
        tolerances: Tolerances,
    ) -> Self {
        StudyScorer {
            reach: reach_tolerances(&tolerances, &weights),
            weights,
            tolerances,
            held_goals: vec![false; goals.len()],
            held_true: vec![false; true_goals.len()],
            same_goals: goals == true_goals,
            goals,
            true_goals,
            sums: [0.0; TERMS.len()],
            last: [0.0; TERMS.len()],
            goal_sum: 0.0,
            goal_last: 0.0,
            true_sum: 0.0,
            true_last: 0.0,
            ticks: 0,
            end: None,
            last_report: None,
        }
    }

    /// The full report of the last finished episode.
    pub fn last_report(&self) -> Option<&StudyScore> {
        self.last_report.as_ref()
    }

    /// Finishes the episode and returns the study's full report.
    pub fn finish_report(&mut self) -> StudyScore {
        let w = &self.weights;
        let remaining = w.horizon.saturating_sub(self.ticks) as f64;
        let mut breakdown = BTreeMap::new();
        let mut tree_and_world = 0.0;
        let mut net = 0.0;
        for (i, name) in TERMS.iter().enumerate() {
            let v = self.sums[i] + self.last[i] * remaining;
            breakdown.insert(name.to_string(), v);
            tree_and_world += v;
            if !matches!(*name, "length" | "depth") {
                net += v;
            }
        }
        let goals = self.goal_sum + self.goal_last * remaining;
        let true_goals = self.true_sum + self.true_last * remaining;
        breakdown.insert("goals".into(), goals);
        breakdown.insert("true_goals".into(), true_goals);
        let status = |gs: &[Goal], held: &[bool]| {
            gs.iter()
                .zip(held)
                .map(|(g, h)| GoalStatus {
                    goal: g.describe(),
                    holds: *h,
                })
                .collect::<Vec<_>>()
        };
        let report = StudyScore {
            score: tree_and_world + goals,
            true_score: tree_and_world + true_goals,
            net_score: net + goals,
            breakdown,
            ticks: self.ticks,
            end: self.end,
            goals: status(&self.goals, &self.held_goals),
            true_goals: status(&self.true_goals, &self.held_true),
        };
        self.sums = [0.0; TERMS.len()];
        self.last = [0.0; TERMS.len()];
        (self.goal_sum, self.goal_last, self.true_sum, self.true_last) = (0.0, 0.0, 0.0, 0.0);
        self.ticks = 0;
        self.end = None;
        self.last_report = Some(report.clone());
        report
    }
}

impl Scorer for StudyScorer {
    fn observe(&mut self, obs: &Observation<'_>) {
        let w = &self.weights;
        let running_left =
            matches!((obs.running_action, obs.previous_action), (Some(r), Some(p)) if r < p);
        let terms = [
            w.length * obs.size as f64,
            w.depth * obs.depth as f64,
            if obs.root == Status::Failure {
                w.failed
            } else {
                0.0
            },
            if obs.tick >= obs.tick_limit {
                w.timeout
            } else {
                0.0
            },
            w.action_failure * obs.failed_actions as f64,
            if running_left { w.running_left } else { 0.0 },
            if obs.world.held.is_some() {
                w.hand_not_empty
            } else {
                0.0
            },
            w.energy * (obs.tcp_travel + w.base_travel_factor * obs.base_travel),
        ];
        for (i, t) in terms.iter().enumerate() {
            self.sums[i] += t;
        }
        self.last = terms;
        let (tol, wts, reach) = (&self.tolerances, &self.weights, &self.reach);
        let assess = |goals: &[Goal], held: &mut [bool]| -> f64 {
            goals
                .iter()
                .zip(held)
                .map(|(g, h)| {
                    let (penalty, holds) = g.assess(obs.world, tol, wts, reach);
                    *h = holds;
                    penalty
                })
                .sum()
        };
        self.goal_last = assess(&self.goals, &mut self.held_goals);
        // The user's goals are most often the task's own: measured once then.
        if self.same_goals {
            self.true_last = self.goal_last;
            self.held_true.clone_from(&self.held_goals);
        } else {
            self.true_last = assess(&self.true_goals, &mut self.held_true);
        }
        self.goal_sum += self.goal_last;
        self.true_sum += self.true_last;
        self.ticks = obs.tick;
        self.end = obs.end;
    }

    fn finish(&mut self) -> Score {
        self.finish_report().into()
    }
}
