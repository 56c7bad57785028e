//! One request line in, one reply line out, over a [`Session`].

use super::args;
use super::reply::{self, Best, Completions, Done, Exported, Hello};
use super::reply::{Id, Pictured, Reply, RunStarted, SessionInfo, Simulated, SkillsEnabled};
use super::request::{Request, Start};
use super::transport::Canceller;
use super::{COMMANDS, ErrorKind, PROTOCOL_VERSION, ProtocolError};
use crate::config::Config;
use crate::domain::Domain;
use crate::error::SessionError;
use crate::events::Event;
use crate::session::Session;
use crate::variant::Variant;
use bt_core::prelude::*;
use serde_json::{Map, Value};
use std::time::Duration;

/// Opens the session of a `start` command: its `task` argument and the configuration.
pub type Opener<D> = Box<dyn Fn(&Value, Config) -> Result<Session<D>, CoreError> + Send>;

/// Serves the protocol over one session at a time: [`Dispatcher::handle`] answers a line,
/// [`Dispatcher::events`] hands over the events raised since.
pub struct Dispatcher<D: Domain> {
    tasks: Box<dyn Fn() -> Vec<String> + Send>,
    open: Opener<D>,
    canceller: Canceller,
    max_threads: usize,
    session: Option<Session<D>>,
    /// Events of a closed session, still to hand over.
    leftover: Vec<Event>,
    closed: bool,
}

/// `{"reply": id, "ok": true}`.
pub(crate) fn reply_ok(id: &Id) -> String {
    reply::line(id, Ok(Reply::Done(Done {})))
}

fn session_error(e: CoreError) -> ProtocolError {
    ProtocolError::new(ErrorKind::Session, e.to_string())
}

/// A session's refusal, with the kind an editor can act on.
fn refused(e: SessionError) -> ProtocolError {
    let kind = match &e {
        SessionError::TextTooLong { .. } => ErrorKind::TextTooLong,
        SessionError::NoTextGoals(_) | SessionError::NoTranslator => ErrorKind::NotImplemented,
        SessionError::NotUnderstood { .. } => ErrorKind::NotUnderstood,
        SessionError::NoGoals { .. } => ErrorKind::NoGoals,
        SessionError::SkillDisabled { .. } => ErrorKind::SkillDisabled,
        SessionError::NoSuchNode { .. } => ErrorKind::NoSuchNode,
        SessionError::NotACondition { .. } => ErrorKind::NotACondition,
        SessionError::Locked { .. } => ErrorKind::LockedNode,
        SessionError::UnknownObject { .. } => ErrorKind::UnknownObject,
        SessionError::GoalsConflict { .. } => ErrorKind::GoalsConflict,
        _ => ErrorKind::Session,
    };
    ProtocolError::new(kind, e.to_string())
}

impl<D: Domain> Dispatcher<D> {
    /// A dispatcher whose `start` opens sessions with `open`; `tasks` are listed by `hello`.
    pub fn new(tasks: Vec<String>, open: Opener<D>) -> Self {
        Self::listing(Box::new(move || tasks.clone()), open)
    }

    /// As [`Dispatcher::new`], with the task list made anew for each `hello` (a directory of
    /// scene files that changes while the server runs).
    pub fn listing(tasks: Box<dyn Fn() -> Vec<String> + Send>, open: Opener<D>) -> Self {
        Dispatcher {
            tasks,
            open,
            canceller: Canceller::default(),
            // The default settings' threads are always allowed, even on a 1-core machine.
            max_threads: std::thread::available_parallelism()
                .map_or(1, |n| n.get())
                .max(crate::config::Settings::default().threads),
            session: None,
            leftover: Vec::new(),
            closed: false,
        }
    }

    /// Refuses a `start` whose `threads` exceed `n` (by default the machine's cores, and at
    /// least the default settings' 2: more only slow every session down, and a client must
    /// not choose how many the server spawns).
    pub fn max_threads(mut self, n: usize) -> Self {
        self.max_threads = n.max(1);
        self
    }

    /// Answers `cancel` on another thread while this dispatcher is busy ([`Canceller`]).
    pub fn canceller(&self) -> Canceller {
        self.canceller.clone()
    }

    /// Whether a `close` was answered (the transport then ends).
    pub fn is_closed(&self) -> bool {
        self.closed
    }

    /// The events raised since the last call, as protocol lines.
    pub fn events(&mut self) -> Vec<String> {
        let mut events = std::mem::take(&mut self.leftover);
        if let Some(s) = &self.session {
            events.extend(s.events());
        }
        events
            .iter()
            .filter_map(|e| serde_json::to_string(e).ok())
            .collect()
    }

