//! Mutations and crossover on trees (docs/algorithms.md, "Genetic programming"). Each returns
//! `None` when it does not apply; the caller redraws. Locked nodes are never removed,
//! replaced or moved (the tree's edit operations refuse).

use bt_core::library::ParamType;
use bt_core::prelude::*;
use rand::{Rng, RngExt};

/// A leaf's planned subtree, if it has one.
pub(crate) type Planned = dyn Fn(&Leaf) -> Option<Node>;

/// A standard normal sample.
fn normal(rng: &mut impl Rng) -> f64 {
    rng.sample(rand_distr::StandardNormal)
}

fn pick<'a, T>(rng: &mut impl Rng, items: &'a [T]) -> Option<&'a T> {
    (!items.is_empty()).then(|| &items[rng.random_range(0..items.len())])
}

fn ids(tree: &BehaviorTree, f: impl Fn(&Node) -> bool) -> Vec<NodeId> {
    tree.root()
        .preorder()
        .into_iter()
        .filter(|n| f(n))
        .map(Node::id)
        .collect()
}

fn is_control(n: &Node) -> bool {
    matches!(n.kind(), NodeKind::Control(_))
}

/// Deletes a random node: its whole subtree, or (for a control node, half the time) only
/// the node, its children taking its place.
pub(crate) fn delete(tree: &BehaviorTree, rng: &mut impl Rng) -> Option<BehaviorTree> {
    let root = tree.root().id();
    let id = *pick(rng, &ids(tree, |n| n.id() != root))?;
    let mut t = tree.clone();
    let node = t.find(id)?.clone();
    if is_control(&node) && rng.random_bool(0.5) {
        let (parent, index) = t.parent_of(id)?;
        let children: Vec<NodeId> = node.children().iter().map(Node::id).collect();
        for (k, c) in children.iter().enumerate() {
            t.move_subtree(*c, parent, index + 1 + k).ok()?;
        }
    }
    t.remove(id).ok()?;
    Some(t)
}

/// Adds a node: a leaf from `leaves` (with its planned subtree from `planned`, if any), or
/// a control node of the other kind wrapping a random child.
pub(crate) fn add(
    tree: &BehaviorTree,
    rng: &mut impl Rng,
    p_leaf: f64,
    leaves: &[Leaf],
    planned: Option<&Planned>,
) -> Option<BehaviorTree> {
    let mut t = tree.clone();
    let parent = *pick(rng, &ids(tree, is_control))?;
    let count = t.find(parent)?.children().len();
    if rng.random_bool(p_leaf) {
        let leaf = pick(rng, leaves)?.clone();
        let node = match planned.and_then(|f| f(&leaf)) {
            Some(sub) if rng.random_bool(0.5) => sub,
            _ => Node::leaf(leaf),
        };
        t.insert(parent, rng.random_range(0..=count), node).ok()?;
    } else {
        let kids: Vec<NodeId> = t.find(parent)?.children().iter().map(Node::id).collect();
        let child = *pick(rng, &kids)?;
        let other = match t.find(parent)?.kind() {
            NodeKind::Control(Control::Sequence) => Control::Fallback,
            _ => Control::Sequence,
        };
        let moved = t.find(child)?.clone();
        t.replace(child, Node::control(other, vec![moved])).ok()?;
    }
    Some(t)
}

/// Mutates one numeric parameter of a random leaf: a Gaussian step with the parameter's
/// sigma per component, clipped to the bounds and snapped to the step.
pub(crate) fn mutate_param(
    tree: &BehaviorTree,
    rng: &mut impl Rng,
    library: &NodeLibrary,
) -> Option<BehaviorTree> {
    let numeric = |l: &Leaf| {
        library.get(&l.behavior).is_some_and(|b| {
            !b.foreign
                && b.params
                    .iter()
                    .any(|p| p.ty.bounds().is_some() && !matches!(p.ty, ParamType::Int { .. }))
        })
    };
    // A leaf bound to the blackboard is kept as it is, like a locked one.
    let free = |l: &Leaf| l.bindings.is_empty() && numeric(l);
    let leaf_ids = ids(tree, |n| !n.is_locked() && n.as_leaf().is_some_and(free));
    let id = *pick(rng, &leaf_ids)?;
    let leaf = tree.find(id)?.as_leaf()?.clone();
    let b = library.get(&leaf.behavior)?;
    let specs: Vec<_> = b
        .params
        .iter()
        .filter(|p| p.ty.bounds().is_some() && !matches!(p.ty, ParamType::Int { .. }))
        .collect();
    let spec = *pick(rng, &specs)?;
    let value = leaf.params.get(&spec.name)?;
    let new = mutate_value(rng, &spec.ty, value)?;
    let mut t = tree.clone();
    t.set_param(library, id, &spec.name, new).ok()?;
    Some(t)
}

