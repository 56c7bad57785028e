//! Editing operations for editors and GP. Each is checked: on error the tree is unchanged.
//! A locked node is kept whole until unlocked: it cannot be removed, replaced, moved or
//! re-parameterised, and nothing inside it can be added, removed, reordered or changed.
//! Additions beside it (to its parent) stay allowed.

use super::{BehaviorTree, Hook, Node, NodeId, NodeKind};
use crate::error::CoreError;

impl BehaviorTree {
    /// The node with id `id`.
    pub fn find(&self, id: NodeId) -> Option<&Node> {
        self.path_of(id).and_then(|p| node_at(&self.root, &p))
    }

    /// Child indices from the root to node `id`.
    pub fn path_of(&self, id: NodeId) -> Option<Vec<usize>> {
        fn search(n: &Node, id: NodeId, path: &mut Vec<usize>) -> bool {
            if n.id == id {
                return true;
            }
            for (i, c) in n.children.iter().enumerate() {
                path.push(i);
                if search(c, id, path) {
                    return true;
                }
                path.pop();
            }
            false
        }
        let mut path = Vec::new();
        search(&self.root, id, &mut path).then_some(path)
    }

    /// The parent of node `id` and its index there.
    pub fn parent_of(&self, id: NodeId) -> Option<(NodeId, usize)> {
        let mut path = self.path_of(id)?;
        let index = path.pop()?;
        Some((node_at(&self.root, &path)?.id, index))
    }

    /// Inserts `subtree` (given fresh ids) as child `index` of `parent`; returns its root id.
    pub fn insert(
        &mut self,
        parent: NodeId,
        index: usize,
        subtree: Node,
    ) -> Result<NodeId, CoreError> {
        self.edit(|t| {
            let mut subtree = subtree;
            t.assign_fresh_ids(&mut subtree);
            let new_id = subtree.id;
            t.refuse_frozen(parent)?;
            let p = t.node_mut(parent)?;
            if matches!(p.kind, NodeKind::Leaf(_)) {
                return Err(CoreError::Edit(format!(
                    "node {parent} is a leaf and cannot have children"
                )));
            }
            if index > p.children.len() {
                return Err(CoreError::Edit(format!(
                    "index {index} is past the {} children of node {parent}",
                    p.children.len()
                )));
            }
            p.children.insert(index, subtree);
            Ok(new_id)
        })
    }

    /// Removes node `id` and its subtree; returns it. The root cannot be removed.
    pub fn remove(&mut self, id: NodeId) -> Result<Node, CoreError> {
        self.edit(|t| {
            t.refuse_locked(id)?;
            let (parent, index) = t.parent_of(id).ok_or_else(|| {
                CoreError::Edit(format!("node {id} is the root or does not exist"))
            })?;
            Ok(t.node_mut(parent)?.children.remove(index))
        })
    }

    /// Replaces node `id` (and its subtree) by `subtree`, given fresh ids; returns the old one.
    pub fn replace(&mut self, id: NodeId, subtree: Node) -> Result<Node, CoreError> {
        self.edit(|t| {
            t.refuse_locked(id)?;
            let mut subtree = subtree;
            t.assign_fresh_ids(&mut subtree);
            let slot = t.node_mut(id)?;
            Ok(std::mem::replace(slot, subtree))
        })
    }

    /// Moves node `id` to be child `index` of `new_parent` (index counted after removal).
    pub fn move_subtree(
        &mut self,
        id: NodeId,
        new_parent: NodeId,
        index: usize,
    ) -> Result<(), CoreError> {
        self.edit(|t| {
            if t.find(id)
                .is_some_and(|n| n.preorder().iter().any(|d| d.id == new_parent))
            {
                return Err(CoreError::Edit(format!(
                    "node {new_parent} lies inside node {id}, which cannot move into itself"
                )));
            }
            t.refuse_locked(id)?;
            t.refuse_frozen(new_parent)?;
            let (parent, at) = t.parent_of(id).ok_or_else(|| {
                CoreError::Edit(format!("node {id} is the root or does not exist"))
            })?;
            let node = t.node_mut(parent)?.children.remove(at);
            let p = t.node_mut(new_parent)?;
            if matches!(p.kind, NodeKind::Leaf(_)) || index > p.children.len() {
                return Err(CoreError::Edit(format!(
                    "cannot insert at index {index} of node {new_parent}"
                )));
            }
            p.children.insert(index, node);
            Ok(())
        })
    }

    /// Swaps children `i` and `j` of `parent`.
    pub fn swap_children(&mut self, parent: NodeId, i: usize, j: usize) -> Result<(), CoreError> {
        self.edit(|t| {
            t.refuse_frozen(parent)?;
            let p = t.node_mut(parent)?;
            let n = p.children.len();
            if i >= n || j >= n {
                return Err(CoreError::Edit(format!(
                    "cannot swap children {i} and {j} of node {parent}: it has {n}"
                )));
            }
            if p.children[i].subtree_locked() || p.children[j].subtree_locked() {
                return Err(CoreError::Edit(format!(
                    "children {i} and {j} of node {parent} hold a locked node"
                )));
            }
            p.children.swap(i, j);
            Ok(())
        })
    }

