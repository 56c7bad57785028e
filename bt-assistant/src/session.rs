//! The assistant session: a background worker that owns the simulator and the optimiser,
//! driven by commands and reporting events.

use crate::variant::Variant;
use bt_core::goals::{GoalTranslator, Rejected};
use bt_core::prelude::*;
use bt_gp::{Gp, leaves_for};
use bt_llm::{OfflineGoalParser, OfflineResolver};
use bt_planner::{Planner, PlannerParams, expansion, plan_and_resolve};
use bt_score::StudyScore;
use bt_sim::planning::{planned_defaults, scene_info};
use bt_sim::{PlanningWorld, Scene, TaskSimulator};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

/// Session settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Which methods may run (FULL).
    pub variant: Variant,
    /// Seed of every generator (0).
    pub seed: u64,
    /// Threads evaluating trees (2).
    pub threads: usize,
    /// Stop optimising after this many evaluations per seed (unlimited).
    pub evaluations: Option<u64>,
    /// Stop optimising after this long per seed (unlimited).
    pub seconds: Option<f64>,
    /// Allow structure changes: GP; otherwise BO on the parameters (true).
    pub allow_structure: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            variant: Variant::Full,
            seed: 0,
            threads: 2,
            evaluations: None,
            seconds: None,
            allow_structure: true,
        }
    }
}

/// What the session reports.
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    /// Goal text became goal conditions, for the user to check.
    GoalsTranslated {
        /// The conditions, in the string form.
        goals: Vec<String>,
        /// What could not be understood.
        rejected: Vec<Rejected>,
    },
    /// The planner expanded the seed.
    Planned {
        /// The planned tree, in the string form.
        tree: String,
        /// Resolution rounds: (failing action, message, inserted conditions).
        rounds: Vec<(String, String, Vec<String>)>,
    },
    /// A better tree.
    Improved {
        /// The tree.
        tree: BehaviorTree,
        /// Its score against the user's goals.
        score: f64,
        /// Its true score.
        true_score: f64,
        /// Its normalised true score, for the study's tasks.
        normalised: Option<f64>,
        /// Its size.
        size: usize,
        /// Whether it reaches every ground-truth goal.
        success: bool,
        /// Evaluations used for this seed so far.
        evaluations: u64,
    },
    /// A method failed; the session carries on with what works.
    Error {
        /// The method.
        method: String,
        /// What happened.
        message: String,
    },
    /// Optimisation of the current seed stopped.
    Finished {
        /// Why.
        reason: String,
        /// Evaluations used for this seed.
        evaluations: u64,
    },
}

enum Command {
    GoalsText(String),
    Goals(BehaviorTree),
    Seed(BehaviorTree),
    AllowStructure(bool),
    Cancel,
    Shutdown,
}

/// One line of the session log.
fn log_line(log: &Mutex<Vec<String>>, kind: &str, what: serde_json::Value) {
    let t = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64());
    if let Ok(mut l) = log.lock() {
        l.push(serde_json::json!({ "t": t, "kind": kind, "what": what }).to_string());
    }
}

fn event_json(e: &Event, library: &NodeLibrary) -> serde_json::Value {
    match e {
        Event::GoalsTranslated { goals, rejected } => {
            serde_json::json!({"event": "goals_translated", "goals": goals, "rejected": rejected.iter().map(|r| &r.line).collect::<Vec<_>>()})
        }
        Event::Planned { tree, rounds } => {
            serde_json::json!({"event": "planned", "tree": tree, "rounds": rounds.len()})
        }
        Event::Improved {
            tree,
            score,
            true_score,
            normalised,
            size,
            success,
            evaluations,
        } => serde_json::json!({
            "event": "improved", "tree": export(tree, library, Format::StringForm), "score": score, "true_score": true_score,
            "normalised": normalised, "size": size, "success": success, "evaluations": evaluations }),
        Event::Error { method, message } => {
            serde_json::json!({"event": "error", "method": method, "message": message})
        }
        Event::Finished {
            reason,
            evaluations,
        } => serde_json::json!({"event": "finished", "reason": reason, "evaluations": evaluations}),
    }
}

