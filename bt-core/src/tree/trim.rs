//! The study's `trim` (docs/algorithms.md): a Sequence or Fallback with one child gives its place
//! to the child, and one directly under a parent of its own kind is merged into it. Both keep
//! what the tree does: a memoryless Sequence or Fallback of one child returns that child's
//! status, and `s( a s( b c ) )` ticks as `s( a b c )`. Only the length and depth terms of
//! the score change (docs/score.md's net score does not; `bt-sim/tests/trim.rs`).

use super::{BehaviorTree, Control, Node, NodeKind};

impl BehaviorTree {
    /// The tree trimmed: locked and named nodes and everything inside a locked node stay as
    /// they are, and so does a root whose only child is a leaf (the root is a control node).
    /// Kept nodes keep their ids.
    pub fn trimmed(&self) -> BehaviorTree {
        let mut root = self.root.clone();
        trim_children(&mut root);
        while root.children.len() == 1
            && removable(&root)
            && matches!(root.children[0].kind, NodeKind::Control(_))
        {
            root = root.children.remove(0);
        }
        BehaviorTree {
            root,
            next_id: self.next_id,
            id: self.id.clone(),
        }
    }
}

/// A memoryless Sequence or Fallback that is neither locked nor named.
fn removable(n: &Node) -> bool {
    matches!(
        n.kind,
        NodeKind::Control(Control::Sequence | Control::Fallback)
    ) && !n.locked
        && n.name.is_none()
}

/// Trims below `n`, children first, so chains like `f( s( x ) )` collapse whole.
fn trim_children(n: &mut Node) {
    if n.locked {
        return;
    }
    let children = std::mem::take(&mut n.children);
    for mut c in children {
        trim_children(&mut c);
        if removable(&c) && c.children.len() == 1 {
            let only = c.children.remove(0);
            push_merged(n, only);
        } else {
            push_merged(n, c);
        }
    }
}

/// Appends `c` to `n`'s children, or its children when it is a removable node of `n`'s kind.
fn push_merged(n: &mut Node, c: Node) {
    let same_kind =
        matches!((&n.kind, &c.kind), (NodeKind::Control(a), NodeKind::Control(b)) if a == b);
    if same_kind && removable(&c) {
        n.children.extend(c.children);
    } else {
        n.children.push(c);
    }
}
