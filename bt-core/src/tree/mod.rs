//! The tree model: nodes with stable ids, control nodes, decorators and leaves.

mod custom;
mod edit;
mod hooks;
pub(crate) mod structure;
mod tokens;
mod trim;
mod view;

pub use custom::{Custom, CustomCategory, CustomPort, SubTree};
pub use hooks::Hook;
pub use structure::{check_structure, node_label};
pub use view::{NodeInfo, NodeKindRef, Tree};

use crate::value::ParamValue;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt;

/// A node's id: stable across edits, unique within its tree.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    PartialOrd,
    Ord,
    Hash,
    Serialize,
    Deserialize,
    schemars::JsonSchema,
)]
#[serde(transparent)]
pub struct NodeId(pub u32);

impl fmt::Display for NodeId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "#{}", self.0)
    }
}

/// Whether a leaf checks or acts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum LeafKind {
    /// Returns Success or Failure within the tick; written with a trailing `?`.
    Condition,
    /// May return Running over several ticks; written with a trailing `!`.
    Action,
}

/// Control nodes. The first two are the study's memoryless (reactive) nodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Control {
    /// Memoryless sequence: every tick restarts at child 0 (BT.CPP `ReactiveSequence`, `s(`).
    Sequence,
    /// Memoryless fallback (BT.CPP `ReactiveFallback`, `f(`).
    Fallback,
    /// Resumes at the running child; restarts after a failure (BT.CPP `Sequence`, `sm(`).
    SequenceWithMemory,
    /// Resumes at the running child; restarts after a success (BT.CPP `Fallback`, `fm(`).
    FallbackWithMemory,
    /// Keeps its place even after a failure (BT.CPP `SequenceWithMemory`, once called
    /// `SequenceStar`; `ss(`).
    SequenceStar,
    /// Ticks all children; succeeds when `success_threshold` succeeded and fails when
    /// `failure_threshold` failed or success became impossible. Negative thresholds count
    /// from the number of children (-1 = all), as in BT.CPP `Parallel` (`p(`).
    Parallel {
        /// Successes needed (default -1 = all children).
        success_threshold: i32,
        /// Failures that fail the node (default 1).
        failure_threshold: i32,
    },
    /// BT.CPP `IfThenElse` (`if_then_else(`), 2 or 3 children: ticks the first until it
    /// completes, then the second on success, the third (or Failure without one) on
    /// failure, and returns what that branch returns.
    IfThenElse,
    /// BT.CPP `WhileDoElse` (`while_do_else(`), 2 or 3 children: like `IfThenElse` but
    /// re-checks the first child every tick, halting the branch that no longer applies.
    WhileDoElse,
    /// BT.CPP `ParallelAll` (`parallel_all:N(`): ticks every child until all completed,
    /// then fails when at least `max_failures` failed (negative counts from the number of
    /// children), else succeeds.
    ParallelAll {
        /// Failures that fail the node (default 1).
        max_failures: i32,
    },
}

/// Decorators: exactly one child.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Decorator {
    /// Swaps Success and Failure.
    Inverter,
    /// Completed becomes Success.
    ForceSuccess,
    /// Completed becomes Failure.
    ForceFailure,
    /// Repeats a succeeding child `cycles` times (-1 = forever); a failure ends it.
    Repeat {
        /// Number of successful runs needed.
        cycles: i32,
    },
    /// Retries a failing child up to `attempts` times (-1 = forever).
    RetryUntilSuccessful {
        /// Number of attempts.
        attempts: i32,
    },
    /// Fails (halting the child) when the child is still running after `ticks` ticks.
    Timeout {
        /// Ticks the child may run; exported to BT.CPP as `msec = 200 x ticks` (one tick is
        /// 0.2 s in the study's world).
        ticks: u32,
    },
    /// BT.CPP `KeepRunningUntilFailure` (`keep_running_until_failure(`): Running while the
    /// child succeeds (it is restarted), Failure when it fails.
    KeepRunningUntilFailure,
    /// BT.CPP `RunOnce` (`run_once(`, `run_once:keep(`): runs the child to completion once;
    /// afterwards it is skipped (`then_skip`) or returns the child's status again.
    RunOnce {
        /// Skip after the first run (BT.CPP's default) instead of repeating its status.
        then_skip: bool,
    },
}

