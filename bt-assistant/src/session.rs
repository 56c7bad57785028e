//! The assistant session an editor holds: commands go to a background worker, events come
//! back; every call and event goes to the session log, when there is one.

use crate::config::{Config, Settings};
use crate::domain::Domain;
use crate::events::{Event, RunId};
use crate::log::{LogEntry, SessionLog};
use crate::methods::{NamedResolver, NamedTranslator, translate_first};
use crate::optimisers::{MethodParams, OptimiserContext, Registered, Role};
use crate::worker::{Command, Worker};
use bt_core::goals::{GoalTranslator, Rejected, Resolver};
use bt_core::prelude::*;
use std::io::Write;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{self, Receiver, Sender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

/// The longest goal text or feedback a session reads, in bytes (64 KiB): a sentence is
/// never near it, and the offline parser reads this much in well under a second.
pub const MAX_TEXT: usize = 64 * 1024;

fn within_text_limit(text: &str) -> Result<(), String> {
    if text.len() > MAX_TEXT {
        return Err(format!(
            "a text of {} bytes is over the limit of {MAX_TEXT}; say the goals in fewer words",
            text.len()
        ));
    }
    Ok(())
}

/// State the caller's thread and the worker share.
pub(crate) struct Shared {
    /// The best tree of the session, against the current goals.
    pub(crate) best: Mutex<Option<Candidate>>,
}

/// Sends events to the caller and the log; a log that fails is reported once.
#[derive(Clone)]
pub(crate) struct Emitter {
    tx: Sender<Event>,
    log: Arc<SessionLog>,
    log_failed: Arc<AtomicBool>,
}

impl Emitter {
    pub(crate) fn emit(&self, e: Event) {
        let logged = self.log.write(LogEntry::Event(Box::new(e.clone())));
        // A caller that dropped its receiver has closed the session; nothing to tell.
        let _ = self.tx.send(e);
        self.log_result(logged);
    }

    fn log_result(&self, r: Result<(), String>) {
        if let Err(message) = r
            && !self.log_failed.swap(true, Ordering::SeqCst)
        {
            let _ = self.tx.send(Event::Error {
                run: None,
                source: "session log".into(),
                message: format!("{message}; later lines are lost"),
            });
        }
    }
}

/// What [`Session::feedback`] did.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Feedback {
    /// The run re-planning or re-optimising with the change.
    pub run: RunId,
    /// What was understood.
    pub request: crate::feedback::Request,
    /// What changed, in words.
    pub changes: Vec<String>,
}

pub use crate::completion::Completion;

/// What [`Session::set_goals_text`] understood.
#[derive(Debug, Clone, PartialEq)]
pub struct Translation {
    /// The run planning and optimising the goals.
    pub run: RunId,
    /// Which translator understood the text.
    pub translator: String,
    /// The goal conditions, each in the string form.
    pub goals: Vec<String>,
    /// Lines of the answer that were refused, with the reasons.
    pub rejected: Vec<Rejected>,
    /// Parts of the text not understood, with the reasons: words to rephrase.
    pub unparsed: Vec<Rejected>,
}

/// Sets up a session: settings and method parameters, goal translators, resolvers, your
/// own optimisers and a log, then [`SessionBuilder::start`].
///
/// Translators and resolvers are tried in the order added, each failure an
/// [`Event::Error`]; with feature `llm` the offline ones come last as the fallback.
pub struct SessionBuilder<D: Domain> {
    domain: D,
    config: Config,
    translators: Vec<NamedTranslator>,
    resolvers: Vec<NamedResolver>,
    optimisers: Vec<Registered>,
    log: Option<Box<dyn Write + Send>>,
    startup_errors: Vec<(String, String)>,
    /// A language model's helpers: the worker's (trees for GP) and the caller's (complete,
    /// feedback).
    helpers: Option<(Helper, Helper)>,
    checkpoint: Option<(std::path::PathBuf, Duration)>,
}

type Helper = Box<dyn crate::methods::ModelHelper>;

impl<D: Domain> SessionBuilder<D> {
    /// Writes the running run's state to `path` after a step at most every `every`
    /// (issue 15; [`crate::Checkpoint`]): a new temporary file renamed over the last, so
    /// a kill leaves a whole checkpoint for [`Session::resume`].
    pub fn checkpoint_to(mut self, path: &std::path::Path, every: Duration) -> Self {
        self.checkpoint = Some((path.to_path_buf(), every));
        self
    }

    /// The settings (default: [`Settings::default`]).
    pub fn settings(mut self, settings: Settings) -> Self {
        self.config.settings = settings;
        self
    }

