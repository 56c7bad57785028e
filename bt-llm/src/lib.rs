//! # bt-llm
//!
//! Language models for betr: a [`LanguageModel`] interface with an OpenAI-compatible HTTP
//! client, a recorder and a replayer; prompts for goal translation and resolution; a
//! tolerant answer parser; and offline implementations of both roles, the defaults when no
//! model is configured.
//!
//! - `model`: messages, requests, replies, the trait.
//! - `openai`: [`OpenAiClient`], configured in code or from `BETR_LLM_BASE_URL`,
//!   `BETR_LLM_MODEL` and `OPENAI_API_KEY`; retries on 429 and 5xx with backoff (feature
//!   `http`, on by default).
//! - `record`: [`Recorder`] and [`Replayer`] (JSON lines files).
//! - `prompts`, `answer`: what is asked and how answers are read.
//! - `roles`: [`LlmGoalTranslator`], [`LlmResolver`].
//! - `offline`: [`OfflineGoalParser`], [`OfflineResolver`].
//!
//! ```
//! use bt_core::goals::{GoalTranslator, SceneInfo, SceneObject};
//! use bt_llm::OfflineGoalParser;
//!
//! let obj = |name: &str, movable, container| SceneObject {
//!     name: name.into(), movable, container, position: [0.0; 3], half_extents: [0.03; 3] };
//! let scene = SceneInfo { objects: vec![obj("green cube", true, false), obj("bowl", false, true)],
//!     right: [0.0, 1.0], front: [1.0, 0.0], ..SceneInfo::default() };
//! let p = OfflineGoalParser.translate("put the green cube in the bowl", &scene)?;
//! assert_eq!(p.conditions.len(), 1);
//! assert!(p.rejected.is_empty());
//! # Ok::<(), bt_core::CoreError>(())
//! ```

mod answer;
mod error;
mod model;
mod offline;
#[cfg(feature = "http")]
mod openai;
mod prompts;
mod record;
mod roles;
mod tree_writer;

pub use answer::parse_answer;
pub use error::LlmError;
pub use model::{ChatReply, ChatRequest, LanguageModel, Message, Role, Usage};
pub use offline::{LibraryGoalParser, OfflineGoalParser, OfflineResolver, offline_translator};
#[cfg(feature = "http")]
pub use openai::{OpenAiClient, OpenAiConfig};
pub use prompts::TEMPERATURE;
pub use record::{Exchange, Recorder, Replayer};
pub use roles::{LlmGoalTranslator, LlmResolver};
pub use tree_writer::{LlmTreeWriter, WrittenTree, parse_tree_answer};
