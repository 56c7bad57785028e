//! # bt-assistant
//!
//! An assistant session an editor can embed (docs/algorithms.md, "Flow"): goals as text
//! (translated by a language model or offline) or as a tree; the planner expands them; GP
//! (structure changes allowed) or BO (parameters only) optimise on a background thread;
//! progress arrives as [`Event`]s; the caller can send a new seed with locked nodes, switch
//! structure changes, cancel, or run a tree on demand at any moment. Every call and event can
//! go to a session log (JSON lines with timestamps, [`SessionBuilder::log_to`]). The
//! [`protocol`] module speaks the same session as JSON to any language (docs/protocol.md).
//!
//! A session works on any [`Domain`]: a robot's node library, a [`Simulator`](bt_core::prelude::Simulator),
//! a [`Scorer`](bt_core::prelude::Scorer) and a planning world. [`StudyTask`] is the study's
//! four tasks in bt-sim's physics world.
//!
//! Each method is a cargo feature (all on by default), so an integrator can leave out what
//! they do not use:
//!
//! | feature | brings | without it |
//! |---|---|---|
//! | `study-tasks` | [`StudyTask`] (bt-sim, bt-score, rapier3d) | bring your own [`Domain`] |
//! | `planner` | back-chaining and the resolver loop (bt-planner) | goals are the seed |
//! | `llm` | LLM roles over any `LanguageModel` + the offline parser and resolver (bt-llm) | goals as conditions only |
//! | `http` | the OpenAI-compatible client, from the environment | no network code |
//! | `gp` | structure and parameter search (bt-gp) | BO only |
//! | `bo` | parameter search (bt-bo, friedrich, argmin) | GP only |
//! | `monitor` | replays written as BT.CPP's logs (bt-monitor: `.btlog`, SQLite `.db3`) | no log files |
//! | `groot` | replays served live to Groot2 (ZeroMQ) | no network server |
//!
//! ```
//! use bt_assistant::{Event, Session, Settings};
//! use bt_core::prelude::Budget;
//! use std::time::Duration;
//!
//! let settings = Settings { budget: Budget::default().evaluations(32), ..Settings::default() };
//! let session = Session::start("demo", settings)?;
//! let run = session.set_goals_text("put the red ball in the goal area")?.run;
//! let mut success = false;
//! while let Some(e) = session.next_event(Duration::from_secs(30)) {
//!     match e {
//!         Event::Improved { success: s, .. } => success = s,
//!         Event::Finished { run: r, .. } if r == run => break,
//!         _ => {}
//!     }
//! }
//! assert!(success);
//! session.close();
//! # Ok::<(), bt_core::CoreError>(())
//! ```

mod benchmark;
mod checkpoint;
mod completion;
mod config;
mod domain;
mod error;
mod events;
mod feedback;
mod goal_graft;
mod log;
mod methods;
mod optimisers;
pub mod protocol;
mod replay;
mod session;
mod simple;
#[cfg(feature = "study-tasks")]
mod study_task;
mod together;
mod variant;
mod worker;

pub use benchmark::Benchmark;
/// bt-core, the types every session call takes and returns.
pub use bt_core;
pub use checkpoint::{Checkpoint, RunCheckpoint};
pub use config::{BoPreset, Config, Settings};
pub use domain::{Domain, GoalPreview};
pub use error::SessionError;
pub use events::{Event, PlanRound, RunId};
pub use feedback::{FeedbackRequest, parse_feedback};
pub use log::{LogEntry, LogLine, read_events};
pub use optimisers::{Evaluator, OptimiserContext, OptimiserFactory, Role};
pub use replay::{Frame, FrameFailure, NodeStatus, Replay, replay};
pub use session::{
    CancelHandle, Completion, Feedback, MAX_TEXT, Session, SessionBuilder, Translation,
};
pub use simple::SimpleDomain;
#[cfg(feature = "study-tasks")]
pub use study_task::StudyTask;
pub use together::{Expansion, Part, Together, TogetherParams, TogetherValidParams};
pub use variant::Variant;

// Compile-time checks (after rapier's `check_pipeline_send_sync`): a session can move to
// the thread that owns an editor's connection, and a study task is shared with the worker.
#[cfg(feature = "study-tasks")]
const _: () = {
    const fn send<T: Send>() {}
    const fn send_sync<T: Send + Sync>() {}
    send::<Session<StudyTask>>();
    send_sync::<StudyTask>();
    send_sync::<Settings>();
    send_sync::<Event>();
};
