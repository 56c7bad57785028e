//! The assistant session an editor holds: commands go to a background worker, events come
//! back; every call and event goes to the session log, when there is one. The builder is
//! in `builder.rs`, the editor's calls (skills, replay, pictures, preview, expand,
//! complete, feedback) in `editing.rs`.

mod builder;
mod editing;
#[cfg(feature = "monitor")]
mod logs;

pub use builder::SessionBuilder;
pub use editing::Feedback;

use crate::config::{Config, Settings};
use crate::domain::Domain;
use crate::error::SessionError;
use crate::events::{Event, RunId};
use crate::log::{LogEntry, SessionLog};
use crate::methods::{NamedTranslator, translate_first};
use crate::worker::Command;
use bt_core::goals::{Ambiguity, Rejected};
use bt_core::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, Sender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

/// The longest goal text or feedback a session reads, in bytes (64 KiB): a sentence is
/// never near it, and the offline parser reads this much in well under a second.
pub const MAX_TEXT: usize = 64 * 1024;

fn within_text_limit(call: &'static str, text: &str) -> Result<(), SessionError> {
    if text.len() > MAX_TEXT {
        return Err(SessionError::TextTooLong {
            call,
            bytes: text.len(),
            limit: MAX_TEXT,
        });
    }
    Ok(())
}

/// A lock's data, also after a thread panicked while holding it: the session's and the
/// worker's locks guard plain data (the best tree, the goals, the skills, the methods) that
/// a panic cannot leave half-written, so all of them take this one rule. The two locks
/// around a writer or a model (the session log, the language model) report the earlier
/// panic instead: a writer that panicked mid-line may be broken.
pub(crate) fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

/// The session's best tree so far, which the caller's thread and the worker share.
pub(crate) struct BestSoFar {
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
            let _ = self.tx.send(Event::Warning {
                run: None,
                source: "session log".into(),
                message: format!("{message}; later lines are lost"),
            });
        }
    }
}

pub use crate::completion::Completion;

type EditorModelBox = Box<dyn crate::methods::EditorModel>;

