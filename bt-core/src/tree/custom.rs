//! Controls and decorators that are not BT.CPP built-ins: a robot's own (`<Control
//! ID="..."/>`), or Nav2's (`PipelineSequence`, `RecoveryNode`, `RoundRobin`,
//! `RateController`, ...). They are kept with their model ID and their attributes as
//! written, exported as read, and never changed by the assistant (docs/interop.md, "Nodes
//! of your own robot"). The executor ticks the Nav2 nodes whose semantics it knows and
//! refuses the others by name.

use serde::{Deserialize, Serialize};

/// Whether a custom node has one child or several.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum CustomCategory {
    /// One or more children.
    Control,
    /// Exactly one child.
    Decorator,
}

impl CustomCategory {
    /// BT.CPP's element name for the category (`Control`, `Decorator`).
    pub fn element(self) -> &'static str {
        match self {
            CustomCategory::Control => "Control",
            CustomCategory::Decorator => "Decorator",
        }
    }
}

/// One attribute of a custom node: a port and its text as written (a literal or a
/// blackboard entry `{key}`; BT.CPP converts it when the node runs).
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CustomPort {
    /// The port's name.
    pub name: String,
    /// The attribute's text.
    pub value: String,
}

/// A control or decorator known only by its BT.CPP model ID.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Custom {
    /// The node's model ID, e.g. `PipelineSequence`.
    pub model_id: String,
    /// Control or decorator.
    pub category: CustomCategory,
    /// The ports the node sets, in the author's order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub ports: Vec<CustomPort>,
}

impl Custom {
    /// A custom node with ports given as (name, text) pairs.
    pub fn new<'a>(
        model_id: &str,
        category: CustomCategory,
        ports: impl IntoIterator<Item = (&'a str, &'a str)>,
    ) -> Self {
        Custom {
            model_id: model_id.to_string(),
            category,
            ports: ports
                .into_iter()
                .map(|(name, value)| CustomPort {
                    name: name.to_string(),
                    value: value.to_string(),
                })
                .collect(),
        }
    }

    /// The text of port `name`, if set.
    pub fn port(&self, name: &str) -> Option<&str> {
        self.ports
            .iter()
            .find(|p| p.name == name)
            .map(|p| p.value.as_str())
    }
}

/// BT.CPP's `<SubTree ID="...">`: a tree of the same file, inlined as this node's one
/// child and ticked in a blackboard scope of its own. Each port maps an entry of the
/// subtree to one of the parent's (`{key}`, `{=}`, `{@key}` for the root) or sets it to a
/// literal text; with `autoremap` every entry it does not map (and whose name does not
/// start with `_`) is the parent's entry of the same name. docs/interop.md, "SubTrees".
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SubTree {
    /// The `<BehaviorTree ID>` it instantiates.
    pub id: String,
    /// The port remappings and literal values, in the author's order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub ports: Vec<CustomPort>,
    /// BT.CPP's `_autoremap`.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub autoremap: bool,
}
