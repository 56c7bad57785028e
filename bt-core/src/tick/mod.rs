//! Tick semantics: BehaviorTree.CPP v4's, node for node (docs/interop.md has the mapping).
//! This file holds the [`Executor`]; `leaves.rs` ticks leaves against the world, `build.rs`
//! compiles a tree into its flat nodes, `controls.rs` holds the control nodes and decorators.
//!
//! One [`Executor::tick`] is one call of BT.CPP's `Tree::tickOnce()`: the root is ticked, and
//! ticked again at once while it is Running and a node asked to be woken up (BT.CPP's
//! `Repeat` and `RetryUntilSuccessful` do after each completed cycle).

mod blackboard_nodes;
mod build;
mod builtins;
mod controls;
mod hooks;
mod leaves;
mod loops;
mod nav2;
mod observer;
mod ports;
mod scope;
mod transitions;

pub use observer::TickObserver;
pub use scope::instance_prefix;
pub use transitions::Transition;

use build::{Builder, LeafTable};
use hooks::HookScripts;

use crate::blackboard::Blackboard;
use crate::error::CoreError;
use crate::library::NodeLibrary;
use crate::script::Script;
use crate::status::Status;
use crate::tree::{BehaviorTree, Control, Decorator, Leaf, NodeId};
use crate::world::{ActionOutcome, Call, World};
use std::borrow::Cow;
use std::sync::Arc;

/// An action that failed during a tick.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ActionFailure {
    /// Pre-order index of the action.
    pub index: usize,
    /// Its id.
    pub id: NodeId,
    /// The world's message.
    pub message: String,
}

/// What happened in one tick. Indices are pre-order positions in the tree.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TickReport {
    /// The tick number, from 1.
    pub tick: u64,
    /// The root's status.
    pub root: Option<Status>,
    /// Every node's last status this tick; `None` = not ticked.
    pub statuses: Vec<Option<Status>>,
    /// Leaves in the order they were ticked.
    pub ticked: Vec<usize>,
    /// Running actions that were halted, in order.
    pub halted: Vec<usize>,
    /// Actions that returned Failure.
    pub failures: Vec<ActionFailure>,
    /// The last action that returned Running.
    pub running_action: Option<usize>,
}

impl TickReport {
    /// Before the first tick of a tree of `n` nodes: no node ticked.
    fn idle(n: usize) -> Self {
        TickReport {
            statuses: vec![None; n],
            ..TickReport::default()
        }
    }
}

#[derive(Debug, Clone, Copy)]
enum Kind {
    Control(Control),
    Decorator(Decorator),
    Condition,
    Action,
    /// BT.CPP's `Script` and `ScriptCondition`, run by the executor over its blackboard.
    Script,
    ScriptCondition,
    /// BT.CPP's `AlwaysSuccess` and `AlwaysFailure`.
    Fixed(Status),
    /// One of Nav2's controls or its rate decorator.
    Nav2(nav2::Nav2),
    /// A SubTree instance: ticks its tree in its own blackboard scope.
    SubTree,
    /// BT.CPP's `SetBlackboard` and `UnsetBlackboard` leaves.
    SetBlackboard,
    UnsetBlackboard,
    /// `SwitchN`, its ports' texts in `Compiled::texts`.
    Switch(u32),
    /// `Precondition`: its script in `Compiled::custom_scripts` and its `else` status.
    Precondition(u32, Status),
    /// `Delay` by these milliseconds, and the `Sleep` leaf, on the executor's clock.
    Delay(u32),
    Sleep,
    /// `LoopInt` and its kin: their queue and ports in `Compiled::loops`.
    Loop(u32),
    /// `SkipUnlessUpdated` / `WaitValueUpdate` (what they return when the entry, its text
    /// in `Compiled::texts`, was not written) and the `WasEntryUpdated` leaf.
    Updated(Status, u32),
    WasUpdated,
}

