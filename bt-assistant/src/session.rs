//! The assistant session an editor holds: commands go to a background worker, events come
//! back; every call and event is logged.

use crate::domain::Domain;
use crate::events::{Event, log_line};
use crate::methods::{NamedResolver, NamedTranslator};
use crate::variant::Variant;
use crate::worker::{Command, Worker};
use bt_core::goals::{GoalTranslator, Resolver};
use bt_core::prelude::*;
use std::sync::mpsc::{self, Receiver, Sender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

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

/// Sets up a session: settings, goal translators and resolvers, then [`SessionBuilder::start`].
///
/// Translators and resolvers are tried in the order added, each failure an
/// [`Event::Error`]; with feature `llm` the offline ones come last as the fallback.
pub struct SessionBuilder<D: Domain> {
    domain: D,
    settings: Settings,
    translators: Vec<NamedTranslator>,
    resolvers: Vec<NamedResolver>,
    startup_errors: Vec<(String, String)>,
}

impl<D: Domain> SessionBuilder<D> {
    /// The settings (default: [`Settings::default`]).
    pub fn settings(mut self, settings: Settings) -> Self {
        self.settings = settings;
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

    /// Translates goals and resolves failed plans with `model` (the offline methods stay as
    /// the fallback).
    #[cfg(feature = "llm")]
    pub fn language_model<M: bt_llm::LanguageModel + Send + 'static>(self, model: M) -> Self {
        let shared = Arc::new(Mutex::new(model));
        let library = self.domain.library().clone();
        let translator = bt_llm::LlmGoalTranslator::new(
            crate::methods::SharedModel(shared.clone()),
            library.clone(),
        );
        let resolver = bt_llm::LlmResolver::new(crate::methods::SharedModel(shared), library);
        self.translator("llm", Box::new(translator))
            .resolver("llm", Box::new(resolver))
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

    /// Starts the worker thread; it waits for goals or a seed.
    #[cfg_attr(
        not(feature = "llm"),
        allow(unused_mut, reason = "offline methods need llm")
    )]
    pub fn start(mut self) -> Result<Session<D>, CoreError> {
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
        let log = Arc::new(Mutex::new(Vec::new()));
        let best = Arc::new(Mutex::new(None));
        log_line(
            &log,
            "call",
            serde_json::json!({"start": domain.name(), "variant": self.settings.variant.to_string(),
                "seed": self.settings.seed, "translators": self.translators.iter().map(|(n, _)| n).collect::<Vec<_>>(),
                "resolvers": self.resolvers.iter().map(|(n, _)| n).collect::<Vec<_>>()}),
        );
        let worker = Worker {
            domain: domain.clone(),
            settings: self.settings,
            events: etx,
            log: log.clone(),
            best: best.clone(),
            translators: self.translators,
            resolvers: self.resolvers,
        };
        let startup_errors = self.startup_errors;
        let handle = std::thread::Builder::new()
            .name("bt-assistant".into())
            .spawn(move || {
                for (method, message) in startup_errors {
                    worker.error(&method, message);
                }
                worker.run(crx)
            })
            .map_err(|e| CoreError::Thread {
                what: "the assistant's worker",
                message: e.to_string(),
            })?;
        Ok(Session {
            commands: ctx,
            events: erx,
            worker: Some(handle),
            log,
            domain,
            best,
        })
    }
}

/// An assistant session for one robot and world ([`Domain`]).
pub struct Session<D: Domain> {
    commands: Sender<Command>,
    events: Receiver<Event>,
    worker: Option<JoinHandle<()>>,
    log: Arc<Mutex<Vec<String>>>,
    domain: Arc<D>,
    best: Arc<Mutex<Option<BehaviorTree>>>,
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
        let builder = Session::builder(crate::StudyTask::load(task)?).settings(settings);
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
            settings: Settings::default(),
            translators: Vec::new(),
            resolvers: Vec::new(),
            startup_errors: Vec::new(),
        }
    }

    /// A session on `domain` with `settings` and the default methods.
    pub fn with_domain(domain: D, settings: Settings) -> Result<Self, CoreError> {
        Session::builder(domain).settings(settings).start()
    }

    fn send(&self, what: &str, value: serde_json::Value, c: Command) {
        log_line(&self.log, "call", serde_json::json!({ what: value }));
        // A worker that is gone has reported why in its events; nothing to add here.
        let _ = self.commands.send(c);
    }

    fn text(&self, tree: &BehaviorTree) -> String {
        export(tree, self.domain.library(), Format::StringForm)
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
        self.send(
            "goals",
            self.text(goals).into(),
            Command::Goals(goals.clone()),
        );
    }

    /// A seed from the user's editor, with its locked nodes: the optimiser restarts from it.
    pub fn send_seed(&self, seed: &BehaviorTree) {
        let locks: Vec<u32> = seed.locked_nodes().iter().map(|i| i.0).collect();
        self.send(
            "seed",
            serde_json::json!({"tree": self.text(seed), "locked": locks}),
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

    /// Runs `tree` in the simulator now, on the caller's thread, scored against the
    /// domain's own goals.
    pub fn simulate(&self, tree: &BehaviorTree) -> Result<Score, CoreError> {
        log_line(
            &self.log,
            "call",
            serde_json::json!({"simulate": self.text(tree)}),
        );
        self.domain
            .simulator()
            .episode(tree, &mut self.domain.scorer(None))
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

    /// The robot and world of the session.
    pub fn domain(&self) -> &D {
        &self.domain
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

impl<D: Domain> Drop for Session<D> {
    fn drop(&mut self) {
        self.shutdown();
    }
}
