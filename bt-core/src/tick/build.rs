//! Compiling a tree into an executor's flat nodes: one pre-order walk that validates each
//! node and stores equal leaves once.

use super::hooks::HookScripts;
use super::ports::Bound;
use super::scope::Scope;
use super::{Flat, Kind, NO_HOOKS};
use crate::error::CoreError;
use crate::library::NodeLibrary;
use crate::library::builtin::{
    SET_BLACKBOARD, SLEEP, UNSET_BLACKBOARD, WAS_ENTRY_UPDATED, fixed_status, is_script,
};
use crate::script::Script;
use crate::tree::{Leaf, LeafKind, Node, NodeId, NodeKind};
use crate::value::ParamValue;
use std::collections::HashMap;

/// A hash of a leaf's behaviour, kind and parameter values (numbers by their bits), to find
/// equal leaves without comparing every pair.
fn leaf_hash(leaf: &Leaf) -> u64 {
    use std::hash::{BuildHasher, Hash, Hasher};
    let mut h = foldhash::fast::FixedState::default().build_hasher();
    leaf.behavior.hash(&mut h);
    leaf.kind.hash(&mut h);
    leaf.bindings.hash(&mut h);
    for (name, value) in &leaf.params {
        name.hash(&mut h);
        match value {
            ParamValue::Object(o) => o.hash(&mut h),
            ParamValue::Vec3(v) => v.iter().for_each(|x| x.to_bits().hash(&mut h)),
            ParamValue::Vec2(v) => v.iter().for_each(|x| x.to_bits().hash(&mut h)),
            ParamValue::Angle(x) | ParamValue::Float(x) => x.to_bits().hash(&mut h),
            ParamValue::Int(x) => x.hash(&mut h),
            ParamValue::Bool(b) => b.hash(&mut h),
            ParamValue::Text(t) => t.hash(&mut h),
        }
    }
    h.finish()
}

/// The distinct leaves of a tree, each stored once, with their postconditions.
#[derive(Default)]
pub(super) struct LeafTable {
    pub(super) leaves: Vec<Leaf>,
    pub(super) post: Vec<Vec<(Leaf, bool)>>,
    pub(super) first: Vec<NodeId>,
    pub(super) scripts: Vec<Option<Script>>,
    pub(super) bound: Vec<Option<Bound>>,
    by_hash: HashMap<u64, Vec<u32>, foldhash::fast::FixedState>,
}

impl LeafTable {
    /// The entry of `leaf`, added (with an action's postconditions) when new. `None` when
    /// a new leaf fails validation.
    fn entry(&mut self, node: &Node, leaf: &Leaf, library: &NodeLibrary) -> Option<u32> {
        let same = self.by_hash.entry(leaf_hash(leaf)).or_default();
        if let Some(&k) = same.iter().find(|&&k| self.leaves[k as usize] == *leaf) {
            return Some(k);
        }
        if !crate::validate::node_ok(node, library, true) {
            return None;
        }
        let script = match (is_script(&leaf.behavior), leaf.params.get("code")) {
            (true, Some(ParamValue::Text(code))) => Some(Script::parse(code).ok()?),
            _ => None,
        };
        let k = self.leaves.len() as u32;
        same.push(k);
        let post = match (leaf.kind, library.get(&leaf.behavior)) {
            (LeafKind::Action, Some(b)) => b
                .postconditions
                .iter()
                .filter_map(|t| t.instantiate(&leaf.params).map(|c| (c, t.negated)))
                .collect(),
            _ => Vec::new(),
        };
        self.leaves.push(leaf.clone());
        self.post.push(post);
        self.first.push(node.id());
        self.scripts.push(script);
        self.bound
            .push(Bound::of(leaf, library.get(&leaf.behavior)));
        Some(k)
    }
}

/// Builds an executor's nodes in one pre-order walk, checking each node as
/// [`crate::validate::validate`] does (each distinct leaf once).
pub(super) struct Builder<'a> {
    pub(super) library: &'a NodeLibrary,
    pub(super) nodes: Vec<Flat>,
    pub(super) children: Vec<u32>,
    pub(super) table: LeafTable,
    pub(super) hooks: Vec<HookScripts>,
    pub(super) depth: usize,
    pub(super) valid: bool,
    /// The first node the executor cannot tick (a custom node of unknown semantics).
    pub(super) refused: Option<CoreError>,
    /// The SubTree scopes so far (the root's first), and the one nodes are added in.
    pub(super) scopes: Vec<Scope>,
    pub(super) scope: u32,
    /// `Compiled::texts` and `Compiled::custom_scripts` so far.
    pub(super) texts: Vec<Vec<String>>,
    pub(super) custom_scripts: Vec<Script>,
    pub(super) loops: Vec<super::loops::LoopSpec>,
}