    /// Settings and every method's parameters at once (e.g. from [`Config::load`]).
    pub fn config(mut self, config: Config) -> Self {
        self.config = config;
        self
    }

    /// The planner's parameters (default: [`bt_planner::PlannerParams::default`]).
    #[cfg(feature = "planner")]
    pub fn planner(mut self, params: bt_planner::PlannerParams) -> Self {
        self.config.planner = params;
        self
    }

    /// GP's parameters (default: the study's); `seed` and `threads` come from the settings.
    #[cfg(feature = "gp")]
    pub fn gp(mut self, params: bt_gp::GpParams) -> Self {
        self.config.gp = params;
        self
    }

    /// BO's parameters (default: ours; the study's is [`bt_bo::BoParams::study`]); `seed`
    /// comes from the settings.
    #[cfg(feature = "bo")]
    pub fn bo(mut self, params: bt_bo::BoParams) -> Self {
        self.config.bo = params;
        self.config.bo_preset = crate::config::BoPreset::Ours;
        self
    }

    /// Adds a goal translator, tried before the offline parser.
    pub fn translator(mut self, name: &str, t: Box<dyn GoalTranslator + Send>) -> Self {
        self.translators.push((name.into(), t));
        self
    }

    /// Adds a resolver, tried before the offline resolver.
    pub fn resolver(mut self, name: &str, r: Box<dyn Resolver + Send>) -> Self {
        self.resolvers.push((name.into(), r));
        self
    }

    /// Runs your own optimiser in `role` in place of GP (structure) or BO (parameters), with
    /// the same events (method `name`), locks, budget and cancellation. `factory` builds it
    /// from an [`OptimiserContext`] for each run (for the parameter role, once per goals).
    /// The first registered for a role wins. See the `custom_optimiser` example.
    pub fn optimiser<F>(mut self, name: &str, role: Role, factory: F) -> Self
    where
        F: for<'a> Fn(OptimiserContext<'a>) -> Result<Box<dyn Suggester + 'a>, CoreError>
            + Send
            + 'static,
    {
        self.optimisers.push(Registered {
            name: name.into(),
            role,
            factory: Box::new(factory),
        });
        self
    }

    /// Writes the session log (JSON lines, [`crate::LogLine`]) to `writer`, flushed per line.
    pub fn log_to(mut self, writer: Box<dyn Write + Send>) -> Self {
        self.log = Some(writer);
        self
    }

    /// Writes the session log to a new file at `path`.
    pub fn log_file(self, path: &std::path::Path) -> Result<Self, CoreError> {
        let file = std::fs::File::create(path).map_err(|e| CoreError::Io {
            path: path.display().to_string(),
            source: e.into(),
        })?;
        Ok(self.log_to(Box::new(std::io::BufWriter::new(file))))
    }

    /// With `model`: translates goals, resolves failed plans, writes a whole tree for GP's
    /// population, proposes completions and reads feedback (the offline methods stay as the
    /// fallback of each).
    #[cfg(feature = "llm")]
    pub fn language_model<M: bt_llm::LanguageModel + Send + 'static>(self, model: M) -> Self {
        use crate::methods::{LlmHelper, SharedModel};
        let shared = Arc::new(Mutex::new(model));
        let library = self.domain.library().clone();
        let translator =
            bt_llm::LlmGoalTranslator::new(SharedModel(shared.clone()), library.clone());
        let resolver = bt_llm::LlmResolver::new(SharedModel(shared.clone()), library.clone());
        let mut b = self
            .translator("llm", Box::new(translator))
            .resolver("llm", Box::new(resolver));
        b.helpers = Some((
            Box::new(LlmHelper::new(&shared, library.clone())),
            Box::new(LlmHelper::new(&shared, library)),
        ));
        b
    }

    /// Uses the OpenAI-compatible server named by `BETR_LLM_BASE_URL` and `BETR_LLM_MODEL`
    /// (key from `OPENAI_API_KEY`) when both are set; otherwise changes nothing. A bad
    /// configuration is reported as the session's first error event.
    #[cfg(feature = "http")]
    pub fn language_model_from_env(mut self) -> Self {
        let Some(config) = bt_llm::OpenAiConfig::from_env() else {
            return self;
        };
        match bt_llm::OpenAiClient::new(config) {
            Ok(client) => self.language_model(client),
            Err(e) => {
                self.startup_errors.push(("llm".into(), e.to_string()));
                self
            }
        }
    }

    /// Checks every parameter and starts the worker thread; it waits for goals or a tree.
    #[cfg_attr(
        not(feature = "llm"),
        allow(unused_mut, reason = "offline methods need llm")
    )]
    pub fn start(mut self) -> Result<Session<D>, CoreError> {
        let params = MethodParams::check(&self.config)?;
        let s = &self.config.settings;
        if s.threads == 0 {
            return Err(ParamError::new("session", "threads", 0, "must be at least 1").into());
        }
        // The offline methods answer last, after everything added.
        #[cfg(feature = "llm")]
        {
            self.translators
                .push(("offline".into(), Box::new(bt_llm::OfflineGoalParser)));
            self.resolvers
                .push(("offline".into(), Box::new(bt_llm::OfflineResolver)));
        }
        let domain = Arc::new(self.domain);
        let (ctx, crx) = mpsc::channel();
        let (etx, erx) = mpsc::channel();
        let log = Arc::new(SessionLog::new(self.log));
        let emitter = Emitter {
            tx: etx,
            log: log.clone(),
            log_failed: Arc::new(AtomicBool::new(false)),
        };
        let shared = Arc::new(Shared {
            best: Mutex::new(None),
        });
        emitter.log_result(log.call(
            "start",
            serde_json::json!({
                "domain": domain.name(),
                "config": &self.config,
                "translators": self.translators.iter().map(|(n, _)| n).collect::<Vec<_>>(),
                "resolvers": self.resolvers.iter().map(|(n, _)| n).collect::<Vec<_>>(),
                "optimisers": self.optimisers.iter().map(|r| &r.name).collect::<Vec<_>>(),
            }),
        ));
        for (method, message) in self.startup_errors {
            emitter.emit(Event::Error {
                run: None,
                source: method,
                message,
            });
        }
        let (worker_helper, helper) = match self.helpers {
            Some((w, h)) => (Some(w), Some(h)),
            None => (None, None),
        };
        let worker = Worker {
            domain: domain.clone(),
            variant: s.variant,
            seed: s.seed,
            threads: s.threads,
            budget: s.budget,
            allow: s.allow_structure,
            params,
            emitter: emitter.clone(),
            shared: shared.clone(),
            resolvers: Mutex::new(self.resolvers),
            optimisers: self.optimisers,
            skills: None,
            writer: Mutex::new(worker_helper),
            checkpoint: self.checkpoint,
            config: self.config.clone(),
        };
        let handle = std::thread::Builder::new()
            .name("bt-assistant".into())
            .spawn(move || worker.run(crx))
            .map_err(|e| CoreError::Thread {
                what: "the assistant's worker",
                message: e.to_string(),
            })?;
        Ok(Session {
            commands: ctx,
            events: erx,
            worker: Some(handle),
            domain,
            shared,
            emitter,
            log,
            translators: Mutex::new(self.translators),
            next_run: AtomicU64::new(1),
            config: self.config,
            goals: Mutex::new(None),
            skills: Mutex::new(None),
            helper: Mutex::new(helper),
        })
    }
}

