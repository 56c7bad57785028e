//! Condition templates (pre- and postconditions over a behaviour's parameters) and string
//! templates (`grasp {target_object}`).

use super::{Behavior, LeafKind, NodeLibrary};
use crate::tree::Leaf;
use crate::value::ParamValue;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Where a condition template takes one argument from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Arg {
    /// The value of the owning behaviour's parameter of this name.
    Param(String),
    /// A fixed value.
    Value(ParamValue),
}

/// A condition written over the parameters of the behaviour that owns it, e.g. the
/// precondition `robot near {target_object}` of `grasp`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ConditionTemplate {
    /// The condition behaviour.
    pub behavior: String,
    /// Whether the condition must *not* hold.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub negated: bool,
    /// One entry per parameter of the condition.
    #[serde(default)]
    pub args: BTreeMap<String, Arg>,
}

impl ConditionTemplate {
    /// A template whose arguments all copy the owner's parameters of the same names.
    pub fn same_params(behavior: &str, params: &[&str]) -> Self {
        ConditionTemplate {
            behavior: behavior.to_string(),
            negated: false,
            args: params
                .iter()
                .map(|p| (p.to_string(), Arg::Param(p.to_string())))
                .collect(),
        }
    }

    /// The condition leaf for an owner leaf's parameters.
    pub fn instantiate(&self, owner: &BTreeMap<String, ParamValue>) -> Option<Leaf> {
        let mut params = BTreeMap::new();
        for (name, arg) in &self.args {
            let v = match arg {
                Arg::Param(p) => owner.get(p)?.clone(),
                Arg::Value(v) => v.clone(),
            };
            params.insert(name.clone(), v);
        }
        Some(Leaf {
            behavior: self.behavior.clone(),
            kind: LeafKind::Condition,
            params,
            bindings: Default::default(),
        })
    }

    pub(crate) fn check(&self, owner: &Behavior, lib: &NodeLibrary) -> Result<(), String> {
        let at = format!("condition template {:?} of {:?}", self.behavior, owner.name);
        let cond = lib
            .get(&self.behavior)
            .ok_or_else(|| format!("{at}: no such behaviour"))?;
        if cond.kind != LeafKind::Condition {
            return Err(format!(
                "{at}: {:?} is an action, not a condition",
                cond.name
            ));
        }
        for p in &cond.params {
            let arg = self
                .args
                .get(&p.name)
                .ok_or_else(|| format!("{at}: argument {:?} is missing", p.name))?;
            match arg {
                Arg::Param(src) => {
                    let s = owner.param(src).ok_or_else(|| {
                        format!("{at}: {:?} has no parameter {src:?}", owner.name)
                    })?;
                    if s.ty.name() != p.ty.name() {
                        return Err(format!(
                            "{at}: {src:?} is a {} but {:?} wants a {}",
                            s.ty.name(),
                            p.name,
                            p.ty.name()
                        ));
                    }
                }
                Arg::Value(v) if !p.ty.accepts(v) => {
                    return Err(format!(
                        "{at}: value {v} does not fit {:?} ({})",
                        p.name,
                        p.ty.name()
                    ));
                }
                Arg::Value(_) => {}
            }
        }
        if let Some(extra) = self.args.keys().find(|k| cond.param(k).is_none()) {
            return Err(format!("{at}: {:?} has no parameter {extra:?}", cond.name));
        }
        Ok(())
    }
}

/// One piece of a string template.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Piece<'a> {
    /// Literal words, compared ignoring runs of whitespace.
    Text(&'a str),
    /// A parameter placeholder.
    Param(&'a str),
}

/// Splits `grasp {target_object}` into pieces.
pub(crate) fn pieces(template: &str) -> Result<Vec<Piece<'_>>, String> {
    let mut out = Vec::new();
    let mut rest = template;
    while !rest.is_empty() {
        match rest.find('{') {
            Some(0) => {
                let end = rest
                    .find('}')
                    .ok_or_else(|| format!("template {template:?} has an unclosed '{{'"))?;
                out.push(Piece::Param(&rest[1..end]));
                rest = &rest[end + 1..];
            }
            Some(i) => {
                out.push(Piece::Text(&rest[..i]));
                rest = &rest[i..];
            }
            None => {
                out.push(Piece::Text(rest));
                rest = "";
            }
        }
    }
    Ok(out)
}

pub(crate) fn check_template(template: &str, b: &Behavior) -> Result<(), String> {
    let ps = pieces(template)?;
    if template.contains(['?', '!', '~', '"', '(', ')']) {
        return Err(format!(
            "template {template:?} of {:?} may not contain ? ! ~ \" ( )",
            b.name
        ));
    }
    if !ps
        .iter()
        .any(|p| matches!(p, Piece::Text(t) if !t.trim().is_empty()))
    {
        return Err(format!(
            "template {template:?} of {:?} needs at least one word",
            b.name
        ));
    }
    for p in &ps {
        if let Piece::Param(name) = p
            && b.param(name).is_none()
        {
            return Err(format!(
                "template {template:?} of {:?} names unknown parameter {{{name}}}",
                b.name
            ));
        }
    }
    Ok(())
}

/// Appends a leaf's text without its trailing `?`/`!`: the template with each parameter's
/// value (texts and objects escaped), or a bound parameter's blackboard key in braces. A
/// template [`pieces`] refuses appends nothing. Written in place, without the list of
/// pieces or a string per value: every GP child's key is its string form.
pub(crate) fn render(
    template: &str,
    params: &BTreeMap<String, ParamValue>,
    bindings: &BTreeMap<String, String>,
    out: &mut String,
) {
    let start = out.len();
    let mut rest = template;
    while let Some(open) = rest.find('{') {
        out.push_str(&rest[..open]);
        let Some(close) = rest[open..].find('}') else {
            out.truncate(start);
            return;
        };
        let name = &rest[open + 1..open + close];
        match (bindings.get(name), params.get(name)) {
            // A bound parameter is its blackboard key in braces, as in BT.CPP's XML.
            (Some(key), _) => {
                out.push('{');
                out.push_str(key);
                out.push('}');
            }
            (None, Some(v)) => v.push_to(out, true),
            (None, None) => {
                out.push('{');
                out.push_str(name);
                out.push('}');
            }
        }
        rest = &rest[open + close + 1..];
    }
    out.push_str(rest);
}
