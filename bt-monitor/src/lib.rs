//! BehaviorTree.CPP's monitoring formats for any betr run, so the tools BT.CPP users already
//! have (Groot2's log replay) can watch one (docs/monitor.md).
//!
//! - [`btlog`]: BT.CPP's `FileLogger2` files (`.btlog`): the tree as XML with node UIDs,
//!   the start time and every node status transition, written from an
//!   [`Executor`](bt_core::tick::Executor)'s transition record and read back.
//! - `db3` (feature `db3`, on by default): BT.CPP's SQLite logger files (`.db3`), any
//!   log written as a session of one and every session read back.
//! - `groot` (feature `groot`, on by default): Groot2's live monitor and debugger, BT.CPP's
//!   `Groot2Publisher` protocol over ZeroMQ: the tree, the node statuses, the blackboards,
//!   breakpoints and replace hooks.
//!
//! ```
//! use bt_core::prelude::*;
//! use bt_core::testing::{ScriptedWorld, scripted_library};
//! use bt_monitor::btlog::{BtLog, Recorder};
//! let lib = scripted_library();
//! let tree = import("s( c? a! )", &lib, Format::StringForm, &Origin::Code)?.tree;
//! let mut exec = Executor::new(&tree, &lib)?;
//! let mut log = Recorder::new(&tree, &lib, &mut exec, 1_700_000_000_000_000);
//! let mut world = ScriptedWorld::new();
//! for tick in 1..=2 {
//!     exec.tick(&mut world)?;
//!     log.record(&mut exec, tick * 200_000); // 200 ms a tick
//! }
//! let bytes = log.finish().to_bytes();
//! let back = BtLog::from_bytes(&bytes)?;
//! assert!(back.xml.contains(r#"_uid="2""#));
//! // Sequence RUNNING, c SUCCESS, a SUCCESS, Sequence SUCCESS, then each back to IDLE.
//! assert_eq!(back.transitions[0].uid, 1);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod btlog;
#[cfg(feature = "db3")]
pub mod db3;
#[cfg(feature = "groot")]
pub mod groot;
#[cfg(any(feature = "groot", feature = "db3"))]
mod uids;

/// What can go wrong reading a monitor file, serving a run or asking a monitor.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum MonitorError {
    /// The bytes are not a log of this kind, or are cut short.
    #[error("not a BT.CPP FileLogger2 log: {0}")]
    BadLog(String),
    /// A SQLite log could not be written or read.
    #[error("BT.CPP SQLite log: {0}")]
    Db3(String),
    /// The Groot2 monitor server could not start.
    #[error("the Groot2 monitor cannot serve: {0}")]
    Server(String),
    /// A request to a monitor (ours or BT.CPP's) got no reply.
    #[error("Groot2 monitor request: {0}")]
    Request(String),
}
