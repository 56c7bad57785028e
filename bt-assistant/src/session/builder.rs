//! [`SessionBuilder`]: a session's settings, methods and log, then its start.

use super::{BestSoFar, EditorModelBox, Emitter, Session};
use crate::config::{Config, Settings};
use crate::domain::Domain;
use crate::events::Event;
use crate::log::SessionLog;
use crate::methods::{NamedResolver, NamedTranslator};
use crate::optimisers::{MethodParams, OptimiserContext, Registered, Role};
use crate::worker::Worker;
use bt_core::goals::{GoalTranslator, Resolver};
use bt_core::params::ParamError;
use bt_core::prelude::*;
use std::io::Write;
use std::sync::atomic::{AtomicBool, AtomicU64};
use std::sync::mpsc::{self};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// Sets up a session: settings and method parameters, goal translators, resolvers, your
/// own optimisers and a log, then [`SessionBuilder::start`].
///
/// Translators and resolvers are tried in the order added, each failure an
/// [`Event::Error`]; with feature `llm` the offline ones come last as the fallback.
pub struct SessionBuilder<D: Domain> {
    pub(super) domain: D,
    pub(super) config: Config,
    pub(super) translators: Vec<NamedTranslator>,
    pub(super) resolvers: Vec<NamedResolver>,
    pub(super) optimisers: Vec<Registered>,
    pub(super) log: Option<Box<dyn Write + Send>>,
    pub(super) startup_errors: Vec<(String, String)>,
    /// A language model's editor_models: the worker's (trees for GP) and the caller's (complete,
    /// feedback).
    pub(super) editor_models: Option<(EditorModelBox, EditorModelBox)>,
    pub(super) checkpoint: Option<(std::path::PathBuf, Duration)>,
}

impl<D: Domain> SessionBuilder<D> {
    /// Writes the running run's state to `path` after a step at most every `every`
    /// ([`crate::Checkpoint`]): a new temporary file renamed over the last, so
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
        use crate::methods::{LlmEditorModel, SharedModel};
        let shared = Arc::new(Mutex::new(model));
        let library = self.domain.library().clone();
        let translator =
            bt_llm::LlmGoalTranslator::new(SharedModel(shared.clone()), library.clone());
        let resolver = bt_llm::LlmResolver::new(SharedModel(shared.clone()), library.clone());
        let mut b = self
            .translator("llm", Box::new(translator))
            .resolver("llm", Box::new(resolver));
        b.editor_models = Some((
            Box::new(LlmEditorModel::new(&shared, library.clone())),
            Box::new(LlmEditorModel::new(&shared, library)),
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
            // The study's parser for the study's conditions, the library's templates else.
            let offline = bt_llm::offline_translator(self.domain.library());
            self.translators.push(("offline".into(), offline));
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
        let shared = Arc::new(BestSoFar {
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
            emitter.emit(Event::Warning {
                run: None,
                source: method,
                message,
            });
        }
        let (worker_model, editor_model) = match self.editor_models {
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
            writer: Mutex::new(worker_model),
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
            editor_model: Mutex::new(editor_model),
        })
    }
}
