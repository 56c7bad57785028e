//! Typed parameter values of leaves.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::fmt::Write as _;

/// The value of one leaf parameter. The node library's schema says which variant a parameter
/// takes; validation checks it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ParamValue {
    /// The name of an object in the scene.
    Object(String),
    /// A 3-D offset in metres.
    Vec3([f64; 3]),
    /// A 2-D (base) offset in metres.
    Vec2([f64; 2]),
    /// An angle in radians.
    Angle(f64),
    /// A plain number.
    Float(f64),
    /// An integer.
    Int(i64),
    /// A flag.
    Bool(bool),
    /// Free text.
    Text(String),
}

impl ParamValue {
    /// The numeric components (empty for objects, text and flags).
    pub fn numbers(&self) -> Vec<f64> {
        match self {
            ParamValue::Vec3(v) => v.to_vec(),
            ParamValue::Vec2(v) => v.to_vec(),
            ParamValue::Angle(x) | ParamValue::Float(x) => vec![*x],
            ParamValue::Int(i) => vec![*i as f64],
            _ => Vec::new(),
        }
    }

    /// The object name, if this is an object.
    pub fn as_object(&self) -> Option<&str> {
        match self {
            ParamValue::Object(s) => Some(s),
            _ => None,
        }
    }
}

/// Formats a number the way the study's string form does: at least one decimal (`0.0`,
/// `0.06`, `-3.14`), shortest representation that round-trips.
pub fn fmt_number(x: f64) -> String {
    let mut s = String::new();
    push_number(x, &mut s);
    s
}

/// Appends [`fmt_number`]`(x)` to `out`, without a string of its own (the string form of
/// every GP child is written, and these were most of its allocations).
pub(crate) fn push_number(x: f64, out: &mut String) {
    if x == 0.0 {
        // Also normalises -0.0, which would otherwise print as "-0.0".
        out.push_str("0.0");
        return;
    }
    let start = out.len();
    let _ = write!(out, "{x}");
    if !out[start..].contains(['.', 'e', 'E', 'i', 'N']) {
        out.push_str(".0");
    }
}

impl ParamValue {
    /// Appends the value as [`fmt::Display`] shows it; with `escaped`, a text's or an
    /// object's backslashes and quotes are escaped (as the string form writes them).
    pub(crate) fn push_to(&self, out: &mut String, escaped: bool) {
        let quoted = |s: &str, out: &mut String| {
            out.push('"');
            if escaped {
                for c in s.chars() {
                    if matches!(c, '\\' | '"') {
                        out.push('\\');
                    }
                    out.push(c);
                }
            } else {
                out.push_str(s);
            }
            out.push('"');
        };
        match self {
            ParamValue::Object(s) | ParamValue::Text(s) => quoted(s, out),
            ParamValue::Vec3([x, y, z]) => {
                out.push('(');
                push_number(*x, out);
                out.push_str(", ");
                push_number(*y, out);
                out.push_str(", ");
                push_number(*z, out);
                out.push(')');
            }
            ParamValue::Vec2([x, y]) => {
                out.push('(');
                push_number(*x, out);
                out.push_str(", ");
                push_number(*y, out);
                out.push(')');
            }
            ParamValue::Angle(x) | ParamValue::Float(x) => push_number(*x, out),
            ParamValue::Int(i) => {
                let _ = write!(out, "{i}");
            }
            ParamValue::Bool(b) => {
                let _ = write!(out, "{b}");
            }
        }
    }
}

impl fmt::Display for ParamValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut s = String::new();
        self.push_to(&mut s, false);
        f.write_str(&s)
    }
}
