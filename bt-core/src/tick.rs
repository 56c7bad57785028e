//! Tick semantics: BehaviorTree.CPP v4's, node for node (INTEROP.md has the mapping).
//!
//! One [`Executor::tick`] is one call of BT.CPP's `Tree::tickOnce()`: the root is ticked, and
//! ticked again at once while it is Running and a node asked to be woken up (BT.CPP's
//! `Repeat` and `RetryUntilSuccessful` do after each completed cycle).

use crate::error::CoreError;
use crate::library::NodeLibrary;
use crate::status::Status;
use crate::tree::LeafKind;
use crate::tree::{BehaviorTree, Control, Decorator, Leaf, NodeId, NodeKind};
use crate::world::{ActionOutcome, World};

/// An action that failed during a tick.
#[derive(Debug, Clone, PartialEq)]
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

#[derive(Debug, Clone)]
enum Kind {
    Control(Control),
    Decorator(Decorator),
    Condition,
    Action,
}

#[derive(Debug, Clone)]
struct Flat {
    id: NodeId,
    kind: Kind,
    leaf: Option<Leaf>,
    children: Vec<usize>,
    /// Postconditions of an action, with their negation flags.
    post: Vec<(Leaf, bool)>,
}

/// Re-ticks of the root within one tick when a node asks to be woken up (`Repeat`,
/// `RetryUntilSuccessful` and `SequenceStar` after a child that finished at once). Bounds
/// the work of one tick; every tree of the BT.CPP comparison stays below it.
pub const MAX_WAKE_UPS: u32 = 64;

/// Runs a tree tick by tick against a [`World`], keeping every node's state.
#[derive(Debug, Clone)]
pub struct Executor {
    nodes: Vec<Flat>,
    /// BT.CPP's node status between ticks (`None` = IDLE).
    state: Vec<Option<Status>>,
    /// Per node: current child (memory controls), cycle or attempt count, ticks running.
    counter: Vec<i64>,
    /// Per Parallel node: which children completed.
    completed: Vec<Vec<bool>>,
    wake_up: bool,
    report: TickReport,
}

/// Each node's children as indices into the pre-order `order`, in one pass: a node's parent
/// is the nearest earlier node still waiting for children. (A map from ids to indices did
/// the same, but its random accesses made 32,000 fallbacks take 7 times 8,000's time.)
fn child_indices(order: &[&crate::tree::Node]) -> Vec<Vec<usize>> {
    let mut children: Vec<Vec<usize>> = order
        .iter()
        .map(|n| Vec::with_capacity(n.children().len()))
        .collect();
    let mut open: Vec<(usize, usize)> = Vec::new();
    for (i, n) in order.iter().enumerate() {
        while open.last().is_some_and(|&(_, left)| left == 0) {
            open.pop();
        }
        if let Some((parent, left)) = open.last_mut() {
            children[*parent].push(i);
            *left -= 1;
        }
        open.push((i, n.children().len()));
    }
    children
}