/// Stops a session's running run from another thread ([`Session::cancel_handle`]); does
/// nothing once the session is closed. The call is not logged: log it with
/// [`Session::cancel`] when the session is free again, as the protocol's transports do.
#[derive(Debug, Clone)]
pub struct CancelHandle(Sender<Command>);

impl CancelHandle {
    /// Stops the running run (its Finished says `cancelled`).
    pub fn cancel(&self) {
        // A worker that is gone has nothing running.
        let _ = self.0.send(Command::Cancel);
    }
}

/// An assistant session for one robot and world ([`Domain`]).
pub struct Session<D: Domain> {
    commands: Sender<Command>,
    events: Receiver<Event>,
    worker: Option<JoinHandle<()>>,
    domain: Arc<D>,
    shared: Arc<Shared>,
    emitter: Emitter,
    log: Arc<SessionLog>,
    translators: Mutex<Vec<NamedTranslator>>,
    next_run: AtomicU64,
    config: Config,
    /// The goals last set, for the preview.
    goals: Mutex<Option<BehaviorTree>>,
    /// The enabled skills, when the user restricted them.
    skills: Mutex<Option<NodeLibrary>>,
    /// The language model's completions and feedback reading, when one is configured.
    helper: Mutex<Option<Helper>>,
}

impl<D: Domain> std::fmt::Debug for Session<D> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Session")
            .field("domain", &self.domain.name())
            .finish()
    }
}

#[cfg(feature = "study-tasks")]
impl Session<crate::StudyTask> {
    /// Starts a session for a shipped task or a scene file, with the language model from
    /// the environment when one is configured (feature `http`), else the offline methods.
    pub fn start(task: &str, settings: Settings) -> Result<Self, CoreError> {
        Self::start_with(
            task,
            Config {
                settings,
                ..Config::default()
            },
        )
    }