/// An assistant session for one task.
pub struct Session {
    commands: Sender<Command>,
    events: Receiver<Event>,
    worker: Option<JoinHandle<()>>,
    log: Arc<Mutex<Vec<String>>>,
    sim: TaskSimulator,
    best: Arc<Mutex<Option<BehaviorTree>>>,
}

impl std::fmt::Debug for Session {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Session")
            .field("task", &self.sim.scene().name)
            .finish()
    }
}

impl Session {
    /// Starts a session for a shipped task or a scene file; the worker thread waits for goals.
    pub fn start(task: &str, settings: Settings) -> Result<Session, CoreError> {
        let scene = Scene::load(task).map_err(CoreError::from)?;
        let sim = TaskSimulator::new(scene.clone());
        let (ctx, crx) = mpsc::channel();
        let (etx, erx) = mpsc::channel();
        let log = Arc::new(Mutex::new(Vec::new()));
        let best = Arc::new(Mutex::new(None));
        log_line(
            &log,
            "call",
            serde_json::json!({"start": task, "variant": settings.variant.to_string(), "seed": settings.seed}),
        );
        let (wlog, wbest) = (log.clone(), best.clone());
        let worker = std::thread::Builder::new()
            .name("bt-assistant".into())
            .spawn(move || Worker::new(scene, settings, etx, wlog, wbest).run(crx))
            .map_err(|e| CoreError::Edit(format!("cannot start the assistant's thread: {e}")))?;
        Ok(Session {
            commands: ctx,
            events: erx,
            worker: Some(worker),
            log,
            sim,
            best,
        })
    }

    fn send(&self, what: &str, value: serde_json::Value, c: Command) {
        log_line(&self.log, "call", serde_json::json!({ what: value }));
        // A worker that is gone has reported why in its events; nothing to add here.
        let _ = self.commands.send(c);
    }

    /// Goals in words: translated, then planned and optimised.
    pub fn set_goals_text(&self, text: &str) {
        self.send(
            "goals_text",
            text.into(),
            Command::GoalsText(text.to_string()),
        );
    }

    /// Goals as a tree of conditions (a goal Sequence).
    pub fn set_goals(&self, goals: &BehaviorTree) {
        let text = export(goals, self.sim.library(), Format::StringForm);
        self.send("goals", text.into(), Command::Goals(goals.clone()));
    }

    /// A seed from the user's editor, with its locked nodes: the optimiser restarts from it.
    pub fn send_seed(&self, seed: &BehaviorTree) {
        let text = export(seed, self.sim.library(), Format::StringForm);
        let locks: Vec<u32> = seed.locked_nodes().iter().map(|i| i.0).collect();
        self.send(
            "seed",
            serde_json::json!({"tree": text, "locked": locks}),
            Command::Seed(seed.clone()),
        );
    }

    /// Allow (GP) or forbid (BO) structure changes; restarts the optimiser on the best tree.
    pub fn allow_structure_changes(&self, allow: bool) {
        self.send(
            "allow_structure",
            allow.into(),
            Command::AllowStructure(allow),
        );
    }

    /// Stops optimising; the session stays open.
    pub fn cancel(&self) {
        self.send("cancel", serde_json::Value::Null, Command::Cancel);
    }

    /// Runs `tree` in the simulator now (on the caller's thread; takes milliseconds).
    pub fn simulate(&self, tree: &BehaviorTree) -> Result<StudyScore, CoreError> {
        log_line(
            &self.log,
            "call",
            serde_json::json!({"simulate": export(tree, self.sim.library(), Format::StringForm)}),
        );
        let mut scorer = self.sim.scorer(None);
        self.sim.episode(tree, &mut scorer)?;
        scorer
            .last_report()
            .cloned()
            .ok_or_else(|| CoreError::Edit("no score".into()))
    }

