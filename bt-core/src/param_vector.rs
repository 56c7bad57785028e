//! The parameter vector of a tree, for any parameter optimiser (BO, an evolution strategy,
//! a researcher's own): every continuous parameter of every leaf that is neither protected
//! by a lock nor a goal condition, in tree order, scaled to [0, 1] by its bounds. Objects
//! and integers are not optimised.
//!
//! [`decode`] keeps the tree's own value wherever the point did not move, so
//! `decode(&t, &vars, &encode(&t, &vars), ..)` is `t` exactly, whatever grids or rounding
//! [`Decoding`] asks for elsewhere.
//!
//! ```
//! use bt_core::param_vector::{Decoding, decode, encode, variables};
//! use bt_core::prelude::*;
//! let library = NodeLibrary::study();
//! let text = r#"s( f( "red cube" in "bowl"? move to "bowl" (0.33, -0.4) -0.79! ) )"#;
//! let tree = import(text, &library, Format::StringForm, &Origin::Code)?.tree;
//! let vars = variables(&tree, &library);
//! assert_eq!(vars.len(), 3);
//! let x = encode(&tree, &vars);
//! let snapped = Decoding { decimals: Some(2), snap_coarse: true };
//! assert_eq!(decode(&tree, &vars, &x, snapped, &library), tree);
//! # Ok::<(), CoreError>(())
//! ```

use crate::format::{Format, export};
use crate::goals::goal_conditions;
use crate::library::{NodeLibrary, ParamType};
use crate::tree::{BehaviorTree, Node, NodeId};
use crate::value::ParamValue;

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

/// A grid of at most this many steps across the range is coarse (e.g. the study's angles,
/// 1.57 rad steps over [-3.14, 3.14]); finer grids are treated as continuous.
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

/// The variables of `tree`, in tree order.
pub fn variables(tree: &BehaviorTree, library: &NodeLibrary) -> Vec<Variable> {
    let goals = goal_conditions(tree);
    let mut out = Vec::new();
    for n in tree.root().preorder() {
        let Some(leaf) = n.as_leaf() else { continue };
        if tree.is_protected(n.id()) || goals.contains(&n.id()) {
            continue;
        }
        // A foreign node's parameters belong to the user's robot: BO leaves them alone.
        let Some(b) = library.get(&leaf.behavior).filter(|b| !b.foreign) else {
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

/// How [`decode`] turns a point back into values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Decoding {
    /// Round moved values to this many decimals (`None`: keep every digit).
    pub decimals: Option<i32>,
    /// Snap moved values to their coarse grid ([`Variable::grid`]).
    ///
    /// Either way the tree's own value counts as one more point of the grid: a moved value
    /// nearer to it than to where rounding or snapping would put it keeps it.
    pub snap_coarse: bool,
}

fn value_of(tree: &BehaviorTree, v: &Variable) -> f64 {
    tree.find(v.node)
        .and_then(Node::as_leaf)
        .and_then(|l| l.params.get(&v.param))
        .and_then(|p| component(p, v.component))
        .unwrap_or(v.lower)
}

/// The tree's current values, scaled to [0, 1].
pub fn encode(tree: &BehaviorTree, vars: &[Variable]) -> Vec<f64> {
    vars.iter()
        .map(|v| ((value_of(tree, v) - v.lower) / (v.upper - v.lower)).clamp(0.0, 1.0))
        .collect()
}

/// The tree with the values `x` (in [0, 1]) written back as `how` says. A coordinate equal
/// to the tree's own encoding keeps the tree's value exactly (no rounding, no snapping).
pub fn decode(
    tree: &BehaviorTree,
    vars: &[Variable],
    x: &[f64],
    how: Decoding,
    library: &NodeLibrary,
) -> BehaviorTree {
    let mut t = tree.clone();
    let own = encode(tree, vars);
    for ((v, xi), oi) in vars.iter().zip(x).zip(own) {
        if *xi == oi || !xi.is_finite() {
            continue;
        }
        let raw = v.lower + xi.clamp(0.0, 1.0) * (v.upper - v.lower);
        let mut value = raw;
        if let Some(d) = how.decimals {
            let scale = 10f64.powi(d);
            value = (value * scale).round() / scale;
        }
        let mut value = if how.snap_coarse && v.grid > 0.0 {
            ParamType::snap(value, v.lower, v.upper, v.grid)
        } else {
            value.clamp(v.lower, v.upper)
        };
        // The tree's own value is one more point of the grid: a small move of a value off
        // it (a planned approach angle of 0.23 rad) keeps it instead of snapping it away,
        // which made every BO candidate from a planned tree worse than the tree
        // (bt-bo/README.md, "Values off the grid").
        let mine = value_of(tree, v);
        if (raw - mine).abs() <= (raw - value).abs() {
            value = mine;
        }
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
        // Values come from the bounds, so the edit is valid; a protected leaf never is a variable.
        let _ = t.set_param(library, v.node, &v.param, new);
    }
    t
}

/// The structure of a tree: its string form with every number replaced by `#`, and the
/// positions of its locked nodes, so that two trees differing only in values compare equal
/// (and have the same variables).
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
    let locked: Vec<String> = tree
        .root()
        .preorder()
        .iter()
        .enumerate()
        .filter(|(_, n)| n.is_locked())
        .map(|(i, _)| i.to_string())
        .collect();
    if !locked.is_empty() {
        out.push_str(" locked ");
        out.push_str(&locked.join(","));
    }
    out
}
