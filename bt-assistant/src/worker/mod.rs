//! The session's background worker: plans what it is sent, runs one optimiser at a time
//! through bt-core's resumable [`Driver`], and reads commands between steps. What it runs
//! (the planner, GP, BO or a registered optimiser, the user's skills) is built in
//! `build.rs`.

mod build;
#[cfg(feature = "planner")]
mod order;
mod report;

use crate::checkpoint::{CHECKPOINT_VERSION, Checkpoint, RunCheckpoint};
use crate::domain::Domain;
use crate::events::{Event, RunId};
use crate::methods::NamedResolver;
use crate::optimisers::{Evaluator, MethodParams, Registered, Role};
use crate::session::{BestSoFar, Emitter, lock};
use crate::variant::Variant;
use bt_core::prelude::*;
use bt_core::suggester::{Progress, RunState};
use std::collections::BTreeMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::sync::{Arc, Mutex};
use std::time::Duration;

pub(crate) enum Command {
    /// New goal conditions: plan and optimise them (the session's best starts afresh).
    Goals {
        run: RunId,
        goals: BehaviorTree,
    },
    /// The study's Send: plan the tree (structure changes on), then optimise it.
    Send {
        run: RunId,
        tree: BehaviorTree,
    },
    /// The skills the methods may use (a subset of the domain's library).
    Skills(NodeLibrary),
    /// The structure switch; restarts from the session's best tree.
    AllowStructure {
        run: RunId,
        allow: bool,
    },
    /// Continue the run of a checkpoint (goals, seed, optimiser state, counts, best).
    Resume {
        run: RunId,
        checkpoint: Box<Checkpoint>,
    },
    Cancel,
    /// End the session; a running run ends with this reason (`cancelled` on close,
    /// `superseded` when a new session replaces this one).
    Shutdown(StopReason),
}

pub(crate) struct Worker<D: Domain> {
    pub(crate) domain: Arc<D>,
    pub(crate) variant: Variant,
    pub(crate) seed: u64,
    pub(crate) threads: usize,
    pub(crate) budget: Budget,
    pub(crate) allow: bool,
    #[cfg_attr(
        not(any(feature = "planner", feature = "gp", feature = "bo")),
        allow(dead_code, reason = "the parameters of the methods built")
    )]
    pub(crate) params: MethodParams,
    pub(crate) emitter: Emitter,
    pub(crate) shared: Arc<BestSoFar>,
    #[cfg_attr(
        not(feature = "planner"),
        allow(dead_code, reason = "used by the planner")
    )]
    pub(crate) resolvers: Mutex<Vec<NamedResolver>>,
    pub(crate) optimisers: Vec<Registered>,
    /// The enabled skills, when the user restricted them: the planner plans with them and
    /// GP adds only them.
    pub(crate) skills: Option<NodeLibrary>,
    /// A language model writing a whole tree for the goals, offered to GP's population.
    pub(crate) writer: Mutex<Option<Box<dyn crate::methods::EditorModel>>>,
    /// Where and how often the running run's state is written.
    pub(crate) checkpoint: Option<(std::path::PathBuf, Duration)>,
    /// The session's configuration, for checkpoints.
    pub(crate) config: crate::config::Config,
}

/// An optimiser with its name (the `method` of its events).
type Named<'s> = (String, Box<dyn Suggester + 's>);

/// The run being optimised.
struct Active<'s> {
    run: RunId,
    /// What the optimiser was initialised with.
    seed: BehaviorTree,
    method: String,
    optimiser: Box<dyn Suggester + 's>,
    /// Whether the optimiser is the session's parameter optimiser (kept after the run).
    kept: bool,
    driver: Driver<'static>,
    state: RunState,
    metrics: BTreeMap<String, f64>,
    /// Evaluations of the run before its optimiser's: the seed's, and its other goal orders'.
    before: u64,
}

impl<'s> Active<'s> {
    fn new(
        run: RunId,
        seed: BehaviorTree,
        (method, optimiser): Named<'s>,
        role: Role,
        driver: Driver<'static>,
        state: RunState,
        before: u64,
    ) -> Self {
        Active {
            run,
            seed,
            method,
            optimiser,
            kept: role == Role::Parameters,
            driver,
            state,
            metrics: BTreeMap::new(),
            before,
        }
    }
}

/// The goals and what is built on them: the scorer's goals and the parameter optimiser that
/// continues across runs while they stay.
struct Context<'s> {
    library: &'s NodeLibrary,
    goals: Option<BehaviorTree>,
    evaluate: Evaluator<'s>,
    parameters: Option<Named<'s>>,
    last_seed: Option<BehaviorTree>,
}