    /// As [`Session::start`], with every method's parameters.
    pub fn start_with(task: &str, config: Config) -> Result<Self, CoreError> {
        let builder = Session::builder(crate::StudyTask::load(task)?).config(config);
        #[cfg(feature = "http")]
        let builder = builder.language_model_from_env();
        builder.start()
    }
}

impl<D: Domain> Session<D> {
    /// A builder for a session on `domain`.
    pub fn builder(domain: D) -> SessionBuilder<D> {
        SessionBuilder {
            domain,
            config: Config::default(),
            translators: Vec::new(),
            resolvers: Vec::new(),
            optimisers: Vec::new(),
            log: None,
            startup_errors: Vec::new(),
            helpers: None,
            checkpoint: None,
        }
    }

    /// A session on `domain` with `settings` and the default methods.
    pub fn with_domain(domain: D, settings: Settings) -> Result<Self, CoreError> {
        Session::builder(domain).settings(settings).start()
    }

    fn call(&self, name: &str, args: serde_json::Value) {
        self.emitter.log_result(self.log.call(name, args));
    }

    fn command(&self, c: Command) {
        // A worker that is gone has reported why in its events; nothing to add here.
        let _ = self.commands.send(c);
    }

    fn new_run(&self) -> RunId {
        RunId(self.next_run.fetch_add(1, Ordering::SeqCst))
    }

    fn checked(&self, tree: &BehaviorTree) -> Result<(), CoreError> {
        bt_core::validate::validate(tree, self.domain.library())
    }

    /// Refuses goals that only a disabled skill achieves, naming the skill.
    fn achievable(&self, tree: &BehaviorTree) -> Result<(), CoreError> {
        let Some(skills) = self.skills.lock().ok().and_then(|s| s.clone()) else {
            return Ok(());
        };
        let full = self.domain.library();
        for id in bt_core::param_vector::goal_conditions(tree) {
            let Some(leaf) = tree.find(id).and_then(Node::as_leaf) else {
                continue;
            };
            let needed = full.achievers(&leaf.behavior);
            if !needed.is_empty() && skills.achievers(&leaf.behavior).is_empty() {
                let names: Vec<&str> = needed.iter().map(|b| b.name.as_str()).collect();
                return Err(CoreError::Method {
                    method: "skills",
                    message: format!(
                        "goal {} needs {}, which is not enabled",
                        bt_core::format::string::leaf_to_string(leaf, full),
                        names.join(" or ")
                    ),
                });
            }
        }
        Ok(())
    }

    /// Skills for the AI: the planner plans with only these behaviours and GP adds only
    /// these; goals that need another are refused, naming it. Returns the enabled set, in
    /// library order.
    pub fn set_skills<S: AsRef<str>>(&self, enabled: &[S]) -> Result<Vec<String>, CoreError> {
        let names: Vec<&str> = enabled.iter().map(AsRef::as_ref).collect();
        self.call("skills", serde_json::json!(names));
        let library = self.domain.library().subset(&names)?;
        let set = library.behaviors().iter().map(|b| b.name.clone()).collect();
        if let Ok(mut s) = self.skills.lock() {
            *s = Some(library.clone());
        }
        for (_, t) in self
            .translators
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .iter_mut()
        {
            t.restrict_to(&library);
        }
        if let Some(h) = self
            .helper
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .as_mut()
        {
            h.restrict_to(&library);
        }
        self.command(Command::Skills(library));
        Ok(set)
    }

    /// Goals in words: translated now (on the caller's thread), then planned and optimised
    /// in a new run. Errors when no translator understands the text or its goals need
    /// what the domain's library lacks; the message says why for each translator. A text
    /// over [`MAX_TEXT`] bytes is refused.
    pub fn set_goals_text(&self, text: &str) -> Result<Translation, CoreError> {
        let refuse = |message: String| CoreError::Method {
            method: "goal translator",
            message,
        };
        within_text_limit(text).map_err(refuse)?;
        self.call("goals_text", text.into());
        let variant = self.config.settings.variant;
        if !variant.translates() {
            return Err(refuse(format!(
                "variant {variant} takes goals as conditions, not text"
            )));
        }
        let mut translators = self.translators.lock().unwrap_or_else(|p| p.into_inner());
        if translators.is_empty() {
            return Err(refuse(
                "no goal translator in this build (feature llm) or session".into(),
            ));
        }
        let scene = self.domain.scene_info();
        let (found, failures) = translate_first(
            &mut translators,
            text,
            &scene,
            self.domain.library(),
            self.domain.name(),
        );
        drop(translators);
        let Some((translator, p)) = found else {
            let why: Vec<String> = failures
                .iter()
                .map(|(name, message)| format!("{name}: {message}"))
                .collect();
            return Err(refuse(format!(
                "no goals understood in {:?} ({})",
                bt_core::text::clip(text),
                why.join("; ")
            )));
        };
        let run = self.new_run();
        for (name, message) in failures {
            self.emitter.emit(Event::Error {
                run: Some(run),
                source: format!("goal translator ({name})"),
                message,
            });
        }
        let library = self.domain.library();
        let goals: Vec<String> = p
            .conditions
            .iter()
            .filter_map(|c| BehaviorTree::new(c.clone()).ok())
            .map(|t| export(&t, library, Format::StringForm))
            .collect();
        let tree = BehaviorTree::new(Node::sequence(p.conditions))?;
        self.achievable(&tree)?;
        self.remember_goals(&tree);
        self.emitter.emit(Event::GoalsTranslated {
            run,
            translator: translator.clone(),
            goals: goals.clone(),
            rejected: p.rejected.clone(),
            unparsed: p.unparsed.clone(),
        });
        self.command(Command::Goals { run, goals: tree });
        Ok(Translation {
            run,
            translator,
            goals,
            rejected: p.rejected,
            unparsed: p.unparsed,
        })
    }

