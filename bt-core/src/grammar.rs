//! The study's validity rules for GP (docs/algorithms.md) as a checkable grammar.

use crate::tree::LeafKind;
use crate::tree::{BehaviorTree, Control, Node, NodeKind};
use crate::validate::node_label;
use serde::{Deserialize, Serialize};

/// One rule of the grammar.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Rule {
    /// The root is a control node.
    ControlRoot,
    /// No control node without children.
    NoEmptyControl,
    /// No two identical leaves side by side.
    NoIdenticalNeighbours,
    /// Among siblings, no action directly followed by a condition.
    ConditionsFirst,
    /// No Fallback directly under a Fallback, nor Sequence under a Sequence.
    NoSameControlNesting,
    /// No two leaves of the same behaviour side by side (stricter than the study: it forbids
    /// a goal Sequence of two `at pos?`; off by default).
    NoSameBehaviourNeighbours,
    /// A behaviour of [`Grammar::same_target_forbidden`] is not followed among siblings by
    /// one of its own on the same target object (the study's: no `at pos?` of the same
    /// object directly after an `at pos?`).
    NoSameTargetAfter,
    /// Target and relative object of a leaf differ.
    DistinctObjects,
    /// The seed's locked nodes are present, in order, at their depth.
    LockedKept,
    /// At least one action.
    HasAction,
}

/// A broken rule, at a node.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Violation {
    /// The rule.
    pub rule: Rule,
    /// Path of the node, as in validation errors.
    pub path: String,
}

/// The grammar: which rules apply (by default the study's: every rule but
/// [`Rule::NoSameBehaviourNeighbours`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Grammar {
    /// Rules that are checked.
    pub rules: Vec<Rule>,
    /// The behaviours [`Rule::NoSameTargetAfter`] applies to (the study's: `at pos`).
    #[serde(default = "study_same_target")]
    pub same_target_forbidden: Vec<String>,
}

fn study_same_target() -> Vec<String> {
    vec!["at pos".to_string()]
}

/// A leaf's target object: its `target_object` parameter, else its first object parameter.
fn target(l: &crate::tree::Leaf) -> Option<&str> {
    l.object("target_object")
        .or_else(|| l.params.values().find_map(|v| v.as_object()))
}

impl Default for Grammar {
    fn default() -> Self {
        use Rule::*;
        Grammar {
            rules: vec![
                ControlRoot,
                NoEmptyControl,
                NoIdenticalNeighbours,
                ConditionsFirst,
                NoSameControlNesting,
                NoSameTargetAfter,
                DistinctObjects,
                LockedKept,
                HasAction,
            ],
            same_target_forbidden: study_same_target(),
        }
    }
}

/// A locked node of a seed: what must survive, where.
#[derive(Debug, Clone, PartialEq)]
struct LockedSpot {
    depth: usize,
    node: Node,
}

impl Grammar {
    /// Every violation of `tree`; `seed` supplies the locked nodes to keep (pass the tree
    /// itself when there is no seed).
    pub fn violations(&self, tree: &BehaviorTree, seed: &BehaviorTree) -> Vec<Violation> {
        let on = |r: Rule| self.rules.contains(&r);
        let mut out = Vec::new();
        let root = tree.root();
        if on(Rule::ControlRoot) && !matches!(root.kind(), NodeKind::Control(_)) {
            out.push(Violation {
                rule: Rule::ControlRoot,
                path: node_label(root),
            });
        }
        let mut path = Vec::new();
        self.walk(root, None, &mut path, &mut out);
        if on(Rule::HasAction)
            && !root
                .preorder()
                .iter()
                .any(|n| n.as_leaf().is_some_and(|l| l.kind == LeafKind::Action))
        {
            out.push(Violation {
                rule: Rule::HasAction,
                path: node_label(root),
            });
        }
        if on(Rule::LockedKept) && !locks_kept(tree, seed) {
            out.push(Violation {
                rule: Rule::LockedKept,
                path: node_label(root),
            });
        }
        out
    }

