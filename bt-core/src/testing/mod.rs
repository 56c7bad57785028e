//! Test doubles for the shared traits (feature `testing`): a world whose leaves follow a
//! script, a simulator over it, a fixed scorer, a recording observer, random trees and
//! random scripts.

mod scripts;
pub use scripts::{SCRIPT_KEYS, random_script};

use crate::error::CoreError;
use crate::library::{NodeLibrary, ParamType};
use crate::observation::{EpisodeEnd, Observation, WorldState};
use crate::score::{Score, Scorer};
use crate::simulator::Simulator;
use crate::status::Status;
use crate::suggester::{DriverEvent, Observer, StopReason};
use crate::tree::LeafKind;
use crate::tree::{BehaviorTree, Control, Decorator, Leaf, Node, NodeId};
use crate::value::ParamValue;
use crate::world::{ActionOutcome, World, WorldError};
use crate::world_episode::{ObservedWorld, WorldEpisode};
use rand::{Rng, RngExt};
use std::collections::BTreeMap;

/// Two parameterless behaviours for scripted tests: the condition `c` (model ID `C`) and
/// the action `a` (model ID `A`), neither with pre- or postconditions.
pub fn scripted_library() -> NodeLibrary {
    let b = |name: &str, id: &str, kind| crate::library::Behavior {
        name: name.into(),
        model_id: id.into(),
        kind,
        description: String::new(),
        params: vec![],
        template: name.into(),
        preconditions: vec![],
        postconditions: vec![],
        cost: 1.0,
        foreign: false,
    };
    NodeLibrary::unchecked(vec![
        b("c", "C", LeafKind::Condition),
        b("a", "A", LeafKind::Action),
    ])
}

/// What a scripted world saw.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum LeafCall {
    /// A condition (or postcondition) was checked.
    Check(NodeId),
    /// An action was started.
    Start(NodeId),
    /// A running action was continued.
    Resume(NodeId),
    /// A running action was halted.
    Halt(NodeId),
}

impl LeafCall {
    /// The call's verb (`check`, `start`, `resume`, `halt`) and its leaf.
    pub fn parts(&self) -> (&'static str, NodeId) {
        match *self {
            LeafCall::Check(id) => ("check", id),
            LeafCall::Start(id) => ("start", id),
            LeafCall::Resume(id) => ("resume", id),
            LeafCall::Halt(id) => ("halt", id),
        }
    }
}

/// A world whose leaves return scripted results: each call of a leaf takes the next entry
/// of its script, and the last entry repeats. A leaf is called once per tick, except when a
/// wake-up re-ticks the tree within one tick (`Repeat`, `RetryUntilSuccessful`,
/// `SequenceStar`); counting calls keeps the script exact in that case too. Unscripted leaves succeed. Postcondition
/// checks (an action's id with a condition leaf) answer `false` unless set with
/// [`ScriptedWorld::postcondition`].
#[derive(Debug, Clone, Default)]
pub struct ScriptedWorld {
    scripts: BTreeMap<NodeId, (Vec<Status>, usize)>,
    post: BTreeMap<NodeId, bool>,
    outputs: BTreeMap<NodeId, Vec<(String, crate::blackboard::Value)>>,
    answers: BTreeMap<NodeId, crate::script::Script>,
    actions: std::collections::BTreeSet<NodeId>,
    /// Every call, in order.
    pub calls: Vec<LeafCall>,
    /// Always empty (see [`ObservedWorld`]).
    state: WorldState,
}

impl ScriptedWorld {
    /// An empty script.
    pub fn new() -> Self {
        Self::default()
    }

    /// An empty script that knows which leaves of `tree` are actions, so that checks with an
    /// action's id are answered as postconditions (default: not holding).
    pub fn for_tree(tree: &BehaviorTree) -> Self {
        let actions = tree
            .root()
            .preorder()
            .into_iter()
            .filter(|n| n.as_leaf().is_some_and(|l| l.kind == LeafKind::Action))
            .map(|n| n.id())
            .collect();
        ScriptedWorld {
            actions,
            ..Self::default()
        }
    }

    /// Sets the script of leaf `id`, builder style.
    pub fn script(mut self, id: NodeId, results: &[Status]) -> Self {
        self.scripts.insert(id, (results.to_vec(), 0));
        self
    }

