//! The variable vector: every continuous parameter of every non-locked leaf that is not a
//! goal condition, in tree order, scaled to [0, 1] by its bounds. Objects are not optimised.

use bt_core::library::ParamType;
use bt_core::prelude::*;

/// One variable: a component of a numeric parameter of a leaf.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// The leaf.
    pub node: NodeId,
    /// The parameter.
    pub param: String,
    /// The component (0 for scalars).
    pub component: usize,
    /// Lower bound.
    pub lower: f64,
    /// Upper bound.
    pub upper: f64,
    /// The parameter's grid when it is coarse (at most [`COARSE`] steps across its range),
    /// else 0: such values are optimised on the grid.
    pub grid: f64,
}

/// A grid of at most this many steps across the range is kept by BO (e.g. the study's
/// angles, 1.57 rad steps over [-3.14, 3.14]); finer grids are treated as continuous.
pub const COARSE: f64 = 10.0;

fn grid_of(ty: &ParamType, lower: f64, upper: f64) -> f64 {
    let step = match ty {
        ParamType::Vec3 { step, .. }
        | ParamType::Vec2 { step, .. }
        | ParamType::Angle { step, .. }
        | ParamType::Float { step, .. } => *step,
        _ => 0.0,
    };
    if step > 0.0 && (upper - lower) / step <= COARSE + 1e-9 {
        step
    } else {
        0.0
    }
}

/// The goal conditions of a tree: the root's condition children and the first child of each
/// root-level Fallback.
pub fn goal_conditions(tree: &BehaviorTree) -> Vec<NodeId> {
    let root = tree.root();
    let tops: Vec<&Node> = if matches!(root.kind(), NodeKind::Control(_)) {
        root.children().iter().collect()
    } else {
        vec![root]
    };
    tops.into_iter()
        .filter_map(|n| match n.kind() {
            NodeKind::Leaf(_) => Some(n.id()),
            NodeKind::Control(Control::Fallback | Control::FallbackWithMemory) => n
                .children()
                .first()
                .filter(|c| c.as_leaf().is_some())
                .map(Node::id),
            _ => None,
        })
        .collect()
}

/// The variables of `tree`, in tree order.
pub fn variables(tree: &BehaviorTree, library: &NodeLibrary) -> Vec<Variable> {
    let goals = goal_conditions(tree);
    let mut out = Vec::new();
    for n in tree.root().preorder() {
        let Some(leaf) = n.as_leaf() else { continue };
        if n.is_locked() || goals.contains(&n.id()) {
            continue;
        }
        let Some(b) = library.get(&leaf.behavior) else {
            continue;
        };
        for p in &b.params {
            if matches!(p.ty, ParamType::Int { .. }) {
                continue;
            }
            let Some((lower, upper)) = p.ty.bounds() else {
                continue;
            };
            for (component, (lo, hi)) in lower.iter().zip(&upper).enumerate() {
                if hi > lo {
                    out.push(Variable {
                        node: n.id(),
                        param: p.name.clone(),
                        component,
                        lower: *lo,
                        upper: *hi,
                        grid: grid_of(&p.ty, *lo, *hi),
                    });
                }
            }
        }
    }
    out
}

fn component(v: &ParamValue, k: usize) -> Option<f64> {
    v.numbers().get(k).copied()
}

/// The tree's current values, scaled to [0, 1].
pub fn encode(tree: &BehaviorTree, vars: &[Variable]) -> Vec<f64> {
    vars.iter()
        .map(|v| {
            let x = tree
                .find(v.node)
                .and_then(Node::as_leaf)
                .and_then(|l| l.params.get(&v.param))
                .and_then(|p| component(p, v.component))
                .unwrap_or(v.lower);
            ((x - v.lower) / (v.upper - v.lower)).clamp(0.0, 1.0)
        })
        .collect()
}

/// The tree with the values `x` (in [0, 1]) written back, rounded to `decimals` (or snapped
/// to a coarse grid).
pub fn decode(
    tree: &BehaviorTree,
    vars: &[Variable],
    x: &[f64],
    decimals: i32,
    library: &NodeLibrary,
) -> BehaviorTree {
    let scale = 10f64.powi(decimals);
    let mut t = tree.clone();
    for (v, xi) in vars.iter().zip(x) {
        let value = ((v.lower + xi.clamp(0.0, 1.0) * (v.upper - v.lower)) * scale).round() / scale;
        let value = if v.grid > 0.0 {
            ParamType::snap(value, v.lower, v.upper, v.grid)
        } else {
            value.clamp(v.lower, v.upper)
        };
        let Some(leaf) = t.find(v.node).and_then(Node::as_leaf).cloned() else {
            continue;
        };
        let Some(old) = leaf.params.get(&v.param) else {
            continue;
        };
        let new = match old.clone() {
            ParamValue::Vec3(mut a) => {
                a[v.component] = value;
                ParamValue::Vec3(a)
            }
            ParamValue::Vec2(mut a) => {
                a[v.component] = value;
                ParamValue::Vec2(a)
            }
            ParamValue::Angle(_) => ParamValue::Angle(value),
            ParamValue::Float(_) => ParamValue::Float(value),
            other => other,
        };
        // Values come from the bounds, so the edit is valid; a locked leaf never is a variable.
        let _ = t.set_param(library, v.node, &v.param, new);
    }
    t
}

/// The structure of a tree: its string form with every number replaced by `#`, so that two
/// trees differing only in values compare equal.
pub fn structure_key(tree: &BehaviorTree, library: &NodeLibrary) -> String {
    let s = export(tree, library, Format::StringForm);
    let mut out = String::with_capacity(s.len());
    let mut in_number = false;
    let mut in_quotes = false;
    for c in s.chars() {
        if c == '"' {
            in_quotes = !in_quotes;
        }
        let numeric = !in_quotes && (c.is_ascii_digit() || c == '-' || c == '.' && in_number);
        if numeric {
            if !in_number {
                out.push('#');
            }
            in_number = true;
        } else {
            in_number = false;
            out.push(c);
        }
    }
    out
}
