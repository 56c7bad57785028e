//! Validation of trees against the tree model's rules and a node library. Every error names
//! the node (its id and label) and the bad value.

use crate::error::CoreError;
use crate::library::{NodeLibrary, ParamType};
use crate::text::{clip, short_number};
use crate::tree::structure::{invalid, structure_errors};
use crate::tree::{BehaviorTree, Node, NodeId, NodeKind};
use crate::value::ParamValue;

pub use crate::tree::{check_structure, node_label};

// The one edit that needs the library lives here, above it, so that the tree layer does not
// depend on the library layer.
impl BehaviorTree {
    /// Sets parameter `name` of leaf `id`, checked against the library (type, bounds, finite).
    pub fn set_param(
        &mut self,
        library: &NodeLibrary,
        id: NodeId,
        name: &str,
        value: ParamValue,
    ) -> Result<(), CoreError> {
        self.edit(|t| {
            t.refuse_locked(id)?;
            match &mut t.node_mut(id)?.kind {
                NodeKind::Leaf(leaf) => {
                    let b = library.get(&leaf.behavior).ok_or_else(|| {
                        CoreError::Edit(format!(
                            "behaviour {:?} is not in the library",
                            leaf.behavior
                        ))
                    })?;
                    if b.param(name).is_none() {
                        return Err(CoreError::Edit(format!(
                            "{:?} has no parameter {name:?}",
                            leaf.behavior
                        )));
                    }
                    leaf.params.insert(name.to_string(), value);
                }
                _ => return Err(CoreError::Edit(format!("node {id} is not a leaf"))),
            }
            validate(t, library).map_err(|e| CoreError::Edit(e.to_string()))
        })
    }
}

/// Checks `tree` against `library`; the first problem found in pre-order.
pub fn validate(tree: &BehaviorTree, library: &NodeLibrary) -> Result<(), CoreError> {
    validate_all(tree, library)
        .into_iter()
        .next()
        .map_or(Ok(()), Err)
}

/// Every problem of `tree` against `library`, in pre-order.
pub fn validate_all(tree: &BehaviorTree, library: &NodeLibrary) -> Vec<CoreError> {
    let mut errors = Vec::new();
    for n in tree.root().preorder() {
        structure_errors(n, &mut errors);
        if let NodeKind::Leaf(_) = n.kind() {
            leaf_errors(n, library, &mut errors);
        }
    }
    errors
}

/// Whether `n` passes [`validate`]'s checks of one node (its structure and, with
/// `leaf_too`, its leaf against `library`), without building messages unless it fails.
pub(crate) fn node_ok(n: &Node, library: &NodeLibrary, leaf_too: bool) -> bool {
    let mut errors = Vec::new();
    structure_errors(n, &mut errors);
    if leaf_too {
        leaf_errors(n, library, &mut errors);
    }
    errors.is_empty()
}

fn leaf_errors(n: &Node, library: &NodeLibrary, out: &mut Vec<CoreError>) {
    if let crate::tree::NodeKind::Custom(c) = n.kind() {
        match library.custom_node(&c.model_id) {
            None => out.push(invalid(
                n,
                format!("custom node <{}> is not in the node library", c.model_id),
            )),
            Some(spec) if spec.category != c.category => out.push(invalid(
                n,
                format!("<{}> is a {:?} in the library", c.model_id, spec.category),
            )),
            Some(_) => {}
        }
        return;
    }
    let Some(leaf) = n.as_leaf() else { return };
    let Some(b) = library.get(&leaf.behavior) else {
        out.push(invalid(n, format!("unknown behaviour {:?}", leaf.behavior)));
        return;
    };
    if b.kind != leaf.kind {
        out.push(invalid(
            n,
            format!(
                "{:?} is a {:?} in the library, not a {:?}",
                b.name, b.kind, leaf.kind
            ),
        ));
    }
    for (name, key) in &leaf.bindings {
        if b.param(name).is_none() {
            out.push(invalid(
                n,
                format!("{:?} has no parameter {name:?} to bind", b.name),
            ));
        } else if leaf.params.contains_key(name) {
            out.push(invalid(
                n,
                format!("parameter {name:?} has a value and is bound to {{{key}}}"),
            ));
        } else if !crate::blackboard::is_key(key) {
            out.push(invalid(
                n,
                format!(
                    "parameter {name:?}: {:?} is not a blackboard key",
                    clip(key)
                ),
            ));
        }
    }
    for spec in &b.params {
        if leaf.bindings.contains_key(&spec.name) {
            continue;
        }
        let Some(v) = leaf.params.get(&spec.name) else {
            // A foreign node's port left out takes the robot's default.
            if b.foreign {
                continue;
            }
            out.push(invalid(n, format!("parameter {:?} is missing", spec.name)));
            continue;
        };
        if !spec.ty.accepts(v) {
            out.push(invalid(
                n,
                format!(
                    "parameter {:?} = {} should be a {}",
                    spec.name,
                    clip(&v.to_string()),
                    spec.ty.name()
                ),
            ));
            continue;
        }
        if let Some(m) = value_problem(&spec.ty, v) {
            out.push(invalid(
                n,
                format!("parameter {:?} = {}: {m}", spec.name, clip(&v.to_string())),
            ));
        }
    }
    if crate::library::builtin::is_script(&b.name)
        && let Some(ParamValue::Text(code)) = leaf.params.get("code")
        && let Err(e) = crate::script::Script::parse(code)
    {
        out.push(invalid(n, e.to_string()));
    }
    for name in leaf.params.keys() {
        if b.param(name).is_none() {
            out.push(invalid(
                n,
                format!("{:?} has no parameter {name:?}", b.name),
            ));
        }
    }
    let objects: Vec<(&String, &str)> = leaf
        .params
        .iter()
        .filter_map(|(k, v)| v.as_object().map(|o| (k, o)))
        .collect();
    for (i, (ka, a)) in objects.iter().enumerate() {
        if a.trim().is_empty() {
            out.push(invalid(n, format!("parameter {ka:?} names no object")));
        }
        for (kb, bb) in &objects[i + 1..] {
            if a == bb {
                out.push(invalid(
                    n,
                    format!("{ka} and {kb} are both {a:?}; they must differ"),
                ));
            }
        }
    }
}

/// Why a well-typed value is unacceptable (not finite, out of bounds), if it is.
pub fn value_problem(ty: &ParamType, v: &ParamValue) -> Option<String> {
    let nums = v.numbers();
    if let Some(x) = nums.iter().find(|x| !x.is_finite()) {
        return Some(format!("{} is not a finite number", short_number(*x)));
    }
    let (lower, upper) = ty.bounds()?;
    // A small slack so that values snapped to the step grid (0.1 + 0.2...) are not refused.
    const SLACK: f64 = 1e-9;
    for ((x, l), u) in nums.iter().zip(&lower).zip(&upper) {
        if *x < l - SLACK || *x > u + SLACK {
            return Some(format!("{} lies outside [{l}, {u}]", short_number(*x)));
        }
    }
    None
}