    /// Goals as a tree of conditions (a goal Sequence), checked against the domain's
    /// library: a new run plans and optimises them, and the session's best starts afresh.
    pub fn set_goals(&self, goals: &BehaviorTree) -> Result<RunId, CoreError> {
        self.call("goals", tree_json(goals));
        self.checked(goals)?;
        self.achievable(goals)?;
        self.remember_goals(goals);
        let run = self.new_run();
        self.command(Command::Goals {
            run,
            goals: goals.clone(),
        });
        Ok(run)
    }

    /// Continues the run of `checkpoint` (written by a session on the same domain with
    /// [`SessionBuilder::checkpoint_to`]): its goals, its optimiser's state, its counts (the
    /// budget counts the whole run, so the evaluations go on from the checkpoint's) and its
    /// best tree, simulated again, as the session's best. The run's events follow as for
    /// any run. Start the session with the checkpoint's `config`.
    pub fn resume(&self, checkpoint: &crate::Checkpoint) -> Result<RunId, CoreError> {
        let origin = Origin::Text("checkpoint".into());
        if checkpoint.domain != self.domain.name() {
            return Err(CoreError::Parse {
                origin,
                message: format!(
                    "the checkpoint is of domain {:?}, this session's is {:?}",
                    checkpoint.domain,
                    self.domain.name()
                ),
            });
        }
        self.call(
            "resume",
            serde_json::json!({"evaluations": checkpoint.run.evaluations, "method": checkpoint.run.method}),
        );
        self.checked(&checkpoint.run.seed)?;
        if let Some(g) = &checkpoint.goals {
            self.checked(g)?;
            self.remember_goals(g);
        }
        let run = self.new_run();
        self.command(Command::Resume {
            run,
            checkpoint: Box::new(checkpoint.clone()),
        });
        Ok(run)
    }

    /// The study's Send: the editor's tree, with its locked nodes, checked against the
    /// domain's library. A new run plans and resolves it (structure changes on, as the
    /// variant allows), evaluates it as it is, then optimises it; a running run ends as
    /// superseded.
    pub fn send(&self, tree: &BehaviorTree) -> Result<RunId, CoreError> {
        self.call("send", tree_json(tree));
        self.checked(tree)?;
        self.achievable(tree)?;
        let run = self.new_run();
        self.command(Command::Send {
            run,
            tree: tree.clone(),
        });
        Ok(run)
    }

    /// Allow (planner + GP) or forbid (BO on the current structure) structure changes; a
    /// new run restarts from the session's best tree.
    pub fn allow_structure_changes(&self, allow: bool) -> RunId {
        self.call("allow_structure", allow.into());
        let run = self.new_run();
        self.command(Command::AllowStructure { run, allow });
        run
    }

    /// Stops the running run (its Finished says `cancelled`); the session stays open.
    pub fn cancel(&self) {
        self.call("cancel", serde_json::Value::Null);
        self.command(Command::Cancel);
    }

    /// Whether a language model takes part (a translator named `llm`, as
    /// [`SessionBuilder::language_model`] adds): what an editor shows its user.
    pub fn has_language_model(&self) -> bool {
        self.translators
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .iter()
            .any(|(name, _)| name == "llm")
    }

    /// A handle that stops the running run from any thread, while this session is busy
    /// with another call (a long goal text, a simulation): what a transport uses to answer
    /// `cancel` at once.
    pub fn cancel_handle(&self) -> CancelHandle {
        CancelHandle(self.commands.clone())
    }

