//! Recording and replaying exchanges, for tests and reproducible runs. A recording is a JSON
//! lines file: one `{"request": ..., "reply": ...}` per exchange.

use crate::error::LlmError;
use crate::model::{ChatReply, ChatRequest, LanguageModel};
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};

/// One recorded exchange.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Exchange {
    /// What was asked.
    pub request: ChatRequest,
    /// What came back.
    pub reply: ChatReply,
}

/// Passes requests to a model and appends every exchange to a file.
#[derive(Debug)]
pub struct Recorder<M> {
    inner: M,
    path: PathBuf,
}

impl<M: LanguageModel> Recorder<M> {
    /// Records `inner`'s exchanges into `path` (appending).
    pub fn new(inner: M, path: &Path) -> Self {
        Recorder {
            inner,
            path: path.to_path_buf(),
        }
    }
}

impl<M: LanguageModel> LanguageModel for Recorder<M> {
    fn complete(&mut self, request: &ChatRequest) -> Result<ChatReply, LlmError> {
        let reply = self.inner.complete(request)?;
        let io = |e: std::io::Error| LlmError::Io {
            path: self.path.display().to_string(),
            message: e.to_string(),
        };
        let line = serde_json::to_string(&Exchange {
            request: request.clone(),
            reply: reply.clone(),
        })
        .map_err(|e| LlmError::Io {
            path: self.path.display().to_string(),
            message: e.to_string(),
        })?;
        let mut f = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&self.path)
            .map_err(io)?;
        writeln!(f, "{line}").map_err(io)?;
        Ok(reply)
    }
}

/// Answers from a recording: the first unused exchange whose messages equal the request's.
#[derive(Debug, Clone)]
pub struct Replayer {
    exchanges: Vec<(Exchange, bool)>,
    origin: String,
}

impl Replayer {
    /// Loads a recording file.
    pub fn from_path(path: &Path) -> Result<Self, LlmError> {
        let text = std::fs::read_to_string(path).map_err(|e| LlmError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_str(&text, &path.display().to_string())
    }

    /// Parses a recording; `origin` names it in errors.
    pub fn from_str(text: &str, origin: &str) -> Result<Self, LlmError> {
        let mut exchanges = Vec::new();
        for (i, line) in text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty())
        {
            let e: Exchange = serde_json::from_str(line)
                .map_err(|e| LlmError::Replay(format!("{origin}:{}: {e}", i + 1)))?;
            exchanges.push((e, false));
        }
        Ok(Replayer {
            exchanges,
            origin: origin.to_string(),
        })
    }

    /// Exchanges not yet replayed.
    pub fn remaining(&self) -> usize {
        self.exchanges.iter().filter(|(_, used)| !used).count()
    }
}

impl LanguageModel for Replayer {
    fn complete(&mut self, request: &ChatRequest) -> Result<ChatReply, LlmError> {
        match self
            .exchanges
            .iter_mut()
            .find(|(e, used)| !*used && e.request.messages == request.messages)
        {
            Some((e, used)) => {
                *used = true;
                Ok(e.reply.clone())
            }
            None => {
                let last = request
                    .messages
                    .last()
                    .map(|m| m.content.chars().take(80).collect::<String>())
                    .unwrap_or_default();
                Err(LlmError::Replay(format!(
                    "{} has no answer for the request ending {last:?}",
                    self.origin
                )))
            }
        }
    }
}
