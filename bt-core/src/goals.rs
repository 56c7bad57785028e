//! Interfaces of the goal translator and the resolver, implemented by bt-llm and used by
//! bt-planner and bt-assistant.

use crate::error::CoreError;
use crate::library::NodeLibrary;
use crate::tree::{BehaviorTree, Control, Leaf, Node, NodeId, NodeKind};
use serde::{Deserialize, Serialize};

/// One object of a scene as a language model or parser needs to know it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SceneObject {
    /// Name as used in leaves.
    pub name: String,
    /// Whether it can be grasped.
    pub movable: bool,
    /// Whether it can contain objects.
    pub container: bool,
    /// Where it is at the start (centre; base centre for containers), metres.
    #[serde(default)]
    pub position: [f64; 3],
    /// Half extents of its bounding box, metres.
    #[serde(default)]
    pub half_extents: [f64; 3],
}

/// What translators and resolvers know of a scene.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SceneInfo {
    /// The objects.
    pub objects: Vec<SceneObject>,
    /// The task's description in plain words.
    pub description: String,
    /// In which frame a person's relative words (left, behind...) are meant, in words.
    #[serde(default)]
    pub relative_words: String,
    /// The direction, in the world frame (x, y), of a person's "right".
    #[serde(default)]
    pub right: [f64; 2],
    /// The direction, in the world frame (x, y), of a person's "in front of".
    #[serde(default)]
    pub front: [f64; 2],
}

/// A line of an answer that did not become a condition, with the reason.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Rejected {
    /// The line as given.
    pub line: String,
    /// Why it was refused.
    pub reason: String,
}

/// Words that read more than one way ("its" after two objects, a tower listed with no
/// order): the reading the conditions follow, and the others, for the user to settle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Ambiguity {
    /// The words, as given.
    pub line: String,
    /// The reading the conditions follow, in words.
    pub chosen: String,
    /// The other readings.
    pub alternatives: Vec<String>,
}

/// Conditions proposed by a translator or resolver, with what was refused.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Proposal {
    /// Conditions, in the order they should hold: condition leaves, or an Inverter over one
    /// for a negated condition (`~grasped "x"?`).
    pub conditions: Vec<Node>,
    /// Lines that were understood but refused (a condition outside the library, an
    /// object that cannot be moved, a container that is none), with the reasons.
    pub rejected: Vec<Rejected>,
    /// Parts of the text that were not understood at all, with the reasons: the user's
    /// words to rephrase (docs/protocol.md's `goals_translated.unparsed`).
    pub unparsed: Vec<Rejected>,
    /// Words read one way of several (docs/protocol.md's `goals_translated.ambiguous`).
    pub ambiguous: Vec<Ambiguity>,
    /// The method's reasoning, if it gave any.
    pub reasoning: String,
}

/// Turns goal text into goal conditions.
pub trait GoalTranslator {
    /// Translates `text` for `scene`.
    fn translate(&mut self, text: &str, scene: &SceneInfo) -> Result<Proposal, CoreError>;

    /// The user enabled only `skills` for the AI: propose (and prompt with) only these
    /// behaviours. A method that proposes from fixed rules may ignore it (the default).
    fn restrict_to(&mut self, skills: &crate::library::NodeLibrary) {
        let _ = skills;
    }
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
    /// The goal conditions the plan is for, in the string form.
    #[serde(default)]
    pub goals: Vec<String>,
}

/// Proposes conditions missing before a failing action.
pub trait Resolver {
    /// Conditions to insert before `failure.action`.
    fn resolve(&mut self, failure: &PlanFailure, scene: &SceneInfo) -> Result<Proposal, CoreError>;

    /// The user enabled only `skills` for the AI, as [`GoalTranslator::restrict_to`].
    fn restrict_to(&mut self, skills: &crate::library::NodeLibrary) {
        let _ = skills;
    }
}

/// The goal conditions of a tree: the root's condition children and the first child of each
/// root-level Fallback.
pub fn goal_conditions(tree: &BehaviorTree) -> Vec<NodeId> {
    let root = tree.root();
    let tops: Vec<&Node> = if matches!(root.kind(), NodeKind::Control(_)) {
        root.children().iter().collect()
    } else {
        vec![root]
    };
    tops.into_iter()
        .filter_map(|n| match n.kind() {
            NodeKind::Leaf(_) => Some(n.id()),
            NodeKind::Control(Control::Fallback | Control::FallbackWithMemory) => n
                .children()
                .first()
                .filter(|c| c.as_leaf().is_some())
                .map(Node::id),
            _ => None,
        })
        .collect()
}

/// The goal conditions of `tree` ([`goal_conditions`]), each in the string form.
pub fn goal_texts(tree: &BehaviorTree, library: &NodeLibrary) -> Vec<String> {
    goal_conditions(tree)
        .iter()
        .filter_map(|id| tree.find(*id).and_then(Node::as_leaf))
        .map(|l| crate::format::string::leaf_to_string(l, library))
        .collect()
}