    /// Runs `tree` in the simulator now, on the caller's thread, scored against the
    /// domain's own goals.
    pub fn simulate(&self, tree: &BehaviorTree) -> Result<Score, CoreError> {
        self.call("simulate", tree_json(tree));
        self.checked(tree)?;
        self.domain
            .simulator()
            .episode(tree, &mut self.domain.scorer(None))
    }

    /// The best tree of the session and its score against the user's goals ("load the best
    /// tree"): the best of every run and seed since the goals were set.
    pub fn best(&self) -> Option<Candidate> {
        self.call("best", serde_json::Value::Null);
        self.shared.best.lock().ok().and_then(|b| b.clone())
    }

    fn remember_goals(&self, goals: &BehaviorTree) {
        if let Ok(mut g) = self.goals.lock() {
            *g = Some(goals.clone());
        }
    }

    /// Runs `tree` and records every `every`-th tick (and the last): node statuses by id,
    /// the running action, failures, held object, base and object poses, and the picture
    /// of the last frame where the domain draws one.
    pub fn replay(&self, tree: &BehaviorTree, every: u64) -> Result<crate::Replay, CoreError> {
        self.call(
            "replay",
            serde_json::json!({"tree": tree_json(tree), "every": every}),
        );
        self.checked(tree)?;
        crate::watch::replay(&*self.domain, tree, every)
    }

    /// The scene after `tick` ticks of `tree`, as an SVG picture; an error when the domain
    /// draws none.
    pub fn picture(&self, tree: &BehaviorTree, tick: u64) -> Result<String, CoreError> {
        self.call(
            "picture",
            serde_json::json!({"tree": tree_json(tree), "tick": tick}),
        );
        self.checked(tree)?;
        self.domain
            .picture(tree, tick)?
            .ok_or_else(|| CoreError::Method {
                method: "picture",
                message: format!("domain {:?} draws no pictures", self.domain.name()),
            })
    }

    /// The goal state of the goals last set, with a picture where the domain draws one, or
    /// why the goals cannot all hold.
    pub fn preview(&self) -> Result<crate::GoalPreview, CoreError> {
        self.call("preview", serde_json::Value::Null);
        let goals = self.goals.lock().ok().and_then(|g| g.clone());
        let refuse = |message: String| CoreError::Method {
            method: "preview",
            message,
        };
        let goals = goals.ok_or_else(|| refuse("no goals yet: set goals first".into()))?;
        self.domain.preview(&goals)?.ok_or_else(|| {
            refuse(format!(
                "domain {:?} has no goal preview",
                self.domain.name()
            ))
        })
    }

    /// The planner's plan of `tree` in the domain's planning world, with the enabled skills
    /// and the session's planner parameters; a failure is an error of `method`.
    #[cfg(feature = "planner")]
    fn plan_here(
        &self,
        tree: &BehaviorTree,
        method: &'static str,
    ) -> Result<bt_planner::Plan, CoreError> {
        let d = &self.domain;
        let skills = self.skills.lock().ok().and_then(|s| s.clone());
        let library = skills.as_ref().unwrap_or(d.library());
        let defaults = |l: &mut Leaf| d.planned_defaults(l);
        let params = self.config.planner.clone().check()?;
        bt_planner::Planner::new(library, params, &defaults)
            .plan(tree, &mut || d.planning_world())
            .map_err(|e| CoreError::Method {
                method,
                message: e.to_string(),
            })
    }

    /// Plan in place: the planner expands condition `node` of `tree` into the subtree that
    /// achieves it from the start of the episode (as when a condition is dropped into an
    /// editor); the rest of the tree stays as it is.
    #[cfg(feature = "planner")]
    pub fn expand(&self, tree: &BehaviorTree, node: NodeId) -> Result<BehaviorTree, CoreError> {
        self.call(
            "expand",
            serde_json::json!({"tree": tree_json(tree), "node": node}),
        );
        self.checked(tree)?;
        let refuse = |message: String| CoreError::Method {
            method: "expand",
            message,
        };
        let leaf = match tree.find(node).map(|n| (n, n.as_leaf())) {
            None => return Err(refuse(format!("no node {node} in the tree"))),
            Some((_, Some(l))) if l.kind == LeafKind::Condition => l.clone(),
            Some((n, _)) => {
                return Err(refuse(format!(
                    "node {node} ({}) is not a condition",
                    n.label()
                )));
            }
        };
        if tree.is_protected(node) {
            return Err(refuse(format!(
                "node {node} is locked or inside a locked node"
            )));
        }
        let parent = tree.parent_of(node).and_then(|(p, _)| tree.find(p));
        if parent.is_some_and(|p| matches!(p.kind(), NodeKind::Decorator(_))) {
            return Err(refuse(format!(
                "node {node} sits under a decorator (a negated goal?); the planner achieves \
                 conditions as they are"
            )));
        }
        let d = &self.domain;
        let alone = BehaviorTree::new(Node::sequence(vec![Node::leaf(leaf.clone())]))?;
        let plan = self.plan_here(&alone, "expand")?;
        let root = plan.tree.root();
        let sub = match root.children() {
            [only] => only.clone(),
            _ => root.clone(),
        };
        if sub.as_leaf() == Some(&leaf) {
            let text = bt_core::format::string::leaf_to_string(&leaf, d.library());
            return Err(refuse(if plan.status == Some(Status::Success) {
                format!("{text} holds at the start already; nothing to expand")
            } else {
                format!("the planner has no action that achieves {text}")
            }));
        }
        let mut out = tree.clone();
        out.replace(node, sub)?;
        Ok(out)
    }

