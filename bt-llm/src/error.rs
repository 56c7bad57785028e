//! Errors of bt-llm. None of them ever contains an API key.

use thiserror::Error;

/// Errors of language-model clients.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum LlmError {
    /// The server answered with an error status.
    #[error("{url}: HTTP {status}: {detail}")]
    Status {
        /// The endpoint.
        url: String,
        /// HTTP status.
        status: u16,
        /// The start of the body, or a hint (e.g. "check OPENAI_API_KEY" for 401).
        detail: String,
    },
    /// No answer within the timeout.
    #[error("{url}: no answer within {seconds} s")]
    Timeout {
        /// The endpoint.
        url: String,
        /// The timeout.
        seconds: f64,
    },
    /// The connection failed.
    #[error("{url}: {message}")]
    Transport {
        /// The endpoint.
        url: String,
        /// What failed.
        message: String,
    },
    /// The answer was not the chat-completions JSON expected.
    #[error("{url}: malformed answer: {message}")]
    Malformed {
        /// The endpoint.
        url: String,
        /// What is wrong, with the start of the body.
        message: String,
    },
    /// The client is not configured (no base URL, no model...).
    #[error("language model configuration: {0}")]
    Config(String),
    /// A replaying client has no recorded answer for a request.
    #[error("replay: {0}")]
    Replay(String),
    /// A recording could not be read or written.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// What the OS said.
        message: String,
    },
}