    /// The calls from the `from`-th on as `verb id` (`start 3`), for tick-by-tick tables.
    pub fn calls_since(&self, from: usize) -> Vec<String> {
        self.calls[from.min(self.calls.len())..]
            .iter()
            .map(|c| {
                let (verb, id) = c.parts();
                format!("{verb} {}", id.0)
            })
            .collect()
    }

    /// What leaf `id` writes to its ports after each call, builder style.
    pub fn outputs(mut self, id: NodeId, values: Vec<(String, crate::blackboard::Value)>) -> Self {
        self.outputs.insert(id, values);
        self
    }

    /// Answers every call of leaf `id` with `script`, run over the blackboard by the
    /// executor ([`World::answer_script`]): its value is the status. Builder style; the
    /// calls are recorded as usual.
    pub fn answer(mut self, id: NodeId, script: crate::script::Script) -> Self {
        self.answers.insert(id, script);
        self
    }

    /// Makes the postconditions of action `id` hold (or not), builder style.
    pub fn postcondition(mut self, id: NodeId, holds: bool) -> Self {
        self.post.insert(id, holds);
        self
    }

    fn next(&mut self, id: NodeId) -> Status {
        match self.scripts.get_mut(&id) {
            Some((s, i)) if !s.is_empty() => {
                let r = s[(*i).min(s.len() - 1)];
                *i += 1;
                r
            }
            _ => Status::Success,
        }
    }
}

fn outcome(s: Status) -> ActionOutcome {
    match s {
        Status::Success => ActionOutcome::Success,
        Status::Running => ActionOutcome::Running,
        Status::Failure => ActionOutcome::Failure("scripted failure".into()),
        Status::Skipped => ActionOutcome::Failure("an action cannot be skipped".into()),
    }
}

impl World for ScriptedWorld {
    fn check(&mut self, node: NodeId, condition: &Leaf) -> Result<bool, WorldError> {
        let _ = condition;
        if let Some(h) = self.post.get(&node) {
            return Ok(*h);
        }
        if self.actions.contains(&node) {
            return Ok(false);
        }
        self.calls.push(LeafCall::Check(node));
        match self.next(node) {
            Status::Running => Err(WorldError {
                message: format!("condition {node} was scripted to return Running"),
            }),
            s => Ok(s == Status::Success),
        }
    }
    fn start(&mut self, node: NodeId, _: &Leaf) -> Result<ActionOutcome, WorldError> {
        self.calls.push(LeafCall::Start(node));
        Ok(outcome(self.next(node)))
    }
    fn resume(&mut self, node: NodeId, _: &Leaf) -> Result<ActionOutcome, WorldError> {
        self.calls.push(LeafCall::Resume(node));
        Ok(outcome(self.next(node)))
    }
    fn halt(&mut self, node: NodeId, _: &Leaf) {
        self.calls.push(LeafCall::Halt(node));
    }
    fn outputs(&mut self, node: NodeId, _: &Leaf) -> Vec<(String, crate::blackboard::Value)> {
        self.outputs.get(&node).cloned().unwrap_or_default()
    }
    fn answer_script(
        &mut self,
        node: NodeId,
        _: &Leaf,
        call: crate::world::Call,
    ) -> Option<crate::script::Script> {
        let script = self.answers.get(&node)?.clone();
        self.calls.push(match call {
            crate::world::Call::Check => LeafCall::Check(node),
            crate::world::Call::Start => LeafCall::Start(node),
            crate::world::Call::Resume => LeafCall::Resume(node),
        });
        Some(script)
    }
}

/// A simulator over [`ScriptedWorld`]s: every episode starts from the same script.
#[derive(Debug, Clone)]
pub struct ScriptedSimulator {
    /// The node library trees are checked against.
    pub library: NodeLibrary,
    /// The script every episode starts from.
    pub world: ScriptedWorld,
    /// Tick limit of an episode.
    pub tick_limit: u64,
}

/// A session of [`ScriptedSimulator`].
pub type ScriptedEpisode = WorldEpisode<ScriptedWorld>;

