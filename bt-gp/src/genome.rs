//! The study's genome: a tree as a pre-order token list with an explicit "up" token closing
//! each control node. Operators work on the tree view of the same genome; this encoding is
//! what the study logged and what size and depth are defined on.

use bt_core::prelude::*;

/// One token of a genome.
#[derive(Debug, Clone, PartialEq)]
pub enum Token {
    /// Opens a control node or decorator.
    Open(NodeKind),
    /// A leaf.
    Leaf(Leaf),
    /// Closes the last open node.
    Up,
}

/// A genome.
#[derive(Debug, Clone, PartialEq)]
pub struct Genome(pub Vec<Token>);

impl Genome {
    /// The genome of a tree.
    pub fn from_tree(tree: &BehaviorTree) -> Self {
        fn walk(n: &Node, out: &mut Vec<Token>) {
            match n.kind() {
                NodeKind::Leaf(l) => out.push(Token::Leaf(l.clone())),
                k => {
                    out.push(Token::Open(k.clone()));
                    n.children().iter().for_each(|c| walk(c, out));
                    out.push(Token::Up);
                }
            }
        }
        let mut out = Vec::new();
        walk(tree.root(), &mut out);
        Genome(out)
    }

    /// The tree of a genome (ids in pre-order), or why it is not one.
    pub fn to_tree(&self) -> Result<BehaviorTree, CoreError> {
        let mut stack: Vec<(NodeKind, Vec<Node>)> = Vec::new();
        let mut root = None;
        let bad = |m: &str| CoreError::Parse {
            origin: Origin::Text("genome".into()),
            message: m.into(),
        };
        for t in &self.0 {
            if root.is_some() {
                return Err(bad("tokens after the root closed"));
            }
            let done = match t {
                Token::Open(k) => {
                    stack.push((k.clone(), Vec::new()));
                    None
                }
                Token::Leaf(l) => Some(Node::leaf(l.clone())),
                Token::Up => {
                    let (kind, children) = stack
                        .pop()
                        .ok_or_else(|| bad("an up token with nothing open"))?;
                    Some(match kind {
                        NodeKind::Control(c) => Node::control(c, children),
                        NodeKind::Decorator(d) => {
                            let mut it = children.into_iter();
                            let child = it
                                .next()
                                .ok_or_else(|| bad("a decorator without a child"))?;
                            Node::decorator(d, child)
                        }
                        NodeKind::Custom(c) => Node::custom(c, children),
                        NodeKind::SubTree(t) => {
                            let mut it = children.into_iter();
                            let root =
                                it.next().ok_or_else(|| bad("a subtree without its tree"))?;
                            Node::subtree(t, root)
                        }
                        NodeKind::Leaf(_) => return Err(bad("a leaf cannot open")),
                    })
                }
            };
            if let Some(n) = done {
                match stack.last_mut() {
                    Some((_, children)) => children.push(n),
                    None => root = Some(n),
                }
            }
        }
        BehaviorTree::new(root.ok_or_else(|| bad("the genome never closes its root"))?)
    }

    /// Size: tokens without "up" (the number of nodes).
    pub fn size(&self) -> usize {
        self.0.iter().filter(|t| !matches!(t, Token::Up)).count()
    }

    /// Depth: nesting of control nodes.
    pub fn depth(&self) -> usize {
        let (mut d, mut max) = (0usize, 0usize);
        for t in &self.0 {
            match t {
                Token::Open(_) => {
                    d += 1;
                    max = max.max(d);
                }
                Token::Up => d = d.saturating_sub(1),
                Token::Leaf(_) => {}
            }
        }
        max
    }
}
