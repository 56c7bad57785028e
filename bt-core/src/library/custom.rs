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

/// Checks a library's custom nodes: each model ID follows BT.CPP's name rules and is used
/// once, by no behaviour (`behaviour_ids`) and by none of BT.CPP's own nodes that betr
/// reads by name; each port name once.
pub(super) fn check_custom(
    custom: &[CustomSpec],
    behaviour_ids: impl Fn(&str) -> bool,
) -> Result<(), String> {
    let mut seen = std::collections::BTreeSet::new();
    for c in custom {
        let id = c.model_id.as_str();
        if !crate::text::is_valid_xml_name(id) {
            return Err(format!(
                "custom node model ID {id:?} breaks BT.CPP's name rules"
            ));
        }
        if !seen.insert(id) || behaviour_ids(id) {
            return Err(format!("model ID {id:?} is used twice"));
        }
        if crate::format::xml::BUILT_IN.contains(&id)
            || super::builtin::builtin_custom()
                .iter()
                .any(|b| b.model_id == id)
        {
            return Err(format!(
                "custom node {id:?} has the name of one of BT.CPP's own nodes"
            ));
        }
        let mut ports = std::collections::BTreeSet::new();
        if let Some(p) = c.ports.iter().find(|p| !ports.insert(p.name.as_str())) {
            return Err(format!("port {:?} of {id:?} is defined twice", p.name));
        }
    }
    Ok(())
}
