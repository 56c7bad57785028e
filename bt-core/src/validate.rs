//! Validation of trees against the tree model's rules and a node library. Every error names
//! the node's path from the root and the bad value.

use crate::error::CoreError;
use crate::library::{NodeLibrary, ParamType};
use crate::tree::{BehaviorTree, Control, Decorator, Node, NodeKind};
use crate::value::ParamValue;

/// Path of a node for messages: child indices from the root and the node's label,
/// e.g. `/0/2 (grasp)`; the root is `/`.
pub fn path_label(path: &[usize], node: &Node) -> String {
    let p: String = path.iter().map(|i| format!("/{i}")).collect();
    format!(
        "{} ({})",
        if p.is_empty() { "/".to_string() } else { p },
        node.label()
    )
}

/// Checks the shape rules that hold for every tree, with or without a library: control
/// nodes have children, decorators exactly one, leaves none, thresholds and counts in range.
pub fn check_structure(root: &Node) -> Result<(), CoreError> {
    let mut errors = Vec::new();
    walk(root, &mut Vec::new(), &mut |path, n| {
        structure_errors(path, n, &mut errors)
    });
    errors.into_iter().next().map_or(Ok(()), Err)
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
    walk(tree.root(), &mut Vec::new(), &mut |path, n| {
        structure_errors(path, n, &mut errors);
        if let NodeKind::Leaf(_) = n.kind() {
            leaf_errors(path, n, library, &mut errors);
        }
    });
    errors
}

fn walk(n: &Node, path: &mut Vec<usize>, f: &mut dyn FnMut(&[usize], &Node)) {
    f(path, n);
    for (i, c) in n.children().iter().enumerate() {
        path.push(i);
        walk(c, path, f);
        path.pop();
    }
}

fn invalid(path: &[usize], n: &Node, message: String) -> CoreError {
    CoreError::Invalid {
        path: path_label(path, n),
        message,
    }
}

fn structure_errors(path: &[usize], n: &Node, out: &mut Vec<CoreError>) {
    let count = n.children().len();
    match n.kind() {
        NodeKind::Control(c) => {
            if count == 0 {
                out.push(invalid(path, n, "control node has no children".into()));
            }
            if let Control::Parallel {
                success_threshold,
                failure_threshold,
            } = c
            {
                for (what, t) in [
                    ("success_threshold", success_threshold),
                    ("failure_threshold", failure_threshold),
                ] {
                    let needed = if *t < 0 {
                        count as i64 + *t as i64 + 1
                    } else {
                        *t as i64
                    };
                    if *t == 0 || needed < 1 || needed > count as i64 {
                        out.push(invalid(
                            path,
                            n,
                            format!("{what} {t} does not fit {count} children"),
                        ));
                    }
                }
            }
        }
        NodeKind::Decorator(d) => {
            if count != 1 {
                out.push(invalid(
                    path,
                    n,
                    format!("decorator has {count} children, needs exactly 1"),
                ));
            }
            let bad = match d {
                Decorator::Repeat { cycles: x }
                | Decorator::RetryUntilSuccessful { attempts: x } => *x == 0 || *x < -1,
                Decorator::Timeout { ticks } => *ticks == 0,
                _ => false,
            };
            if bad {
                out.push(invalid(
                    path,
                    n,
                    format!("{d:?}: the count must be at least 1 (or -1 for forever)"),
                ));
            }
        }
        NodeKind::Leaf(_) => {
            if count != 0 {
                out.push(invalid(path, n, format!("leaf has {count} children")));
            }
        }
    }
}

fn leaf_errors(path: &[usize], n: &Node, library: &NodeLibrary, out: &mut Vec<CoreError>) {
    let Some(leaf) = n.as_leaf() else { return };
    let Some(b) = library.get(&leaf.behavior) else {
        out.push(invalid(
            path,
            n,
            format!("unknown behaviour {:?}", leaf.behavior),
        ));
        return;
    };
    if b.kind != leaf.kind {
        out.push(invalid(
            path,
            n,
            format!(
                "{:?} is a {:?} in the library, not a {:?}",
                b.name, b.kind, leaf.kind
            ),
        ));
    }
    for spec in &b.params {
        let Some(v) = leaf.params.get(&spec.name) else {
            out.push(invalid(
                path,
                n,
                format!("parameter {:?} is missing", spec.name),
            ));
            continue;
        };
        if !spec.ty.accepts(v) {
            out.push(invalid(
                path,
                n,
                format!(
                    "parameter {:?} = {v} should be a {}",
                    spec.name,
                    spec.ty.name()
                ),
            ));
            continue;
        }
        if let Some(m) = value_problem(&spec.ty, v) {
            out.push(invalid(
                path,
                n,
                format!("parameter {:?} = {v}: {m}", spec.name),
            ));
        }
    }
    for name in leaf.params.keys() {
        if b.param(name).is_none() {
            out.push(invalid(
                path,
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
            out.push(invalid(
                path,
                n,
                format!("parameter {ka:?} names no object"),
            ));
        }
        for (kb, bb) in &objects[i + 1..] {
            if a == bb {
                out.push(invalid(
                    path,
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
        return Some(format!("{x} is not a finite number"));
    }
    let (lower, upper) = ty.bounds()?;
    // A small slack so that values snapped to the step grid (0.1 + 0.2...) are not refused.
    const SLACK: f64 = 1e-9;
    for ((x, l), u) in nums.iter().zip(&lower).zip(&upper) {
        if *x < l - SLACK || *x > u + SLACK {
            return Some(format!("{x} lies outside [{l}, {u}]"));
        }
    }
    None
}