/// A mutated copy of a numeric value.
pub fn mutate_value(rng: &mut impl Rng, ty: &ParamType, v: &ParamValue) -> Option<ParamValue> {
    let mut step = |x: f64, lo: f64, hi: f64, grid: f64, sigma: f64| {
        ParamType::snap(x + sigma * normal(rng), lo, hi, grid)
    };
    Some(match (ty, v) {
        (
            ParamType::Vec3 {
                lower,
                upper,
                step: g,
                sigma,
                ..
            },
            ParamValue::Vec3(x),
        ) => ParamValue::Vec3([0, 1, 2].map(|k| step(x[k], lower[k], upper[k], *g, *sigma))),
        (
            ParamType::Vec2 {
                lower,
                upper,
                step: g,
                sigma,
                ..
            },
            ParamValue::Vec2(x),
        ) => ParamValue::Vec2([0, 1].map(|k| step(x[k], lower[k], upper[k], *g, *sigma))),
        (
            ParamType::Angle {
                lower,
                upper,
                step: g,
                sigma,
                ..
            },
            ParamValue::Angle(x),
        ) => ParamValue::Angle(step(*x, *lower, *upper, *g, *sigma)),
        (
            ParamType::Float {
                lower,
                upper,
                step: g,
                sigma,
                ..
            },
            ParamValue::Float(x),
        ) => ParamValue::Float(step(*x, *lower, *upper, *g, *sigma)),
        _ => return None,
    })
}

/// Swaps two children of a random control node.
pub(crate) fn swap(tree: &BehaviorTree, rng: &mut impl Rng) -> Option<BehaviorTree> {
    let parents = ids(tree, |n| is_control(n) && n.children().len() >= 2);
    let parent = *pick(rng, &parents)?;
    let n = tree.find(parent)?.children().len();
    let i = rng.random_range(0..n);
    let j = (i + 1 + rng.random_range(0..n - 1)) % n;
    let mut t = tree.clone();
    t.swap_children(parent, i, j).ok()?;
    Some(t)
}

/// The study's change-node: a random node other than the root changes into another of its
/// kind: a Sequence into a Fallback and back, and (when `leaves` is not empty) a leaf into
/// a different leaf of `leaves` of the same kind (a condition into a condition, an action
/// into an action), in its place.
pub fn change_node(
    tree: &BehaviorTree,
    rng: &mut impl Rng,
    leaves: &[Leaf],
) -> Option<BehaviorTree> {
    let root = tree.root().id();
    let nodes = ids(tree, |n| {
        n.id() != root
            && !n.is_locked()
            && match n.kind() {
                NodeKind::Control(c) => matches!(c, Control::Sequence | Control::Fallback),
                NodeKind::Leaf(_) => !leaves.is_empty(),
                NodeKind::Decorator(_) | NodeKind::Custom(_) | NodeKind::SubTree(_) => false,
            }
    });
    let id = *pick(rng, &nodes)?;
    let node = tree.find(id)?;
    let changed = match node.kind() {
        NodeKind::Control(Control::Sequence) => {
            Node::control(Control::Fallback, node.children().to_vec())
        }
        NodeKind::Control(_) => Node::control(Control::Sequence, node.children().to_vec()),
        NodeKind::Leaf(l) => {
            let others: Vec<&Leaf> = leaves
                .iter()
                .filter(|o| o.kind == l.kind && *o != l)
                .collect();
            Node::leaf((*pick(rng, &others)?).clone())
        }
        NodeKind::Decorator(_) | NodeKind::Custom(_) | NodeKind::SubTree(_) => return None,
    };
    let mut t = tree.clone();
    t.replace(id, changed).ok()?;
    Some(t)
}

/// Insert-crossover: a random subtree of `b` inserted under a random control node of `a`;
/// nothing is removed.
pub(crate) fn insert_crossover(
    a: &BehaviorTree,
    b: &BehaviorTree,
    rng: &mut impl Rng,
) -> Option<BehaviorTree> {
    let broot = b.root().id();
    let donor = *pick(rng, &ids(b, |n| n.id() != broot))?;
    let sub = b.find(donor)?.clone();
    let parent = *pick(rng, &ids(a, is_control))?;
    let count = a.find(parent)?.children().len();
    let mut t = a.clone();
    let new = t.insert(parent, rng.random_range(0..=count), sub).ok()?;
    // Copies of the other parent's locked nodes are ordinary nodes here.
    let copied: Vec<NodeId> = t.find(new)?.preorder().iter().map(|n| n.id()).collect();
    for id in copied {
        t.set_locked(id, false).ok()?;
    }
    Some(t)
}
