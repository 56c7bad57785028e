//! Conflicts between goals (docs/algorithms.md, "Conflicts"): when achieving a later goal undoes
//! an earlier one (stacking on an object that must stay put, grasping while holding), the
//! later subtree moves in front of the earlier one, as the 2019 paper describes.

use crate::error::PlanError;
use bt_core::prelude::*;

/// The goal condition a top-level subtree achieves: the condition itself, or the left child
/// of its Fallback.
fn goal_of(n: &Node) -> Option<&Leaf> {
    match n.kind() {
        NodeKind::Leaf(l) if l.kind == LeafKind::Condition => Some(l),
        NodeKind::Control(Control::Fallback) => n.children().first().and_then(Node::as_leaf),
        _ => None,
    }
}

fn holds<W: World>(library: &NodeLibrary, world: &mut W, goal: &Leaf) -> Result<bool, PlanError> {
    let t = BehaviorTree::new(Node::leaf(goal.clone()))?;
    Ok(Executor::new(&t, library)?.tick(world)?.root == Some(Status::Success))
}

/// How many top-level goals hold after running the subtrees in `order` one after another
/// in one planning world.
fn goals_reached<W: World>(
    kids: &[Node],
    order: &[usize],
    library: &NodeLibrary,
    make_world: &mut dyn FnMut() -> W,
) -> Result<usize, PlanError> {
    let mut world = make_world();
    for &k in order {
        let t = BehaviorTree::new(kids[k].clone())?;
        Executor::new(&t, library)?.tick(&mut world)?;
    }
    let mut n = 0;
    for &k in order {
        if let Some(goal) = goal_of(&kids[k]) {
            n += usize::from(holds(library, &mut world, goal)?);
        }
    }
    Ok(n)
}

/// The next permutation in lexicographic order, or `false` after the last.
fn next_permutation(p: &mut [usize]) -> bool {
    let Some(i) = (1..p.len()).rev().find(|&i| p[i - 1] < p[i]) else {
        return false;
    };
    let j = (i..p.len()).rev().find(|&j| p[j] > p[i - 1]).unwrap_or(i);
    p.swap(i - 1, j);
    p[i..].reverse();
    true
}

/// Up to this many goal subtrees, every order is tried and planned (5! = 120 plans).
pub(crate) const MAX_EXHAUSTIVE: usize = 5;

/// The orders of `n` goal subtrees worth trying, the given order first; an order may not
/// move a subtree holding a locked node, nor reorder a locked root.
pub(crate) fn orders(kids: &[Node], root_locked: bool) -> Vec<Vec<usize>> {
    let n = kids.len();
    let mut order: Vec<usize> = (0..n).collect();
    if root_locked || !(2..=MAX_EXHAUSTIVE).contains(&n) {
        return vec![order];
    }
    let mut out = vec![order.clone()];
    while next_permutation(&mut order) {
        if !order
            .iter()
            .enumerate()
            .any(|(pos, &k)| pos != k && holds_lock(&kids[k]))
        {
            out.push(order.clone());
        }
    }
    out
}

fn holds_lock(n: &Node) -> bool {
    n.preorder().iter().any(|d| d.is_locked())
}

/// The tree with the root's children in `order`, and the goals that moved.
pub(crate) fn permuted(
    tree: &BehaviorTree,
    order: &[usize],
    library: &NodeLibrary,
) -> Result<(BehaviorTree, Vec<String>), PlanError> {
    let mut t = tree.clone();
    let kids = t.root().children().to_vec();
    let root = t.root().id();
    t.reorder_children(root, order)?;
    let mut moved = Vec::new();
    for (pos, &k) in order.iter().enumerate() {
        if k != pos {
            moved.push(
                goal_of(&kids[k])
                    .map(|g| bt_core::format::string::leaf_to_string(g, library))
                    .unwrap_or_default(),
            );
        }
    }
    Ok((t, moved))
}

/// How many of the root's goal subtrees hold after running them in order.
pub(crate) fn reached<W: World>(
    tree: &BehaviorTree,
    library: &NodeLibrary,
    make_world: &mut dyn FnMut() -> W,
) -> Result<usize, PlanError> {
    let kids = tree.root().children();
    let order: Vec<usize> = (0..kids.len()).collect();
    goals_reached(kids, &order, library, make_world)
}
