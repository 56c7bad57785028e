//! Reading text, below every format: JSON into any serde type with the line, column and
//! path of a bad field; the name rule that XML IDs and port names follow.

use crate::error::{CoreError, Origin};
use serde::de::DeserializeOwned;

/// Deserialises any configuration type, reporting line, column and the path to the bad field.
pub fn json_from_str<T: DeserializeOwned>(text: &str, origin: &Origin) -> Result<T, CoreError> {
    let de = &mut serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let (line, column) = if inner.line() == 0 {
            line_col(text, text.len())
        } else {
            (inner.line(), inner.column())
        };
        // serde_json appends its own "at line L column C"; the position is in the fields.
        let text = inner.to_string();
        let message = text.split(" at line ").next().unwrap_or(&text).to_string();
        CoreError::Syntax {
            origin: origin.clone(),
            line,
            column,
            message: format!("at {path}: {message}"),
        }
    })
}

/// Whether `name` follows BT.CPP's (and XML's) rules for IDs and port names; we allow the
/// safe subset `[A-Za-z_][A-Za-z0-9_]*`.
pub fn is_valid_xml_name(name: &str) -> bool {
    let mut chars = name.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// 1-based line and column of a byte offset in `text`.
pub(crate) fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = text.get(..offset).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}