    /// Puts the children of `parent` in `order` (a permutation of their indices: child
    /// `order[k]` becomes child `k`). Children holding a locked node keep their index.
    pub fn reorder_children(&mut self, parent: NodeId, order: &[usize]) -> Result<(), CoreError> {
        self.edit(|t| {
            t.refuse_frozen(parent)?;
            let p = t.node_mut(parent)?;
            let n = p.children.len();
            let mut seen = vec![false; n];
            let permutation = order.len() == n
                && order
                    .iter()
                    .all(|&k| k < n && !std::mem::replace(&mut seen[k], true));
            if !permutation {
                return Err(CoreError::Edit(format!(
                    "{order:?} is not an order of the {n} children of node {parent}"
                )));
            }
            if let Some((pos, &k)) = order
                .iter()
                .enumerate()
                .find(|&(pos, &k)| pos != k && p.children[k].subtree_locked())
            {
                return Err(CoreError::Edit(format!(
                    "child {k} of node {parent} holds a locked node and cannot move to {pos}"
                )));
            }
            let old = std::mem::take(&mut p.children);
            let mut slots: Vec<Option<Node>> = old.into_iter().map(Some).collect();
            p.children = order.iter().filter_map(|&k| slots[k].take()).collect();
            Ok(())
        })
    }

    /// The nodes of the user's own robot in pre-order: custom controls and decorators and
    /// leaves of `foreign` behaviours. The assistant keeps them: a GP child whose list
    /// differs from its seed's is refused.
    pub fn foreign_nodes(&self, library: &crate::library::NodeLibrary) -> Vec<&NodeKind> {
        let foreign = |n: &&Node| match n.kind() {
            NodeKind::Custom(_) => true,
            NodeKind::Leaf(l) => library.get(&l.behavior).is_some_and(|b| b.foreign),
            _ => false,
        };
        self.root
            .preorder()
            .into_iter()
            .filter(foreign)
            .map(Node::kind)
            .collect()
    }

    /// Whether node `id` is locked, lies inside a locked node, is a leaf bound to the
    /// blackboard or a custom node: then no edit may change it.
    pub fn is_protected(&self, id: NodeId) -> bool {
        // A leaf bound to the blackboard is kept as it is, like a locked one; so is a
        // custom node of the user's robot.
        let fixed = self.find(id).is_some_and(|n| match n.kind() {
            NodeKind::Leaf(l) => !l.bindings.is_empty(),
            NodeKind::Custom(_) => true,
            _ => false,
        });
        if fixed {
            return true;
        }
        self.path_of(id).is_some_and(|path| {
            let mut n = &self.root;
            if n.locked {
                return true;
            }
            for i in path {
                n = &n.children[i];
                if n.locked {
                    return true;
                }
            }
            false
        })
    }

    /// Locks or unlocks node `id` (always allowed).
    pub fn set_locked(&mut self, id: NodeId, locked: bool) -> Result<(), CoreError> {
        self.node_mut(id)?.locked = locked;
        Ok(())
    }

    /// Sets or clears the display name of node `id`.
    pub fn set_name(&mut self, id: NodeId, name: Option<&str>) -> Result<(), CoreError> {
        self.node_mut(id)?.name = name.map(str::to_string);
        Ok(())
    }

    /// Sets (`Some(code)`) or removes (`None`) a pre- or post-condition script of node `id`.
    pub fn set_hook(
        &mut self,
        id: NodeId,
        hook: Hook,
        code: Option<&str>,
    ) -> Result<(), CoreError> {
        let hooks = &mut self.node_mut(id)?.hooks;
        match code {
            Some(c) => hooks.insert(hook, c.to_string()),
            None => hooks.remove(&hook),
        };
        Ok(())
    }

    /// Ids of the locked nodes in pre-order.
    pub fn locked_nodes(&self) -> Vec<NodeId> {
        self.root
            .preorder()
            .into_iter()
            .filter(|n| n.locked)
            .map(|n| n.id)
            .collect()
    }

    /// Runs `f` on a copy and keeps the result only if `f` succeeds and the structure stays valid.
    pub(crate) fn edit<R>(
        &mut self,
        f: impl FnOnce(&mut BehaviorTree) -> Result<R, CoreError>,
    ) -> Result<R, CoreError> {
        let mut copy = self.clone();
        let r = f(&mut copy)?;
        super::check_structure(&copy.root).map_err(|e| CoreError::Edit(e.to_string()))?;
        *self = copy;
        Ok(r)
    }

    pub(crate) fn node_mut(&mut self, id: NodeId) -> Result<&mut Node, CoreError> {
        let path = self
            .path_of(id)
            .ok_or_else(|| CoreError::Edit(format!("no node {id} in the tree")))?;
        let mut n = &mut self.root;
        for i in path {
            n = &mut n.children[i];
        }
        Ok(n)
    }

    /// Refuses changing node `id` itself: it is, holds or lies inside a locked node.
    pub(crate) fn refuse_locked(&self, id: NodeId) -> Result<(), CoreError> {
        match self.find(id) {
            None => Err(CoreError::Edit(format!("no node {id} in the tree"))),
            Some(n) if n.subtree_locked() => Err(CoreError::Edit(format!(
                "node {id} is or holds a locked node"
            ))),
            Some(_) => self.refuse_frozen(id),
        }
    }

    /// Refuses changing what node `id` holds: it is or lies inside a locked node.
    pub(crate) fn refuse_frozen(&self, id: NodeId) -> Result<(), CoreError> {
        if self.find(id).is_none() {
            return Err(CoreError::Edit(format!("no node {id} in the tree")));
        }
        if self.is_protected(id) {
            return Err(CoreError::Edit(format!(
                "node {id} is or lies inside a locked node, whose children are kept"
            )));
        }
        Ok(())
    }

    fn assign_fresh_ids(&mut self, subtree: &mut Node) {
        let mut next = self.next_id;
        super::renumber(subtree, &mut next);
        self.next_id = next;
    }
}

impl Node {
    fn subtree_locked(&self) -> bool {
        self.locked || self.children.iter().any(Node::subtree_locked)
    }
}

pub(crate) fn node_at<'a>(root: &'a Node, path: &[usize]) -> Option<&'a Node> {
    let mut n = root;
    for &i in path {
        n = n.children.get(i)?;
    }
    Some(n)
}
