//! Checkpoints: a session writes the state of its run to a file at a bounded
//! interval ([`crate::SessionBuilder::checkpoint_to`]), each write to a temporary name
//! renamed over the last, so a kill (even `kill -9`) leaves a whole checkpoint; a new
//! session continues from it with [`crate::Session::resume`]: the optimiser's state
//! ([`Suggester::snapshot`]: GP's population and generator, BO's samples), the run's counts
//! (so the budget counts the whole run) and the session's best tree.

use crate::config::Config;
use bt_core::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The format version of checkpoint files.
pub(crate) const CHECKPOINT_VERSION: u32 = 1;

/// A session's run, as a checkpoint file holds it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Checkpoint {
    /// The format version: 1 (a file of another version is refused when read).
    pub version: u32,
    /// The domain's name (a task, say): a resume on another domain is refused.
    pub domain: String,
    /// The session's settings and method parameters.
    pub config: Config,
    /// The goals the run scores against (none: the domain's own).
    pub goals: Option<BehaviorTree>,
    /// The run being optimised.
    pub run: RunCheckpoint,
    /// The session's best tree and its score's value, when there was one.
    pub best: Option<(BehaviorTree, f64)>,
}

/// The optimising run of a [`Checkpoint`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunCheckpoint {
    /// The optimiser (`gp`, `bo` or a registered name).
    pub method: String,
    /// Whether structure changes were on.
    pub allow_structure: bool,
    /// The run's seed (the planned tree), as the optimiser was initialised with it.
    pub seed: BehaviorTree,
    /// Steps the driver ran.
    pub iterations: u64,
    /// Evaluations the run used, its seed's included.
    pub evaluations: u64,
    /// Wall time the run had used, seconds.
    pub seconds: f64,
    /// [`Suggester::snapshot`] of the optimiser.
    pub optimiser: serde_json::Value,
}

impl Checkpoint {
    /// Reads a checkpoint file; an unreadable or foreign file is an error naming it.
    pub fn load(path: &Path) -> Result<Checkpoint, CoreError> {
        let text = std::fs::read_to_string(path).map_err(|e| CoreError::Io {
            path: path.display().to_string(),
            source: e.into(),
        })?;
        let origin = Origin::File(path.display().to_string());
        let c: Checkpoint = bt_core::text::json_from_str(&text, &origin)?;
        if c.version != CHECKPOINT_VERSION {
            return Err(CoreError::Parse {
                origin,
                message: format!(
                    "checkpoint version {} is not supported (expected {CHECKPOINT_VERSION})",
                    c.version
                ),
            });
        }
        Ok(c)
    }

    /// Writes the checkpoint to a temporary file beside `path`, flushed, then renamed
    /// over `path`.
    pub fn save(&self, path: &Path) -> Result<(), CoreError> {
        let io = |e: std::io::Error| CoreError::Io {
            path: path.display().to_string(),
            source: e.into(),
        };
        let text = serde_json::to_string(self).map_err(|e| io(std::io::Error::other(e)))?;
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        let mut tmp = tempfile::NamedTempFile::new_in(dir).map_err(io)?;
        std::io::Write::write_all(&mut tmp, text.as_bytes()).map_err(io)?;
        tmp.as_file().sync_all().map_err(io)?;
        tmp.persist(path).map_err(|e| io(e.error))?;
        Ok(())
    }
}
