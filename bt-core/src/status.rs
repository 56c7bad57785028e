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
}

impl Status {
    /// `true` for [`Status::Success`] and [`Status::Failure`].
    pub fn is_completed(self) -> bool {
        !matches!(self, Status::Running)
    }

    /// Upper-case name as BehaviorTree.CPP prints it (`SUCCESS`, `FAILURE`, `RUNNING`).
    pub fn as_btcpp(self) -> &'static str {
        match self {
            Status::Success => "SUCCESS",
            Status::Failure => "FAILURE",
            Status::Running => "RUNNING",
        }
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Status::Success => "success",
            Status::Failure => "failure",
            Status::Running => "running",
        })
    }
}
