//! BT.CPP's `FileLogger2` format (`.btlog`, what Groot2 replays), as BT.CPP 4.8 writes it:
//! the 18 bytes `BTCPP4-FileLogger2`, a protocol byte (1), the XML's length (4 bytes,
//! little-endian) and the XML of the tree with node UIDs, the start time (8 bytes,
//! microseconds since the Unix epoch), then one 9-byte record per transition: microseconds
//! since the start (6 bytes), the node's UID (2 bytes) and its new status (1 byte: IDLE 0,
//! RUNNING 1, SUCCESS 2, FAILURE 3, SKIPPED 4). Every number is little-endian.

use crate::MonitorError;
use bt_core::format::xml::{XmlOptions, to_string as to_xml};
use bt_core::prelude::*;
use bt_core::tick::Executor;

const MAGIC: &[u8] = b"BTCPP4-FileLogger2";
const PROTOCOL: u8 = 1;

/// BT.CPP's code of a status (`None` is IDLE).
pub fn status_code(status: Option<Status>) -> u8 {
    match status {
        None => 0,
        Some(Status::Running) => 1,
        Some(Status::Success) => 2,
        Some(Status::Failure) => 3,
        Some(Status::Skipped) => 4,
    }
}

/// The status of BT.CPP's code `code` (`Some(None)` is IDLE), `None` for no status.
pub fn status_of(code: u8) -> Option<Option<Status>> {
    Some(match code {
        0 => None,
        1 => Some(Status::Running),
        2 => Some(Status::Success),
        3 => Some(Status::Failure),
        4 => Some(Status::Skipped),
        _ => return None,
    })
}

/// One status change of a log.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LoggedTransition {
    /// Microseconds since the log's start.
    pub time_us: u64,
    /// The node's UID (its pre-order position plus one).
    pub uid: u16,
    /// Its new status; `None` is IDLE.
    pub status: Option<Status>,
}

/// A whole log: the tree, when it started, what changed.
#[derive(Debug, Clone, PartialEq)]
pub struct BtLog {
    /// The tree as BT.CPP writes it for loggers (`XmlOptions::uids`).
    pub xml: String,
    /// Microseconds since the Unix epoch when the log started.
    pub start_us: i64,
    /// Every transition, in order.
    pub transitions: Vec<LoggedTransition>,
}

impl BtLog {
    /// The file's bytes. Times beyond 6 bytes (about 8.9 years) are cut as BT.CPP cuts
    /// them.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(35 + self.xml.len() + 9 * self.transitions.len());
        out.extend_from_slice(MAGIC);
        out.push(PROTOCOL);
        out.extend_from_slice(&(self.xml.len() as u32).to_le_bytes());
        out.extend_from_slice(self.xml.as_bytes());
        out.extend_from_slice(&self.start_us.to_le_bytes());
        for t in &self.transitions {
            out.extend_from_slice(&t.time_us.to_le_bytes()[..6]);
            out.extend_from_slice(&t.uid.to_le_bytes());
            out.push(status_code(t.status));
        }
        out
    }

    /// Reads a log, naming what is wrong (the byte offset of a bad record).
    pub fn from_bytes(bytes: &[u8]) -> Result<BtLog, MonitorError> {
        let bad = |m: String| MonitorError::BadLog(m);
        if !bytes.starts_with(MAGIC) {
            return Err(bad("it does not start with BTCPP4-FileLogger2".into()));
        }
        let mut at = MAGIC.len();
        let take = |at: &mut usize, n: usize, what: &str| -> Result<&[u8], MonitorError> {
            let part = bytes
                .get(*at..*at + n)
                .ok_or_else(|| bad(format!("it ends at byte {} inside {what}", bytes.len())))?;
            *at += n;
            Ok(part)
        };
        let protocol = take(&mut at, 1, "the protocol byte")?[0];
        if protocol != PROTOCOL {
            return Err(bad(format!("protocol {protocol} is not 1")));
        }
        let len = take(&mut at, 4, "the XML's length")?;
        let len = u32::from_le_bytes([len[0], len[1], len[2], len[3]]) as usize;
        let xml = std::str::from_utf8(take(&mut at, len, "the XML")?)
            .map_err(|e| bad(format!("the XML is not UTF-8: {e}")))?
            .to_string();
        let mut start = [0u8; 8];
        start.copy_from_slice(take(&mut at, 8, "the start time")?);
        let start_us = i64::from_le_bytes(start);
        let rest = &bytes[at..];
        if !rest.len().is_multiple_of(9) {
            return Err(bad(format!(
                "{} bytes of transitions after byte {at} are not whole 9-byte records",
                rest.len()
            )));
        }
        let transitions = rest
            .chunks(9)
            .enumerate()
            .map(|(k, r)| {
                let mut time = [0u8; 8];
                time[..6].copy_from_slice(&r[..6]);
                let status = status_of(r[8]).ok_or_else(|| {
                    bad(format!(
                        "status {} at byte {} is no status",
                        r[8],
                        at + 9 * k + 8
                    ))
                })?;
                Ok(LoggedTransition {
                    time_us: u64::from_le_bytes(time),
                    uid: u16::from_le_bytes([r[6], r[7]]),
                    status,
                })
            })
            .collect::<Result<_, MonitorError>>()?;
        Ok(BtLog {
            xml,
            start_us,
            transitions,
        })
    }
}