    /// The goals last set, each in the string form (empty before any).
    fn goal_texts(&self) -> Vec<String> {
        let goals = self.goals.lock().ok().and_then(|g| g.clone());
        let library = self.domain.library();
        goals
            .map(|g| bt_core::param_vector::goal_texts(&g, library))
            .unwrap_or_default()
    }

    /// Auto-complete: additions to the user's tree, proposed without simulation. Each keeps
    /// every leaf of the user's tree in order and its locked nodes unchanged (locked again),
    /// adds only enabled skills and is valid in the library. The language model proposes
    /// first when one is configured (a refused proposal or a failing model is an error
    /// event); then, offline, the planner expands the conditions that fail when the tree is
    /// ticked in the planning world. An empty list when nothing is missing.
    pub fn complete(&self, tree: &BehaviorTree) -> Result<Vec<Completion>, CoreError> {
        self.call("complete", tree_json(tree));
        self.checked(tree)?;
        let d = &self.domain;
        let library = d.library();
        let skills = self.skills.lock().ok().and_then(|s| s.clone());
        let mut out = Vec::new();
        let mut helper = self.helper.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(h) = helper.as_mut() {
            let text = export(tree, library, Format::StringForm);
            let error = |message: String| {
                self.emitter.emit(Event::Error {
                    run: None,
                    source: "complete (llm)".into(),
                    message,
                });
            };
            match h.complete(&text, &self.goal_texts(), &d.scene_info()) {
                Ok((trees, refused)) => {
                    refused.into_iter().for_each(&error);
                    for t in trees {
                        match crate::completion::as_addition(tree, t, library, skills.as_ref()) {
                            Ok((t, added)) => out.push(Completion {
                                text: export(&t, library, Format::StringForm),
                                tree: t,
                                method: "llm".into(),
                                expanded: added,
                            }),
                            Err(why) => error(format!("a proposal refused: {why}")),
                        }
                    }
                }
                Err(e) => error(e.to_string()),
            }
        }
        drop(helper);
        #[cfg(feature = "planner")]
        match self.planned_completion(tree) {
            Ok(c) => out.extend(c),
            Err(e) if out.is_empty() => return Err(e),
            Err(e) => self.emitter.emit(Event::Error {
                run: None,
                source: "complete (planner)".into(),
                message: e.to_string(),
            }),
        }
        Ok(out)
    }

    /// The planner's expansion of the conditions of `tree` that fail in the planning world,
    /// with the enabled skills, keeping locked nodes.
    #[cfg(feature = "planner")]
    fn planned_completion(&self, tree: &BehaviorTree) -> Result<Option<Completion>, CoreError> {
        let library = self.domain.library();
        let plan = self.plan_here(tree, "complete")?;
        if plan.expanded.is_empty() || !bt_core::grammar::locks_kept(&plan.tree, tree) {
            return Ok(None);
        }
        bt_core::validate::validate(&plan.tree, library)?;
        Ok(Some(Completion {
            text: export(&plan.tree, library, Format::StringForm),
            tree: plan.tree,
            method: "planner".into(),
            expanded: plan.expanded,
        }))
    }