impl Kind {
    /// Whether BT.CPP derives the node from its `DecoratorNode` (one child).
    fn is_decorator(self) -> bool {
        matches!(
            self,
            Kind::Decorator(_)
                | Kind::Precondition(..)
                | Kind::Delay(_)
                | Kind::Loop(_)
                | Kind::Updated(..)
                | Kind::SubTree
                | Kind::Nav2(nav2::Nav2::Rate { .. })
        )
    }
}

/// One node as the executor runs it: small and `Copy`, so walking a large tree stays in
/// cache; leaves and child lists live in [`Compiled`]'s shared vectors.
#[derive(Debug, Clone, Copy)]
struct Flat {
    id: NodeId,
    /// The blackboard scope the node's scripts and ports use (`Compiled::scopes`).
    scope: u32,
    kind: Kind,
    /// Index into [`Compiled::leaves`] (leaves only).
    leaf: u32,
    /// This node's children: `Compiled::children[first..first + count]`.
    first: u32,
    count: u32,
    /// Index into [`Compiled::hooks`], or [`NO_HOOKS`].
    hooks: u32,
}

/// [`Flat::hooks`] of a node without pre- or post-conditions.
const NO_HOOKS: u32 = u32::MAX;

/// The part of an executor no tick changes, shared by its clones (an episode keeps a fresh
/// copy to reset to; cloning it copies only the per-node state).
#[derive(Debug)]
struct Compiled {
    nodes: Vec<Flat>,
    children: Vec<u32>,
    /// Distinct leaves: equal leaves of the tree share one entry.
    leaves: Vec<Leaf>,
    /// Per entry of `leaves`: an action's library postconditions, with their negation flags.
    post: Vec<Vec<(Leaf, bool)>>,
    /// Per entry of `leaves`: the id of its first node in pre-order.
    first: Vec<NodeId>,
    /// Per entry of `leaves`: its script, parsed, for the built-in script leaves.
    scripts: Vec<Option<Script>>,
    /// Per entry of `leaves`: its blackboard-bound parameters, if any.
    bound: Vec<Option<ports::Bound>>,
    /// Per node with pre- or post-conditions: its scripts, parsed, by [`Hook::index`].
    hooks: Vec<HookScripts>,
    /// The tree's depth.
    depth: usize,
    /// The SubTree scopes, the root tree's first.
    scopes: Vec<scope::Scope>,
    /// The port texts of the `Switch` nodes.
    texts: Vec<Vec<String>>,
    /// The scripts of the `Precondition` nodes.
    custom_scripts: Vec<Script>,
    /// The loops' queues and ports.
    loops: Vec<loops::LoopSpec>,
}

/// Re-ticks of the root within one tick when a node asks to be woken up (`Repeat`,
/// `RetryUntilSuccessful` and `SequenceStar` after a child that finished at once). Bounds
/// the work of one tick; every tree of the BT.CPP comparison stays below it.
pub const MAX_WAKE_UPS: u32 = 64;

/// Runs a tree tick by tick against a [`World`], keeping every node's state.
#[derive(Debug, Clone)]
pub struct Executor {
    compiled: Arc<Compiled>,
    /// BT.CPP's node status between ticks (`None` = IDLE).
    state: Vec<Option<Status>>,
    /// Per node: current child (memory controls), cycle or attempt count, ticks running.
    counter: Vec<i64>,
    /// Per child slot of a Parallel or ParallelAll node (`Flat::first + k`): whether that
    /// child completed. Empty when the tree has neither.
    completed: Vec<bool>,
    wake_up: bool,
    report: TickReport,
    /// What the tree's scripts read and write; empty at the start and after a reset.
    blackboard: Blackboard,
    /// Per loop: what is left of its literal queue.
    queues: Vec<Vec<crate::blackboard::Value>>,
    /// Per node, its status as the transition record last saw it (empty: not recording).
    logged: Vec<Option<Status>>,
    recording: bool,
    transitions: Vec<Transition>,
    observer: Option<observer::Observer>,
}