impl<D: Domain> Worker<D> {
    fn error(&self, run: Option<RunId>, source: &str, message: String) {
        self.emitter.emit(Event::Error {
            run,
            source: source.into(),
            message,
        });
    }

    /// A [`Event::Warning`]: the run goes on.
    fn warning(&self, run: Option<RunId>, source: &str, message: String) {
        self.emitter.emit(Event::Warning {
            run,
            source: source.into(),
            message,
        });
    }

    fn finished(
        &self,
        run: RunId,
        reason: StopReason,
        evaluations: u64,
        metrics: BTreeMap<String, f64>,
    ) {
        self.emitter.emit(Event::Finished {
            run,
            reason,
            evaluations,
            metrics,
        });
    }

    fn text(&self, tree: &BehaviorTree) -> String {
        export(tree, self.domain.library(), Format::StringForm)
    }

    fn evaluator<'s>(&self, sim: &'s D::Simulator, goals: Option<BehaviorTree>) -> Evaluator<'s> {
        let d = self.domain.clone();
        Arc::new(move |t: &BehaviorTree| sim.episode(t, &mut d.scorer(goals.as_ref())))
    }

    pub(crate) fn run(mut self, commands: Receiver<Command>) {
        let domain = self.domain.clone();
        let sim = domain.simulator();
        let mut cx = Context {
            library: domain.library(),
            goals: None,
            evaluate: self.evaluator(sim, None),
            parameters: None,
            last_seed: None,
        };
        let mut active: Option<Active<'_>> = None;
        let mut last_checkpoint = std::time::Instant::now();
        loop {
            // Wait for a command when idle; only look when optimising.
            let command = if active.is_some() {
                commands.try_recv().ok()
            } else {
                match commands.recv_timeout(Duration::from_millis(200)) {
                    Ok(c) => Some(c),
                    Err(RecvTimeoutError::Timeout) => continue,
                    Err(RecvTimeoutError::Disconnected) => return,
                }
            };
            match command {
                Some(Command::Shutdown(reason)) => {
                    if let Some(a) = active.take() {
                        self.end(a, reason, &mut cx);
                    }
                    return;
                }
                Some(Command::Skills(library)) => self.restrict_to(library),
                Some(Command::Cancel) => {
                    if let Some(a) = active.take() {
                        self.end(a, StopReason::Cancelled, &mut cx);
                    }
                }
                Some(Command::Goals { run, goals }) => {
                    if let Some(a) = active.take() {
                        self.end(a, StopReason::Superseded, &mut cx);
                    }
                    // New goals: a new scorer, a new parameter optimiser, a new best.
                    cx.evaluate = self.evaluator(sim, Some(goals.clone()));
                    cx.goals = Some(goals.clone());
                    cx.parameters = None;
                    *lock(&self.shared.best) = None;
                    active = self.start(sim, run, goals, &mut cx);
                }
                Some(Command::Resume { run, checkpoint }) => {
                    if let Some(a) = active.take() {
                        self.end(a, StopReason::Superseded, &mut cx);
                    }
                    cx.evaluate = self.evaluator(sim, checkpoint.goals.clone());
                    cx.goals = checkpoint.goals.clone();
                    cx.parameters = None;
                    *lock(&self.shared.best) = None;
                    active = self.resume(sim, run, *checkpoint, &mut cx);
                }
                Some(Command::Send { run, tree }) => {
                    if let Some(a) = active.take() {
                        self.end(a, StopReason::Superseded, &mut cx);
                    }
                    active = self.start(sim, run, tree, &mut cx);
                }
                Some(Command::AllowStructure { run, allow }) => {
                    if let Some(a) = active.take() {
                        self.end(a, StopReason::Superseded, &mut cx);
                    }
                    self.allow = allow;
                    let from = lock(&self.shared.best)
                        .as_ref()
                        .map(|c| c.tree.clone())
                        .or_else(|| cx.last_seed.clone());
                    match from {
                        Some(seed) => active = self.start(sim, run, seed, &mut cx),
                        None => self.finished(run, StopReason::Finished, 0, BTreeMap::new()),
                    }
                }
                None => {}
            }
            if let Some(mut a) = active.take() {
                match self.step(&mut a, &cx) {
                    None => {
                        if let Some((path, every)) = &self.checkpoint
                            && last_checkpoint.elapsed() >= *every
                        {
                            self.write_checkpoint(&a, &cx, path);
                            last_checkpoint = std::time::Instant::now();
                        }
                        active = Some(a)
                    }
                    Some(reason) => self.end(a, reason, &mut cx),
                }
            }
        }
    }

    /// Writes the running run's state; a failure is an error event, the run goes on.
    fn write_checkpoint(&self, a: &Active<'_>, cx: &Context<'_>, path: &std::path::Path) {
        let Some(optimiser) = a.optimiser.snapshot() else {
            return;
        };
        let best = lock(&self.shared.best)
            .as_ref()
            .filter(|c| c.score.value.is_finite())
            .map(|c| (c.tree.clone(), c.score.value));
        let checkpoint = Checkpoint {
            version: CHECKPOINT_VERSION,
            domain: self.domain.name().to_string(),
            config: self.config.clone(),
            goals: cx.goals.clone(),
            run: RunCheckpoint {
                method: a.method.clone(),
                allow_structure: self.allow,
                seed: a.seed.clone(),
                iterations: a.state.iterations(),
                evaluations: a.state.evaluations() + a.before,
                seconds: a.state.elapsed().as_secs_f64(),
                optimiser,
            },
            best,
        };
        if let Err(e) = checkpoint.save(path) {
            self.warning(Some(a.run), "checkpoint", e.to_string());
        }
    }

    /// Continues a checkpoint's run: the optimiser of its role rebuilt and restored, the
    /// counts going on, the best tree simulated again as the session's best.
    fn resume<'s>(
        &mut self,
        sim: &'s D::Simulator,
        run: RunId,
        c: Checkpoint,
        cx: &mut Context<'s>,
    ) -> Option<Active<'s>> {
        self.allow = c.run.allow_structure;
        let fail = |e: String| {
            self.error(Some(run), "checkpoint", e);
            self.finished(run, StopReason::Failed, 0, BTreeMap::new());
            None
        };
        if let Err(e) = bt_core::validate::validate(&c.run.seed, self.domain.library()) {
            return fail(e.to_string());
        }
        if let Some((tree, _)) = &c.best {
            match (cx.evaluate)(tree) {
                Ok(score) => self.consider(run, tree, &score, "resumed", c.run.evaluations, cx),
                Err(e) => return fail(e.to_string()),
            }
        }
        let seed = c.run.seed;
        cx.last_seed = Some(seed.clone());
        let role = if self.allow && self.variant.uses_gp() {
            Role::Structure
        } else {
            Role::Parameters
        };
        let (method, mut optimiser) = match self.optimiser(sim, role, &seed, cx) {
            Some(Ok(o)) => o,
            Some(Err(e)) => return fail(e.to_string()),
            None => return fail("no optimiser to continue in this build".into()),
        };
        if method != c.run.method {
            return fail(format!(
                "the checkpoint's run used {:?}; this session would use {method:?}",
                c.run.method
            ));
        }
        let mut budget = self.budget;
        budget.evaluations = budget.evaluations.map(|n| n.saturating_sub(1));
        let mut driver = Driver::new(budget);
        let done = (
            c.run.iterations,
            c.run.evaluations.saturating_sub(1),
            Duration::from_secs_f64(c.run.seconds.max(0.0)),
        );
        let resumed = catch_unwind(AssertUnwindSafe(|| {
            driver.resume(&mut optimiser, &seed, &c.run.optimiser, done)
        }));
        let state = match resumed {
            Ok(Ok(state)) => state,
            Ok(Err(e)) => return fail(e.to_string()),
            Err(_) => return fail(format!("{method} panicked restoring its state")),
        };
        Some(Active::new(
            run,
            seed,
            (method, optimiser),
            role,
            driver,
            state,
            1,
        ))
    }

    /// Ends a run with its one Finished; a kept parameter optimiser goes back for the next.
    fn end<'s>(&self, mut a: Active<'s>, reason: StopReason, cx: &mut Context<'s>) {
        let reason = match a.driver.stop(&mut a.state, reason) {
            Progress::Stopped(r) => r,
            _ => reason,
        };
        self.finished(a.run, reason, a.state.evaluations() + a.before, a.metrics);
        if a.kept {
            cx.parameters = Some((a.method, a.optimiser));
        }
    }

    /// Starts run `run` from `seed`: validate, plan (structure changes on), evaluate the
    /// seed as it is, then the optimiser. A run that cannot start ends here, with its Finished.
    fn start<'s>(
        &self,
        sim: &'s D::Simulator,
        run: RunId,
        seed: BehaviorTree,
        cx: &mut Context<'s>,
    ) -> Option<Active<'s>> {
        let library = self.domain.library();
        if let Err(e) = bt_core::validate::validate(&seed, library) {
            self.error(Some(run), "seed", e.to_string());
            self.finished(run, StopReason::Failed, 0, BTreeMap::new());
            return None;
        }
        let seed = if self.allow && self.variant.plans() {
            self.plan(run, &seed)
        } else {
            seed
        };
        cx.last_seed = Some(seed.clone());
        let score = match catch_unwind(AssertUnwindSafe(|| (cx.evaluate)(&seed))) {
            Ok(Ok(score)) => {
                self.seed_evaluated(run, &seed, &score, cx);
                score
            }
            Ok(Err(e)) => {
                self.error(Some(run), "simulator", e.to_string());
                self.finished(run, StopReason::Failed, 1, BTreeMap::new());
                return None;
            }
            Err(_) => {
                self.error(
                    Some(run),
                    "simulator",
                    "the simulator panicked on the seed (a custom skill?)".into(),
                );
                self.finished(run, StopReason::Failed, 1, BTreeMap::new());
                return None;
            }
        };
        // The seed's evaluation, and its other goal orders', are the run's budget too.
        #[cfg(feature = "planner")]
        let (seed, before) = if self.allow && self.variant.plans() {
            let room = self
                .budget
                .evaluations
                .map_or(u64::MAX, |n| n.saturating_sub(1));
            let (tree, ordered, used) = self.best_order(run, seed.clone(), score, room, cx);
            if tree != seed {
                self.consider(run, &tree, &ordered, "order", 1 + used, cx);
                cx.last_seed = Some(tree.clone());
            }
            (tree, 1 + used)
        } else {
            (seed, 1)
        };
        #[cfg(not(feature = "planner"))]
        let before = {
            let _ = score;
            1
        };
        let role = if self.allow && self.variant.uses_gp() {
            Role::Structure
        } else {
            Role::Parameters
        };
        let built = if role == Role::Parameters && cx.parameters.is_some() {
            cx.parameters.take().map(Ok)
        } else {
            self.optimiser(sim, role, &seed, cx)
        };
        let (method, mut optimiser) = match built {
            None => {
                // MANUAL_ONLY, or no method in this build: the seed is all there is.
                self.finished(run, StopReason::Finished, before, BTreeMap::new());
                return None;
            }
            Some(Err(e)) => {
                self.error(Some(run), "optimiser", e.to_string());
                self.finished(run, StopReason::Failed, before, BTreeMap::new());
                return None;
            }
            Some(Ok(o)) => o,
        };
        let mut budget = self.budget;
        budget.evaluations = budget.evaluations.map(|n| n.saturating_sub(before));
        let mut driver = Driver::new(budget);
        let began = catch_unwind(AssertUnwindSafe(|| driver.begin(&mut optimiser, &seed)));
        let state = match began {
            Ok(Ok(state)) => state,
            Ok(Err(e)) => {
                self.error(Some(run), &method, e.to_string());
                self.finished(run, StopReason::Failed, before, BTreeMap::new());
                return None;
            }
            Err(_) => {
                self.error(Some(run), &method, "the optimiser panicked in init".into());
                self.finished(run, StopReason::Failed, before, BTreeMap::new());
                return None;
            }
        };
        if role == Role::Structure && self.variant.translates() {
            self.offer_written_tree(run, &seed, &mut optimiser);
        }
        Some(Active::new(
            run,
            seed,
            (method, optimiser),
            role,
            driver,
            state,
            before,
        ))
    }

    /// One driver step; the stop reason once the run is over.
    fn step<'s>(&self, a: &mut Active<'s>, cx: &Context<'s>) -> Option<StopReason> {
        let progress = catch_unwind(AssertUnwindSafe(|| {
            a.driver.step(&mut a.optimiser, &mut a.state)
        }));
        match progress {
            Ok(Ok(Progress::Stepped { report, improved })) => {
                a.metrics = report.metrics;
                if improved && let Some(c) = a.optimiser.best().cloned() {
                    let evaluations = a.state.evaluations() + a.before;
                    // GP and BO together: the part that found it.
                    let method = a.optimiser.last_part().unwrap_or(&a.method).to_string();
                    self.consider(a.run, &c.tree, &c.score, &method, evaluations, cx);
                }
                a.state.reason()
            }
            Ok(Ok(Progress::Stopped(reason))) => Some(reason),
            Ok(Ok(_)) => None,
            Ok(Err(e)) => {
                self.error(Some(a.run), &a.method, e.to_string());
                Some(StopReason::Failed)
            }
            Err(_) => {
                self.error(
                    Some(a.run),
                    &a.method,
                    "the optimiser panicked (a custom skill?); the session goes on".into(),
                );
                Some(StopReason::Failed)
            }
        }
    }
}
