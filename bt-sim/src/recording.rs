//! What a physics episode records for the episodes of trees bred from its tree
//! (`docs/resume.md`): per tick the action calls the executor made with the world's answers
//! and the states they left, the state a scorer saw and the travel; and every few ticks a snapshot of the whole world.

use crate::worlds::PhysicsWorld;
use bt_core::prelude::*;
use bt_core::trace::TraceData;
use bt_core::world::{ActionOutcome, World, WorldError};
use std::collections::BTreeMap;
use std::sync::Arc;

/// Ticks between two snapshots of the world: each costs about half a tick, and a child
/// resumes from the last one before it diverged, simulating up to this many ticks less one
/// again. 8 is measured against 4 and 16 in docs/resume.md.
pub(crate) const SNAPSHOT_EVERY: u64 = 8;

/// Which action call of the [`World`] interface. Condition checks are not recorded: they
/// are a function of the state alone, which a replay answers from the recorded states.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    Start,
    Resume,
    Halt,
}

/// One action call: which node, which leaf (an index into [`Recording::leaves`]), the
/// outcome (none for a halt) and the state after it (none when it changed nothing).
#[derive(Debug, Clone)]
pub(crate) struct CallRecord {
    pub kind: Kind,
    pub id: NodeId,
    pub leaf: u32,
    pub outcome: Option<ActionOutcome>,
    pub state: Option<Arc<WorldState>>,
}

/// One tick: where its calls end in [`Recording::calls`], the state after it, its travel.
#[derive(Debug, Clone)]
pub(crate) struct TickRecord {
    pub calls_end: usize,
    pub state: Arc<WorldState>,
    pub travel: (f64, f64),
}

/// The world after tick `tick`, with, for each running skill, the index of the call that
/// started it: call indices are the same in every episode whose calls match this one's, node
/// ids need not be (a mutation renumbers nodes).
#[derive(Debug)]
pub(crate) struct Snapshot {
    pub tick: u64,
    pub world: PhysicsWorld,
    pub started: Vec<(NodeId, usize)>,
}

/// A physics episode's trace ([`bt_core::trace::Trace`]).
#[derive(Debug, Default)]
pub(crate) struct Recording {
    /// The state before the first tick.
    pub start: Arc<WorldState>,
    /// The distinct leaves called, in order of first call.
    pub leaves: Vec<Leaf>,
    pub calls: Vec<CallRecord>,
    pub ticks: Vec<TickRecord>,
    /// In tick order; shared with the recordings of children that resumed from them.
    pub snapshots: Vec<Arc<Snapshot>>,
    /// Interned leaves by address (only addresses inside the executor's compiled tree,
    /// which live as long as the episode; a leaf read from the blackboard is compared).
    by_address: Vec<(usize, u32)>,
}

impl Recording {
    /// An empty recording for an episode of `exec`'s tree from `start`.
    pub(crate) fn for_executor(exec: &Executor, start: Arc<WorldState>) -> Self {
        let by_address = exec
            .distinct_leaves()
            .map(|(_, leaf)| (leaf as *const Leaf as usize, u32::MAX))
            .collect();
        Recording {
            start,
            by_address,
            ..Recording::default()
        }
    }

    /// The index of `leaf` in [`Recording::leaves`], added (cloned) the first time.
    pub(crate) fn intern(&mut self, leaf: &Leaf) -> u32 {
        let address = leaf as *const Leaf as usize;
        let slot = self.by_address.iter().position(|(a, _)| *a == address);
        if let Some(i) = slot
            .map(|k| self.by_address[k].1)
            .filter(|&i| i != u32::MAX)
        {
            return i;
        }
        let i = match self.leaves.iter().position(|l| l == leaf) {
            Some(i) => i as u32,
            None => {
                self.leaves.push(leaf.clone());
                (self.leaves.len() - 1) as u32
            }
        };
        if let Some(k) = slot {
            self.by_address[k].1 = i;
        }
        i
    }

    /// `state` shared: the last state recorded when it is equal (an arm moving with an
    /// empty gripper changes nothing a scorer or a condition sees), a new copy otherwise.
    pub(crate) fn share(&self, state: &WorldState) -> Arc<WorldState> {
        let tick_end = self.ticks.last().map_or(0, |t| t.calls_end);
        let in_this_tick = self.calls[tick_end..]
            .iter()
            .rev()
            .find_map(|c| c.state.as_ref());
        let last = match (in_this_tick, self.ticks.last()) {
            (Some(c), _) => c,
            (None, Some(t)) => &t.state,
            (None, None) => &self.start,
        };
        if **last == *state {
            last.clone()
        } else {
            Arc::new(state.clone())
        }
    }