    /// Feedback while editing: "move the red cube first" reorders the goals, "a bit further
    /// left" nudges one, and both re-plan them; "don't touch the glass" and "keep the
    /// knife's angle" lock nodes of the best tree and send it. The language model reads the
    /// sentence when one is configured (a failure is an error event), the offline rules
    /// ([`crate::feedback::parse`]) otherwise. Says back what changed (also as
    /// [`Event::FeedbackApplied`]).
    pub fn feedback(&self, text: &str) -> Result<Feedback, CoreError> {
        use crate::feedback::{Request, first, locked, nudged, parse};
        let refuse = |message: String| CoreError::Method {
            method: "feedback",
            message,
        };
        within_text_limit(text).map_err(refuse)?;
        self.call("feedback", text.into());
        let scene = self.domain.scene_info();
        let read = {
            let mut helper = self.helper.lock().unwrap_or_else(|p| p.into_inner());
            helper
                .as_mut()
                .map(|h| h.feedback(text, &self.goal_texts(), &scene))
        };
        let request = match read {
            Some(Ok(r)) => r,
            Some(Err(e)) => {
                self.emitter.emit(Event::Error {
                    run: None,
                    source: "feedback (llm)".into(),
                    message: e.to_string(),
                });
                parse(text, &scene).map_err(|why| refuse(format!("{why} (the model: {e})")))?
            }
            None => parse(text, &scene).map_err(refuse)?,
        };
        let library = self.domain.library();
        let goals = || {
            self.goals
                .lock()
                .ok()
                .and_then(|g| g.clone())
                .ok_or_else(|| refuse("no goals yet: set goals first".into()))
        };
        let words = |t: &BehaviorTree| export(t, library, Format::StringForm);
        let (tree, changes, replan) = match &request {
            Request::First { object } => {
                let g = first(&goals()?, object)
                    .ok_or_else(|| refuse(format!("no goal concerns {object:?}")))?;
                let order = words(&g);
                (g, vec![format!("goal order: {order}")], true)
            }
            Request::Nudge { object, offset } => {
                let g = nudged(&goals()?, object, *offset, library)
                    .ok_or_else(|| refuse(format!("no \"at pos\" goal places {object:?}")))?;
                let [dx, dy] = offset;
                (
                    g.clone(),
                    vec![format!(
                        "goal of {object:?} moved by ({dx:.2}, {dy:.2}): {}",
                        words(&g)
                    )],
                    true,
                )
            }
            Request::Keep { object } | Request::KeepAngle { object } => {
                let best = self
                    .shared
                    .best
                    .lock()
                    .ok()
                    .and_then(|b| b.as_ref().map(|c| c.tree.clone()))
                    .ok_or_else(|| refuse("no tree yet to lock nodes in".into()))?;
                let angle = matches!(request, Request::KeepAngle { .. });
                let (t, ids) = locked(&best, object, angle);
                if ids.is_empty() {
                    return Err(refuse(format!(
                        "no node of the best tree concerns {object:?}"
                    )));
                }
                let what: Vec<String> = ids
                    .iter()
                    .filter_map(|id| t.find(*id))
                    .map(|n| format!("locked node {} ({})", n.id(), n.label()))
                    .collect();
                (t, what, false)
            }
        };
        self.checked(&tree)?;
        let run = self.new_run();
        self.emitter.emit(Event::FeedbackApplied {
            run,
            request: request.clone(),
            changes: changes.clone(),
        });
        if replan {
            self.remember_goals(&tree);
            self.command(Command::Goals { run, goals: tree });
        } else {
            self.command(Command::Send { run, tree });
        }
        Ok(Feedback {
            run,
            request,
            changes,
        })
    }

    /// The next event, waiting at most `timeout`.
    pub fn next_event(&self, timeout: Duration) -> Option<Event> {
        self.events.recv_timeout(timeout).ok()
    }

    /// The events up to and with run `run`'s `Finished`, waiting at most `timeout` for each;
    /// fewer (without the `Finished`) when one does not come in time.
    pub fn wait(&self, run: RunId, timeout: Duration) -> Vec<Event> {
        let mut seen = Vec::new();
        while let Some(e) = self.next_event(timeout) {
            let done = matches!(&e, Event::Finished { run: r, .. } if *r == run);
            seen.push(e);
            if done {
                break;
            }
        }
        seen
    }

    /// The events that arrived, without waiting.
    pub fn events(&self) -> Vec<Event> {
        self.events.try_iter().collect()
    }

    /// The robot and world of the session.
    pub fn domain(&self) -> &D {
        &self.domain
    }

    /// The settings and parameters the session runs with.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// Ends the session and waits for its thread (a running run ends as cancelled); returns
    /// the events not yet taken.
    pub fn close(mut self) -> Vec<Event> {
        self.shutdown();
        self.events.try_iter().collect()
    }

    fn shutdown(&mut self) {
        let _ = self.commands.send(Command::Shutdown);
        if let Some(w) = self.worker.take() {
            let _ = w.join();
        }
    }
}

fn tree_json(tree: &BehaviorTree) -> serde_json::Value {
    serde_json::to_value(tree).unwrap_or_default()
}

impl<D: Domain> Drop for Session<D> {
    fn drop(&mut self) {
        self.shutdown();
    }
}
