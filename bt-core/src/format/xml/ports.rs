//! Port values in XML attributes: a blackboard entry (`{key}`, `{=}`, `{@key}`) or a
//! literal converted to the port's type as BT.CPP's `convertFromString` does.

use crate::library::ParamType;
use crate::text::clip;
use crate::value::ParamValue;

/// The blackboard key of a port written `{key}`, `{=}` (the port's own name) or `{@key}`
/// (the root blackboard's entry).
pub(super) fn port_key(v: &str, port: &str) -> Option<String> {
    let key = v.trim().strip_prefix('{')?.strip_suffix('}')?;
    match key {
        "=" => Some(port.to_string()),
        k if crate::blackboard::is_key(k) => Some(k.to_string()),
        _ => None,
    }
}

/// `v` as BT.CPP's `convertFromString<bool>` reads it: `1`, `0`, and `true` / `false` in
/// lower case, upper case or capitalised.
pub(crate) fn btcpp_bool(v: &str) -> Option<bool> {
    match v {
        "1" | "true" | "TRUE" | "True" => Some(true),
        "0" | "false" | "FALSE" | "False" => Some(false),
        _ => None,
    }
}

/// `v` as a value of type `ty`, as BT.CPP's `convertFromString` reads it.
pub(crate) fn parse_port(v: &str, ty: &ParamType) -> Result<ParamValue, String> {
    if v.trim_start().starts_with('{') {
        return Err("is not a blackboard entry ({key}, {=} or {@key}) nor a value".into());
    }
    let num = |s: &str| {
        s.trim()
            .parse::<f64>()
            .map_err(|_| format!("{:?} is not a number", clip(s)))
    };
    let nums = |n: usize| -> Result<Vec<f64>, String> {
        let parts: Vec<&str> = v.split(';').collect();
        if parts.len() != n {
            return Err(format!("expected {n} numbers separated by ';'"));
        }
        parts.into_iter().map(num).collect()
    };
    Ok(match ty {
        ParamType::Object { .. } => ParamValue::Object(v.to_string()),
        ParamType::Text { .. } => ParamValue::Text(v.to_string()),
        ParamType::Vec3 { .. } => {
            let x = nums(3)?;
            ParamValue::Vec3([x[0], x[1], x[2]])
        }
        ParamType::Vec2 { .. } => {
            let x = nums(2)?;
            ParamValue::Vec2([x[0], x[1]])
        }
        ParamType::Angle { .. } => ParamValue::Angle(num(v)?),
        ParamType::Float { .. } => ParamValue::Float(num(v)?),
        ParamType::Int { .. } => ParamValue::Int(
            v.trim()
                .parse()
                .map_err(|_| format!("{:?} is not an integer", clip(v)))?,
        ),
        ParamType::Bool { .. } => match v.trim() {
            "true" | "1" => ParamValue::Bool(true),
            "false" | "0" => ParamValue::Bool(false),
            _ => return Err(format!("{:?} is not true or false", clip(v))),
        },
    })
}
