//! The string form of nodes that have no template: a custom control or decorator
//! `@RecoveryNode[number_of_retries="6"](` and a foreign leaf
//! `ComputePathToPose[goal={goal} planner_id="GridBased"]!`. The list in brackets is
//! `name=value` pairs separated by spaces; a value is a quoted text, a number, `true` /
//! `false`, or a blackboard entry in braces (leaves only: a custom node keeps its
//! attributes as text, braces included).

use super::string::{escape, parse_binding, parse_quoted, parse_value};
use crate::library::Behavior;
use crate::tree::{Custom, CustomPort, Leaf, LeafKind, SubTree};
use crate::value::ParamValue;
use std::collections::BTreeMap;

/// `[a="x" b={k}]`, or nothing when there are no pairs.
fn bracket(pairs: Vec<String>) -> String {
    match pairs.is_empty() {
        true => String::new(),
        false => format!("[{}]", pairs.join(" ")),
    }
}

/// A custom node's opener, e.g. `@RateController[hz="1.0"](`.
pub(super) fn custom_opener(c: &Custom) -> String {
    let pairs = c
        .ports
        .iter()
        .map(|p| format!("{}=\"{}\"", p.name, escape(&p.value)))
        .collect();
    format!("@{}{}(", c.model_id, bracket(pairs))
}

/// A SubTree's opener, e.g. `subtree:Talk[message="{msg}" _autoremap="true"](`.
pub(super) fn subtree_opener(t: &SubTree) -> String {
    let mut pairs: Vec<String> = t
        .ports
        .iter()
        .map(|p| format!("{}=\"{}\"", p.name, escape(&p.value)))
        .collect();
    if t.autoremap {
        pairs.push("_autoremap=\"true\"".into());
    }
    format!("subtree:{}{}(", t.id, bracket(pairs))
}

/// Reads `subtree:Id[...](` at the start of `s`: the SubTree and the text after `(`.
pub(super) fn read_subtree_opener(s: &str) -> Option<(SubTree, &str)> {
    let (id, ports, rest) = read_custom_opener(&format!("@{}", s.strip_prefix("subtree:")?))
        .map(|(id, ports, rest)| (id.to_string(), ports, rest.len()))?;
    let mut t = SubTree {
        id,
        ports: Vec::new(),
        autoremap: false,
    };
    for p in ports {
        match (p.name.as_str(), p.value.as_str()) {
            ("_autoremap", "true") => t.autoremap = true,
            ("_autoremap", "false") => {}
            ("_autoremap", _) => return None,
            _ => t.ports.push(p),
        }
    }
    Some((t, &s[s.len() - rest..]))
}

/// A foreign leaf without its `?` / `!`, ports in the behaviour's order.
pub(super) fn foreign_leaf(leaf: &Leaf, b: &Behavior) -> String {
    let pairs = b
        .params
        .iter()
        .filter_map(|p| {
            let value = match (leaf.bindings.get(&p.name), leaf.params.get(&p.name)) {
                (Some(key), _) => format!("{{{key}}}"),
                (None, Some(ParamValue::Text(t) | ParamValue::Object(t))) => {
                    format!("\"{}\"", escape(t))
                }
                (None, Some(v)) => v.to_string(),
                (None, None) => return None,
            };
            Some(format!("{}={value}", p.name))
        })
        .collect();
    format!("{}{}", b.model_id, bracket(pairs))
}

/// The name, the optional `[...]` list and the rest of the text after the list's `]`.
fn name_and_list(s: &str) -> Option<(&str, Option<&str>, &str)> {
    let end = s
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .unwrap_or(s.len());
    let (name, rest) = s.split_at(end);
    if name.is_empty() {
        return None;
    }
    let Some(mut list) = rest.strip_prefix('[') else {
        return Some((name, None, rest));
    };
    let start = list;
    // Find the closing bracket outside quotes.
    let mut in_quotes = false;
    let mut escaped = false;
    for (i, ch) in list.char_indices() {
        match ch {
            _ if escaped => escaped = false,
            '\\' if in_quotes => escaped = true,
            '"' => in_quotes = !in_quotes,
            ']' if !in_quotes => {
                list = &start[..i];
                return Some((name, Some(list), &start[i + 1..]));
            }
            _ => {}
        }
    }
    None
}

/// The pairs of a list: each name and the text of its value, up to the next pair.
fn pairs(list: &str) -> Option<Vec<(&str, &str)>> {
    let mut out = Vec::new();
    let mut rest = list.trim_start();
    while !rest.is_empty() {
        let (name, after) = rest.split_once('=')?;
        let value_len = match after.strip_prefix('"') {
            Some(_) => after.len() - parse_quoted(after)?.1.len(),
            None => after.find(char::is_whitespace).unwrap_or(after.len()),
        };
        out.push((name.trim(), &after[..value_len]));
        rest = after[value_len..].trim_start();
    }
    Some(out)
}

/// Reads `@Id[...](` at the start of `s`: the model ID, the ports and the text after `(`.
pub(super) fn read_custom_opener(s: &str) -> Option<(&str, Vec<CustomPort>, &str)> {
    let (id, list, rest) = name_and_list(s.strip_prefix('@')?)?;
    let rest = rest.strip_prefix('(')?;
    let ports = pairs(list.unwrap_or(""))?
        .into_iter()
        .map(|(name, value)| {
            Some(CustomPort {
                name: name.to_string(),
                value: parse_quoted(value)?.0,
            })
        })
        .collect::<Option<Vec<_>>>()?;
    Some((id, ports, rest))
}

/// Reads a foreign leaf's body (without `?` / `!`) against behaviour `b`.
pub(super) fn read_foreign_leaf(body: &str, kind: LeafKind, b: &Behavior) -> Option<Leaf> {
    let (id, list, rest) = name_and_list(body.trim())?;
    if id != b.model_id || kind != b.kind || !rest.trim().is_empty() {
        return None;
    }
    let mut params = BTreeMap::new();
    let mut bindings = BTreeMap::new();
    for (name, value) in pairs(list.unwrap_or(""))? {
        let spec = b.param(name)?;
        if let Some((key, "")) = parse_binding(value) {
            bindings.insert(name.to_string(), key.to_string());
            continue;
        }
        let (v, after) = parse_value(value, &spec.ty)?;
        if !after.is_empty() {
            return None;
        }
        params.insert(name.to_string(), v);
    }
    Some(Leaf {
        behavior: b.name.clone(),
        kind,
        params,
        bindings,
    })
}
