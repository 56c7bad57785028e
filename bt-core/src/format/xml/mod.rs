//! BehaviorTree.CPP v4 XML, with a `<TreeNodesModel>` for Groot2.
//!
//! Mapping: Sequence/Fallback = `ReactiveSequence`/`ReactiveFallback`; SequenceWithMemory /
//! FallbackWithMemory = BT.CPP `Sequence` / `Fallback`; SequenceStar = `SequenceWithMemory`;
//! Parallel = `Parallel` (`success_count`, `failure_count`); decorators by their BT.CPP names
//! (`Repeat num_cycles`, `RetryUntilSuccessful num_attempts`, `Timeout msec` with one tick =
//! 200 ms). Leaves in compact form with ports as attributes: objects as names, vectors as
//! `;`-separated numbers.

mod infer;
mod ports;
mod read;
mod subtree;
mod write;

pub use infer::Inferred;
pub(crate) use ports::{btcpp_bool, parse_port};
pub(crate) use read::BUILT_IN;
pub use read::{XmlImport, from_str};
pub use write::{instance_paths, node_paths, to_string};

use crate::value::{ParamValue, fmt_number};

/// Milliseconds per tick used to map `Timeout(ticks)` to BT.CPP's `msec`.
pub const MSEC_PER_TICK: u32 = 200;

/// BT.CPP's reserved attributes: kept (`name`) or reported, never an error.
pub(crate) const RESERVED: &[&str] = &[
    "_skipIf",
    "_successIf",
    "_failureIf",
    "_while",
    "_onSuccess",
    "_onFailure",
    "_onHalted",
    "_post",
    "_description",
    "_autoremap",
    "_uid",
    "_fullpath",
];

/// Export options.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct XmlOptions {
    /// The `ID` of a tree that has none of its own ([`crate::tree::BehaviorTree::id`];
    /// default `MainTree`).
    pub tree_id: String,
    /// Write leaf ports (set to false for BT.CPP's port-less simple nodes; the built-in
    /// `Script` and `ScriptCondition` keep their `code`).
    pub ports: bool,
    /// Write the `<TreeNodesModel>`.
    pub model: bool,
    /// Write the tree as BT.CPP's loggers and Groot2's monitor send it (`WriteTreeToXML`
    /// with metadata): every node with its `name` and `_uid` (its pre-order position plus
    /// one, SubTrees counted where they stand), one `<BehaviorTree>` per SubTree instance
    /// with its `_fullpath`. Not meant to be read back.
    pub uids: bool,
}

impl Default for XmlOptions {
    fn default() -> Self {
        XmlOptions {
            tree_id: "MainTree".into(),
            ports: true,
            model: true,
            uids: false,
        }
    }
}

/// The XML text of a parameter value.
pub fn value_text(v: &ParamValue) -> String {
    match v {
        ParamValue::Object(s) | ParamValue::Text(s) => s.clone(),
        ParamValue::Vec3(a) => a
            .iter()
            .map(|x| fmt_number(*x))
            .collect::<Vec<_>>()
            .join(";"),
        ParamValue::Vec2(a) => a
            .iter()
            .map(|x| fmt_number(*x))
            .collect::<Vec<_>>()
            .join(";"),
        ParamValue::Angle(x) | ParamValue::Float(x) => fmt_number(*x),
        ParamValue::Int(i) => i.to_string(),
        ParamValue::Bool(b) => b.to_string(),
    }
}