    /// The best tree so far ("load the best tree").
    pub fn best(&self) -> Option<BehaviorTree> {
        log_line(&self.log, "call", serde_json::json!({"load_best": true}));
        self.best.lock().ok().and_then(|b| b.clone())
    }

    /// The next event, waiting at most `timeout`.
    pub fn next_event(&self, timeout: Duration) -> Option<Event> {
        self.events.recv_timeout(timeout).ok()
    }

    /// The events that arrived, without waiting.
    pub fn events(&self) -> Vec<Event> {
        self.events.try_iter().collect()
    }

    /// The session log so far, as JSON lines.
    pub fn log_jsonl(&self) -> String {
        self.log
            .lock()
            .map(|l| l.join("\n") + "\n")
            .unwrap_or_default()
    }

    /// The simulator the session uses.
    pub fn simulator(&self) -> &TaskSimulator {
        &self.sim
    }

    /// Ends the session and waits for its thread.
    pub fn close(mut self) {
        self.shutdown();
    }

    fn shutdown(&mut self) {
        let _ = self.commands.send(Command::Shutdown);
        if let Some(w) = self.worker.take() {
            let _ = w.join();
        }
    }
}

impl Drop for Session {
    fn drop(&mut self) {
        self.shutdown();
    }
}

/// The optimiser of the current seed.
enum Optimiser<'s> {
    Gp(Box<Gp<'s, TaskSimulator, Box<dyn Fn() -> bt_score::StudyScorer + Sync + 's>>>),
    Bo(Box<bt_bo::Bo<'s, TaskSimulator, Box<dyn Fn() -> bt_score::StudyScorer + Sync + 's>>>),
}

struct Worker {
    scene: Arc<Scene>,
    settings: Settings,
    events: Sender<Event>,
    log: Arc<Mutex<Vec<String>>>,
    best: Arc<Mutex<Option<BehaviorTree>>>,
    library: NodeLibrary,
}

impl Worker {
    fn new(
        scene: Scene,
        settings: Settings,
        events: Sender<Event>,
        log: Arc<Mutex<Vec<String>>>,
        best: Arc<Mutex<Option<BehaviorTree>>>,
    ) -> Self {
        Worker {
            scene: Arc::new(scene),
            settings,
            events,
            log,
            best,
            library: NodeLibrary::study(),
        }
    }

    fn emit(&self, e: Event) {
        log_line(&self.log, "event", event_json(&e, &self.library));
        let _ = self.events.send(e);
    }

    fn error(&self, method: &str, message: String) {
        self.emit(Event::Error {
            method: method.into(),
            message,
        });
    }

    /// Goal text to a goal Sequence.
    fn translate(&self, text: &str) -> Option<BehaviorTree> {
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
        let p = match OfflineGoalParser.translate(text, &scene_info(&self.scene)) {
            Ok(p) => p,
            Err(e) => {
                self.error("goal translator", e.to_string());
                return None;
            }
        };
        let goals: Vec<String> = p
            .conditions
            .iter()
            .filter_map(|c| BehaviorTree::new(c.clone()).ok())
            .map(|t| export(&t, &self.library, Format::StringForm))
            .collect();
        self.emit(Event::GoalsTranslated {
            goals,
            rejected: p.rejected,
        });
        if p.conditions.is_empty() {
            self.error("goal translator", format!("no goal conditions in {text:?}"));
            return None;
        }
        BehaviorTree::new(Node::sequence(p.conditions)).ok()
    }

