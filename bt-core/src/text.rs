//! Reading text, below every format: JSON into any serde type with the line, column and
//! path of a bad field, maps whose keys must differ, the name rule of XML IDs and port
//! names, and short quotes of bad values for messages.

use crate::error::{CoreError, Origin};
use serde::de::DeserializeOwned;

/// Deserialises any configuration type, reporting line, column and the path to the bad field.
/// A byte-order mark is skipped; anything after the value but white space is refused.
pub fn json_from_str<T: DeserializeOwned>(text: &str, origin: &Origin) -> Result<T, CoreError> {
    let text = strip_bom(text);
    let de = &mut serde_json::Deserializer::from_str(text);
    let value = serde_path_to_error::deserialize(&mut *de).map_err(|e| {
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
    })?;
    // serde_json stops after the value; trailing garbage was accepted before (issue 10).
    de.end().map_err(|e| CoreError::Syntax {
        origin: origin.clone(),
        line: e.line(),
        column: e.column(),
        message: "unexpected text after the JSON value".into(),
    })?;
    Ok(value)
}

/// Deserialises a map refusing a key given twice (serde keeps the last one silently), for
/// `#[serde(deserialize_with = "...")]` on parameter maps.
pub fn unique_keys<'de, D, V>(de: D) -> Result<std::collections::BTreeMap<String, V>, D::Error>
where
    D: serde::Deserializer<'de>,
    V: serde::Deserialize<'de>,
{
    struct Unique<V>(std::marker::PhantomData<V>);
    impl<'de, V: serde::Deserialize<'de>> serde::de::Visitor<'de> for Unique<V> {
        type Value = std::collections::BTreeMap<String, V>;
        fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            f.write_str("a map with distinct keys")
        }
        fn visit_map<A: serde::de::MapAccess<'de>>(
            self,
            mut map: A,
        ) -> Result<Self::Value, A::Error> {
            let mut out = std::collections::BTreeMap::new();
            while let Some((k, v)) = map.next_entry::<String, V>()? {
                if out.contains_key(&k) {
                    return Err(serde::de::Error::custom(format!(
                        "key {:?} is given twice",
                        clip(&k)
                    )));
                }
                out.insert(k, v);
            }
            Ok(out)
        }
    }
    de.deserialize_map(Unique(std::marker::PhantomData))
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

/// Longest part of a bad value an error message quotes, in characters.
pub const QUOTE_LIMIT: usize = 80;

/// `value` cut to [`QUOTE_LIMIT`] characters for an error message, saying how long it was
/// (a 10 MB attribute must not become 10 MB of message).
pub fn clip(value: &str) -> String {
    let n = value.chars().count();
    if n <= QUOTE_LIMIT {
        return value.to_string();
    }
    let head: String = value.chars().take(QUOTE_LIMIT).collect();
    format!("{head}... ({n} characters)")
}

/// A number for an error message: plain below a million, in exponent form above (1e308,
/// not 309 digits).
pub fn short_number(x: f64) -> String {
    if x.is_finite() && x.abs() < 1e6 {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// `text` without a leading byte-order mark, which every reader accepts alike.
pub fn strip_bom(text: &str) -> &str {
    text.strip_prefix('\u{feff}').unwrap_or(text)
}
