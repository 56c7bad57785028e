//! Leaves whose parameters are bound to blackboard entries (`target_object="{target}"`):
//! each tick their values are read from the executor's blackboard and converted to the
//! parameter's type, as BT.CPP's `getInput` converts an entry for a port.

use crate::blackboard::{Blackboard, Value, exact_int};
use crate::error::CoreError;
use crate::library::{Behavior, ConditionTemplate, ParamType, PortDirection};
use crate::tree::{Leaf, NodeId};
use crate::value::ParamValue;

/// What an executor keeps of a bound leaf: its bound parameters' types and, for an action,
/// its postcondition templates (instantiated once the values are known).
#[derive(Debug)]
pub(super) struct Bound {
    /// Parameter, entry, type and whether a missing entry is fine (an in/out port).
    ports: Vec<(String, String, ParamType, bool)>,
    post: Vec<ConditionTemplate>,
}

impl Bound {
    /// `None` for a leaf without bindings.
    pub(super) fn of(leaf: &Leaf, behavior: Option<&Behavior>) -> Option<Bound> {
        if leaf.bindings.is_empty() {
            return None;
        }
        let b = behavior?;
        let ports = leaf
            .bindings
            .iter()
            .filter_map(|(param, key)| {
                let spec = b.param(param)?;
                // The node writes an output port's entry; nothing is read for it.
                let optional = match spec.direction {
                    PortDirection::Output => return None,
                    PortDirection::InOut => true,
                    PortDirection::Input => false,
                };
                Some((param.clone(), key.clone(), spec.ty.clone(), optional))
            })
            .collect();
        Some(Bound {
            ports,
            post: b.postconditions.clone(),
        })
    }

    /// `leaf` with its bound parameters read from `bb`; an entry that is missing or does
    /// not convert is an error naming the node, the port and the entry.
    pub(super) fn resolve(
        &self,
        id: NodeId,
        leaf: &Leaf,
        bb: &Blackboard,
        stored: &dyn Fn(&str) -> String,
    ) -> Result<Leaf, CoreError> {
        let mut out = leaf.clone();
        for (param, key, ty, optional) in &self.ports {
            let fail = |message: String| CoreError::Leaf {
                node: id.to_string(),
                behavior: leaf.behavior.clone(),
                message: format!("port {param}=\"{{{key}}}\": {message}"),
            };
            let entry = stored(key);
            let value = match bb.get(&entry) {
                Some(v) => v,
                None if *optional => continue,
                None => return Err(fail(format!("the blackboard has no entry {entry:?}"))),
            };
            let v = convert(value, ty).map_err(&fail)?;
            if let Some(problem) = crate::validate::value_problem(ty, &v) {
                return Err(fail(format!("{v}: {problem}")));
            }
            out.params.insert(param.clone(), v);
        }
        Ok(out)
    }

    /// An action's postconditions for its values of this tick.
    pub(super) fn postconditions(&self, resolved: &Leaf) -> Vec<(Leaf, bool)> {
        self.post
            .iter()
            .filter_map(|t| t.instantiate(&resolved.params).map(|c| (c, t.negated)))
            .collect()
    }
}

impl super::Executor {
    /// What the world writes to the ports of leaf `i` (asked only of bound leaves).
    pub(super) fn outputs_of(
        &self,
        i: usize,
        w: &mut dyn crate::world::World,
        leaf: &Leaf,
    ) -> Vec<(String, Value)> {
        let f = self.node(i);
        match self.compiled.bound.get(f.leaf as usize) {
            Some(Some(_)) => w.outputs(f.id, leaf),
            _ => Vec::new(),
        }
    }

    /// Stores `values` in the entries the leaf's ports are bound to.
    pub(super) fn write_outputs(
        &mut self,
        i: usize,
        values: Vec<(String, Value)>,
    ) -> Result<(), CoreError> {
        // Every leaf tick passes here; most leaves write nothing.
        if values.is_empty() {
            return Ok(());
        }
        let f = self.node(i);
        let leaf = self.leaf_of(i)?;
        let mut writes = Vec::new();
        for (port, value) in values {
            let Some(key) = leaf.bindings.get(&port) else {
                continue;
            };
            let stored = super::scope::stored_key(&self.compiled.scopes, f.scope, key);
            let value = match self.blackboard.get(&stored) {
                Some(old) => value.converted_like(old).map_err(|m| CoreError::Leaf {
                    node: f.id.to_string(),
                    behavior: leaf.behavior.clone(),
                    message: format!("output port {port}=\"{{{key}}}\": {m}"),
                })?,
                None => value,
            };
            writes.push((stored, value));
        }
        for (key, value) in writes {
            self.blackboard.set(&key, value);
        }
        Ok(())
    }
}

/// An entry as a parameter value: strings as BT.CPP's `convertFromString` reads them,
/// numbers where the type is a number (or an object named by it).
fn convert(value: &Value, ty: &ParamType) -> Result<ParamValue, String> {
    let text = value.to_string();
    match (value, ty) {
        (Value::Str(s), _) => crate::format::xml::parse_port(s, ty),
        (_, ParamType::Object { .. }) => Ok(ParamValue::Object(text)),
        (_, ParamType::Text { .. }) => Ok(ParamValue::Text(text)),
        (v, ParamType::Float { .. }) => Ok(ParamValue::Float(v.number().unwrap_or(f64::NAN))),
        (v, ParamType::Angle { .. }) => Ok(ParamValue::Angle(v.number().unwrap_or(f64::NAN))),
        (Value::Int(i), ParamType::Int { .. }) => Ok(ParamValue::Int(*i)),
        (Value::Double(x), ParamType::Int { .. }) => exact_int(*x)
            .map(ParamValue::Int)
            .ok_or_else(|| format!("the double {text} is not an integer")),
        (Value::Int(i @ (0 | 1)), ParamType::Bool { .. }) => Ok(ParamValue::Bool(*i == 1)),
        (v, _) => Err(format!(
            "the {} {text} is not a {}",
            v.type_name(),
            ty.name()
        )),
    }
}