/// A leaf: a condition or action of a behaviour of the node library, with its parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Leaf {
    /// The behaviour's name in the node library, e.g. `grasp`.
    pub behavior: String,
    /// Condition or action (must agree with the library).
    pub kind: LeafKind,
    /// Parameter values by name (a name given twice in a file is refused).
    #[serde(default, deserialize_with = "crate::text::unique_keys")]
    pub params: BTreeMap<String, ParamValue>,
    /// Parameters bound to blackboard entries instead of a value (BT.CPP's
    /// `target_object="{target}"`): parameter name to the entry's key, read when the leaf
    /// is ticked. The assistant never changes a bound leaf (it is protected like a lock).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub bindings: BTreeMap<String, String>,
}

impl Leaf {
    /// A condition leaf.
    pub fn condition(
        behavior: &str,
        params: impl IntoIterator<Item = (&'static str, ParamValue)>,
    ) -> Self {
        Leaf::new(behavior, LeafKind::Condition, params)
    }

    /// An action leaf.
    pub fn action(
        behavior: &str,
        params: impl IntoIterator<Item = (&'static str, ParamValue)>,
    ) -> Self {
        Leaf::new(behavior, LeafKind::Action, params)
    }

    /// BT.CPP's `Script`: an action running `code` over the blackboard (docs/scripts.md).
    pub fn script(code: &str) -> Self {
        let code = [("code", ParamValue::Text(code.to_string()))];
        Leaf::new(crate::library::builtin::SCRIPT, LeafKind::Action, code)
    }

    /// BT.CPP's `ScriptCondition`: a condition holding when `code`'s value is true.
    pub fn script_condition(code: &str) -> Self {
        let code = [("code", ParamValue::Text(code.to_string()))];
        Leaf::new(
            crate::library::builtin::SCRIPT_CONDITION,
            LeafKind::Condition,
            code,
        )
    }

    /// BT.CPP's `SetBlackboard`: writes `value` (a literal, or `{key}` to copy an entry)
    /// into the entry `output_key`.
    pub fn set_blackboard(output_key: &str, value: &str) -> Self {
        let text = |s: &str| ParamValue::Text(s.to_string());
        let params = [("output_key", text(output_key)), ("value", text(value))];
        Leaf::new(
            crate::library::builtin::SET_BLACKBOARD,
            LeafKind::Action,
            params,
        )
    }

    /// BT.CPP's `UnsetBlackboard`: removes the entry `key` of its scope.
    pub fn unset_blackboard(key: &str) -> Self {
        let params = [("key", ParamValue::Text(key.to_string()))];
        Leaf::new(
            crate::library::builtin::UNSET_BLACKBOARD,
            LeafKind::Action,
            params,
        )
    }

    /// BT.CPP's `WasEntryUpdated`: succeeds if the entry (`key` or `{key}`) was written
    /// since the node last looked.
    pub fn was_entry_updated(entry: &str) -> Self {
        let params = [("entry", ParamValue::Text(entry.to_string()))];
        let name = crate::library::builtin::WAS_ENTRY_UPDATED;
        Leaf::new(name, LeafKind::Action, params)
    }

    fn new(
        behavior: &str,
        kind: LeafKind,
        params: impl IntoIterator<Item = (&'static str, ParamValue)>,
    ) -> Self {
        Leaf {
            behavior: behavior.to_string(),
            kind,
            params: params
                .into_iter()
                .map(|(k, v)| (k.to_string(), v))
                .collect(),
            bindings: BTreeMap::new(),
        }
    }

    /// Binds parameter `param` to blackboard entry `key`, builder style (the entry is read
    /// when the leaf is ticked; a value of the same parameter is then ignored).
    pub fn bound(mut self, param: &str, key: &str) -> Self {
        self.params.remove(param);
        self.bindings.insert(param.to_string(), key.to_string());
        self
    }

    /// The object parameter `name`, if set.
    pub fn object(&self, name: &str) -> Option<&str> {
        self.params.get(name).and_then(ParamValue::as_object)
    }

    /// The number parameter `name` (a float, an angle or an integer), if set.
    pub fn number(&self, name: &str) -> Option<f64> {
        match self.params.get(name)? {
            ParamValue::Float(x) | ParamValue::Angle(x) => Some(*x),
            ParamValue::Int(i) => Some(*i as f64),
            _ => None,
        }
    }
}

/// What a node is.
#[derive(Debug, Clone, PartialEq)]
pub enum NodeKind {
    /// A control node.
    Control(Control),
    /// A decorator.
    Decorator(Decorator),
    /// A condition or action.
    Leaf(Leaf),
    /// A control or decorator the library declares by its model ID only ([`Custom`]).
    Custom(Custom),
    /// A SubTree: another tree of the file, its root this node's one child.
    SubTree(SubTree),
}

/// One node with its subtree.
#[derive(Debug, Clone)]
pub struct Node {
    pub(crate) id: NodeId,
    pub(crate) kind: NodeKind,
    pub(crate) locked: bool,
    pub(crate) name: Option<String>,
    /// Pre- and post-condition scripts, in BT.CPP's order of evaluation.
    pub(crate) hooks: BTreeMap<Hook, String>,
    /// The attribute names of the XML element it was read from, in the author's order,
    /// which the XML export keeps (not compared: it is layout, not behaviour).
    pub(crate) layout: Option<std::sync::Arc<[String]>>,
    pub(crate) children: Vec<Node>,
}

impl PartialEq for Node {
    fn eq(&self, other: &Self) -> bool {
        self.id == other.id
            && self.kind == other.kind
            && self.locked == other.locked
            && self.name == other.name
            && self.hooks == other.hooks
            && self.children == other.children
    }
}

impl Node {
    /// A control node with children (ids are assigned when it joins a tree).
    pub fn control(control: Control, children: Vec<Node>) -> Self {
        Node {
            id: NodeId(0),
            kind: NodeKind::Control(control),
            locked: false,
            name: None,
            hooks: BTreeMap::new(),
            layout: None,
            children,
        }
    }

    /// A memoryless sequence.
    pub fn sequence(children: Vec<Node>) -> Self {
        Node::control(Control::Sequence, children)
    }

    /// A memoryless fallback.
    pub fn fallback(children: Vec<Node>) -> Self {
        Node::control(Control::Fallback, children)
    }

    /// A decorator over one child.
    pub fn decorator(decorator: Decorator, child: Node) -> Self {
        Node {
            id: NodeId(0),
            kind: NodeKind::Decorator(decorator),
            locked: false,
            name: None,
            hooks: BTreeMap::new(),
            layout: None,
            children: vec![child],
        }
    }

    /// A custom control or decorator over its children.
    pub fn custom(custom: Custom, children: Vec<Node>) -> Self {
        Node {
            id: NodeId(0),
            kind: NodeKind::Custom(custom),
            locked: false,
            name: None,
            hooks: BTreeMap::new(),
            layout: None,
            children,
        }
    }

    /// A SubTree instance over the tree it names (its root).
    pub fn subtree(subtree: SubTree, root: Node) -> Self {
        Node {
            id: NodeId(0),
            kind: NodeKind::SubTree(subtree),
            locked: false,
            name: None,
            hooks: BTreeMap::new(),
            layout: None,
            children: vec![root],
        }
    }

    /// A leaf.
    pub fn leaf(leaf: Leaf) -> Self {
        Node {
            id: NodeId(0),
            kind: NodeKind::Leaf(leaf),
            locked: false,
            name: None,
            hooks: BTreeMap::new(),
            layout: None,
            children: Vec::new(),
        }
    }

    /// Marks the node locked (the assistant must keep it), builder style.
    pub fn locked(mut self) -> Self {
        self.locked = true;
        self
    }

    /// Gives the node a display name (BT.CPP's `name` attribute), builder style.
    pub fn named(mut self, name: &str) -> Self {
        self.name = Some(name.to_string());
        self
    }

    /// Attaches a pre- or post-condition script (BT.CPP's `_skipIf="..."` and the like),
    /// builder style; the code is checked when the tree is validated.
    pub fn with_hook(mut self, hook: Hook, code: &str) -> Self {
        self.hooks.insert(hook, code.to_string());
        self
    }

    /// The node's pre- and post-condition scripts, in BT.CPP's order of evaluation.
    pub fn hooks(&self) -> &BTreeMap<Hook, String> {
        &self.hooks
    }

    /// The node's id.
    pub fn id(&self) -> NodeId {
        self.id
    }

    /// What the node is.
    pub fn kind(&self) -> &NodeKind {
        &self.kind
    }

    /// Whether the assistant must keep this node.
    pub fn is_locked(&self) -> bool {
        self.locked
    }

    /// The display name, if any.
    pub fn name(&self) -> Option<&str> {
        self.name.as_deref()
    }

    /// The children, left to right.
    pub fn children(&self) -> &[Node] {
        &self.children
    }

    /// The leaf, if this is one.
    pub fn as_leaf(&self) -> Option<&Leaf> {
        match &self.kind {
            NodeKind::Leaf(l) => Some(l),
            _ => None,
        }
    }

    /// Number of nodes in this subtree.
    pub fn size(&self) -> usize {
        1 + self.children.iter().map(Node::size).sum::<usize>()
    }

    /// Nesting of non-leaf nodes (a control node over leaves has depth 1; a leaf 0).
    pub fn depth(&self) -> usize {
        match self.kind {
            NodeKind::Leaf(_) => 0,
            _ => 1 + self.children.iter().map(Node::depth).max().unwrap_or(0),
        }
    }

    /// Pre-order walk of this subtree.
    pub fn preorder(&self) -> Vec<&Node> {
        let mut out = Vec::with_capacity(self.size());
        fn walk<'a>(n: &'a Node, out: &mut Vec<&'a Node>) {
            out.push(n);
            for c in &n.children {
                walk(c, out);
            }
        }
        walk(self, &mut out);
        out
    }

    /// Label used in messages and pictures: the control or decorator name or the behaviour.
    pub fn label(&self) -> String {
        match &self.kind {
            NodeKind::Control(c) => c.token().trim_end_matches('(').to_string(),
            NodeKind::Decorator(d) => d.token().trim_end_matches('(').to_string(),
            NodeKind::Leaf(l) => l.behavior.clone(),
            NodeKind::Custom(c) => c.model_id.clone(),
            NodeKind::SubTree(t) => format!("subtree {}", t.id),
        }
    }

    /// Whether the two subtrees do the same: kinds, parameters and children in order,
    /// ignoring ids, names and locks.
    pub fn same_content(&self, other: &Node) -> bool {
        self.kind == other.kind
            && self.children.len() == other.children.len()
            && self
                .children
                .iter()
                .zip(&other.children)
                .all(|(a, b)| a.same_content(b))
    }

    /// Whether the two subtrees are the same ignoring ids.
    pub fn same_structure(&self, other: &Node) -> bool {
        self.kind == other.kind
            && self.locked == other.locked
            && self.name == other.name
            && self.children.len() == other.children.len()
            && self
                .children
                .iter()
                .zip(&other.children)
                .all(|(a, b)| a.same_structure(b))
    }
}

/// An owned behaviour tree: a root, the id counter that keeps ids unique across edits,
/// and the tree's own ID if it has one (a BT.CPP file's `<BehaviorTree ID>`, kept on
/// export; trees that differ only in it are equal).
#[derive(Debug, Clone)]
pub struct BehaviorTree {
    root: Node,
    next_id: u32,
    id: Option<String>,
}

impl PartialEq for BehaviorTree {
    fn eq(&self, other: &Self) -> bool {
        self.root == other.root && self.next_id == other.next_id
    }
}

impl BehaviorTree {
    /// A tree from a root; ids are assigned in pre-order from 0. Structure is checked
    /// (controls have children, decorators one, leaves none).
    pub fn new(mut root: Node) -> Result<Self, crate::CoreError> {
        let mut next = 0;
        renumber(&mut root, &mut next);
        let tree = BehaviorTree {
            root,
            next_id: next,
            id: None,
        };
        check_structure(&tree.root)?;
        Ok(tree)
    }

    /// A tree keeping the ids it has (e.g. loaded from JSON); they must be unique.
    pub(crate) fn with_ids(root: Node) -> Result<Self, crate::CoreError> {
        let mut seen = std::collections::BTreeSet::new();
        for n in root.preorder() {
            if !seen.insert(n.id) {
                return Err(crate::CoreError::Invalid {
                    path: n.id.to_string(),
                    message: format!("node id {} is used twice", n.id.0),
                });
            }
        }
        let next_id = seen.last().map_or(0, |i| i.0.saturating_add(1));
        check_structure(&root)?;
        Ok(BehaviorTree {
            root,
            next_id,
            id: None,
        })
    }

    /// The root node.
    pub fn root(&self) -> &Node {
        &self.root
    }

    /// Number of nodes.
    pub fn size(&self) -> usize {
        self.root.size()
    }

    /// Depth (see [`Node::depth`]).
    pub fn depth(&self) -> usize {
        self.root.depth()
    }

    /// The same tree with ids renumbered in pre-order (what the string and XML forms keep).
    pub fn renumbered(&self) -> Self {
        let mut root = self.root.clone();
        let mut next = 0;
        renumber(&mut root, &mut next);
        BehaviorTree {
            root,
            next_id: next,
            id: self.id.clone(),
        }
    }

    /// The tree's own ID (a BT.CPP file's main `<BehaviorTree ID>`), if it has one.
    pub fn id(&self) -> Option<&str> {
        self.id.as_deref()
    }

    /// Names the tree (`None`: no ID of its own; export then uses its default).
    pub fn set_id(&mut self, id: Option<&str>) {
        self.id = id.map(str::to_string);
    }
}

pub(crate) fn renumber(node: &mut Node, next: &mut u32) {
    node.id = NodeId(*next);
    *next += 1;
    for c in &mut node.children {
        renumber(c, next);
    }
}
