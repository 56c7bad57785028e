//! Reading text, below every format: JSON and TOML into any serde type with the line,
//! column and path of a bad field (never the bad value itself), maps whose keys must differ, the name rule of XML IDs and port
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
        let message = without_values(text.split(" at line ").next().unwrap_or(&text));
        CoreError::Syntax {
            origin: origin.clone(),
            line,
            column,
            message: format!("at {path}: {message}"),
        }
    })?;
    // serde_json stops after the value; trailing garbage was accepted before.
    de.end().map_err(|e| CoreError::Syntax {
        origin: origin.clone(),
        line: e.line(),
        column: e.column(),
        message: "unexpected text after the JSON value".into(),
    })?;
    Ok(value)
}

/// Deserialises any configuration type from TOML, reporting line, column and the path to
/// the bad field as [`json_from_str`] does. toml's `Display` quotes the offending source
/// line; this keeps only its message, without the values it quotes.
pub fn toml_from_str<T: DeserializeOwned>(text: &str, origin: &Origin) -> Result<T, CoreError> {
    let text = strip_bom(text);
    let de = toml::de::Deserializer::parse(text).map_err(|e| toml_error(&e, text, "", origin))?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let at = if path == "." {
            String::new()
        } else {
            format!("at {path}: ")
        };
        toml_error(&e.into_inner(), text, &at, origin)
    })
}

fn toml_error(e: &toml::de::Error, text: &str, at: &str, origin: &Origin) -> CoreError {
    let (line, column) = e.span().map_or((0, 0), |s| line_col(text, s.start));
    let message: Vec<String> = e
        .message()
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .map(without_values)
        .collect();
    CoreError::Syntax {
        origin: origin.clone(),
        line,
        column,
        message: format!("{at}{}", message.join(", ")),
    }
}

/// A serde message without the values it quotes from the input: `invalid type: string
/// "sk-...", expected f64` becomes `invalid type: string, expected f64`. Only serde's own
/// forms that quote a value are cut (invalid type, invalid value, unknown variant); what
/// follows "expected" comes from the type and stays, as do keys (`unknown field`), the
/// grammar's tokens and this workspace's own messages. So a file that is not what it
/// should be (a secret's file named by mistake) never has its content echoed in an error.
pub fn without_values(message: &str) -> String {
    let quoting = ["invalid type:", "invalid value:", "unknown variant"];
    if !quoting.iter().any(|k| message.starts_with(k)) {
        return message.to_string();
    }
    let (head, tail) = match message.find(", expected") {
        Some(i) => message.split_at(i),
        None => (message, ""),
    };
    let mut out = String::with_capacity(head.len());
    let mut quote: Option<char> = None;
    let mut escaped = false;
    for c in head.chars() {
        match quote {
            // A quoted string is written as Rust's Debug writes it: `\"` inside it.
            Some(_) if escaped => escaped = false,
            Some('"') if c == '\\' => escaped = true,
            Some(q) if c == q => quote = None,
            Some(_) => {}
            None if c == '"' || c == '`' => {
                quote = Some(c);
            }
            None => out.push(c),
        }
    }
    let out = out.split_whitespace().collect::<Vec<_>>().join(" ");
    let out = out.trim_end_matches([' ', ':', ',']).to_string();
    format!("{out}{tail}")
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
    clip_to(value, QUOTE_LIMIT)
}

/// `value` cut to `limit` characters the way [`clip`] cuts it.
pub fn clip_to(value: &str, limit: usize) -> String {
    let n = value.chars().count();
    if n <= limit {
        return value.to_string();
    }
    let head: String = value.chars().take(limit).collect();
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

#[cfg(test)]
#[allow(clippy::unwrap_used, reason = "tests fail by panicking")]
mod tests {
    use super::*;

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code, reason = "only its shape is read")]
    struct Probe {
        name: String,
        size: f64,
        kind: Kind,
    }

    #[derive(Debug, serde::Deserialize)]
    #[serde(rename_all = "snake_case")]
    enum Kind {
        Box,
    }

    /// A file's text in each format, the message's part that must be there, and the
    /// secret that must not.
    fn check(json: bool, text: &str, must: &str) {
        let origin = Origin::File("creds".into());
        let e = if json {
            json_from_str::<Probe>(text, &origin).unwrap_err()
        } else {
            toml_from_str::<Probe>(text, &origin).unwrap_err()
        };
        let m = e.to_string();
        assert!(!m.contains("sk-"), "{text}: the secret in {m}");
        assert!(m.contains(must), "{text}: {m}");
    }

    #[test]
    fn parse_errors_name_the_field_and_position_never_the_value() {
        let cases: [(bool, &str, &str); 10] = [
            (
                true,
                r#""sk-1""#,
                "invalid type: string, expected struct Probe",
            ),
            (
                true,
                r#"{"name": 5}"#,
                "at name: invalid type: integer, expected a string",
            ),
            (
                true,
                r#"{"size": "sk-2"}"#,
                "at size: invalid type: string, expected f64",
            ),
            (
                true,
                r#"{"kind": "sk-3"}"#,
                "at kind: unknown variant, expected `box`",
            ),
            (
                true,
                r#"{"api_token": "sk-4"}"#,
                "unknown field `api_token`",
            ),
            (true, r#"{"name": "sk-5""#, "creds:1:15"),
            (false, "api_token = \"sk-6\"\n", "unknown field `api_token`"),
            (false, "name = \"sk-7\nsize = 1\n", "creds:1:"),
            (
                false,
                "size = \"sk-8\"\n",
                "at size: invalid type: string, expected f64",
            ),
            (
                false,
                "name = 'x'\nsize = 1.0\nkind = \"sk-9\"\n",
                "creds:3:8",
            ),
        ];
        for (json, text, must) in cases {
            check(json, text, must);
        }
    }

    #[test]
    fn without_values_keeps_the_grammar_and_the_keys() {
        let cases = [
            ("expected `,` or `}`", "expected `,` or `}`"),
            ("missing field `size`", "missing field `size`"),
            ("key \"a\" is given twice", "key \"a\" is given twice"),
            (
                "invalid value: integer `7`, expected u8",
                "invalid value: integer, expected u8",
            ),
            (
                r#"invalid type: string "a\"b", expected f64"#,
                "invalid type: string, expected f64",
            ),
            (
                "invalid length 3, expected 2 items",
                "invalid length 3, expected 2 items",
            ),
        ];
        for (message, want) in cases {
            assert_eq!(without_values(message), want);
        }
    }
}