impl Simulator for ScriptedSimulator {
    type Episode = ScriptedEpisode;
    fn start(&self, tree: &BehaviorTree) -> Result<ScriptedEpisode, CoreError> {
        WorldEpisode::new(tree, &self.library, self.world.clone(), self.tick_limit)
    }
}

/// A scripted world has no robot and no objects: scorers see an empty state.
impl ObservedWorld for ScriptedWorld {
    fn state(&self) -> &WorldState {
        &self.state
    }
    /// Every script starts again at its first entry; the calls are forgotten.
    fn reset(&mut self) {
        for (_, next) in self.scripts.values_mut() {
            *next = 0;
        }
        self.calls.clear();
    }
}

/// A scorer that gives every episode the same value and counts what it saw.
#[derive(Debug, Clone, Default)]
pub struct FixedScorer {
    /// The value every episode gets.
    pub value: f64,
    ticks: u64,
    end: Option<EpisodeEnd>,
}

impl FixedScorer {
    /// A scorer that always returns `value`.
    pub fn new(value: f64) -> Self {
        FixedScorer {
            value,
            ..Self::default()
        }
    }
}

impl Scorer for FixedScorer {
    fn observe(&mut self, obs: &Observation<'_>) {
        self.ticks = obs.tick;
        self.end = obs.end;
    }
    fn finish(&mut self) -> Score {
        let s = Score {
            value: self.value,
            ticks: self.ticks,
            end: self.end,
            ..Score::default()
        };
        self.ticks = 0;
        self.end = None;
        s
    }
}

/// A driver event, owned.
#[derive(Debug, Clone, PartialEq)]
pub enum Recorded {
    /// A step: iteration, evaluations so far, best score.
    Step(u64, u64, Option<f64>),
    /// An improvement: iteration and new best score.
    Improved(u64, f64),
    /// The end of the run.
    Finished(StopReason),
}

/// An observer that records every event.
#[derive(Debug, Clone, Default)]
pub struct RecordingObserver {
    /// The events, in order.
    pub events: Vec<Recorded>,
}

impl Observer for RecordingObserver {
    fn observe(&mut self, e: &DriverEvent<'_>) {
        self.events.push(match e {
            DriverEvent::Step {
                iteration,
                evaluations,
                best,
                ..
            } => Recorded::Step(*iteration, *evaluations, *best),
            DriverEvent::Improved {
                iteration,
                candidate,
            } => Recorded::Improved(*iteration, candidate.score.value),
            DriverEvent::Finished { reason } => Recorded::Finished(*reason),
        });
    }
}

fn random_value(rng: &mut impl Rng, ty: &ParamType, objects: &[&str]) -> ParamValue {
    let pick = |rng: &mut dyn rand::Rng, lo: f64, hi: f64, step: f64| {
        let x: f64 = lo + (hi - lo) * rng.random::<f64>();
        ParamType::snap(x, lo, hi, step)
    };
    match ty {
        ParamType::Object { .. } => {
            ParamValue::Object(objects[rng.random_range(0..objects.len())].to_string())
        }
        ParamType::Vec3 {
            lower, upper, step, ..
        } => ParamValue::Vec3([0, 1, 2].map(|i| pick(rng, lower[i], upper[i], *step))),
        ParamType::Vec2 {
            lower, upper, step, ..
        } => ParamValue::Vec2([0, 1].map(|i| pick(rng, lower[i], upper[i], *step))),
        ParamType::Angle {
            lower, upper, step, ..
        } => ParamValue::Angle(pick(rng, *lower, *upper, *step)),
        ParamType::Float {
            lower, upper, step, ..
        } => ParamValue::Float(pick(rng, *lower, *upper, *step)),
        ParamType::Int { lower, upper, .. } => ParamValue::Int(rng.random_range(*lower..=*upper)),
        ParamType::Bool { .. } => ParamValue::Bool(rng.random()),
        ParamType::Text { .. } => {
            ParamValue::Text(objects[rng.random_range(0..objects.len())].to_string())
        }
    }
}

