//! What a session reports, and its log of calls and events (JSON lines).

use bt_core::goals::Rejected;
use bt_core::prelude::*;
use std::sync::Mutex;
use std::time::{SystemTime, UNIX_EPOCH};

/// What the session reports.
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    /// Goal text became goal conditions, for the user to check.
    GoalsTranslated {
        /// The conditions, in the string form.
        goals: Vec<String>,
        /// What could not be understood.
        rejected: Vec<Rejected>,
        /// Which translator produced them (`llm`, `offline`, or a custom name).
        translator: String,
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

/// One line of the session log.
pub(crate) fn log_line(log: &Mutex<Vec<String>>, kind: &str, what: serde_json::Value) {
    let t = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64());
    if let Ok(mut l) = log.lock() {
        l.push(serde_json::json!({ "t": t, "kind": kind, "what": what }).to_string());
    }
}

pub(crate) fn event_json(e: &Event, library: &NodeLibrary) -> serde_json::Value {
    match e {
        Event::GoalsTranslated {
            goals,
            rejected,
            translator,
        } => {
            serde_json::json!({"event": "goals_translated", "goals": goals, "translator": translator,
                "rejected": rejected.iter().map(|r| &r.line).collect::<Vec<_>>()})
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