/// The nodes' statuses at one time of a log: what an editor shows for that moment.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LogFrame {
    /// Microseconds since the log's start.
    pub time_us: u64,
    /// By UID (ascending): each node whose status is not IDLE at the end of this time (a
    /// node still RUNNING from before included), and each node that went IDLE during it,
    /// with the last status it had before (a node reset at the end of a tick still shows
    /// how it ended).
    pub statuses: Vec<(u16, Status)>,
}

impl BtLog {
    /// The log as frames, one per distinct time (one per tick for betr's logs).
    pub fn frames(&self) -> Vec<LogFrame> {
        use std::collections::BTreeMap;
        let mut frames: Vec<LogFrame> = Vec::new();
        // The statuses that are not IDLE now, and what the frame being built shows.
        let mut now: BTreeMap<u16, Status> = BTreeMap::new();
        let mut shown = now.clone();
        let mut time = None;
        for t in &self.transitions {
            if time.is_some_and(|at| at != t.time_us) {
                frames.push(LogFrame {
                    time_us: time.unwrap_or_default(),
                    statuses: std::mem::replace(&mut shown, now.clone())
                        .into_iter()
                        .collect(),
                });
            }
            time = Some(t.time_us);
            match t.status {
                Some(s) => {
                    now.insert(t.uid, s);
                    shown.insert(t.uid, s);
                }
                None => {
                    now.remove(&t.uid);
                }
            }
        }
        if let Some(at) = time {
            frames.push(LogFrame {
                time_us: at,
                statuses: shown.into_iter().collect(),
            });
        }
        frames
    }
}

/// Builds a log from a run: made before the first tick (it turns the executor's
/// transition record on), then [`Recorder::record`] after each tick (and after a halt).
#[derive(Debug)]
pub struct Recorder {
    log: BtLog,
}

impl Recorder {
    /// A log of `tree` run by `exec`, started at `start_us` (microseconds since the Unix
    /// epoch; pass a fixed time for reproducible files).
    pub fn new(
        tree: &BehaviorTree,
        library: &NodeLibrary,
        exec: &mut Executor,
        start_us: i64,
    ) -> Recorder {
        exec.record_transitions(true);
        let opts = XmlOptions {
            uids: true,
            ..XmlOptions::default()
        };
        Recorder {
            log: BtLog {
                xml: to_xml(tree, library, &opts),
                start_us,
                transitions: Vec::new(),
            },
        }
    }

    /// Adds the transitions since the last call, at `time_us` microseconds since the start.
    pub fn record(&mut self, exec: &mut Executor, time_us: u64) {
        self.add(&exec.take_transitions(), time_us);
    }

    /// Adds `transitions` (taken from the executor by the caller, who may pass them on to
    /// a live monitor too) at `time_us` microseconds since the start.
    pub fn add(&mut self, transitions: &[bt_core::tick::Transition], time_us: u64) {
        self.log
            .transitions
            .extend(transitions.iter().map(|t| LoggedTransition {
                time_us,
                uid: u16::try_from(t.index + 1).unwrap_or(u16::MAX),
                status: t.status,
            }));
    }

    /// The log.
    pub fn finish(self) -> BtLog {
        self.log
    }
}