impl Executor {
    /// Compiles `tree` after validating it against `library`; actions get their library
    /// postconditions.
    pub fn new(tree: &BehaviorTree, library: &NodeLibrary) -> Result<Self, CoreError> {
        crate::validate::validate(tree, library)?;
        let order = tree.root().preorder();
        let mut children = child_indices(&order).into_iter();
        let nodes: Vec<Flat> = order
            .iter()
            .map(|n| {
                let children = children.next().unwrap_or_default();
                let (kind, leaf, post) = match n.kind() {
                    NodeKind::Control(c) => (Kind::Control(*c), None, Vec::new()),
                    NodeKind::Decorator(d) => (Kind::Decorator(*d), None, Vec::new()),
                    NodeKind::Leaf(l) if l.kind == LeafKind::Condition => {
                        (Kind::Condition, Some(l.clone()), Vec::new())
                    }
                    NodeKind::Leaf(l) => {
                        let post = library
                            .get(&l.behavior)
                            .map(|b| {
                                b.postconditions
                                    .iter()
                                    .filter_map(|t| {
                                        t.instantiate(&l.params).map(|c| (c, t.negated))
                                    })
                                    .collect()
                            })
                            .unwrap_or_default();
                        (Kind::Action, Some(l.clone()), post)
                    }
                };
                Flat {
                    id: n.id(),
                    kind,
                    leaf,
                    children,
                    post,
                }
            })
            .collect();
        let n = nodes.len();
        // Only a Parallel node remembers its children (one allocation fewer for the others).
        let completed = nodes
            .iter()
            .map(|f| match f.kind {
                Kind::Control(Control::Parallel { .. }) => vec![false; f.children.len()],
                _ => Vec::new(),
            })
            .collect();
        Ok(Executor {
            nodes,
            state: vec![None; n],
            counter: vec![0; n],
            completed,
            wake_up: false,
            report: TickReport {
                statuses: vec![None; n],
                ..TickReport::default()
            },
        })
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Always false: a tree has a root.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The id of the node at pre-order index `index`.
    pub fn id_at(&self, index: usize) -> Option<NodeId> {
        self.nodes.get(index).map(|f| f.id)
    }

    /// The pre-order index of node `id`.
    pub fn index_of(&self, id: NodeId) -> Option<usize> {
        self.nodes.iter().position(|f| f.id == id)
    }

    /// The leaf at pre-order index `index`.
    pub fn leaf_at(&self, index: usize) -> Option<&Leaf> {
        self.nodes.get(index).and_then(|f| f.leaf.as_ref())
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
            // one tick; the flag then stays set and the next tick goes on (issue 10).
            if s == Status::Running && self.wake_up && wake_ups < MAX_WAKE_UPS {
                self.wake_up = false;
                wake_ups += 1;
            } else if s == Status::Running && self.wake_up {
                break;
            } else {
                if s.is_completed() {
                    // BT.CPP resets the root's own status after it completes.
                    self.state[0] = None;
                }
                break;
            }
        }
        Ok(&self.report)
    }

    /// Halts the whole tree (running actions are told), as BT.CPP's `haltTree`.
    pub fn halt(&mut self, world: &mut dyn World) {
        self.report.halted.clear();
        self.halt_node(0, world);
    }

