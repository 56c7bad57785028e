//! The arguments of each command, as serde types (unknown fields refused by name), and the
//! parsing of trees given as JSON, the string form or BT.CPP XML.

use super::{ErrorKind, ProtocolError};
use crate::config::Config;
use crate::variant::Variant;
use bt_core::prelude::*;
use serde::Deserialize;
use serde::de::DeserializeOwned;

/// No arguments.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct NoArgs {}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Start {
    /// A shipped task's name, or a scene object.
    pub(crate) task: serde_json::Value,
    pub(crate) variant: Option<Variant>,
    pub(crate) seed: Option<u64>,
    pub(crate) seconds: Option<f64>,
    pub(crate) evaluations: Option<u64>,
    pub(crate) allow_structure: Option<bool>,
    pub(crate) config: Option<Config>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Text {
    pub(crate) text: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TreeOnly {
    pub(crate) tree: serde_json::Value,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Replay {
    pub(crate) tree: serde_json::Value,
    /// Every how many ticks a frame is kept (1).
    #[serde(default = "one")]
    pub(crate) every: u64,
}

fn one() -> u64 {
    1
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Picture {
    pub(crate) tree: serde_json::Value,
    pub(crate) tick: u64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
#[cfg_attr(
    not(feature = "planner"),
    allow(dead_code, reason = "checked, then refused without the planner")
)]
pub(crate) struct Expand {
    pub(crate) tree: serde_json::Value,
    /// The id of the condition to expand.
    pub(crate) node: NodeId,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Skills {
    /// Behaviour names.
    pub(crate) enabled: Vec<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Allow {
    pub(crate) allow: bool,
}

/// Export formats by their protocol names.
#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "snake_case")]
pub(crate) enum ExportFormat {
    Xml,
    Json,
    Bt,
    Dot,
    Svg,
}

impl From<ExportFormat> for Format {
    fn from(f: ExportFormat) -> Format {
        match f {
            ExportFormat::Xml => Format::Xml,
            ExportFormat::Json => Format::Json,
            ExportFormat::Bt => Format::StringForm,
            ExportFormat::Dot => Format::Dot,
            ExportFormat::Svg => Format::Svg,
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Export {
    pub(crate) tree: serde_json::Value,
    pub(crate) format: ExportFormat,
}

/// The arguments of command `cmd`, naming the field that is wrong.
pub(crate) fn parse<T: DeserializeOwned>(
    cmd: &str,
    args: serde_json::Map<String, serde_json::Value>,
) -> Result<T, ProtocolError> {
    serde_path_to_error::deserialize(serde_json::Value::Object(args)).map_err(|e| {
        let path = e.path().to_string();
        let at = if path == "." {
            String::new()
        } else {
            format!(" at {path}")
        };
        ProtocolError::new(
            ErrorKind::InvalidArgument,
            format!("{cmd}{at}: {}", e.into_inner()),
        )
    })
}

/// A tree argument: the JSON tree format, or a string in the string form or BT.CPP XML;
/// checked against `library`.
pub(crate) fn tree(
    value: serde_json::Value,
    library: &NodeLibrary,
    field: &str,
) -> Result<BehaviorTree, ProtocolError> {
    let bad = |m: String| ProtocolError::new(ErrorKind::InvalidTree, format!("{field}: {m}"));
    let tree = match value {
        serde_json::Value::String(text) => {
            let format = if text.trim_start().starts_with('<') {
                Format::Xml
            } else {
                Format::StringForm
            };
            // The error names the field through its origin (`send.tree:1:4: ...`).
            import(&text, library, format, &Origin::Text(field.into()))
                .map_err(|e| ProtocolError::new(ErrorKind::InvalidTree, e.to_string()))?
                .tree
        }
        v @ serde_json::Value::Object(_) => serde_path_to_error::deserialize(v).map_err(|e| {
            let path = e.path().to_string();
            bad(format!("at {path}: {}", e.into_inner()))
        })?,
        other => {
            return Err(bad(format!(
                "{} is neither a JSON tree nor a string",
                bt_core::text::clip(&other.to_string())
            )));
        }
    };
    bt_core::validate::validate(&tree, library).map_err(|e| bad(e.to_string()))?;
    Ok(tree)
}
