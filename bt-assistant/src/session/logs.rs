//! A tree's run written as BT.CPP logs it, for Groot2's replay or betr's editor: the
//! session's replay with every node status transition recorded, or served live to Groot2
//! (docs/monitor.md).

use super::{Session, tree_json};
use crate::domain::Domain;
use crate::error::SessionError;
use bt_core::format::xml::MSEC_PER_TICK;
use bt_core::prelude::*;
use bt_monitor::btlog::Recorder;
use std::path::Path;

impl<D: Domain> Session<D> {
    /// [`Session::replay`], also writing the run to `path` as BT.CPP logs it: a `.btlog`
    /// (FileLogger2) is written anew, a `.db3` or `.btdb` (the SQLite logger) gets the run
    /// as one more session. A tick is 200 ms of the log's clock, which starts now.
    pub fn replay_to_file(
        &self,
        tree: &BehaviorTree,
        every: u64,
        path: &Path,
    ) -> Result<crate::Replay, SessionError> {
        self.call(
            "replay_to_file",
            serde_json::json!({"tree": tree_json(tree), "every": every, "path": path.display().to_string()}),
        );
        let refused = |why: String| SessionError::Refused {
            call: "replay_to_file",
            why,
        };
        let kind = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        if !matches!(kind, "btlog" | "db3" | "btdb") {
            return Err(refused(format!(
                "{}: a log is a .btlog, .db3 or .btdb file",
                path.display()
            )));
        }
        self.checked(tree)?;
        let library = self.domain.library();
        let start = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| i64::try_from(d.as_micros()).unwrap_or(i64::MAX));
        // Made before the first tick, fed after each: both closures hold it.
        let recorder = std::cell::RefCell::new(None);
        let replay = crate::replay::replay_watched(
            &*self.domain,
            tree,
            every,
            &mut |episode| {
                *recorder.borrow_mut() = episode
                    .executor()
                    .map(|exec| Recorder::new(tree, library, exec, start));
            },
            &mut |episode| {
                if let (Some(log), Some(exec)) =
                    (recorder.borrow_mut().as_mut(), episode.executor())
                {
                    let tick = exec.report().tick;
                    log.record(
                        exec,
                        tick.saturating_sub(1) * u64::from(MSEC_PER_TICK) * 1000,
                    );
                }
            },
        )?;
        let log = recorder
            .into_inner()
            .ok_or_else(|| {
                refused(format!(
                    "domain {:?}: its episodes show no executor to log",
                    self.domain.name()
                ))
            })?
            .finish();
        match kind {
            "btlog" => std::fs::write(path, log.to_bytes())
                .map_err(|e| refused(format!("{}: {e}", path.display())))?,
            _ => {
                bt_monitor::db3::write_db3(path, &log, tree, library, true)
                    .map_err(|e| refused(e.to_string()))?;
            }
        }
        Ok(replay)
    }

    /// [`Session::replay`], served live to Groot2 (or any client of BT.CPP's monitor
    /// protocol) by `publisher`, which must have been bound for this `tree` and the
    /// session's library: statuses and the blackboard after every tick, the hooks acting on
    /// the run (a breakpoint pauses the replay until unlocked, a replace hook forces a
    /// node's status), one tick each `pace`.
    #[cfg(feature = "groot")]
    pub fn replay_to_groot(
        &self,
        tree: &BehaviorTree,
        every: u64,
        publisher: &bt_monitor::groot::Groot2Publisher,
        pace: std::time::Duration,
    ) -> Result<crate::Replay, SessionError> {
        self.call(
            "replay_to_groot",
            serde_json::json!({"tree": tree_json(tree), "every": every,
                "port": publisher.port(), "pace_ms": pace.as_millis()}),
        );
        let refused = |why: String| SessionError::Refused {
            call: "replay_to_groot",
            why,
        };
        self.checked(tree)?;
        let library = self.domain.library();
        if !publisher.serves(tree, library) {
            return Err(refused(format!(
                "the publisher on port {} serves another tree",
                publisher.port()
            )));
        }
        let watched = std::cell::Cell::new(false);
        let replay = crate::replay::replay_watched(
            &*self.domain,
            tree,
            every,
            &mut |episode| {
                if let Some(exec) = episode.executor() {
                    exec.observe(Some(publisher.observer()));
                    watched.set(true);
                }
            },
            &mut |episode| {
                if let Some(exec) = episode.executor() {
                    publisher.publish_blackboard(exec.blackboard());
                }
                std::thread::sleep(pace);
            },
        )?;
        if !watched.get() {
            return Err(refused(format!(
                "domain {:?}: its episodes show no executor to watch",
                self.domain.name()
            )));
        }
        Ok(replay)
    }
}
