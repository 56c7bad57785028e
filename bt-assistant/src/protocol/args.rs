//! A request's arguments parsed into its [`Request`] with the path of a wrong field, and
//! the parsing of trees given as JSON, the string form or BT.CPP XML.

use super::request::Request;
use super::{COMMANDS, ErrorKind, ProtocolError};
use bt_core::prelude::*;
use serde::de::DeserializeOwned;

/// The request of command `cmd` with arguments `a`. Routed by name rather than through
/// [`Request`]'s own `Deserialize`, so that an error names the field's path.
pub(crate) fn request(
    cmd: &str,
    a: serde_json::Map<String, serde_json::Value>,
) -> Result<Request, ProtocolError> {
    Ok(match cmd {
        "hello" => Request::Hello(parse(cmd, a)?),
        "start" => Request::Start(Box::new(parse(cmd, a)?)),
        "goals_text" => Request::GoalsText(parse(cmd, a)?),
        "goals" => Request::Goals(parse(cmd, a)?),
        "send" => Request::Send(parse(cmd, a)?),
        "allow_structure" => Request::AllowStructure(parse(cmd, a)?),
        "simulate" => Request::Simulate(parse(cmd, a)?),
        "replay" => Request::Replay(parse(cmd, a)?),
        "picture" => Request::Picture(parse(cmd, a)?),
        "preview" => Request::Preview(parse(cmd, a)?),
        "expand" => Request::Expand(parse(cmd, a)?),
        "complete" => Request::Complete(parse(cmd, a)?),
        "skills" => Request::Skills(parse(cmd, a)?),
        "feedback" => Request::Feedback(parse(cmd, a)?),
        "best" => Request::Best(parse(cmd, a)?),
        "export" => Request::Export(parse(cmd, a)?),
        "cancel" => Request::Cancel(parse(cmd, a)?),
        "close" => Request::Close(parse(cmd, a)?),
        _ => {
            return Err(ProtocolError::new(
                ErrorKind::UnknownCommand,
                format!(
                    "unknown command {:?}; the commands are {}",
                    bt_core::text::clip(cmd),
                    COMMANDS.join(", ")
                ),
            ));
        }
    })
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