impl Executor {
    /// Compiles `tree` after validating it against `library`; actions get their library
    /// postconditions.
    pub fn new(tree: &BehaviorTree, library: &NodeLibrary) -> Result<Self, CoreError> {
        let mut b = Builder {
            library,
            nodes: Vec::new(),
            children: Vec::new(),
            table: LeafTable::default(),
            hooks: Vec::new(),
            depth: 0,
            valid: true,
            refused: None,
            scopes: vec![scope::Scope::root()],
            scope: 0,
            texts: Vec::new(),
            custom_scripts: Vec::new(),
            loops: Vec::new(),
        };
        b.add(tree.root(), 0);
        if !b.valid {
            // The full validation names the first problem in pre-order with its path.
            crate::validate::validate(tree, library)?;
            return Err(CoreError::Invalid {
                path: "root".into(),
                message: "the tree failed validation".into(),
            });
        }
        if let Some(e) = b.refused {
            return Err(e);
        }
        let n = b.nodes.len();
        let loops = b.loops.len();
        let parallel = b.nodes.iter().any(|f| {
            matches!(
                f.kind,
                Kind::Control(Control::Parallel { .. } | Control::ParallelAll { .. })
            )
        });
        let completed = if parallel {
            vec![false; b.children.len()]
        } else {
            Vec::new()
        };
        Ok(Executor {
            compiled: Arc::new(Compiled {
                nodes: b.nodes,
                children: b.children,
                leaves: b.table.leaves,
                post: b.table.post,
                first: b.table.first,
                scripts: b.table.scripts,
                bound: b.table.bound,
                hooks: b.hooks,
                depth: b.depth,
                scopes: b.scopes,
                texts: b.texts,
                custom_scripts: b.custom_scripts,
                loops: b.loops,
            }),
            state: vec![None; n],
            counter: vec![0; n],
            completed,
            wake_up: false,
            report: TickReport::idle(n),
            blackboard: Blackboard::new(),
            queues: vec![Vec::new(); loops],
            logged: Vec::new(),
            recording: false,
            transitions: Vec::new(),
            observer: None,
        })
        .map(|mut e| {
            scope::set_literals(&e.compiled.scopes, &mut e.blackboard);
            e
        })
    }

    /// Back to the state before the first tick: every node IDLE, no memory, tick 0.
    pub fn reset(&mut self) {
        self.state.fill(None);
        self.counter.fill(0);
        self.completed.fill(false);
        self.wake_up = false;
        self.report = TickReport::idle(self.state.len());
        self.blackboard = Blackboard::new();
        self.queues.iter_mut().for_each(Vec::clear);
        self.logged.fill(None);
        self.transitions.clear();
        scope::set_literals(&self.compiled.scopes, &mut self.blackboard);
    }

    /// The blackboard the tree's scripts read and write.
    pub fn blackboard(&self) -> &Blackboard {
        &self.blackboard
    }

    /// The blackboard, to set entries before a tick (a reset empties it).
    pub fn blackboard_mut(&mut self) -> &mut Blackboard {
        &mut self.blackboard
    }

    /// The tree's depth ([`BehaviorTree::depth`]).
    pub fn depth(&self) -> usize {
        self.compiled.depth
    }

    /// The tree's distinct leaves (equal leaves once), each with the id of its first node
    /// in pre-order; what a simulator checks against its scene once per leaf.
    pub fn distinct_leaves(&self) -> impl Iterator<Item = (NodeId, &Leaf)> {
        self.compiled
            .first
            .iter()
            .copied()
            .zip(&self.compiled.leaves)
    }

    /// Node `i` (pre-order index).
    fn node(&self, i: usize) -> Flat {
        self.compiled.nodes[i]
    }

    /// Child `k` of node `i`.
    fn child(&self, i: usize, k: usize) -> usize {
        let f = &self.compiled.nodes[i];
        self.compiled.children[f.first as usize + k] as usize
    }

    /// Number of children of node `i`.
    fn child_count(&self, i: usize) -> usize {
        self.compiled.nodes[i].count as usize
    }