/// A random leaf of `library` with valid parameters (distinct objects from `objects`, which
/// needs at least as many names as a behaviour has object parameters).
pub fn random_leaf(rng: &mut impl Rng, library: &NodeLibrary, objects: &[&str]) -> Leaf {
    let b = &library.behaviors()[rng.random_range(0..library.behaviors().len())];
    let mut params = BTreeMap::new();
    let mut used: Vec<String> = Vec::new();
    for p in &b.params {
        let mut v = random_value(rng, &p.ty, objects);
        if let ParamValue::Object(_) = v {
            let free: Vec<&str> = objects
                .iter()
                .copied()
                .filter(|o| !used.iter().any(|u| u == o))
                .collect();
            let name = free[rng.random_range(0..free.len())].to_string();
            used.push(name.clone());
            v = ParamValue::Object(name);
        }
        params.insert(p.name.clone(), v);
    }
    Leaf {
        behavior: b.name.clone(),
        kind: b.kind,
        params,
        bindings: Default::default(),
    }
}

/// A random valid tree of about `size` nodes using every control node and decorator kind.
pub fn random_tree(
    rng: &mut impl Rng,
    library: &NodeLibrary,
    objects: &[&str],
    size: usize,
) -> BehaviorTree {
    fn node(
        rng: &mut dyn rand::Rng,
        lib: &NodeLibrary,
        objects: &[&str],
        budget: usize,
        depth: usize,
    ) -> Node {
        let mut r = rand::rngs::SmallRng::seed_from_u64(rng.next_u64());
        if budget <= 1 || depth > 5 || r.random_bool(0.3) {
            return Node::leaf(random_leaf(&mut r, lib, objects));
        }
        if r.random_bool(0.2) {
            let d = match r.random_range(0..8) {
                6 => Decorator::KeepRunningUntilFailure,
                7 => Decorator::RunOnce {
                    then_skip: r.random_bool(0.5),
                },
                0 => Decorator::Inverter,
                1 => Decorator::ForceSuccess,
                2 => Decorator::ForceFailure,
                3 => Decorator::Repeat {
                    cycles: r.random_range(1..4),
                },
                4 => Decorator::RetryUntilSuccessful {
                    attempts: r.random_range(1..4),
                },
                _ => Decorator::Timeout {
                    ticks: r.random_range(1..6),
                },
            };
            return Node::decorator(d, node(&mut r, lib, objects, budget - 1, depth + 1));
        }
        let n = r.random_range(1..=budget.clamp(1, 4));
        let children: Vec<Node> = (0..n)
            .map(|_| node(&mut r, lib, objects, (budget - 1) / n, depth + 1))
            .collect();
        let k = children.len() as i32;
        let c = match r.random_range(0..9) {
            6 if (2..=3).contains(&k) => Control::IfThenElse,
            7 if (2..=3).contains(&k) => Control::WhileDoElse,
            6..=8 => Control::ParallelAll {
                max_failures: if r.random_bool(0.2) {
                    -1
                } else {
                    r.random_range(1..=k)
                },
            },
            0 => Control::Sequence,
            1 => Control::Fallback,
            2 => Control::SequenceWithMemory,
            3 => Control::FallbackWithMemory,
            4 => Control::SequenceStar,
            _ => Control::Parallel {
                success_threshold: r.random_range(1..=k),
                failure_threshold: r.random_range(1..=k),
            },
        };
        Node::control(c, children)
    }
    use rand::SeedableRng;
    let root = node(rng, library, objects, size.max(1), 0);
    let root = match root.kind() {
        crate::tree::NodeKind::Leaf(_) | crate::tree::NodeKind::Decorator(_) => {
            Node::sequence(vec![root])
        }
        _ => root,
    };
    // Always valid by construction; fall back to a one-leaf tree rather than panic.
    BehaviorTree::new(root).unwrap_or_else(|_| {
        let leaf = Leaf {
            behavior: library.behaviors()[0].name.clone(),
            kind: LeafKind::Condition,
            params: BTreeMap::new(),
            bindings: Default::default(),
        };
        BehaviorTree::new(Node::sequence(vec![Node::leaf(leaf)]))
            .unwrap_or_else(|_| unreachable_tree())
    })
}

fn unreachable_tree() -> BehaviorTree {
    // Safe: a control node with one leaf is always structurally valid.
    match BehaviorTree::new(Node::sequence(vec![Node::leaf(Leaf::action("idle", []))])) {
        Ok(t) => t,
        Err(_) => unreachable!("a sequence over one leaf is valid"),
    }
}
