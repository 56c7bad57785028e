//! The session's background worker: owns the optimiser, reads commands between steps.

use crate::domain::{Domain, reaches_goals, true_score};
use crate::events::{Event, event_json, log_line};
use crate::methods::{NamedResolver, NamedTranslator, translate_first};
use crate::session::Settings;
use bt_core::prelude::*;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::mpsc::{Receiver, RecvTimeoutError, Sender};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

pub(crate) enum Command {
    GoalsText(String),
    Goals(BehaviorTree),
    Seed(BehaviorTree),
    AllowStructure(bool),
    Cancel,
    Shutdown,
}

pub(crate) struct Worker<D: Domain> {
    pub(crate) domain: Arc<D>,
    pub(crate) settings: Settings,
    pub(crate) events: Sender<Event>,
    pub(crate) log: Arc<Mutex<Vec<String>>>,
    pub(crate) best: Arc<Mutex<Option<BehaviorTree>>>,
    pub(crate) translators: Vec<NamedTranslator>,
    #[cfg_attr(
        not(feature = "planner"),
        allow(dead_code, reason = "used by the planner")
    )]
    pub(crate) resolvers: Vec<NamedResolver>,
}

/// The optimiser of the current seed, with the run's counters.
struct Run<'s> {
    optimiser: Box<dyn Suggester + 's>,
    evaluations: u64,
    started: Instant,
    best_value: f64,
}

impl<D: Domain> Worker<D> {
    fn emit(&self, e: Event) {
        log_line(&self.log, "event", event_json(&e, self.domain.library()));
        let _ = self.events.send(e);
    }

    pub(crate) fn error(&self, method: &str, message: String) {
        self.emit(Event::Error {
            method: method.into(),
            message,
        });
    }

    fn string_form(&self, node: &Node) -> Option<String> {
        BehaviorTree::new(node.clone())
            .ok()
            .map(|t| export(&t, self.domain.library(), Format::StringForm))
    }

    /// Goal text to a goal Sequence, through the first translator that understands it.
    fn translate(&mut self, text: &str) -> Option<BehaviorTree> {
        if !self.settings.variant.translates() {
            self.error(
                "goal translator",
                format!(
                    "variant {} takes goals as conditions, not text",
                    self.settings.variant
                ),
            );
            return None;
        }
        if self.translators.is_empty() {
            self.error(
                "goal translator",
                "no goal translator in this build (feature llm) or session".into(),
            );
            return None;
        }
        let scene = self.domain.scene_info();
        let mut translators = std::mem::take(&mut self.translators);
        let (found, failures) = translate_first(&mut translators, text, &scene);
        self.translators = translators;
        for (name, message) in failures {
            self.error(&format!("goal translator ({name})"), message);
        }
        let (name, p) = found?;
        let goals = p
            .conditions
            .iter()
            .filter_map(|c| self.string_form(c))
            .collect();
        self.emit(Event::GoalsTranslated {
            goals,
            rejected: p.rejected,
            translator: name,
        });
        BehaviorTree::new(Node::sequence(p.conditions)).ok()
    }

