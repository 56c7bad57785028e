//! What a session reports. Events are serde types: serialised, each is one protocol event
//! (`{"event": "improved", ...}`, docs/protocol.md) and one line of the session log.

use bt_core::goals::{Ambiguity, Rejected};
use bt_core::prelude::*;
use bt_core::score::GoalStatus;
use serde::{Deserialize, Serialize};
use std::fmt;

/// The identity of one run: what a goals, send or structure-switch command started. Its
/// events carry it; each run ends with exactly one [`Event::Finished`].
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    PartialOrd,
    Ord,
    Hash,
    Serialize,
    Deserialize,
    schemars::JsonSchema,
)]
#[serde(transparent)]
pub struct RunId(pub u64);

impl fmt::Display for RunId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "run {}", self.0)
    }
}

/// One round of the plan-resolve loop: an action failed in the planning world, the
/// resolver added conditions before it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct PlanRound {
    /// The failing action, in the string form.
    pub action: String,
    /// Its failure message.
    pub failure: String,
    /// The conditions added before it, in the string form.
    pub added: Vec<String>,
}

/// What the session reports. New variants may come (match with a `_` arm).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "event", rename_all = "snake_case")]
#[non_exhaustive]
pub enum Event {
    /// Goal text became goal conditions, for the user to check; the run planning them follows.
    GoalsTranslated {
        /// The run that plans and optimises these goals.
        run: RunId,
        /// Which translator produced them (`llm`, `offline`, or a custom name).
        translator: String,
        /// The conditions, each in the string form (importable).
        goals: Vec<String>,
        /// Lines of the answer that were refused, with the reasons.
        rejected: Vec<Rejected>,
        /// Parts of the text not understood, with the reasons (words to rephrase).
        #[serde(default)]
        unparsed: Vec<Rejected>,
        /// Words read one way of several: the reading the goals follow and the others.
        #[serde(default)]
        ambiguous: Vec<Ambiguity>,
    },
    /// The planner expanded (and the resolver completed) the run's seed.
    Planned {
        /// The run.
        run: RunId,
        /// The planned tree (ids, locks).
        tree: BehaviorTree,
        /// The same in the string form.
        text: String,
        /// The resolution rounds.
        rounds: Vec<PlanRound>,
        /// Goals moved in front of others to resolve conflicts (string form).
        reordered: Vec<String>,
    },
    /// A tree better than every earlier one of the session (scored against the user's goals).
    Improved {
        /// The run that found it.
        run: RunId,
        /// The tree.
        tree: BehaviorTree,
        /// The same in the string form.
        text: String,
        /// What produced it: `seed` (the run's seed, evaluated as it is), `order` (the
        /// planned seed with its goals in another order), `gp`, `bo`, or a registered
        /// optimiser's name.
        method: String,
        /// Its score against the user's goals.
        score: f64,
        /// Its size (nodes).
        size: usize,
        /// Whether it reaches every goal the user set.
        success: bool,
        /// How many of the user's goals it reaches.
        goals_reached: usize,
        /// Per goal the user set (string form), whether it holds at the end.
        goals: Vec<GoalStatus>,
        /// The same tree on the task's own ground-truth goals, for a task that ships them
        /// (the study's benchmark); absent otherwise.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        benchmark: Option<crate::Benchmark>,
        /// Evaluations of this run so far (the seed's included).
        evaluations: u64,
    },
    /// A run's seed (the sent or planned tree) as evaluated, whether or not it beats the
    /// session's best: how the user's own tree did.
    Evaluated {
        /// The run it seeds.
        run: RunId,
        /// The tree.
        tree: BehaviorTree,
        /// The same in the string form.
        text: String,
        /// Its score against the user's goals.
        score: f64,
        /// Whether it reaches every goal the user set.
        success: bool,
        /// How many of the user's goals it reaches.
        goals_reached: usize,
        /// Per goal the user set (string form), whether it holds at the end.
        goals: Vec<GoalStatus>,
        /// How the episode ended (`success`, `failure`, `timeout`).
        end: Option<EpisodeEnd>,
        /// Ticks the episode ran.
        ticks: u64,
        /// The same tree on the task's ground-truth goals, where the task ships them.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        benchmark: Option<crate::Benchmark>,
    },
    /// A sentence of feedback was applied; the run it started follows.
    FeedbackApplied {
        /// The run re-planning with the change.
        run: RunId,
        /// What was understood.
        request: crate::FeedbackRequest,
        /// What changed, in words.
        changes: Vec<String>,
    },
    /// Something did not work as asked but the session carried on with a fallback or a
    /// partial result: a language model that failed (the offline method answered), a
    /// resolver with nothing to add, a plan kept as the sent tree, a checkpoint not written.
    Warning {
        /// The run it happened in, if any.
        run: Option<RunId>,
        /// Which method or role (`goal translator (llm)`, `resolver (offline)`, ...).
        source: String,
        /// What happened.
        message: String,
    },
    /// What fails a run: the seed, the simulator or the optimiser failed; the run ends
    /// with `finished` and reason `failed`.
    Error {
        /// The run it happened in, if any.
        run: Option<RunId>,
        /// Which method or role (`goal translator (llm)`, `planner`, `optimiser`, ...).
        source: String,
        /// What happened.
        message: String,
    },
    /// A run stopped; every run ends with exactly one.
    Finished {
        /// The run.
        run: RunId,
        /// Why: the driver's stop reason, or `superseded` (a new command replaced it),
        /// `failed` (an error event says why), `cancelled`.
        reason: StopReason,
        /// Evaluations the run used (its seed's included).
        evaluations: u64,
        /// The optimiser's own figures at its last step (BO: `samples`, ...).
        metrics: std::collections::BTreeMap<String, f64>,
    },
}

impl Event {
    /// The run the event belongs to, if any.
    pub fn run(&self) -> Option<RunId> {
        match self {
            Event::GoalsTranslated { run, .. }
            | Event::Planned { run, .. }
            | Event::Improved { run, .. }
            | Event::Evaluated { run, .. }
            | Event::FeedbackApplied { run, .. }
            | Event::Finished { run, .. } => Some(*run),
            Event::Warning { run, .. } | Event::Error { run, .. } => *run,
        }
    }
}
