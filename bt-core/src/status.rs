//! Node statuses.

use serde::{Deserialize, Serialize};
use std::fmt;

/// What a node returns when it is ticked.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// The node reached its goal.
    Success,
    /// The node cannot reach its goal.
    Failure,
    /// The node needs more ticks.
    Running,
    /// The node was not run: a pre-condition (`_skipIf`, `_while`) skipped it, or every
    /// child of a control was skipped. BT.CPP's `SKIPPED`: the node itself stays idle and
    /// its parent goes on as if it were not there. Study trees never produce it.
    Skipped,
}

impl Status {
    /// `true` for [`Status::Success`] and [`Status::Failure`].
    pub fn is_completed(self) -> bool {
        matches!(self, Status::Success | Status::Failure)
    }

    /// Upper-case name as BehaviorTree.CPP prints it (`SUCCESS`, `FAILURE`, `RUNNING`,
    /// `SKIPPED`).
    pub fn as_btcpp(self) -> &'static str {
        match self {
            Status::Success => "SUCCESS",
            Status::Failure => "FAILURE",
            Status::Running => "RUNNING",
            Status::Skipped => "SKIPPED",
        }
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Status::Success => "success",
            Status::Failure => "failure",
            Status::Running => "running",
            Status::Skipped => "skipped",
        })
    }
}
