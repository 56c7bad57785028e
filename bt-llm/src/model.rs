//! The `LanguageModel` interface: chat messages in, text and token usage out.

use crate::error::LlmError;
use serde::{Deserialize, Serialize};

/// Who says a message.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    /// Instructions.
    System,
    /// The question.
    User,
    /// A model's answer (for worked examples).
    Assistant,
}

/// One chat message.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Message {
    /// Who says it.
    pub role: Role,
    /// What is said.
    pub content: String,
}

impl Message {
    /// A system message.
    pub fn system(content: impl Into<String>) -> Self {
        Message {
            role: Role::System,
            content: content.into(),
        }
    }
    /// A user message.
    pub fn user(content: impl Into<String>) -> Self {
        Message {
            role: Role::User,
            content: content.into(),
        }
    }
}

/// A chat request.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChatRequest {
    /// The conversation.
    pub messages: Vec<Message>,
    /// Sampling temperature (the study used 0.1).
    pub temperature: f64,
}

/// Tokens used by one exchange.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Usage {
    /// Prompt tokens.
    pub prompt_tokens: u64,
    /// Completion tokens.
    pub completion_tokens: u64,
}

/// A model's answer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChatReply {
    /// The text.
    pub text: String,
    /// Token usage, when the server reports it.
    #[serde(default)]
    pub usage: Usage,
}

/// A chat model: the HTTP client, a recorder, a replayer, or a test double.
///
/// ```
/// use bt_llm::{ChatReply, ChatRequest, LanguageModel, LlmError, Usage};
/// /// Always answers the same.
/// struct Parrot(String);
/// impl LanguageModel for Parrot {
///     fn complete(&mut self, _: &ChatRequest) -> Result<ChatReply, LlmError> {
///         Ok(ChatReply { text: self.0.clone(), usage: Usage::default() })
///     }
/// }
/// let mut m = Parrot("Conditions:\n\"red cube\" in \"bowl\"?".into());
/// let r = m.complete(&ChatRequest { messages: vec![], temperature: 0.1 })?;
/// assert!(r.text.contains("bowl"));
/// # Ok::<(), LlmError>(())
/// ```
pub trait LanguageModel {
    /// Answers one request.
    fn complete(&mut self, request: &ChatRequest) -> Result<ChatReply, LlmError>;
}

impl<M: LanguageModel + ?Sized> LanguageModel for &mut M {
    fn complete(&mut self, request: &ChatRequest) -> Result<ChatReply, LlmError> {
        (**self).complete(request)
    }
}

impl<M: LanguageModel + ?Sized> LanguageModel for Box<M> {
    fn complete(&mut self, request: &ChatRequest) -> Result<ChatReply, LlmError> {
        (**self).complete(request)
    }
}
