//! One request line in, one reply line out, over a [`Session`].

use super::args::{self, Allow, Export, NoArgs, Start, Text, TreeOnly};
use super::args::{Expand, Picture, Replay, Skills};
use super::transport::Canceller;
use super::{COMMANDS, ErrorKind, PROTOCOL_VERSION, ProtocolError};
use crate::config::Config;
use crate::domain::Domain;
use crate::error::SessionError;
use crate::events::Event;
use crate::session::Session;
use crate::variant::Variant;
use bt_core::prelude::*;
use serde_json::{Map, Value, json};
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
pub(crate) fn reply_ok(id: &Value) -> String {
    reply(id, Ok(Map::new()))
}

fn reply(id: &Value, result: Result<Map<String, Value>, ProtocolError>) -> String {
    let mut out = Map::new();
    out.insert("reply".into(), id.clone());
    match result {
        Ok(fields) => {
            out.insert("ok".into(), true.into());
            out.extend(fields);
        }
        Err(e) => {
            out.insert("ok".into(), false.into());
            out.insert("error".into(), json!(e));
        }
    }
    Value::Object(out).to_string()
}

fn fields(v: Value) -> Map<String, Value> {
    match v {
        Value::Object(m) => m,
        _ => Map::new(),
    }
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
        let value: Value = match serde_json::from_str(line) {
            Ok(v) => v,
            Err(e) => {
                let m = format!("the line is not JSON ({e}): {}", bt_core::text::clip(line));
                return reply(&Value::Null, Err(ProtocolError::new(ErrorKind::Parse, m)));
            }
        };
        let Value::Object(mut request) = value else {
            let m = format!(
                "a request is a JSON object, not {}",
                bt_core::text::clip(&value.to_string())
            );
            return reply(
                &Value::Null,
                Err(ProtocolError::new(ErrorKind::InvalidRequest, m)),
            );
        };
        let id = request.remove("id").unwrap_or(Value::Null);
        if !(id.is_null() || id.is_number() || id.is_string()) {
            let m = format!("id must be a number or a string, not {id}");
            return reply(
                &Value::Null,
                Err(ProtocolError::new(ErrorKind::InvalidRequest, m)),
            );
        }
        let cmd = match request.remove("cmd") {
            Some(Value::String(c)) => c,
            Some(other) => {
                let m = format!("cmd must be a string, not {other}");
                return reply(&id, Err(ProtocolError::new(ErrorKind::InvalidRequest, m)));
            }
            None => {
                let m = "the request has no \"cmd\"";
                return reply(&id, Err(ProtocolError::new(ErrorKind::InvalidRequest, m)));
            }
        };
        reply(&id, self.command(&cmd, request))
    }

    fn command(
        &mut self,
        cmd: &str,
        a: Map<String, Value>,
    ) -> Result<Map<String, Value>, ProtocolError> {
        if !COMMANDS.contains(&cmd) {
            return Err(ProtocolError::new(
                ErrorKind::UnknownCommand,
                format!(
                    "unknown command {:?}; the commands are {}",
                    bt_core::text::clip(cmd),
                    COMMANDS.join(", ")
                ),
            ));
        }
        match cmd {
            "hello" => {
                args::parse::<NoArgs>(cmd, a)?;
                Ok(self.hello())
            }
            "start" => self.start(args::parse(cmd, a)?),
            "close" => {
                args::parse::<NoArgs>(cmd, a)?;
                self.canceller.set(None);
                if let Some(s) = self.session.take() {
                    self.leftover.extend(s.close());
                }
                self.closed = true;
                Ok(Map::new())
            }
            _ => self.session_command(cmd, a),
        }
    }

    fn hello(&self) -> Map<String, Value> {
        let features: Vec<&str> = [
            ("study-tasks", cfg!(feature = "study-tasks")),
            ("planner", cfg!(feature = "planner")),
            ("llm", cfg!(feature = "llm")),
            ("http", cfg!(feature = "http")),
            ("gp", cfg!(feature = "gp")),
            ("bo", cfg!(feature = "bo")),
        ]
        .into_iter()
        .filter_map(|(name, on)| on.then_some(name))
        .collect();
        let variants: Vec<String> = Variant::ALL.iter().map(|v| v.to_string()).collect();
        fields(json!({
            "protocol": PROTOCOL_VERSION,
            "tasks": (self.tasks)(),
            "variants": variants,
            "features": features,
            "commands": COMMANDS,
        }))
    }

    fn start(&mut self, a: Start) -> Result<Map<String, Value>, ProtocolError> {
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
        let out = json!({
            "session": {
                "domain": session.domain().name(),
                "library": session.domain().library(),
                "objects": session.domain().scene_info(),
                "language_model": session.has_language_model(),
                "config": session.config(),
            }
        });
        self.session = Some(session);
        Ok(fields(out))
    }

    fn session_command(
        &mut self,
        cmd: &str,
        a: Map<String, Value>,
    ) -> Result<Map<String, Value>, ProtocolError> {
        let Some(s) = &self.session else {
            return Err(ProtocolError::new(
                ErrorKind::NoSession,
                format!("{cmd} needs a session: send start first"),
            ));
        };
        let library = s.domain().library();
        let with_tree =
            |t: &BehaviorTree| json!({"tree": t, "text": export(t, library, Format::StringForm)});
        Ok(match cmd {
            "goals_text" => {
                let a: Text = args::parse(cmd, a)?;
                let t = s.set_goals_text(&a.text).map_err(refused)?;
                fields(json!({
                    "run": t.run, "translator": t.translator, "goals": t.goals,
                    "rejected": t.rejected, "unparsed": t.unparsed,
                }))
            }
            "goals" => {
                let a: TreeOnly = args::parse(cmd, a)?;
                let tree = args::tree(a.tree, library, "goals.tree")?;
                fields(json!({"run": s.set_goals(&tree).map_err(refused)?}))
            }
            "send" => {
                let a: TreeOnly = args::parse(cmd, a)?;
                let tree = args::tree(a.tree, library, "send.tree")?;
                fields(json!({"run": s.send(&tree).map_err(refused)?}))
            }
            "allow_structure" => {
                let a: Allow = args::parse(cmd, a)?;
                fields(json!({"run": s.allow_structure_changes(a.allow)}))
            }
            "simulate" => {
                let a: TreeOnly = args::parse(cmd, a)?;
                let tree = args::tree(a.tree, library, "simulate.tree")?;
                let score = s.simulate(&tree).map_err(refused)?;
                let benchmark = s.benchmark(&tree, &score).map_err(refused)?;
                let (success, reached) = crate::benchmark::reached(&score.goals);
                let mut m = fields(json!({
                    "score": score.value, "goals": score.goals, "goals_reached": reached,
                    "success": success,
                    "ticks": score.ticks, "end": score.end, "breakdown": score.breakdown,
                }));
                if let Some(b) = benchmark {
                    m.insert("benchmark".into(), json!(b));
                }
                m
            }
            "best" => {
                args::parse::<NoArgs>(cmd, a)?;
                match s.best() {
                    Some(c) => {
                        let mut m = fields(with_tree(&c.tree));
                        m.insert("score".into(), json!(c.score.value));
                        if let Some(b) = s.benchmark(&c.tree, &c.score).map_err(refused)? {
                            m.insert("benchmark".into(), json!(b));
                        }
                        m
                    }
                    None => fields(json!({"tree": null})),
                }
            }
            "export" => {
                let a: Export = args::parse(cmd, a)?;
                let tree = args::tree(a.tree, library, "export.tree")?;
                fields(json!({"text": export(&tree, library, a.format.into())}))
            }
            "cancel" => {
                args::parse::<NoArgs>(cmd, a)?;
                s.cancel();
                Map::new()
            }
            "replay" => {
                let a: Replay = args::parse(cmd, a)?;
                if a.every == 0 {
                    return Err(ProtocolError::new(
                        ErrorKind::InvalidArgument,
                        "replay at every: 0; a frame every 1 tick or more",
                    ));
                }
                let tree = args::tree(a.tree, library, "replay.tree")?;
                fields(json!(s.replay(&tree, a.every).map_err(refused)?))
            }
            "picture" => {
                let a: Picture = args::parse(cmd, a)?;
                let tree = args::tree(a.tree, library, "picture.tree")?;
                fields(json!({"svg": s.picture(&tree, a.tick).map_err(refused)?}))
            }
            "feedback" => {
                let a: Text = args::parse(cmd, a)?;
                fields(json!(s.feedback(&a.text).map_err(refused)?))
            }
            "skills" => {
                let a: Skills = args::parse(cmd, a)?;
                if a.enabled.is_empty() {
                    return Err(ProtocolError::new(
                        ErrorKind::InvalidArgument,
                        "skills at enabled: []; enable at least one skill",
                    ));
                }
                fields(json!({"enabled": s.set_skills(&a.enabled).map_err(refused)?}))
            }
            "preview" => {
                args::parse::<NoArgs>(cmd, a)?;
                fields(json!(s.preview().map_err(refused)?))
            }
            #[cfg(feature = "planner")]
            "expand" => {
                let a: Expand = args::parse(cmd, a)?;
                let tree = args::tree(a.tree, library, "expand.tree")?;
                with_tree(&s.expand(&tree, a.node).map_err(refused)?)
                    .as_object()
                    .cloned()
                    .unwrap_or_default()
            }
            "complete" => {
                let a: TreeOnly = args::parse(cmd, a)?;
                let tree = args::tree(a.tree, library, "complete.tree")?;
                fields(json!({"suggestions": s.complete(&tree).map_err(refused)?}))
            }
            #[cfg(not(feature = "planner"))]
            "expand" => {
                let _: Expand = args::parse(cmd, a)?;
                return Err(ProtocolError::new(
                    ErrorKind::NotImplemented,
                    "expand needs the planner (bt-assistant's feature planner)",
                ));
            }
            other => {
                return Err(ProtocolError::new(
                    ErrorKind::UnknownCommand,
                    format!("unknown command {other:?}"),
                ));
            }
        })
    }
}