    /// Ends tick `tick` (from 1): its state and travel.
    pub(crate) fn end_tick(&mut self, state: &WorldState, travel: (f64, f64)) {
        let state = self.share(state);
        self.ticks.push(TickRecord {
            calls_end: self.calls.len(),
            state,
            travel,
        });
    }

    /// The state before tick `tick` (from 1).
    pub(crate) fn state_before(&self, tick: u64) -> &Arc<WorldState> {
        let t = usize::try_from(tick).unwrap_or(usize::MAX);
        match t.checked_sub(2).and_then(|p| self.ticks.get(p)) {
            Some(r) => &r.state,
            None => &self.start,
        }
    }

    /// The calls of tick `tick` (from 1), as a range of [`Recording::calls`].
    pub(crate) fn tick_calls(&self, tick: u64) -> Option<std::ops::Range<usize>> {
        let t = usize::try_from(tick).ok()?.checked_sub(1)?;
        let end = self.ticks.get(t)?.calls_end;
        let start = t.checked_sub(1).map_or(0, |p| self.ticks[p].calls_end);
        Some(start..end)
    }

    /// Keeps the first `ticks` ticks only (what a resumed child takes over from its replay).
    pub(crate) fn truncate(&mut self, ticks: u64) {
        let t = usize::try_from(ticks)
            .unwrap_or(usize::MAX)
            .min(self.ticks.len());
        self.ticks.truncate(t);
        let calls = t.checked_sub(1).map_or(0, |p| self.ticks[p].calls_end);
        self.calls.truncate(calls);
        self.snapshots.retain(|s| s.tick <= ticks);
    }
}

impl TraceData for Recording {
    fn bytes(&self) -> usize {
        let state = |s: &WorldState| {
            std::mem::size_of::<WorldState>()
                + s.objects.capacity() * std::mem::size_of::<ObjectState>()
                + s.objects.iter().map(|o| o.name.capacity()).sum::<usize>()
        };
        self.leaves.capacity() * std::mem::size_of::<Leaf>()
            + self.calls.capacity() * std::mem::size_of::<CallRecord>()
            + self.ticks.capacity() * std::mem::size_of::<TickRecord>()
            + self.ticks.iter().map(|t| state(&t.state)).sum::<usize>()
            + self
                .calls
                .iter()
                .filter_map(|c| c.state.as_deref())
                .map(state)
                .sum::<usize>()
            + self
                .snapshots
                .iter()
                .map(|s| s.world.approximate_bytes())
                .sum::<usize>()
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}

/// The physics world with every call recorded: what a recording episode ticks against.
pub(crate) struct Recorder<'a> {
    pub world: &'a mut PhysicsWorld,
    pub recording: &'a mut Recording,
    /// For each node whose skill runs, the call that started it.
    pub started: &'a mut BTreeMap<NodeId, usize>,
}

impl Recorder<'_> {
    fn action(
        &mut self,
        kind: Kind,
        id: NodeId,
        leaf: &Leaf,
        call: impl FnOnce(&mut PhysicsWorld) -> Result<ActionOutcome, WorldError>,
    ) -> Result<ActionOutcome, WorldError> {
        let was_running = self.world.is_running(id);
        let out = call(self.world)?;
        if !was_running && self.world.is_running(id) {
            self.started.insert(id, self.recording.calls.len());
        }
        let leaf = self.recording.intern(leaf);
        let state = self.recording.share(&self.world.sim_state().world);
        self.recording.calls.push(CallRecord {
            kind,
            id,
            leaf,
            outcome: Some(out.clone()),
            state: Some(state),
        });
        Ok(out)
    }
}

impl World for Recorder<'_> {
    fn check(&mut self, id: NodeId, condition: &Leaf) -> Result<bool, WorldError> {
        self.world.check(id, condition)
    }

    fn start(&mut self, id: NodeId, action: &Leaf) -> Result<ActionOutcome, WorldError> {
        self.action(Kind::Start, id, action, |w| w.start(id, action))
    }

    fn resume(&mut self, id: NodeId, action: &Leaf) -> Result<ActionOutcome, WorldError> {
        self.action(Kind::Resume, id, action, |w| w.resume(id, action))
    }

    fn halt(&mut self, id: NodeId, action: &Leaf) {
        self.world.halt(id, action);
        let leaf = self.recording.intern(action);
        self.recording.calls.push(CallRecord {
            kind: Kind::Halt,
            id,
            leaf,
            outcome: None,
            state: None,
        });
    }
}
