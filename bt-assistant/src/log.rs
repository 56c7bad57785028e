//! The session log: one JSON line per call and per event, written through serde to the
//! caller's writer and flushed per line, so memory stays bounded and a crash loses nothing.
//! [`read_events`] reads the events back.

use crate::events::Event;
use bt_core::prelude::*;
use serde::{Deserialize, Serialize};
use std::io::{BufRead, Write};
use std::sync::Mutex;
use std::time::{SystemTime, UNIX_EPOCH};

/// One line of the log.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LogLine {
    /// Seconds since the Unix epoch.
    pub t: f64,
    /// A call or an event.
    #[serde(flatten)]
    pub entry: LogEntry,
}

/// A call the caller made, or an event the session raised.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LogEntry {
    /// A call: its name and arguments.
    Call {
        /// The session method (`goals_text`, `send`, ...).
        name: String,
        /// Its arguments.
        args: serde_json::Value,
    },
    /// An event, as the caller received it.
    Event(Box<Event>),
}

/// Where a session writes its log (nowhere by default).
pub(crate) struct SessionLog {
    writer: Option<Mutex<Box<dyn Write + Send>>>,
}

impl SessionLog {
    pub(crate) fn new(writer: Option<Box<dyn Write + Send>>) -> Self {
        SessionLog {
            writer: writer.map(Mutex::new),
        }
    }

    /// Writes one line; the error, if any, for the caller to report.
    pub(crate) fn write(&self, entry: LogEntry) -> Result<(), String> {
        let Some(w) = &self.writer else {
            return Ok(());
        };
        let t = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0.0, |d| d.as_secs_f64());
        let line = serde_json::to_string(&LogLine { t, entry }).map_err(|e| e.to_string())?;
        let mut w = w
            .lock()
            .map_err(|_| "the log writer panicked".to_string())?;
        writeln!(w, "{line}")
            .and_then(|()| w.flush())
            .map_err(|e| e.to_string())
    }

    pub(crate) fn call(&self, name: &str, args: serde_json::Value) -> Result<(), String> {
        self.write(LogEntry::Call {
            name: name.into(),
            args,
        })
    }
}

/// The events of a session log, in order (calls skipped).
pub fn read_events(reader: impl BufRead, origin: &str) -> Result<Vec<Event>, CoreError> {
    let mut out = Vec::new();
    for (i, line) in reader.lines().enumerate() {
        let line = line.map_err(|e| CoreError::Io {
            path: origin.into(),
            source: e.into(),
        })?;
        if line.trim().is_empty() {
            continue;
        }
        let at = Origin::Text(format!("{origin}, line {}", i + 1));
        let l: LogLine = bt_core::text::json_from_str(&line, &at)?;
        if let LogEntry::Event(e) = l.entry {
            out.push(*e);
        }
    }
    Ok(out)
}