impl Builder<'_> {
    /// Adds `n` and its subtree below `controls` non-leaf ancestors; returns its index.
    pub(super) fn add(&mut self, n: &Node, controls: usize) -> u32 {
        let i = self.nodes.len() as u32;
        let scope = self.scope;
        let (kind, leaf) = match n.kind() {
            NodeKind::SubTree(t) => {
                self.scopes.push(Scope::of(n, t, scope));
                (Kind::SubTree, None)
            }
            NodeKind::Control(c) => (Kind::Control(*c), None),
            NodeKind::Decorator(d) => (Kind::Decorator(*d), None),
            NodeKind::Custom(c) => match super::blackboard_nodes::builtin_kind(
                c,
                n.children().len(),
                &mut self.texts,
                &mut self.custom_scripts,
            )
            .or_else(|| super::loops::loop_kind(c, &mut self.loops, &mut self.texts))
            .unwrap_or_else(|| super::nav2::Nav2::of(c).map(Kind::Nav2))
            {
                Ok(kind) => (kind, None),
                Err(message) => {
                    self.refused.get_or_insert(CoreError::Invalid {
                        path: crate::tree::node_label(n),
                        message,
                    });
                    (Kind::Fixed(crate::status::Status::Failure), None)
                }
            },
            NodeKind::Leaf(l) if is_script(&l.behavior) && l.kind == LeafKind::Condition => {
                (Kind::ScriptCondition, Some(l))
            }
            NodeKind::Leaf(l) if is_script(&l.behavior) => (Kind::Script, Some(l)),
            NodeKind::Leaf(l) if l.behavior == SET_BLACKBOARD => (Kind::SetBlackboard, Some(l)),
            NodeKind::Leaf(l) if l.behavior == UNSET_BLACKBOARD => (Kind::UnsetBlackboard, Some(l)),
            NodeKind::Leaf(l) if l.behavior == SLEEP => (Kind::Sleep, Some(l)),
            NodeKind::Leaf(l) if l.behavior == WAS_ENTRY_UPDATED => (Kind::WasUpdated, Some(l)),
            NodeKind::Leaf(l) => match (l.kind, fixed_status(&l.behavior)) {
                (LeafKind::Condition, _) => (Kind::Condition, Some(l)),
                (LeafKind::Action, Some(s)) => (Kind::Fixed(s), Some(l)),
                (LeafKind::Action, None) => (Kind::Action, Some(l)),
            },
        };
        let control = leaf.is_none();
        let leaf = match leaf {
            Some(l) => {
                // A repeated leaf is checked once; its children (none allowed) each time.
                self.valid &= n.children().is_empty();
                self.table.entry(n, l, self.library).unwrap_or_else(|| {
                    self.valid = false;
                    u32::MAX
                })
            }
            None => {
                self.valid &= crate::validate::node_ok(n, self.library, false);
                self.depth = self.depth.max(controls + 1);
                u32::MAX
            }
        };
        let count = n.children().len() as u32;
        let first = self.children.len() as u32;
        self.children.extend(std::iter::repeat_n(0, count as usize));
        let hooks = if n.hooks().is_empty() {
            NO_HOOKS
        } else {
            match HookScripts::parse(n) {
                Some(h) => {
                    self.hooks.push(h);
                    self.hooks.len() as u32 - 1
                }
                None => {
                    self.valid = false;
                    NO_HOOKS
                }
            }
        };
        if matches!(kind, Kind::SubTree) {
            self.scope = self.scopes.len() as u32 - 1;
        }
        self.nodes.push(Flat {
            scope,
            id: n.id(),
            kind,
            leaf,
            first,
            count,
            hooks,
        });
        let below = controls + usize::from(control);
        for (j, c) in n.children().iter().enumerate() {
            let index = self.add(c, below);
            self.children[first as usize + j] = index;
        }
        self.scope = scope;
        i
    }
}
