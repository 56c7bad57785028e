//! The `Suggester` trait and the one driver loop that runs any suggester under a budget.

use crate::error::CoreError;
use crate::score::Score;
use crate::tree::{BehaviorTree, NodeId};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// A tree with its score.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// The tree.
    pub tree: BehaviorTree,
    /// Its score.
    pub score: Score,
}

/// What one step did.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StepReport {
    /// Episodes simulated in this step (cache hits excluded).
    pub evaluations: u64,
    /// The step's computing besides its episodes, in episodes' worth, as the method
    /// estimates it from counts, never the clock (BO's surrogate fit and search); 0 for a
    /// method whose cost is its episodes. Schedules that share time between methods read
    /// `evaluations + work` (docs/together.md).
    pub work: f64,
    /// The method's own figures (best, mean, diversity, ...), by name.
    pub metrics: BTreeMap<String, f64>,
    /// Set when the method has nothing more to try.
    pub finished: bool,
}

/// Anything that proposes better trees from a seed: planner, resolver loop, GP, BO, or a
/// researcher's new method.
///
/// ```
/// use bt_core::prelude::*;
/// /// Proposes the seed once and stops.
/// #[derive(Default)]
/// struct Echo { best: Option<Candidate> }
/// impl Suggester for Echo {
///     fn init(&mut self, seed: &BehaviorTree) -> Result<(), CoreError> {
///         self.best = Some(Candidate { tree: seed.clone(), score: Score::default() });
///         Ok(())
///     }
///     fn step(&mut self) -> Result<StepReport, CoreError> {
///         Ok(StepReport { finished: true, ..StepReport::default() })
///     }
///     fn best(&self) -> Option<&Candidate> { self.best.as_ref() }
/// }
/// let seed = BehaviorTree::new(Node::sequence(vec![Node::leaf(Leaf::action("idle", []))]))?;
/// let run = Driver::new(Budget::default().iterations(10)).run(&mut Echo::default(), &seed)?;
/// assert_eq!(run.reason, StopReason::Finished);
/// # Ok::<(), CoreError>(())
/// ```
pub trait Suggester {
    /// Starts (or restarts) from `seed`.
    fn init(&mut self, seed: &BehaviorTree) -> Result<(), CoreError>;
    /// Starts (or restarts) from `seed` with the search confined to the subtrees rooted at
    /// `focus` where the method can (a parameter search: their leaves' parameters only, the
    /// rest of the tree as it is); an empty `focus` is [`Suggester::init`]. The default
    /// ignores `focus`.
    fn init_focused(&mut self, seed: &BehaviorTree, focus: &[NodeId]) -> Result<(), CoreError> {
        let _ = focus;
        self.init(seed)
    }
    /// One step of the method (a generation, an evaluation, a plan).
    fn step(&mut self) -> Result<StepReport, CoreError>;
    /// The best tree so far.
    fn best(&self) -> Option<&Candidate>;
    /// Told before each step how many evaluations the budget has left (`None`: no
    /// evaluation budget); a suggester that evaluates in batches trims its next batch to
    /// it, so that a run never overshoots. The default ignores it.
    fn limit_evaluations(&mut self, remaining: Option<u64>) {
        let _ = remaining;
    }
    /// A candidate from outside the method (a language model's tree for the goals, say),
    /// offered after [`Suggester::init`]: a method that keeps a population may evaluate it
    /// with its next step and let it compete. Returns whether it was taken; the default
    /// takes nothing.
    fn inject(&mut self, tree: &BehaviorTree) -> Result<bool, CoreError> {
        let _ = tree;
        Ok(false)
    }
    /// For a suggester made of others (the assistant's GP and BO together): the name of the
    /// part that made the last step, reported as the method of what that step found.
    /// `None`, the default, for a single method.
    fn last_part(&self) -> Option<&str> {
        None
    }
    /// The method's state between two steps as JSON, for a checkpoint that
    /// [`Suggester::restore`] continues from in another process; `None`, the
    /// default, when the method cannot be saved. Trees go in as text and scores are
    /// simulated again on restore, so a snapshot holds no non-finite numbers.
    fn snapshot(&self) -> Option<serde_json::Value> {
        None
    }
    /// Continues from a [`Suggester::snapshot`] of the same method with the same settings,
    /// after [`Suggester::init`] with the same seed. The default refuses: the method has no
    /// snapshot.
    fn restore(&mut self, snapshot: &serde_json::Value) -> Result<(), CoreError> {
        let _ = snapshot;
        Err(CoreError::Method {
            method: "optimiser",
            message: "this method cannot continue from a checkpoint".into(),
        })
    }
}

