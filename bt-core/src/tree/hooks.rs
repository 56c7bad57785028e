//! BT.CPP's pre- and post-conditions: scripts attached to any node as the attributes
//! `_failureIf`, `_successIf`, `_skipIf`, `_while` (checked before the node ticks) and
//! `_onSuccess`, `_onFailure`, `_onHalted`, `_post` (run after). docs/scripts.md has the
//! order of evaluation; `bt_core::tick` runs them.

use serde::{Deserialize, Serialize};
use std::fmt;

/// One of the eight script attributes a node may carry. The order of the variants is
/// BT.CPP's order of evaluation (pre-conditions first), which is also the order they are
/// written in.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    PartialOrd,
    Ord,
    Hash,
    Serialize,
    Deserialize,
    schemars::JsonSchema,
)]
pub enum Hook {
    /// Before the node starts: fail without ticking it when the script is true.
    #[serde(rename = "_failureIf")]
    FailureIf,
    /// Before the node starts: succeed without ticking it when the script is true.
    #[serde(rename = "_successIf")]
    SuccessIf,
    /// Before the node starts: skip it (status `Skipped`) when the script is true.
    #[serde(rename = "_skipIf")]
    SkipIf,
    /// Before the node starts, skip it when the script is false; while it runs, halt it and
    /// skip it when the script turns false.
    #[serde(rename = "_while")]
    While,
    /// After the node succeeded.
    #[serde(rename = "_onSuccess")]
    OnSuccess,
    /// After the node failed.
    #[serde(rename = "_onFailure")]
    OnFailure,
    /// After the node was halted while running.
    #[serde(rename = "_onHalted")]
    OnHalted,
    /// After the node completed (success or failure), after `_onSuccess` / `_onFailure`.
    #[serde(rename = "_post")]
    Post,
}

impl Hook {
    /// Every hook in BT.CPP's order of evaluation.
    pub const ALL: [Hook; 8] = [
        Hook::FailureIf,
        Hook::SuccessIf,
        Hook::SkipIf,
        Hook::While,
        Hook::OnSuccess,
        Hook::OnFailure,
        Hook::OnHalted,
        Hook::Post,
    ];

    /// The XML attribute (and string-form token), e.g. `_skipIf`.
    pub fn attribute(self) -> &'static str {
        match self {
            Hook::FailureIf => "_failureIf",
            Hook::SuccessIf => "_successIf",
            Hook::SkipIf => "_skipIf",
            Hook::While => "_while",
            Hook::OnSuccess => "_onSuccess",
            Hook::OnFailure => "_onFailure",
            Hook::OnHalted => "_onHalted",
            Hook::Post => "_post",
        }
    }

    /// The hook an attribute names, if any.
    pub fn from_attribute(name: &str) -> Option<Hook> {
        Hook::ALL.into_iter().find(|h| h.attribute() == name)
    }

    /// `true` for the four checked before a tick.
    pub fn is_pre(self) -> bool {
        self <= Hook::While
    }

    /// Position in [`Hook::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }
}

impl fmt::Display for Hook {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.attribute())
    }
}
