//! What a library says about ports beyond their type, and the controls and decorators of
//! a robot's own that it declares (docs/interop.md, "Nodes of your own robot").

use super::ParamSpec;
use serde::{Deserialize, Serialize};

/// Which way a port passes data between a node and the blackboard.
#[derive(
    Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum PortDirection {
    /// The node reads it (BT.CPP `input_port`); a bound entry must exist when it runs.
    #[default]
    Input,
    /// The node writes it (`output_port`); a bound entry need not exist before.
    Output,
    /// Both (`inout_port`).
    InOut,
}

impl PortDirection {
    /// Whether this is an input port (the default, left out of files).
    pub fn is_input(&self) -> bool {
        *self == PortDirection::Input
    }

    /// BT.CPP's element for such a port in a `<TreeNodesModel>`.
    pub fn element(self) -> &'static str {
        match self {
            PortDirection::Input => "input_port",
            PortDirection::Output => "output_port",
            PortDirection::InOut => "inout_port",
        }
    }
}

/// A control or decorator of the robot's own (or Nav2's), declared by its model ID and
/// ports so that trees using it load ([`crate::tree::Custom`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CustomSpec {
    /// BT.CPP model ID, e.g. `PipelineSequence`.
    pub model_id: String,
    /// Control or decorator.
    pub category: crate::tree::CustomCategory,
    /// What it does, for editors.
    #[serde(default)]
    pub description: String,
    /// Its ports (their values stay text as written).
    #[serde(default)]
    pub ports: Vec<ParamSpec>,
}