    /// The planned seed (or the goals themselves without a planner).
    #[cfg(feature = "planner")]
    fn plan(&mut self, goals: &BehaviorTree) -> BehaviorTree {
        use crate::methods::ResolverChain;
        use bt_planner::{Planner, PlannerParams, plan_and_resolve};
        if !self.settings.variant.plans() {
            return goals.clone();
        }
        let d = self.domain.clone();
        let params = match PlannerParams::default().check() {
            Ok(p) => p,
            Err(e) => {
                self.error("planner", e.to_string());
                return goals.clone();
            }
        };
        let defaults = |l: &mut Leaf| d.planned_defaults(l);
        let planner = Planner::new(d.library(), params, &defaults);
        let held = |w: &D::PlanningWorld| d.held(w);
        let goal_texts: Vec<String> = goals
            .root()
            .children()
            .iter()
            .filter_map(|c| self.string_form(c))
            .collect();
        let mut resolvers = std::mem::take(&mut self.resolvers);
        let mut chain = ResolverChain {
            resolvers: &mut resolvers,
            failures: Vec::new(),
        };
        let use_resolver = self.settings.variant.translates() && !chain.resolvers.is_empty();
        let scene = d.scene_info();
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            plan_and_resolve(
                &planner,
                goals,
                &mut || d.planning_world(),
                &held,
                use_resolver.then_some(&mut chain as &mut dyn bt_core::goals::Resolver),
                &scene,
                &goal_texts,
            )
        }));
        let failures = std::mem::take(&mut chain.failures);
        self.resolvers = resolvers;
        for (name, message) in failures {
            self.error(&format!("resolver ({name})"), message);
        }
        match outcome {
            Ok(Ok(r)) => {
                let rounds = r
                    .rounds
                    .iter()
                    .map(|x| (x.action.clone(), x.message.clone(), x.inserted.clone()))
                    .collect();
                self.emit(Event::Planned {
                    tree: export(&r.tree, d.library(), Format::StringForm),
                    rounds,
                });
                r.tree
            }
            Ok(Err(e)) => {
                self.error("planner", e.to_string());
                goals.clone()
            }
            Err(_) => {
                self.error(
                    "planner",
                    "the planner panicked (a custom world?); the goals are the seed".into(),
                );
                goals.clone()
            }
        }
    }

    #[cfg(not(feature = "planner"))]
    fn plan(&mut self, goals: &BehaviorTree) -> BehaviorTree {
        if self.settings.variant.plans() {
            self.error(
                "planner",
                "not in this build (feature planner); the goals are the seed".into(),
            );
        }
        goals.clone()
    }

    /// The optimiser for `seed` under the variant and the structure switch.
    fn optimiser<'s>(
        &self,
        sim: &'s D::Simulator,
        seed: &BehaviorTree,
        goals: BehaviorTree,
        allow: bool,
    ) -> Result<Option<Box<dyn Suggester + 's>>, String> {
        let v = self.settings.variant;
        let d = self.domain.clone();
        let make = move || d.scorer(Some(&goals));
        if allow && v.uses_gp() {
            return self.gp(sim, seed, make, false);
        }
        if v.uses_bo() {
            #[cfg(feature = "bo")]
            {
                let p = bt_bo::BoParams::default()
                    .seed(self.settings.seed)
                    .check()
                    .map_err(|e| e.to_string())?;
                return Ok(Some(Box::new(bt_bo::Bo::new(
                    p,
                    self.domain.library().clone(),
                    sim,
                    make,
                ))));
            }
            #[cfg(not(feature = "bo"))]
            return Err("BO is not in this build (feature bo)".into());
        }
        if v.uses_gp() {
            // NO_BO with structure changes off: GP on the parameters only.
            return self.gp(sim, seed, make, true);
        }
        Ok(None)
    }

    #[allow(unused_variables, reason = "without feature gp nothing is built")]
    fn gp<'s, Sc: Scorer + 's>(
        &self,
        sim: &'s D::Simulator,
        seed: &BehaviorTree,
        make: impl Fn() -> Sc + Sync + 's,
        fixed: bool,
    ) -> Result<Option<Box<dyn Suggester + 's>>, String> {
        #[cfg(feature = "gp")]
        {
            let p = bt_gp::GpParams::study()
                .seed(self.settings.seed)
                .threads(self.settings.threads)
                .fixed_structure(fixed)
                .check()
                .map_err(|e| e.to_string())?;
            let library = self.domain.library().clone();
            let leaves = if fixed {
                Vec::new()
            } else {
                bt_gp::leaves_for(&library, seed)
            };
            #[cfg_attr(
                not(feature = "planner"),
                allow(unused_mut, reason = "set by the planner")
            )]
            let mut gp = bt_gp::Gp::new(p, library, sim, make, leaves);
            #[cfg(feature = "planner")]
            if !fixed && self.settings.variant.plans() {
                let d = self.domain.clone();
                gp = gp.with_planned_subtrees(Box::new(move |leaf: &Leaf| {
                    bt_planner::expansion(d.library(), leaf, &|l: &mut Leaf| d.planned_defaults(l))
                }));
            }
            Ok(Some(Box::new(gp)))
        }
        #[cfg(not(feature = "gp"))]
        Err("GP is not in this build (feature gp)".into())
    }

    pub(crate) fn run(mut self, commands: Receiver<Command>) {
        let domain = self.domain.clone();
        let sim = domain.simulator();
        let mut goals: Option<BehaviorTree> = None;
        let mut allow = self.settings.allow_structure;
        let mut run: Option<Run<'_>> = None;
        let mut current_seed: Option<BehaviorTree> = None;
        loop {
            // Wait for a command when idle; only look when optimising.
            let command = if run.is_some() {
                commands.try_recv().ok()
            } else {
                match commands.recv_timeout(Duration::from_millis(200)) {
                    Ok(c) => Some(c),
                    Err(RecvTimeoutError::Timeout) => continue,
                    Err(RecvTimeoutError::Disconnected) => return,
                }
            };
            let mut restart_from: Option<BehaviorTree> = None;
            match command {
                Some(Command::Shutdown) => return,
                Some(Command::Cancel) => {
                    if let Some(r) = run.take() {
                        self.emit(Event::Finished {
                            reason: "cancelled".into(),
                            evaluations: r.evaluations,
                        });
                    }
                }
                Some(Command::GoalsText(text)) => {
                    if let Some(g) = self.translate(&text) {
                        restart_from = Some(self.plan(&g));
                        goals = Some(g);
                    }
                }
                Some(Command::Goals(g)) => {
                    restart_from = Some(self.plan(&g));
                    goals = Some(g);
                }
                Some(Command::Seed(seed)) => restart_from = Some(seed),
                Some(Command::AllowStructure(a)) => {
                    allow = a;
                    restart_from = self
                        .best
                        .lock()
                        .ok()
                        .and_then(|b| b.clone())
                        .or_else(|| current_seed.clone());
                }
                None => {}
            }
            if let Some(seed) = restart_from {
                current_seed = Some(seed.clone());
                run = self.start_run(
                    sim,
                    &seed,
                    goals.clone().unwrap_or_else(|| seed.clone()),
                    allow,
                );
            }
            if let Some(r) = run.as_mut()
                && !self.step(r)
            {
                run = None;
            }
        }
    }

    fn start_run<'s>(
        &self,
        sim: &'s D::Simulator,
        seed: &BehaviorTree,
        goals: BehaviorTree,
        allow: bool,
    ) -> Option<Run<'s>> {
        let mut optimiser = match self.optimiser(sim, seed, goals, allow) {
            Ok(o) => o,
            Err(e) => {
                self.error("optimiser", e);
                None
            }
        };
        if let Some(o) = optimiser.as_mut()
            && let Err(e) = o.init(seed)
        {
            self.error("optimiser", e.to_string());
            optimiser = None;
        }
        let Some(optimiser) = optimiser else {
            // MANUAL_ONLY, or nothing can run: report the seed itself.
            match sim.episode(seed, &mut self.domain.scorer(None)) {
                Ok(score) => self.improved(seed, &score, 0),
                Err(e) => self.error("simulator", e.to_string()),
            }
            self.emit(Event::Finished {
                reason: "nothing to optimise".into(),
                evaluations: 0,
            });
            return None;
        };
        Some(Run {
            optimiser,
            evaluations: 0,
            started: Instant::now(),
            best_value: f64::NEG_INFINITY,
        })
    }

    /// One step of the run; false once it has finished.
    fn step(&self, r: &mut Run<'_>) -> bool {
        let remaining = self
            .settings
            .evaluations
            .map(|n| n.saturating_sub(r.evaluations));
        let step = catch_unwind(AssertUnwindSafe(|| {
            r.optimiser.limit_evaluations(remaining);
            r.optimiser
                .step()
                .map(|rep| (rep, r.optimiser.best().cloned()))
        }));
        match step {
            Ok(Ok((report, best))) => {
                r.evaluations += report.evaluations;
                if let Some(c) = best.filter(|c| c.score.value > r.best_value) {
                    r.best_value = c.score.value;
                    // Scored against the user's goals; a scorer that does not also report
                    // the truth (bt-score's does) gets one more episode for it.
                    let truth = if c.score.metrics.contains_key("true_score") {
                        Ok(c.score.clone())
                    } else {
                        let mut scorer = self.domain.scorer(None);
                        self.domain.simulator().episode(&c.tree, &mut scorer)
                    };
                    match truth {
                        Ok(t) => self.improved_with(&c.tree, &c.score, &t, r.evaluations),
                        Err(e) => self.error("simulator", e.to_string()),
                    }
                }
                let out_of_evals = self
                    .settings
                    .evaluations
                    .is_some_and(|n| r.evaluations >= n);
                let out_of_time = self
                    .settings
                    .seconds
                    .is_some_and(|s| r.started.elapsed().as_secs_f64() >= s);
                if !(report.finished || out_of_evals || out_of_time) {
                    return true;
                }
                let reason = if report.finished {
                    "finished"
                } else if out_of_evals {
                    "evaluations"
                } else {
                    "wall time"
                };
                self.emit(Event::Finished {
                    reason: reason.into(),
                    evaluations: r.evaluations,
                });
            }
            Ok(Err(e)) => self.error("optimiser", e.to_string()),
            Err(_) => self.error(
                "optimiser",
                "a method panicked (a custom skill?); optimisation stopped, the session goes on"
                    .into(),
            ),
        }
        false
    }

    fn improved(&self, tree: &BehaviorTree, score: &Score, evaluations: u64) {
        self.improved_with(tree, score, score, evaluations);
    }

    /// Reports a better tree: `score` against the user's goals, `truth` against the domain's.
    fn improved_with(&self, tree: &BehaviorTree, score: &Score, truth: &Score, evaluations: u64) {
        if let Ok(mut b) = self.best.lock() {
            *b = Some(tree.clone());
        }
        let t = true_score(truth);
        self.emit(Event::Improved {
            tree: tree.clone(),
            score: score.value,
            true_score: t,
            normalised: self.domain.normalise(t),
            size: tree.size(),
            success: reaches_goals(truth),
            evaluations,
        });
    }
}