impl<S: Suggester + ?Sized> Suggester for Box<S> {
    fn init(&mut self, seed: &BehaviorTree) -> Result<(), CoreError> {
        (**self).init(seed)
    }
    fn init_focused(&mut self, seed: &BehaviorTree, focus: &[NodeId]) -> Result<(), CoreError> {
        (**self).init_focused(seed, focus)
    }
    fn step(&mut self) -> Result<StepReport, CoreError> {
        (**self).step()
    }
    fn best(&self) -> Option<&Candidate> {
        (**self).best()
    }
    fn limit_evaluations(&mut self, remaining: Option<u64>) {
        (**self).limit_evaluations(remaining)
    }
    fn inject(&mut self, tree: &BehaviorTree) -> Result<bool, CoreError> {
        (**self).inject(tree)
    }
    fn last_part(&self) -> Option<&str> {
        (**self).last_part()
    }
    fn snapshot(&self) -> Option<serde_json::Value> {
        (**self).snapshot()
    }
    fn restore(&mut self, snapshot: &serde_json::Value) -> Result<(), CoreError> {
        (**self).restore(snapshot)
    }
}

/// Limits of a run; unset limits do not apply. Build with the setters. As serde, a map of
/// `iterations`, `evaluations`, `seconds` (the wall time, a number >= 0) and `target_score`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct Budget {
    /// Maximum steps.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub iterations: Option<u64>,
    /// Maximum evaluations (episodes).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub evaluations: Option<u64>,
    /// Maximum wall time.
    #[serde(
        rename = "seconds",
        with = "seconds",
        skip_serializing_if = "Option::is_none"
    )]
    #[schemars(with = "Option<f64>", range(min = 0.0))]
    pub wall_time: Option<Duration>,
    /// Stop as soon as the best score reaches this.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub target_score: Option<f64>,
}

/// A wall time as seconds (a finite number >= 0).
mod seconds {
    use serde::{Deserialize, Deserializer, Serializer, de::Error};
    use std::time::Duration;

    pub(super) fn serialize<S: Serializer>(d: &Option<Duration>, s: S) -> Result<S::Ok, S::Error> {
        match d {
            Some(d) => s.serialize_f64(d.as_secs_f64()),
            None => s.serialize_none(),
        }
    }

    pub(super) fn deserialize<'de, D: Deserializer<'de>>(
        d: D,
    ) -> Result<Option<Duration>, D::Error> {
        match Option::<f64>::deserialize(d)? {
            None => Ok(None),
            Some(x) => Duration::try_from_secs_f64(x).map(Some).map_err(|_| {
                D::Error::custom(format!("seconds = {x}: must be a finite number >= 0"))
            }),
        }
    }
}

impl Budget {
    /// At most `n` steps.
    pub fn iterations(mut self, n: u64) -> Self {
        self.iterations = Some(n);
        self
    }
    /// At most `n` evaluations.
    pub fn evaluations(mut self, n: u64) -> Self {
        self.evaluations = Some(n);
        self
    }
    /// At most this much wall time (results then depend on machine speed).
    pub fn wall_time(mut self, d: Duration) -> Self {
        self.wall_time = Some(d);
        self
    }
    /// Stop when the best score is at least `s`.
    pub fn target_score(mut self, s: f64) -> Self {
        self.target_score = Some(s);
        self
    }
}

/// Why a run stopped (as serde, the protocol's names: `"iterations"`, `"evaluations"`,
/// `"time"`, `"target"`, `"cancelled"`, `"done"`, `"superseded"`, `"failed"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum StopReason {
    /// The step budget ran out.
    Iterations,
    /// The evaluation budget ran out.
    Evaluations,
    /// The wall-time budget ran out.
    #[serde(rename = "time")]
    WallTime,
    /// The target score was reached.
    #[serde(rename = "target")]
    TargetReached,
    /// Cancelled through the [`CancelToken`].
    Cancelled,
    /// The method said it has nothing more to try.
    #[serde(rename = "done")]
    Finished,
    /// A new command (a new seed or goals, the structure switch) replaced the run.
    Superseded,
    /// The method failed; the run's error says why.
    Failed,
}

/// Cancels a running driver from another thread.
#[derive(Debug, Clone, Default)]
pub struct CancelToken(Arc<AtomicBool>);

impl CancelToken {
    /// A fresh token.
    pub fn new() -> Self {
        Self::default()
    }
    /// Asks the run to stop after the current step.
    pub fn cancel(&self) {
        self.0.store(true, Ordering::SeqCst);
    }
    /// Whether cancellation was asked for.
    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::SeqCst)
    }
}

