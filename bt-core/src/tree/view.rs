//! The `Tree` trait: how every algorithm reads a behaviour tree.

use super::{BehaviorTree, Control, Custom, Decorator, Leaf, Node, NodeId, NodeKind, SubTree};

/// What a node is, borrowed from whatever model stores it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NodeKindRef<'a> {
    /// A control node.
    Control(Control),
    /// A decorator.
    Decorator(Decorator),
    /// A condition or action.
    Leaf(&'a Leaf),
    /// A custom control or decorator.
    Custom(&'a Custom),
    /// A SubTree instance.
    SubTree(&'a SubTree),
}

/// One node as seen through [`Tree`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NodeInfo<'a> {
    /// The node's stable id.
    pub id: NodeId,
    /// What it is.
    pub kind: NodeKindRef<'a>,
    /// Whether the assistant must keep it.
    pub locked: bool,
}

/// Read access to a behaviour tree. [`BehaviorTree`] implements it; so can an editor's own
/// document model, which then works with every algorithm unchanged.
///
/// Three required methods instead of the usual one or two: a handle-based view needs the
/// root, the children of a handle and the node behind it, and nothing less.
///
/// ```
/// use bt_core::prelude::*;
/// use bt_core::tree::{NodeInfo, NodeKindRef};
/// /// An editor's document: nodes in a flat list, children by index.
/// struct Doc { kinds: Vec<NodeKind>, children: Vec<Vec<usize>> }
/// impl Tree for Doc {
///     type Handle<'a> = usize;
///     fn root(&self) -> usize { 0 }
///     fn children(&self, n: usize) -> Vec<usize> { self.children[n].clone() }
///     fn info(&self, n: usize) -> NodeInfo<'_> {
///         let kind = match &self.kinds[n] {
///             NodeKind::Control(c) => NodeKindRef::Control(*c),
///             NodeKind::Decorator(d) => NodeKindRef::Decorator(*d),
///             NodeKind::Leaf(l) => NodeKindRef::Leaf(l),
///             NodeKind::Custom(c) => NodeKindRef::Custom(c),
///             NodeKind::SubTree(t) => NodeKindRef::SubTree(t),
///         };
///         NodeInfo { id: NodeId(n as u32), kind, locked: false }
///     }
/// }
/// let idle = Leaf::action("idle", []);
/// let doc = Doc { kinds: vec![NodeKind::Control(Control::Sequence), NodeKind::Leaf(idle)],
///                 children: vec![vec![1], vec![]] };
/// assert_eq!((doc.size(), doc.tree_depth()), (2, 1));
/// assert_eq!(doc.to_behavior_tree()?.root().children().len(), 1);
/// # Ok::<(), bt_core::CoreError>(())
/// ```
pub trait Tree {
    /// A cheap handle to one node.
    type Handle<'a>: Copy
    where
        Self: 'a;

    /// The root.
    fn root(&self) -> Self::Handle<'_>;

    /// The children of `node`, left to right.
    fn children<'a>(&'a self, node: Self::Handle<'a>) -> Vec<Self::Handle<'a>>;

    /// The node behind a handle.
    fn info<'a>(&'a self, node: Self::Handle<'a>) -> NodeInfo<'a>;

    /// Number of nodes.
    fn size(&self) -> usize {
        self.preorder().len()
    }

    /// Nesting of non-leaf nodes (a root over leaves only has depth 1).
    fn tree_depth(&self) -> usize {
        fn d<'a, T: Tree + ?Sized>(t: &'a T, n: T::Handle<'a>) -> usize {
            match t.info(n).kind {
                NodeKindRef::Leaf(_) => 0,
                _ => {
                    1 + t
                        .children(n)
                        .into_iter()
                        .map(|c| d(t, c))
                        .max()
                        .unwrap_or(0)
                }
            }
        }
        d(self, self.root())
    }

    /// All nodes in pre-order.
    fn preorder(&self) -> Vec<NodeInfo<'_>> {
        fn walk<'a, T: Tree + ?Sized>(t: &'a T, n: T::Handle<'a>, out: &mut Vec<NodeInfo<'a>>) {
            out.push(t.info(n));
            for c in t.children(n) {
                walk(t, c, out);
            }
        }
        let mut out = Vec::new();
        walk(self, self.root(), &mut out);
        out
    }

    /// An owned copy, keeping ids and locks (checked like any loaded tree).
    fn to_behavior_tree(&self) -> Result<BehaviorTree, crate::CoreError> {
        fn build<'a, T: Tree + ?Sized>(t: &'a T, n: T::Handle<'a>) -> Node {
            let info = t.info(n);
            let kind = match info.kind {
                NodeKindRef::Control(c) => NodeKind::Control(c),
                NodeKindRef::Decorator(d) => NodeKind::Decorator(d),
                NodeKindRef::Leaf(l) => NodeKind::Leaf(l.clone()),
                NodeKindRef::Custom(c) => NodeKind::Custom(c.clone()),
                NodeKindRef::SubTree(t) => NodeKind::SubTree(t.clone()),
            };
            let children = t.children(n).into_iter().map(|c| build(t, c)).collect();
            Node {
                id: info.id,
                kind,
                locked: info.locked,
                name: None,
                hooks: Default::default(),
                layout: None,
                children,
            }
        }
        BehaviorTree::with_ids(build(self, self.root()))
    }
}

impl Tree for BehaviorTree {
    type Handle<'a> = &'a Node;

    fn root(&self) -> &Node {
        BehaviorTree::root(self)
    }

    fn children<'a>(&'a self, node: &'a Node) -> Vec<&'a Node> {
        node.children.iter().collect()
    }

    fn info<'a>(&'a self, node: &'a Node) -> NodeInfo<'a> {
        let kind = match &node.kind {
            NodeKind::Control(c) => NodeKindRef::Control(*c),
            NodeKind::Decorator(d) => NodeKindRef::Decorator(*d),
            NodeKind::Leaf(l) => NodeKindRef::Leaf(l),
            NodeKind::Custom(c) => NodeKindRef::Custom(c),
            NodeKind::SubTree(t) => NodeKindRef::SubTree(t),
        };
        NodeInfo {
            id: node.id,
            kind,
            locked: node.locked,
        }
    }

    fn size(&self) -> usize {
        self.root().size()
    }

    fn to_behavior_tree(&self) -> Result<BehaviorTree, crate::CoreError> {
        Ok(self.clone())
    }
}

impl<T: Tree + ?Sized> Tree for &T {
    type Handle<'a>
        = T::Handle<'a>
    where
        Self: 'a;
    fn root(&self) -> Self::Handle<'_> {
        (**self).root()
    }
    fn children<'a>(&'a self, node: Self::Handle<'a>) -> Vec<Self::Handle<'a>> {
        (**self).children(node)
    }
    fn info<'a>(&'a self, node: Self::Handle<'a>) -> NodeInfo<'a> {
        (**self).info(node)
    }
}

impl<T: Tree + ?Sized> Tree for Box<T> {
    type Handle<'a>
        = T::Handle<'a>
    where
        Self: 'a;
    fn root(&self) -> Self::Handle<'_> {
        (**self).root()
    }
    fn children<'a>(&'a self, node: Self::Handle<'a>) -> Vec<Self::Handle<'a>> {
        (**self).children(node)
    }
    fn info<'a>(&'a self, node: Self::Handle<'a>) -> NodeInfo<'a> {
        (**self).info(node)
    }
}
