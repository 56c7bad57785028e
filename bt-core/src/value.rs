//! Typed parameter values of leaves.

use serde::{Deserialize, Serialize};
use std::fmt;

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
    if x == 0.0 {
        // Also normalises -0.0, which would otherwise print as "-0.0".
        return "0.0".to_string();
    }
    let s = format!("{x}");
    if s.contains(['.', 'e', 'E', 'i', 'N']) {
        s
    } else {
        format!("{s}.0")
    }
}

impl fmt::Display for ParamValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamValue::Object(s) | ParamValue::Text(s) => write!(f, "\"{s}\""),
            ParamValue::Vec3([x, y, z]) => {
                write!(
                    f,
                    "({}, {}, {})",
                    fmt_number(*x),
                    fmt_number(*y),
                    fmt_number(*z)
                )
            }
            ParamValue::Vec2([x, y]) => write!(f, "({}, {})", fmt_number(*x), fmt_number(*y)),
            ParamValue::Angle(x) | ParamValue::Float(x) => f.write_str(&fmt_number(*x)),
            ParamValue::Int(i) => write!(f, "{i}"),
            ParamValue::Bool(b) => write!(f, "{b}"),
        }
    }
}