/// What observers are told.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum DriverEvent<'a> {
    /// A step finished.
    Step {
        /// Steps so far.
        iteration: u64,
        /// Evaluations so far.
        evaluations: u64,
        /// The step's report.
        report: &'a StepReport,
        /// Best score so far.
        best: Option<f64>,
    },
    /// The best tree improved.
    Improved {
        /// Steps so far.
        iteration: u64,
        /// The new best.
        candidate: &'a Candidate,
    },
    /// The run stopped.
    Finished {
        /// Why.
        reason: StopReason,
    },
}

/// Receives driver events; algorithms report, observers decide what to show.
pub trait Observer {
    /// One event.
    fn observe(&mut self, event: &DriverEvent<'_>);
}

impl Observer for () {
    fn observe(&mut self, _: &DriverEvent<'_>) {}
}

impl<F: FnMut(&DriverEvent<'_>)> Observer for F {
    fn observe(&mut self, event: &DriverEvent<'_>) {
        self(event)
    }
}

/// The result of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    /// The best tree found.
    pub best: Option<Candidate>,
    /// Why it stopped.
    pub reason: StopReason,
    /// Steps run.
    pub iterations: u64,
    /// Evaluations used.
    pub evaluations: u64,
    /// Wall time used.
    pub elapsed: Duration,
}

/// Where a run stands: counters and, once stopped, why.
#[derive(Debug, Clone, PartialEq)]
pub struct RunState {
    start: Instant,
    iteration: u64,
    evaluations: u64,
    best_value: Option<f64>,
    reason: Option<StopReason>,
}

impl RunState {
    /// Steps run.
    pub fn iterations(&self) -> u64 {
        self.iteration
    }
    /// Evaluations used.
    pub fn evaluations(&self) -> u64 {
        self.evaluations
    }
    /// Why the run stopped, once it has.
    pub fn reason(&self) -> Option<StopReason> {
        self.reason
    }
    /// Wall time since the run began.
    pub fn elapsed(&self) -> Duration {
        self.start.elapsed()
    }
    /// The summary of the run, stopped for `reason`.
    pub fn summary<S: Suggester + ?Sized>(&self, suggester: &S, reason: StopReason) -> RunSummary {
        RunSummary {
            best: suggester.best().cloned(),
            reason: self.reason.unwrap_or(reason),
            iterations: self.iteration,
            evaluations: self.evaluations,
            elapsed: self.start.elapsed(),
        }
    }
}

/// What one [`Driver::step`] did.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Progress {
    /// The suggester stepped; `improved` when its best got better.
    Stepped {
        /// The step's report.
        report: StepReport,
        /// Whether the best score improved.
        improved: bool,
    },
    /// The run has stopped (this call or before).
    Stopped(StopReason),
}

/// The one loop that runs any suggester: step, observe, check the budget, stop.
pub struct Driver<'o> {
    budget: Budget,
    cancel: CancelToken,
    observers: Vec<&'o mut dyn Observer>,
}

impl<'o> Driver<'o> {
    /// A driver with a budget.
    pub fn new(budget: Budget) -> Self {
        Driver {
            budget,
            cancel: CancelToken::new(),
            observers: Vec::new(),
        }
    }

    /// Uses `token` for cancellation.
    pub fn with_cancel(mut self, token: CancelToken) -> Self {
        self.cancel = token;
        self
    }

    /// Adds an observer.
    pub fn observe(mut self, observer: &'o mut dyn Observer) -> Self {
        self.observers.push(observer);
        self
    }

    fn emit(&mut self, e: &DriverEvent<'_>) {
        for o in &mut self.observers {
            o.observe(e);
        }
    }

    /// Initialises `suggester` with `seed` and steps it until the budget, the target, the
    /// method or the cancel token stops it.
    pub fn run<S: Suggester + ?Sized>(
        &mut self,
        suggester: &mut S,
        seed: &BehaviorTree,
    ) -> Result<RunSummary, CoreError> {
        let mut state = self.begin(suggester, seed)?;
        let reason = loop {
            if let Progress::Stopped(r) = self.step(suggester, &mut state)? {
                break r;
            }
        };
        Ok(state.summary(suggester, reason))
    }