    /// The events of a session the last command ended (`start` replacing it, `close`), as
    /// protocol lines: a transport sends them before that command's reply.
    pub fn ended_events(&mut self) -> Vec<String> {
        std::mem::take(&mut self.leftover)
            .iter()
            .filter_map(|e| serde_json::to_string(e).ok())
            .collect()
    }

    /// Waits up to `timeout` for the next event of the session.
    pub fn wait_event(&mut self, timeout: Duration) -> Option<String> {
        if !self.leftover.is_empty() {
            return serde_json::to_string(&self.leftover.remove(0)).ok();
        }
        let e = self.session.as_ref()?.next_event(timeout)?;
        serde_json::to_string(&e).ok()
    }

    /// The reply to one request line.
    pub fn handle(&mut self, line: &str) -> String {
        let (id, mut fields) = match reply::split_line(line) {
            Ok(split) => split,
            Err((id, e)) => return reply::line(&id, Err(e)),
        };
        let cmd = match fields
            .remove("cmd")
            .map(|raw| serde_json::from_str(raw.get()))
        {
            Some(Ok(Value::String(c))) => c,
            Some(other) => {
                let shown = other.map_or_else(|e| e.to_string(), |v: Value| v.to_string());
                let m = format!("cmd must be a string, not {}", bt_core::text::clip(&shown));
                let e = ProtocolError::new(ErrorKind::InvalidRequest, m);
                return reply::line(&id, Err(e));
            }
            None => {
                let m = "the request has no \"cmd\"";
                let e = ProtocolError::new(ErrorKind::InvalidRequest, m);
                return reply::line(&id, Err(e));
            }
        };
        let mut args = Map::new();
        for (key, raw) in fields {
            match serde_json::from_str(raw.get()) {
                Ok(v) => {
                    args.insert(key, v);
                }
                Err(e) => {
                    let m = format!("{cmd} at {key}: {e}");
                    let e = ProtocolError::new(ErrorKind::InvalidArgument, m);
                    return reply::line(&id, Err(e));
                }
            }
        }
        let result = args::request(&cmd, args).and_then(|r| self.command(r));
        reply::line(&id, result)
    }

    fn command(&mut self, request: Request) -> Result<Reply, ProtocolError> {
        match request {
            Request::Hello(_) => Ok(Reply::Hello(self.hello())),
            Request::Start(a) => self.start(*a),
            Request::Close(_) => {
                self.canceller.set(None);
                if let Some(s) = self.session.take() {
                    self.leftover.extend(s.close());
                }
                self.closed = true;
                Ok(Reply::Done(Done {}))
            }
            other => self.session_command(other),
        }
    }

    fn hello(&self) -> Hello {
        let features = [
            ("study-tasks", cfg!(feature = "study-tasks")),
            ("planner", cfg!(feature = "planner")),
            ("llm", cfg!(feature = "llm")),
            ("http", cfg!(feature = "http")),
            ("gp", cfg!(feature = "gp")),
            ("bo", cfg!(feature = "bo")),
        ]
        .into_iter()
        .filter(|(_, on)| *on)
        .map(|(name, _)| name.to_string())
        .collect();
        Hello {
            protocol: PROTOCOL_VERSION,
            tasks: (self.tasks)(),
            variants: Variant::ALL.to_vec(),
            features,
            commands: COMMANDS.iter().map(|c| c.to_string()).collect(),
        }
    }

    fn start(&mut self, a: Start) -> Result<Reply, ProtocolError> {
        let mut config = a.config.unwrap_or_default();
        let s = &mut config.settings;
        if let Some(v) = a.variant {
            s.variant = v;
        }
        if let Some(seed) = a.seed {
            s.seed = seed;
        }
        if let Some(n) = a.evaluations {
            if n == 0 {
                return Err(ProtocolError::new(
                    ErrorKind::InvalidArgument,
                    "start at evaluations: 0; a run needs at least 1 (its seed)",
                ));
            }
            s.budget.evaluations = Some(n);
        }
        if let Some(x) = a.seconds {
            s.budget.wall_time = Some(Duration::try_from_secs_f64(x).map_err(|_| {
                ProtocolError::new(
                    ErrorKind::InvalidArgument,
                    format!("start at seconds: {x} is not a finite number >= 0"),
                )
            })?);
        }
        if let Some(allow) = a.allow_structure {
            s.allow_structure = allow;
        }
        if s.threads > self.max_threads {
            return Err(ProtocolError::new(
                ErrorKind::InvalidArgument,
                format!(
                    "start at config.settings.threads: {} is more than this server allows ({}, \
                     its cores)",
                    s.threads, self.max_threads
                ),
            ));
        }
        // A start that is refused (an unknown task) leaves the open session as it was.
        let session = (self.open)(&a.task, config).map_err(session_error)?;
        if let Some(old) = self.session.take() {
            // Run ids stay unique for the server's life; the old run ends `superseded`,
            // and the transport sends its last events before this reply.
            session.number_runs_from(old.next_run_id());
            self.leftover.extend(old.close_superseded());
        }
        self.canceller.set(Some(session.cancel_handle()));
        let info = SessionInfo {
            domain: session.domain().name().to_string(),
            library: session.domain().library().clone(),
            objects: session.domain().scene_info(),
            language_model: session.has_language_model(),
            config: session.config().clone(),
        };
        self.session = Some(session);
        Ok(Reply::Started(Box::new(reply::Started { session: info })))
    }