    fn tick_node(&mut self, i: usize, w: &mut dyn World) -> Result<Status, CoreError> {
        let s = match self.nodes[i].kind {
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
            },
            Kind::Decorator(d) => self.decorator(i, w, d)?,
            Kind::Condition => {
                self.report.ticked.push(i);
                let f = &self.nodes[i];
                let leaf = f.leaf.as_ref().ok_or_else(|| internal(i))?;
                let ok = w.check(f.id, leaf).map_err(|e| leaf_error(f.id, leaf, e))?;
                if ok { Status::Success } else { Status::Failure }
            }
            Kind::Action => self.action(i, w)?,
        };
        self.state[i] = Some(s);
        self.report.statuses[i] = Some(s);
        Ok(s)
    }

    fn action(&mut self, i: usize, w: &mut dyn World) -> Result<Status, CoreError> {
        self.report.ticked.push(i);
        let prev = self.state[i];
        if let Some(done) = prev.filter(|s| s.is_completed()) {
            // BT.CPP's StatefulActionNode returns a completed status that nobody reset.
            return Ok(done);
        }
        let f = &self.nodes[i];
        let leaf = f.leaf.as_ref().ok_or_else(|| internal(i))?;
        if !f.post.is_empty() {
            let mut all = true;
            for (cond, negated) in &f.post {
                let holds = w.check(f.id, cond).map_err(|e| leaf_error(f.id, cond, e))?;
                if holds == *negated {
                    all = false;
                    break;
                }
            }
            if all {
                if prev == Some(Status::Running) {
                    w.halt(f.id, leaf);
                    self.report.halted.push(i);
                }
                return Ok(Status::Success);
            }
        }
        let out = if prev == Some(Status::Running) {
            w.resume(f.id, leaf)
        } else {
            w.start(f.id, leaf)
        };
        let out = out.map_err(|e| leaf_error(f.id, leaf, e))?;
        Ok(match out {
            ActionOutcome::Running => {
                self.report.running_action = Some(i);
                Status::Running
            }
            ActionOutcome::Success => Status::Success,
            ActionOutcome::Failure(message) => {
                self.report.failures.push(ActionFailure {
                    index: i,
                    id: f.id,
                    message,
                });
                Status::Failure
            }
        })
    }

    fn reactive(
        &mut self,
        i: usize,
        w: &mut dyn World,
        sequence: bool,
    ) -> Result<Status, CoreError> {
        let n = self.nodes[i].children.len();
        for k in 0..n {
            let c = self.nodes[i].children[k];
            match self.tick_node(c, w)? {
                Status::Running => {
                    for j in 0..n {
                        if j != k {
                            self.reset_child(self.nodes[i].children[j], w);
                        }
                    }
                    return Ok(Status::Running);
                }
                Status::Failure if sequence => {
                    self.reset_children(i, w);
                    return Ok(Status::Failure);
                }
                Status::Success if !sequence => {
                    self.reset_children(i, w);
                    return Ok(Status::Success);
                }
                _ => {}
            }
        }
        self.reset_children(i, w);
        Ok(if sequence {
            Status::Success
        } else {
            Status::Failure
        })
    }

    fn sequence_memory(
        &mut self,
        i: usize,
        w: &mut dyn World,
        keep_on_failure: bool,
    ) -> Result<Status, CoreError> {
        let n = self.nodes[i].children.len();
        let mut idx = self.counter[i].max(0) as usize;
        while idx < n {
            let c = self.nodes[i].children[idx];
            let prev = self.state[c];
            match self.tick_node(c, w)? {
                Status::Running => {
                    self.counter[i] = idx as i64;
                    return Ok(Status::Running);
                }
                Status::Success if keep_on_failure && prev.is_none() && idx + 1 < n => {
                    // BT.CPP's SequenceWithMemory yields after a child that completed in one
                    // tick and asks to be woken up at once (measured with behaviortreepy).
                    self.counter[i] = idx as i64 + 1;
                    self.wake_up = true;
                    return Ok(Status::Running);
                }
                Status::Failure => {
                    if keep_on_failure {
                        for j in idx..n {
                            self.reset_child(self.nodes[i].children[j], w);
                        }
                        self.counter[i] = idx as i64;
                    } else {
                        self.reset_children(i, w);
                        self.counter[i] = 0;
                    }
                    return Ok(Status::Failure);
                }
                Status::Success => idx += 1,
            }
        }
        self.reset_children(i, w);
        self.counter[i] = 0;
        Ok(Status::Success)
    }

    fn fallback_memory(&mut self, i: usize, w: &mut dyn World) -> Result<Status, CoreError> {
        let n = self.nodes[i].children.len();
        let mut idx = self.counter[i].max(0) as usize;
        while idx < n {
            let c = self.nodes[i].children[idx];
            match self.tick_node(c, w)? {
                Status::Running => {
                    self.counter[i] = idx as i64;
                    return Ok(Status::Running);
                }
                Status::Success => {
                    self.reset_children(i, w);
                    self.counter[i] = 0;
                    return Ok(Status::Success);
                }
                Status::Failure => idx += 1,
            }
        }
        self.reset_children(i, w);
        self.counter[i] = 0;
        Ok(Status::Failure)
    }

    fn parallel(
        &mut self,
        i: usize,
        w: &mut dyn World,
        st: i32,
        ft: i32,
    ) -> Result<Status, CoreError> {
        let n = self.nodes[i].children.len();
        let threshold = |t: i32| {
            if t < 0 {
                (n as i64 + t as i64 + 1).max(0) as usize
            } else {
                t as usize
            }
        };
        let (need_success, need_failure) = (threshold(st), threshold(ft));
        for k in 0..n {
            if !self.completed[i][k] {
                let c = self.nodes[i].children[k];
                match self.tick_node(c, w)? {
                    Status::Running => {}
                    s => {
                        self.completed[i][k] = true;
                        // Successes and failures are kept in `counter` as success + n * failure.
                        self.counter[i] += if s == Status::Success {
                            1
                        } else {
                            n as i64 + 1
                        };
                    }
                }
            }
            let (successes, failures) = self.parallel_counts(i);
            if successes >= need_success {
                self.clear_parallel(i);
                self.reset_children(i, w);
                return Ok(Status::Success);
            }
            if n - failures < need_success || failures == need_failure {
                self.clear_parallel(i);
                self.reset_children(i, w);
                return Ok(Status::Failure);
            }
        }
        Ok(Status::Running)
    }

    fn parallel_counts(&self, i: usize) -> (usize, usize) {
        let done = &self.completed[i];
        let n = done.len() as i64;
        let failures = (self.counter[i] / (n + 1)) as usize;
        let successes = (self.counter[i] % (n + 1)) as usize;
        (successes, failures)
    }

    fn clear_parallel(&mut self, i: usize) {
        self.completed[i].iter_mut().for_each(|c| *c = false);
        self.counter[i] = 0;
    }

    fn decorator(
        &mut self,
        i: usize,
        w: &mut dyn World,
        d: Decorator,
    ) -> Result<Status, CoreError> {
        let c = self.nodes[i].children[0];
        match d {
            Decorator::Inverter => {
                let s = self.tick_node(c, w)?;
                if s.is_completed() {
                    self.reset_child(c, w);
                }
                Ok(match s {
                    Status::Success => Status::Failure,
                    Status::Failure => Status::Success,
                    Status::Running => Status::Running,
                })
            }
            Decorator::ForceSuccess | Decorator::ForceFailure => {
                let s = self.tick_node(c, w)?;
                if s.is_completed() {
                    self.reset_child(c, w);
                    return Ok(if d == Decorator::ForceSuccess {
                        Status::Success
                    } else {
                        Status::Failure
                    });
                }
                Ok(s)
            }
            Decorator::Repeat { cycles } => self.repeat(i, c, w, cycles, Status::Success),
            Decorator::RetryUntilSuccessful { attempts } => {
                self.repeat(i, c, w, attempts, Status::Failure)
            }
            Decorator::Timeout { ticks } => {
                if self.state[i] != Some(Status::Running) {
                    self.counter[i] = 0;
                }
                self.counter[i] += 1;
                if self.counter[i] > ticks as i64 {
                    self.reset_child(c, w);
                    self.counter[i] = 0;
                    return Ok(Status::Failure);
                }
                let s = self.tick_node(c, w)?;
                if s.is_completed() {
                    self.reset_child(c, w);
                    self.counter[i] = 0;
                }
                Ok(s)
            }
        }
    }

    /// Repeat (`again` = Success) and RetryUntilSuccessful (`again` = Failure).
    fn repeat(
        &mut self,
        i: usize,
        c: usize,
        w: &mut dyn World,
        limit: i32,
        again: Status,
    ) -> Result<Status, CoreError> {
        let more = |count: i64| limit == -1 || count < limit as i64;
        let mut count = self.counter[i];
        while more(count) {
            let prev = self.state[c];
            let s = self.tick_node(c, w)?;
            if s == Status::Running {
                self.counter[i] = count;
                return Ok(Status::Running);
            }
            self.reset_child(c, w);
            if s != again {
                self.counter[i] = 0;
                return Ok(s);
            }
            count += 1;
            if prev.is_none() && more(count) {
                // BT.CPP yields after each cycle and asks to be woken up at once.
                self.counter[i] = count;
                self.wake_up = true;
                return Ok(Status::Running);
            }
        }
        self.counter[i] = 0;
        Ok(if again == Status::Success {
            Status::Success
        } else {
            Status::Failure
        })
    }

    /// BT.CPP `haltChild`/`resetChild`: halt if running, then back to IDLE.
    fn reset_child(&mut self, c: usize, w: &mut dyn World) {
        if self.state[c] == Some(Status::Running) {
            self.halt_node(c, w);
        }
        self.state[c] = None;
    }

    fn reset_children(&mut self, i: usize, w: &mut dyn World) {
        for k in 0..self.nodes[i].children.len() {
            self.reset_child(self.nodes[i].children[k], w);
        }
    }

    /// BT.CPP `haltNode`: resets the node's memory and halts running descendants.
    fn halt_node(&mut self, i: usize, w: &mut dyn World) {
        match self.nodes[i].kind {
            Kind::Action => {
                if self.state[i] == Some(Status::Running) {
                    let f = &self.nodes[i];
                    if let Some(leaf) = &f.leaf {
                        w.halt(f.id, leaf);
                    }
                    self.report.halted.push(i);
                }
            }
            Kind::Condition => {}
            Kind::Control(c) => {
                self.reset_children(i, w);
                if matches!(c, Control::Parallel { .. }) {
                    self.clear_parallel(i);
                } else if c != Control::SequenceStar {
                    // BT.CPP's SequenceWithMemory keeps its place when halted; all others reset.
                    self.counter[i] = 0;
                }
            }
            Kind::Decorator(_) => {
                self.reset_children(i, w);
                self.counter[i] = 0;
            }
        }
        self.state[i] = None;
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