    /// The leaf of node `i`, or an internal error for a control node.
    /// The leaf at index `i` with its blackboard-bound parameters read for this tick.
    fn resolved(&self, i: usize) -> Result<Cow<'_, Leaf>, CoreError> {
        let f = &self.compiled.nodes[i];
        let leaf = self.leaf_of(i)?;
        match self.compiled.bound.get(f.leaf as usize) {
            Some(Some(bound)) => {
                let key = |k: &str| scope::stored_key(&self.compiled.scopes, f.scope, k);
                Ok(Cow::Owned(bound.resolve(
                    f.id,
                    leaf,
                    &self.blackboard,
                    &key,
                )?))
            }
            _ => Ok(Cow::Borrowed(leaf)),
        }
    }

    fn leaf_of(&self, i: usize) -> Result<&Leaf, CoreError> {
        let f = &self.compiled.nodes[i];
        self.compiled
            .leaves
            .get(f.leaf as usize)
            .ok_or_else(|| internal(i))
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.compiled.nodes.len()
    }

    /// Always false: a tree has a root.
    pub fn is_empty(&self) -> bool {
        self.compiled.nodes.is_empty()
    }

    /// The id of the node at pre-order index `index`.
    pub fn id_at(&self, index: usize) -> Option<NodeId> {
        self.compiled.nodes.get(index).map(|f| f.id)
    }

    /// The pre-order index of node `id`.
    pub fn index_of(&self, id: NodeId) -> Option<usize> {
        self.compiled.nodes.iter().position(|f| f.id == id)
    }

    /// The leaf at pre-order index `index`.
    pub fn leaf_at(&self, index: usize) -> Option<&Leaf> {
        let f = self.compiled.nodes.get(index)?;
        self.compiled.leaves.get(f.leaf as usize)
    }

    /// The last tick's report.
    pub fn report(&self) -> &TickReport {
        &self.report
    }

    /// Ticks the tree once (BT.CPP `tickOnce`, with at most [`MAX_WAKE_UPS`] re-ticks).
    pub fn tick(&mut self, world: &mut dyn World) -> Result<&TickReport, CoreError> {
        let r = &mut self.report;
        r.tick += 1;
        r.root = None;
        r.statuses.iter_mut().for_each(|s| *s = None);
        r.ticked.clear();
        r.halted.clear();
        r.failures.clear();
        r.running_action = None;
        let mut wake_ups = 0;
        loop {
            let s = self.tick_node(0, world)?;
            self.report.root = Some(s);
            // Like BT.CPP's wake-up signal, the flag survives a tick whose root completed and
            // is consumed by the next Running root (measured with behaviortreepy). Unlike
            // BT.CPP's tickOnce, which re-ticks for as long as it is woken (forever, for
            // `retry:-1( c? )` over a failing condition), at most MAX_WAKE_UPS re-ticks run in
            // one tick; the flag then stays set and the next tick goes on.
            if s == Status::Running && self.wake_up && wake_ups < MAX_WAKE_UPS {
                self.wake_up = false;
                wake_ups += 1;
            } else if s == Status::Running && self.wake_up {
                break;
            } else {
                if s.is_completed() {
                    // BT.CPP resets the root's own status after it completes.
                    self.set_state(0, None);
                }
                break;
            }
        }
        if let Some(o) = &self.observer {
            o.0.tick_done(&self.blackboard);
        }
        Ok(&self.report)
    }

    /// Halts the whole tree (running actions are told), as BT.CPP's `haltTree`: the root,
    /// then every node once more, so every `_onHalted` script runs. The error of a failing
    /// `_onHalted` script is returned after the halt completed.
    pub fn halt(&mut self, world: &mut dyn World) -> Result<(), CoreError> {
        self.report.halted.clear();
        let mut first = self.halt_node(0, world).err();
        for i in 0..self.len() {
            if let Err(e) = self.halt_node(i, world) {
                first.get_or_insert(e);
            }
        }
        first.map_or(Ok(()), Err)
    }

    /// BT.CPP's `executeTick`: the pre-conditions, else the node's own tick; then the
    /// post-conditions of a completed node. A skipped node keeps its state.
    fn tick_node(&mut self, i: usize, w: &mut dyn World) -> Result<Status, CoreError> {
        let hooked = self.node(i).hooks != NO_HOOKS;
        let pre = if hooked {
            self.pre_conditions(i, w)?
        } else {
            None
        };
        let counter_before = self.counter[i];
        let s = match pre.or_else(|| self.replaced(i)) {
            Some(s) => s,
            None => {
                self.log_running_first(i);
                self.tick_body(i, w)?
            }
        };
        if hooked && s.is_completed() {
            self.post_conditions(i, s)?;
        }
        match s {
            // Every control and decorator sets itself Running before it ticks its children,
            // and a skipped node's status is not stored: a control whose children were all
            // skipped stays Running, as in BT.CPP.
            Status::Skipped if pre.is_none() && self.set_running_before(i, counter_before) => {
                self.set_state(i, Some(Status::Running))
            }
            Status::Skipped => {}
            s => self.set_state(i, Some(s)),
        }
        // BT.CPP's DecoratorNode::executeTick then resets a child that completed.
        if self.node(i).kind.is_decorator() {
            let c = self.child(i, 0);
            if self.state[c].is_some_and(Status::is_completed) {
                self.set_state(c, None);
            }
        }
        self.report.statuses[i] = Some(s);
        Ok(s)
    }

    fn tick_body(&mut self, i: usize, w: &mut dyn World) -> Result<Status, CoreError> {
        Ok(match self.node(i).kind {
            Kind::Control(c) => match c {
                Control::Sequence => self.reactive(i, w, true)?,
                Control::Fallback => self.reactive(i, w, false)?,
                Control::SequenceWithMemory => self.sequence_memory(i, w, false)?,
                Control::SequenceStar => self.sequence_memory(i, w, true)?,
                Control::FallbackWithMemory => self.fallback_memory(i, w)?,
                Control::Parallel {
                    success_threshold,
                    failure_threshold,
                } => self.parallel(i, w, success_threshold, failure_threshold)?,
                Control::IfThenElse => self.if_then_else(i, w)?,
                Control::WhileDoElse => self.while_do_else(i, w)?,
                Control::ParallelAll { max_failures } => self.parallel_all(i, w, max_failures)?,
            },
            Kind::Decorator(d) => self.decorator(i, w, d)?,
            Kind::Condition => self.condition(i, w)?,
            Kind::Action => self.action(i, w)?,
            Kind::Nav2(n) => self.nav2(i, w, n)?,
            Kind::SetBlackboard => self.set_blackboard(i)?,
            Kind::UnsetBlackboard => self.unset_blackboard(i)?,
            Kind::Switch(ports) => self.switch(i, w, ports)?,
            Kind::Delay(ms) => self.delay(i, w, ms)?,
            Kind::Sleep => self.sleep(i)?,
            Kind::Loop(spec) => self.queue_loop(i, w, spec)?,
            Kind::Updated(otherwise, entry) => self.updated(i, w, otherwise, entry)?,
            Kind::WasUpdated => self.was_entry_updated(i)?,
            Kind::Precondition(script, otherwise) => self.precondition(i, w, script, otherwise)?,
            Kind::SubTree => {
                // BT.CPP's SubTreeNode resets its tree once it completed.
                let c = self.child(i, 0);
                let s = self.tick_node(c, w)?;
                if s.is_completed() {
                    self.reset_child(c, w)?;
                }
                s
            }
            Kind::Script | Kind::ScriptCondition => self.script(i)?,
            Kind::Fixed(s) => {
                self.report.ticked.push(i);
                s
            }
        })
    }
}

fn internal(i: usize) -> CoreError {
    CoreError::Invalid {
        path: format!("pre-order index {i}"),
        message: "leaf without behaviour".into(),
    }
}

fn leaf_error(id: NodeId, leaf: &Leaf, e: crate::world::WorldError) -> CoreError {
    CoreError::Leaf {
        node: id.to_string(),
        behavior: leaf.behavior.clone(),
        message: e.message,
    }
}
