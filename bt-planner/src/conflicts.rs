//! Conflicts between goals (ALGORITHMS.md, "Conflicts"): when achieving a later goal undoes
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

/// The first (earlier, later) pair of top-level subtrees where running the later one undoes
/// the earlier one's goal, in one shared planning world.
fn first_conflict<W: World>(
    root: &Node,
    library: &NodeLibrary,
    make_world: &mut dyn FnMut() -> W,
) -> Result<Option<(usize, usize)>, PlanError> {
    let mut world = make_world();
    let kids = root.children();
    for (k, sub) in kids.iter().enumerate() {
        let t = BehaviorTree::new(sub.clone())?;
        let status = Executor::new(&t, library)?.tick(&mut world)?.root;
        if status == Some(Status::Failure) && k > 0 {
            // It fails after the earlier goals (grasping while holding, say) but may work
            // before them: let it bubble one place forward.
            let alone = Executor::new(&t, library)?.tick(&mut make_world())?.root;
            if alone == Some(Status::Success) {
                return Ok(Some((k - 1, k)));
            }
        }
        for (j, earlier) in kids[..k].iter().enumerate() {
            if let Some(goal) = goal_of(earlier) {
                if !holds(library, &mut world, goal)? {
                    return Ok(Some((j, k)));
                }
            }
        }
    }
    Ok(None)
}

/// How many top-level goals hold after running the subtrees in order in one world.
fn goals_reached<W: World>(
    root: &Node,
    library: &NodeLibrary,
    make_world: &mut dyn FnMut() -> W,
) -> Result<usize, PlanError> {
    let mut world = make_world();
    for sub in root.children() {
        let t = BehaviorTree::new(sub.clone())?;
        Executor::new(&t, library)?.tick(&mut world)?;
    }
    let mut n = 0;
    for sub in root.children() {
        if let Some(goal) = goal_of(sub) {
            n += usize::from(holds(library, &mut world, goal)?);
        }
    }
    Ok(n)
}

/// Moves conflicting goal subtrees of a Sequence root in front of the goals they undo, when
/// that makes more goals hold at the end; locked subtrees never move.
pub fn reorder<W: World>(
    tree: &BehaviorTree,
    library: &NodeLibrary,
    make_world: &mut dyn FnMut() -> W,
    moved: &mut Vec<String>,
) -> Result<BehaviorTree, PlanError> {
    let mut t = tree.clone();
    if !matches!(t.root().kind(), NodeKind::Control(Control::Sequence)) {
        return Ok(t);
    }
    let n = t.root().children().len();
    for _ in 0..n * n {
        let Some((j, k)) = first_conflict(t.root(), library, make_world)? else {
            break;
        };
        let root = t.root().id();
        let id = t.root().children()[k].id();
        let label = goal_of(&t.root().children()[k])
            .map(|g| bt_core::format::string::leaf_to_string(g, library));
        let mut candidate = t.clone();
        if candidate.move_subtree(id, root, j).is_err() {
            break; // a locked subtree: keep the user's order
        }
        if goals_reached(candidate.root(), library, make_world)?
            <= goals_reached(t.root(), library, make_world)?
        {
            break; // moving it does not help: not a conflict this rule can fix
        }
        t = candidate;
        moved.push(label.unwrap_or_default());
    }
    Ok(t)
}