    fn session_command(&mut self, request: Request) -> Result<Reply, ProtocolError> {
        let cmd = request.command();
        let Some(s) = &self.session else {
            return Err(ProtocolError::new(
                ErrorKind::NoSession,
                format!("{cmd} needs a session: send start first"),
            ));
        };
        let library = s.domain().library();
        let tree = |value: Value| args::tree(value, library, &format!("{cmd}.tree"));
        let text = |t: &BehaviorTree| export(t, library, Format::StringForm);
        Ok(match request {
            Request::GoalsText(a) => Reply::Goals(s.set_goals_text(&a.text).map_err(refused)?),
            Request::Goals(a) => {
                let run = s.set_goals(&tree(a.tree)?).map_err(refused)?;
                Reply::Run(RunStarted { run })
            }
            Request::Send(a) => {
                let run = s.send(&tree(a.tree)?).map_err(refused)?;
                Reply::Run(RunStarted { run })
            }
            Request::AllowStructure(a) => Reply::Run(RunStarted {
                run: s.allow_structure_changes(a.allow),
            }),
            Request::Simulate(a) => {
                let tree = tree(a.tree)?;
                let score = s.simulate(&tree).map_err(refused)?;
                let benchmark = s.benchmark(&tree, &score).map_err(refused)?;
                let (success, goals_reached) = crate::benchmark::reached(&score.goals);
                Reply::Simulated(Box::new(Simulated {
                    score: score.value,
                    goals: score.goals,
                    goals_reached,
                    success,
                    ticks: score.ticks,
                    end: score.end,
                    breakdown: score.breakdown,
                    benchmark,
                }))
            }
            Request::Best(_) => Reply::Best(Box::new(match s.best() {
                Some(c) => Best {
                    text: Some(text(&c.tree)),
                    score: Some(c.score.value),
                    benchmark: s.benchmark(&c.tree, &c.score).map_err(refused)?,
                    tree: Some(c.tree),
                },
                None => Best {
                    tree: None,
                    text: None,
                    score: None,
                    benchmark: None,
                },
            })),
            Request::Export(a) => Reply::Text(Exported {
                text: export(&tree(a.tree)?, library, a.format.into()),
            }),
            Request::Cancel(_) => {
                s.cancel();
                Reply::Done(Done {})
            }
            Request::Replay(a) => {
                if a.every == 0 {
                    return Err(ProtocolError::new(
                        ErrorKind::InvalidArgument,
                        "replay at every: 0; a frame every 1 tick or more",
                    ));
                }
                Reply::Replay(s.replay(&tree(a.tree)?, a.every).map_err(refused)?)
            }
            Request::Picture(a) => Reply::Picture(Pictured {
                svg: s.picture(&tree(a.tree)?, a.tick).map_err(refused)?,
            }),
            Request::Feedback(a) => Reply::Feedback(s.feedback(&a.text).map_err(refused)?),
            Request::Skills(a) => {
                if a.enabled.is_empty() {
                    return Err(ProtocolError::new(
                        ErrorKind::InvalidArgument,
                        "skills at enabled: []; enable at least one skill",
                    ));
                }
                Reply::Skills(SkillsEnabled {
                    enabled: s.set_skills(&a.enabled).map_err(refused)?,
                })
            }
            Request::Preview(_) => Reply::Preview(s.preview().map_err(refused)?),
            #[cfg(feature = "planner")]
            Request::Expand(a) => {
                let expanded = s.expand(&tree(a.tree)?, a.node).map_err(refused)?;
                Reply::Tree(reply::Expanded {
                    text: text(&expanded),
                    tree: expanded,
                })
            }
            #[cfg(not(feature = "planner"))]
            Request::Expand(_) => {
                return Err(ProtocolError::new(
                    ErrorKind::NotImplemented,
                    "expand needs the planner (bt-assistant's feature planner)",
                ));
            }
            Request::Complete(a) => Reply::Completions(Completions {
                suggestions: s.complete(&tree(a.tree)?).map_err(refused)?,
            }),
            Request::Hello(_) | Request::Start(_) | Request::Close(_) => {
                return Err(ProtocolError::new(
                    ErrorKind::InvalidRequest,
                    format!("{cmd} is not a session command"),
                ));
            }
        })
    }
}