    /// Whether `tree` breaks no rule.
    pub fn is_valid(&self, tree: &BehaviorTree, seed: &BehaviorTree) -> bool {
        self.violations(tree, seed).is_empty()
    }

    fn walk(
        &self,
        n: &Node,
        parent: Option<Control>,
        path: &mut Vec<usize>,
        out: &mut Vec<Violation>,
    ) {
        let on = |r: Rule| self.rules.contains(&r);
        let mut push = |rule, _path: &[usize], node: &Node| {
            out.push(Violation {
                rule,
                path: node_label(node),
            })
        };
        match n.kind() {
            NodeKind::Control(c) => {
                if on(Rule::NoEmptyControl) && n.children().is_empty() {
                    push(Rule::NoEmptyControl, path, n);
                }
                if on(Rule::NoSameControlNesting)
                    && parent == Some(*c)
                    && matches!(c, Control::Sequence | Control::Fallback)
                {
                    push(Rule::NoSameControlNesting, path, n);
                }
            }
            NodeKind::Leaf(l) => {
                if on(Rule::DistinctObjects) {
                    let objs: Vec<&str> = l.params.values().filter_map(|v| v.as_object()).collect();
                    if objs
                        .iter()
                        .enumerate()
                        .any(|(i, a)| objs[i + 1..].contains(a))
                    {
                        push(Rule::DistinctObjects, path, n);
                    }
                }
            }
            NodeKind::Decorator(_) | NodeKind::Custom(_) | NodeKind::SubTree(_) => {}
        }
        for (i, pair) in n.children().windows(2).enumerate() {
            let (a, b) = (&pair[0], &pair[1]);
            if let (Some(la), Some(lb)) = (a.as_leaf(), b.as_leaf()) {
                let at = [path.as_slice(), &[i + 1]].concat();
                if on(Rule::NoIdenticalNeighbours) && la == lb {
                    push(Rule::NoIdenticalNeighbours, &at, b);
                } else if on(Rule::NoSameBehaviourNeighbours) && la.behavior == lb.behavior {
                    push(Rule::NoSameBehaviourNeighbours, &at, b);
                } else if on(Rule::NoSameTargetAfter)
                    && la.behavior == lb.behavior
                    && self.same_target_forbidden.contains(&la.behavior)
                    && target(la).is_some()
                    && target(la) == target(lb)
                {
                    push(Rule::NoSameTargetAfter, &at, b);
                }
                if on(Rule::ConditionsFirst)
                    && la.kind == LeafKind::Action
                    && lb.kind == LeafKind::Condition
                {
                    push(Rule::ConditionsFirst, &at, b);
                }
            }
        }
        let control = match n.kind() {
            NodeKind::Control(c) => Some(*c),
            _ => None,
        };
        for (i, c) in n.children().iter().enumerate() {
            path.push(i);
            self.walk(c, control, path, out);
            path.pop();
        }
    }
}

fn locked_spots(tree: &BehaviorTree) -> Vec<LockedSpot> {
    fn walk(n: &Node, depth: usize, out: &mut Vec<LockedSpot>) {
        if n.is_locked() {
            out.push(LockedSpot {
                depth,
                node: n.clone(),
            });
        }
        for c in n.children() {
            walk(c, depth + 1, out);
        }
    }
    let mut out = Vec::new();
    walk(tree.root(), 0, &mut out);
    out
}

/// Whether every locked node of `seed` appears in `tree` in the same pre-order order, at
/// the same depth, with the same content: its kind and parameters and, for a control node
/// or decorator, the same children in the same order, recursively (ids, display names and
/// the lock flags inside it may differ).
pub fn locks_kept(tree: &BehaviorTree, seed: &BehaviorTree) -> bool {
    let wanted = locked_spots(seed);
    let have = locked_spots(tree);
    let mut it = have.iter();
    wanted
        .iter()
        .all(|w| it.any(|h| h.depth == w.depth && h.node.same_content(&w.node)))
}