    /// The planned seed (or the goals themselves without a planner).
    fn plan(&self, goals: &BehaviorTree) -> BehaviorTree {
        if !self.settings.variant.plans() {
            return goals.clone();
        }
        let defaults = planned_defaults(&self.scene);
        let Ok(params) = PlannerParams::default().check() else {
            return goals.clone();
        };
        let planner = Planner::new(&self.library, params, &defaults);
        let held = |w: &PlanningWorld| w.state.world.held.clone();
        let goal_texts: Vec<String> = goals
            .root()
            .children()
            .iter()
            .filter_map(|c| BehaviorTree::new(c.clone()).ok())
            .map(|t| export(&t, &self.library, Format::StringForm))
            .collect();
        let mut resolver = OfflineResolver;
        let resolver: Option<&mut dyn bt_core::goals::Resolver> =
            if self.settings.variant.translates() {
                Some(&mut resolver)
            } else {
                None
            };
        let scene = self.scene.clone();
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            plan_and_resolve(
                &planner,
                goals,
                &mut || PlanningWorld::new(scene.clone()),
                &held,
                resolver,
                &scene_info(&self.scene),
                &goal_texts,
            )
        }));
        match outcome {
            Ok(Ok(r)) => {
                let rounds = r
                    .rounds
                    .iter()
                    .map(|x| (x.action.clone(), x.message.clone(), x.inserted.clone()))
                    .collect();
                self.emit(Event::Planned {
                    tree: export(&r.tree, &self.library, Format::StringForm),
                    rounds,
                });
                r.tree
            }
            Ok(Err(e)) => {
                self.error("planner", e.to_string());
                goals.clone()
            }
            Err(_) => {
                self.error("planner", "the planner panicked".into());
                goals.clone()
            }
        }
    }

    fn run(self, commands: Receiver<Command>) {
        let sim = TaskSimulator::new((*self.scene).clone());
        let normaliser = sim.normaliser();
        let mut goals: Option<BehaviorTree> = None;
        let mut allow = self.settings.allow_structure;
        let mut optimiser: Option<Optimiser<'_>> = None;
        let mut best_value = f64::NEG_INFINITY;
        let (mut evaluations, mut started) = (0u64, Instant::now());
        let mut current_seed: Option<BehaviorTree> = None;
        loop {
            // Wait for a command when idle; only look when optimising.
            let command = if optimiser.is_some() {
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
                Some(Command::Cancel) if optimiser.is_some() => {
                    optimiser = None;
                    self.emit(Event::Finished {
                        reason: "cancelled".into(),
                        evaluations,
                    });
                }
                Some(Command::Cancel) => {}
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
                evaluations = 0;
                started = Instant::now();
                best_value = f64::NEG_INFINITY;
                let g = goals.clone().unwrap_or_else(|| seed.clone());
                let scorer_sim = sim.clone();
                let make: Box<dyn Fn() -> bt_score::StudyScorer + Sync> =
                    Box::new(move || scorer_sim.scorer(Some(&g)));
                let v = self.settings.variant;
                optimiser = if allow && v.uses_gp() {
                    let params = Gp::params()
                        .seed(self.settings.seed)
                        .threads(self.settings.threads)
                        .check();
                    params.ok().map(|p| {
                        let mut gp = Gp::new(
                            p,
                            self.library.clone(),
                            &sim,
                            make,
                            leaves_for(&self.library, &seed),
                        );
                        if v.plans() {
                            let (lib, defaults) =
                                (self.library.clone(), planned_defaults(&self.scene));
                            gp = gp.with_planned_subtrees(Box::new(move |leaf: &Leaf| {
                                expansion(&lib, leaf, &defaults)
                            }));
                        }
                        Optimiser::Gp(Box::new(gp))
                    })
                } else if v.uses_bo() {
                    bt_bo::params()
                        .seed(self.settings.seed)
                        .check()
                        .ok()
                        .map(|p| {
                            Optimiser::Bo(Box::new(bt_bo::Bo::new(
                                p,
                                self.library.clone(),
                                &sim,
                                make,
                            )))
                        })
                } else if v.uses_gp() {
                    // NO_BO with structure changes off: GP on the parameters only.
                    let params = Gp::params()
                        .seed(self.settings.seed)
                        .threads(self.settings.threads)
                        .fixed_structure(true)
                        .check();
                    params.ok().map(|p| {
                        Optimiser::Gp(Box::new(Gp::new(
                            p,
                            self.library.clone(),
                            &sim,
                            make,
                            Vec::new(),
                        )))
                    })
                } else {
                    None
                };
                let init = match optimiser.as_mut() {
                    Some(Optimiser::Gp(gp)) => gp.init(&seed),
                    Some(Optimiser::Bo(bo)) => bo.init(&seed),
                    None => Ok(()),
                };
                if let Err(e) = init {
                    self.error("optimiser", e.to_string());
                    optimiser = None;
                }
                if optimiser.is_none() {
                    // MANUAL_ONLY, or nothing can run: report the seed itself.
                    self.report_tree(&sim, &seed, normaliser, 0, &mut best_value);
                    self.emit(Event::Finished {
                        reason: "nothing to optimise".into(),
                        evaluations: 0,
                    });
                }
            }
            let Some(opt) = optimiser.as_mut() else {
                continue;
            };
            let step = catch_unwind(AssertUnwindSafe(|| match opt {
                Optimiser::Gp(gp) => gp.step().map(|r| (r, gp.best().cloned())),
                Optimiser::Bo(bo) => bo.step().map(|r| (r, bo.best().cloned())),
            }));
            match step {
                Ok(Ok((report, best))) => {
                    evaluations += report.evaluations;
                    if let Some(c) = best.filter(|c| c.score.value > best_value) {
                        best_value = c.score.value;
                        self.improved(&c, normaliser, evaluations);
                    }
                    let out_of_evals = self.settings.evaluations.is_some_and(|n| evaluations >= n);
                    let out_of_time = self
                        .settings
                        .seconds
                        .is_some_and(|s| started.elapsed().as_secs_f64() >= s);
                    if report.finished || out_of_evals || out_of_time {
                        let reason = if report.finished {
                            "finished"
                        } else if out_of_evals {
                            "evaluations"
                        } else {
                            "wall time"
                        };
                        self.emit(Event::Finished {
                            reason: reason.into(),
                            evaluations,
                        });
                        optimiser = None;
                    }
                }
                Ok(Err(e)) => {
                    self.error("optimiser", e.to_string());
                    optimiser = None;
                }
                Err(_) => {
                    self.error("optimiser", "a method panicked (a custom skill?); optimisation stopped, the session goes on".into());
                    optimiser = None;
                }
            }
        }
    }

    fn report_tree(
        &self,
        sim: &TaskSimulator,
        tree: &BehaviorTree,
        normaliser: Option<bt_score::Normaliser>,
        evaluations: u64,
        best_value: &mut f64,
    ) {
        match sim.episode(tree, &mut sim.scorer(None)) {
            Ok(score) => {
                *best_value = score.value;
                self.improved(
                    &Candidate {
                        tree: tree.clone(),
                        score,
                    },
                    normaliser,
                    evaluations,
                );
            }
            Err(e) => self.error("simulator", e.to_string()),
        }
    }

    fn improved(&self, c: &Candidate, normaliser: Option<bt_score::Normaliser>, evaluations: u64) {
        let true_score = c
            .score
            .metrics
            .get("true_score")
            .copied()
            .unwrap_or(f64::NAN);
        let goals = c
            .score
            .goals
            .iter()
            .filter(|g| g.goal.starts_with("true: "))
            .collect::<Vec<_>>();
        if let Ok(mut b) = self.best.lock() {
            *b = Some(c.tree.clone());
        }
        self.emit(Event::Improved {
            tree: c.tree.clone(),
            score: c.score.value,
            true_score,
            normalised: normaliser.and_then(|n| n.normalise(true_score)),
            size: c.tree.size(),
            success: !goals.is_empty() && goals.iter().all(|g| g.holds),
            evaluations,
        });
    }
}
