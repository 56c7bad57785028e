//! Interfaces of the goal translator and the resolver, implemented by bt-llm and used by
//! bt-planner and bt-assistant.

use crate::error::CoreError;
use crate::tree::Leaf;
use serde::{Deserialize, Serialize};

/// One object of a scene as a language model or parser needs to know it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneObject {
    /// Name as used in leaves.
    pub name: String,
    /// Whether it can be grasped.
    pub movable: bool,
    /// Whether it can contain objects.
    pub container: bool,
}

/// What translators and resolvers know of a scene.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SceneInfo {
    /// The objects.
    pub objects: Vec<SceneObject>,
    /// The task's description in plain words.
    pub description: String,
}

/// A line of an answer that did not become a condition, with the reason.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Rejected {
    /// The line as given.
    pub line: String,
    /// Why it was refused.
    pub reason: String,
}

/// Conditions proposed by a translator or resolver, with what was refused.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Proposal {
    /// Conditions, in the order they should hold.
    pub conditions: Vec<Leaf>,
    /// Lines that were not understood.
    pub rejected: Vec<Rejected>,
    /// The method's reasoning, if it gave any.
    pub reasoning: String,
}

/// Turns goal text into goal conditions.
pub trait GoalTranslator {
    /// Translates `text` for `scene`.
    fn translate(&mut self, text: &str, scene: &SceneInfo) -> Result<Proposal, CoreError>;
}

/// An action that failed while planning.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanFailure {
    /// The failing action.
    pub action: Leaf,
    /// The world's failure message.
    pub message: String,
    /// The object in the gripper, if any.
    pub held: Option<String>,
}

/// Proposes conditions missing before a failing action.
pub trait Resolver {
    /// Conditions to insert before `failure.action`.
    fn resolve(&mut self, failure: &PlanFailure, scene: &SceneInfo) -> Result<Proposal, CoreError>;
}