    /// Starts a run that the caller steps with [`Driver::step`], so that it can do other
    /// work (read commands, say) between steps.
    ///
    /// ```
    /// use bt_core::prelude::*;
    /// use bt_core::suggester::Progress;
    /// /// Never finishes on its own.
    /// struct Idle;
    /// impl Suggester for Idle {
    ///     fn init(&mut self, _: &BehaviorTree) -> Result<(), CoreError> { Ok(()) }
    ///     fn step(&mut self) -> Result<StepReport, CoreError> { Ok(StepReport::default()) }
    ///     fn best(&self) -> Option<&Candidate> { None }
    /// }
    /// let seed = BehaviorTree::new(Node::sequence(vec![Node::leaf(Leaf::action("idle", []))]))?;
    /// let mut s = Idle;
    /// let mut driver = Driver::new(Budget::default().iterations(3));
    /// let mut run = driver.begin(&mut s, &seed)?;
    /// let mut steps = 0;
    /// while let Progress::Stepped { .. } = driver.step(&mut s, &mut run)? {
    ///     steps += 1; // the caller's own work goes here
    /// }
    /// assert_eq!((steps, run.reason()), (3, Some(StopReason::Iterations)));
    /// # Ok::<(), CoreError>(())
    /// ```
    pub fn begin<S: Suggester + ?Sized>(
        &mut self,
        suggester: &mut S,
        seed: &BehaviorTree,
    ) -> Result<RunState, CoreError> {
        let start = Instant::now();
        suggester.init(seed)?;
        Ok(RunState {
            start,
            iteration: 0,
            evaluations: 0,
            best_value: suggester.best().map(|c| c.score.value),
            reason: None,
        })
    }

    /// [`Driver::begin`] for a run that continues from a checkpoint: `suggester` is
    /// initialised with `seed` and restored from `snapshot`, and the run's counters go on
    /// from `done` (steps, evaluations, wall time), so the budget counts the whole run.
    pub fn resume<S: Suggester + ?Sized>(
        &mut self,
        suggester: &mut S,
        seed: &BehaviorTree,
        snapshot: &serde_json::Value,
        done: (u64, u64, Duration),
    ) -> Result<RunState, CoreError> {
        let (iteration, evaluations, elapsed) = done;
        suggester.init(seed)?;
        suggester.restore(snapshot)?;
        let now = Instant::now();
        Ok(RunState {
            start: now.checked_sub(elapsed).unwrap_or(now),
            iteration,
            evaluations,
            best_value: suggester.best().map(|c| c.score.value),
            reason: None,
        })
    }

    /// One step of a run from [`Driver::begin`]: stops (once, telling the observers) when
    /// the budget, the target, the cancel token or the method says so, else steps.
    pub fn step<S: Suggester + ?Sized>(
        &mut self,
        suggester: &mut S,
        state: &mut RunState,
    ) -> Result<Progress, CoreError> {
        if let Some(r) = state.reason {
            return Ok(Progress::Stopped(r));
        }
        if let Some(r) = self.check(
            state.iteration,
            state.evaluations,
            state.best_value,
            state.start,
        ) {
            return Ok(self.stop(state, r));
        }
        let remaining = self
            .budget
            .evaluations
            .map(|n| n.saturating_sub(state.evaluations));
        suggester.limit_evaluations(remaining);
        let report = suggester.step()?;
        state.iteration += 1;
        state.evaluations += report.evaluations;
        let best = suggester.best();
        let value = best.map(|c| c.score.value);
        let mut improved = false;
        if let (Some(c), Some(v)) = (best, value)
            && state.best_value.is_none_or(|b| v > b)
        {
            improved = true;
            let c = c.clone();
            self.emit(&DriverEvent::Improved {
                iteration: state.iteration,
                candidate: &c,
            });
        }
        state.best_value = value.or(state.best_value);
        self.emit(&DriverEvent::Step {
            iteration: state.iteration,
            evaluations: state.evaluations,
            report: &report,
            best: state.best_value,
        });
        if report.finished {
            self.stop(state, StopReason::Finished);
        }
        Ok(Progress::Stepped { report, improved })
    }

    /// Ends a run early for a reason of the caller's (superseded, failed): the observers
    /// are told once; later steps do nothing.
    pub fn stop(&mut self, state: &mut RunState, reason: StopReason) -> Progress {
        if state.reason.is_none() {
            state.reason = Some(reason);
            self.emit(&DriverEvent::Finished { reason });
        }
        Progress::Stopped(state.reason.unwrap_or(reason))
    }

    fn check(
        &self,
        iteration: u64,
        evaluations: u64,
        best: Option<f64>,
        start: Instant,
    ) -> Option<StopReason> {
        let b = &self.budget;
        if self.cancel.is_cancelled() {
            Some(StopReason::Cancelled)
        } else if b.target_score.zip(best).is_some_and(|(t, v)| v >= t) {
            Some(StopReason::TargetReached)
        } else if b.iterations.is_some_and(|n| iteration >= n) {
            Some(StopReason::Iterations)
        } else if b.evaluations.is_some_and(|n| evaluations >= n) {
            Some(StopReason::Evaluations)
        } else if b.wall_time.is_some_and(|d| start.elapsed() >= d) {
            Some(StopReason::WallTime)
        } else {
            None
        }
    }
}