/// What [`Session::set_goals_text`] understood (also the protocol's `goals_text` reply).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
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
    /// Words read one way of several: the reading taken and the others.
    pub ambiguous: Vec<Ambiguity>,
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
    shared: Arc<BestSoFar>,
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
    editor_model: Mutex<Option<EditorModelBox>>,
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
        #[allow(
            clippy::needless_update,
            reason = "the planner, gp and bo features add fields"
        )]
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
            editor_models: None,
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

    /// `tree` validates in the library and names only the scene's objects (when the domain
    /// lists its objects), so a bad tree is refused now rather than failing its run later.
    fn checked(&self, tree: &BehaviorTree) -> Result<(), SessionError> {
        bt_core::validate::validate(tree, self.domain.library())?;
        let known: Vec<String> = self
            .domain
            .scene_info()
            .objects
            .into_iter()
            .map(|o| o.name)
            .collect();
        if known.is_empty() {
            return Ok(());
        }
        for node in tree.root().preorder() {
            let Some(leaf) = node.as_leaf() else { continue };
            for (param, value) in &leaf.params {
                if let ParamValue::Object(object) = value
                    && !known.contains(object)
                {
                    return Err(SessionError::UnknownObject {
                        call: "tree",
                        node: node.id(),
                        behavior: leaf.behavior.clone(),
                        param: param.clone(),
                        object: object.clone(),
                        known,
                    });
                }
            }
        }
        Ok(())
    }

    /// Goals are conditions only, and can all hold at once (the domain's goal preview,
    /// where it has one).
    fn goals_checked(&self, call: &'static str, goals: &BehaviorTree) -> Result<(), SessionError> {
        for node in goals.root().preorder() {
            if let Some(leaf) = node.as_leaf()
                && leaf.kind == LeafKind::Action
            {
                return Err(SessionError::NotACondition {
                    call,
                    node: node.id(),
                    label: format!("{}, an action; goals are conditions", leaf.behavior),
                });
            }
        }
        if let Err(e) = self.domain.preview(goals) {
            return Err(SessionError::GoalsConflict {
                call,
                why: e.to_string(),
            });
        }
        Ok(())
    }

    /// Goals in words: translated now (on the caller's thread), then planned and optimised
    /// in a new run. Errors when no translator understands the text or its goals need
    /// what the domain's library lacks; the message says why for each translator. A text
    /// over [`MAX_TEXT`] bytes is refused.
    pub fn set_goals_text(&self, text: &str) -> Result<Translation, SessionError> {
        within_text_limit("goal translator", text)?;
        self.call("goals_text", text.into());
        let variant = self.config.settings.variant;
        if !variant.translates() {
            return Err(SessionError::NoTextGoals(variant));
        }
        let mut translators = lock(&self.translators);
        if translators.is_empty() {
            return Err(SessionError::NoTranslator);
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
            return Err(SessionError::NotUnderstood {
                call: "goal translator",
                why: format!(
                    "no goals understood in {:?} ({})",
                    bt_core::text::clip(text),
                    why.join("; ")
                ),
            });
        };
        let run = self.new_run();
        for (name, message) in failures {
            self.emitter.emit(Event::Warning {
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
        self.goals_checked("goals_text", &tree)?;
        self.achievable(&tree)?;
        self.remember_goals(&tree);
        self.emitter.emit(Event::GoalsTranslated {
            run,
            translator: translator.clone(),
            goals: goals.clone(),
            rejected: p.rejected.clone(),
            unparsed: p.unparsed.clone(),
            ambiguous: p.ambiguous.clone(),
        });
        self.command(Command::Goals { run, goals: tree });
        Ok(Translation {
            run,
            translator,
            goals,
            rejected: p.rejected,
            unparsed: p.unparsed,
            ambiguous: p.ambiguous,
        })
    }

    /// Goals as a tree of conditions (a goal Sequence), checked against the domain's
    /// library: a new run plans and optimises them, and the session's best starts afresh.
    pub fn set_goals(&self, goals: &BehaviorTree) -> Result<RunId, SessionError> {
        self.call("goals", tree_json(goals));
        self.checked(goals)?;
        self.goals_checked("goals", goals)?;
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
    pub fn resume(&self, checkpoint: &crate::Checkpoint) -> Result<RunId, SessionError> {
        let origin = Origin::Text("checkpoint".into());
        if checkpoint.domain != self.domain.name() {
            return Err(CoreError::Parse {
                origin,
                message: format!(
                    "the checkpoint is of domain {:?}, this session's is {:?}",
                    checkpoint.domain,
                    self.domain.name()
                ),
            }
            .into());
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
    pub fn send(&self, tree: &BehaviorTree) -> Result<RunId, SessionError> {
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
        lock(&self.translators)
            .iter()
            .any(|(name, _)| name == "llm")
    }

    /// A handle that stops the running run from any thread, while this session is busy
    /// with another call (a long goal text, a simulation): what a transport uses to answer
    /// `cancel` at once.
    pub fn cancel_handle(&self) -> CancelHandle {
        CancelHandle(self.commands.clone())
    }

    /// Runs `tree` in the simulator now, on the caller's thread, scored against the goals
    /// the user set (the domain's own before any are set). [`Session::benchmark`] gives the
    /// same episode on the task's ground-truth goals.
    pub fn simulate(&self, tree: &BehaviorTree) -> Result<Score, SessionError> {
        self.call("simulate", tree_json(tree));
        self.checked(tree)?;
        let goals = lock(&self.goals).clone();
        Ok(self
            .domain
            .simulator()
            .episode(tree, &mut self.domain.scorer(goals.as_ref()))?)
    }

    /// `tree` on the task's own ground-truth goals (the study's benchmark), given `score`,
    /// its episode as [`Session::simulate`] or an event reported it; `None` when the domain
    /// ships no such goals ([`Domain::has_benchmark`]).
    pub fn benchmark(
        &self,
        tree: &BehaviorTree,
        score: &Score,
    ) -> Result<Option<crate::Benchmark>, SessionError> {
        let user_goals = lock(&self.goals).is_some();
        Ok(crate::benchmark::benchmark_of(
            &*self.domain,
            tree,
            score,
            user_goals,
        )?)
    }

    /// The best tree of the session and its score against the user's goals ("load the best
    /// tree"): the best of every run and seed since the goals were set.
    pub fn best(&self) -> Option<Candidate> {
        self.call("best", serde_json::Value::Null);
        lock(&self.shared.best).clone()
    }

    fn remember_goals(&self, goals: &BehaviorTree) {
        *lock(&self.goals) = Some(goals.clone());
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
        self.shutdown(StopReason::Cancelled);
        self.events.try_iter().collect()
    }

    /// Ends the session because another replaces it: a running run finishes with
    /// `superseded`. Returns the events not yet taken.
    pub fn close_superseded(mut self) -> Vec<Event> {
        self.shutdown(StopReason::Superseded);
        self.events.try_iter().collect()
    }

    /// Numbers this session's runs from `first` on (a server keeping run ids unique over
    /// all its sessions); call before the first run.
    pub fn number_runs_from(&self, first: RunId) {
        self.next_run.fetch_max(first.0, Ordering::SeqCst);
    }

    /// The id the next run will get.
    pub fn next_run_id(&self) -> RunId {
        RunId(self.next_run.load(Ordering::SeqCst))
    }

    fn shutdown(&mut self, reason: StopReason) {
        let _ = self.commands.send(Command::Shutdown(reason));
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
        self.shutdown(StopReason::Cancelled);
    }
}
