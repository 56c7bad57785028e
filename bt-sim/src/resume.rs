//! Episodes that resume from a parent's recording (`docs/resume.md`): the child's executor
//! is ticked against the parent's recorded answers (no physics) while its action calls
//! match the parent's; at the first tick that differs, or past the parent's end, the world is
//! restored from the parent's last snapshot before that tick and the episode goes on in
//! physics. The scorer sees exactly the observations a whole episode gives it.

use crate::recording::{CallRecord, Kind, Recorder, Recording, SNAPSHOT_EVERY, Snapshot};
use crate::scene::Scene;
use crate::state::Geometry;
use crate::worlds::PhysicsWorld;
use bt_core::prelude::*;
use bt_core::simulator::EndRule;
use bt_core::tick::ActionFailure;
use bt_core::world::{ActionOutcome, Checks, World, WorldError};
use bt_core::world_episode::ObservedWorld;
use std::collections::BTreeMap;
use std::sync::Arc;

/// Where the episode is, outside the world: cloned at each snapshot a replay passes, so
/// that a divergence goes back to it.
#[derive(Clone)]
struct Progress {
    exec: Executor,
    rule: EndRule,
    end: Option<EpisodeEnd>,
    running: Option<usize>,
    previous: Option<usize>,
    first_failure: Option<ActionFailure>,
}

impl Progress {
    /// Takes in the tick the executor just ran (its root, running action, failures).
    fn after_tick(&mut self) {
        let r = self.exec.report();
        self.previous = self.running;
        self.running = r.running_action;
        self.end = self.rule.update(r.tick, r.root.unwrap_or(Status::Failure));
        if self.first_failure.is_none() {
            self.first_failure = r.failures.first().cloned();
        }
    }

    /// What the tick just run shows a scorer, apart from the world.
    fn seen(&self) -> Seen {
        let r = self.exec.report();
        Seen {
            tick: r.tick,
            root: r.root.unwrap_or(Status::Failure),
            size: self.exec.len(),
            depth: self.exec.depth(),
            failed_actions: r.failures.len(),
            running: self.running,
            previous: self.previous,
            end: self.end,
        }
    }
}

/// A tick's observation apart from the world (and kept until a replay passes a snapshot).
struct Seen {
    tick: u64,
    root: Status,
    size: usize,
    depth: usize,
    failed_actions: usize,
    running: Option<usize>,
    previous: Option<usize>,
    end: Option<EpisodeEnd>,
}

impl Seen {
    fn observation<'w>(
        &self,
        world: &'w WorldState,
        travel: (f64, f64),
        limit: u64,
        checks: Checks<'w>,
    ) -> Observation<'w> {
        Observation {
            tick: self.tick,
            tick_limit: limit,
            root: self.root,
            size: self.size,
            depth: self.depth,
            failed_actions: self.failed_actions,
            running_action: self.running,
            previous_action: self.previous,
            tcp_travel: travel.0,
            base_travel: travel.1,
            world,
            end: self.end,
            checks,
        }
    }
}

/// The parent's recording as a world. Each action call must be the parent's next call of
/// this tick (same kind, an equal leaf, node ids that map one to one) and gets the parent's
/// outcome; anything else marks the replay diverged. A condition is answered from the state
/// the calls so far left (conditions depend on it alone), so it need not match.
struct Replay<'a> {
    scene: &'a Scene,
    parent: &'a Recording,
    /// The state now: before this tick, or after its last action call.
    state: &'a Arc<WorldState>,
    next: usize,
    end: usize,
    own: &'a mut Recording,
    /// Child leaf index to the parent's equal leaf, once looked up.
    leaf_map: &'a mut Vec<Option<Option<u32>>>,
    /// Parent node id to child node id.
    ids: &'a mut Vec<(NodeId, NodeId)>,
    diverged: bool,
}

impl Replay<'_> {
    fn call(&mut self, kind: Kind, id: NodeId, leaf: &Leaf) -> Option<ActionOutcome> {
        if self.diverged || self.next >= self.end {
            self.diverged = true;
            return None;
        }
        let p = &self.parent.calls[self.next];
        let mine = self.own.intern(leaf);
        let slot = mine as usize;
        if self.leaf_map.len() <= slot {
            self.leaf_map.resize(slot + 1, None);
        }
        let parent = &self.parent.leaves;
        let same_leaf = *self.leaf_map[slot]
            .get_or_insert_with(|| parent.iter().position(|l| l == leaf).map(|i| i as u32))
            == Some(p.leaf);
        if p.kind != kind || !same_leaf || !self.same_node(p.id, id) {
            self.diverged = true;
            return None;
        }
        self.own.calls.push(CallRecord {
            kind,
            id,
            leaf: mine,
            ..p.clone()
        });
        if let Some(state) = &p.state {
            self.state = state;
        }
        self.next += 1;
        p.outcome.clone()
    }

    /// Whether parent node `p` and child node `c` keep the ids' one-to-one map.
    fn same_node(&mut self, p: NodeId, c: NodeId) -> bool {
        match self.ids.iter().find(|(a, b)| *a == p || *b == c) {
            Some(&(a, b)) => a == p && b == c,
            None => {
                self.ids.push((p, c));
                true
            }
        }
    }

    fn action(&mut self, kind: Kind, id: NodeId, leaf: &Leaf) -> Result<ActionOutcome, WorldError> {
        self.call(kind, id, leaf).ok_or_else(diverged)
    }
}

fn diverged() -> WorldError {
    WorldError::new("the replay diverged from the parent's recording")
}

impl World for Replay<'_> {
    fn check(&mut self, id: NodeId, condition: &Leaf) -> Result<bool, WorldError> {
        crate::worlds::check(self.scene, self.state, id, condition)
    }

    fn start(&mut self, id: NodeId, action: &Leaf) -> Result<ActionOutcome, WorldError> {
        self.action(Kind::Start, id, action)
    }

    fn resume(&mut self, id: NodeId, action: &Leaf) -> Result<ActionOutcome, WorldError> {
        self.action(Kind::Resume, id, action)
    }

    fn halt(&mut self, id: NodeId, action: &Leaf) {
        let _ = self.call(Kind::Halt, id, action);
    }
}

/// How much of a resumed episode was replayed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ResumeStats {
    /// Ticks answered from the parent's recording (no physics).
    pub replayed: u64,
    /// Ticks simulated in physics.
    pub simulated: u64,
    /// Of those, ticks the replay had matched after its last snapshot: simulated again
    /// because the world is restored from that snapshot.
    pub rewound: u64,
    /// Physics steps run (a whole episode's are [`PhysicsWorld::physics_steps`] at its end).
    pub steps: u64,
    /// The tick the replay diverged in (0: it did not, or there was no parent).
    pub diverged_at: u64,
}

/// One episode of `exec`'s (checked) tree in `scene`, resuming from `parent` where the calls
/// match, recording when `record`.
pub(crate) fn episode(
    scene: &Arc<Scene>,
    geometry: &Arc<Geometry>,
    exec: Executor,
    parent: Option<&Recording>,
    record: bool,
    scorer: &mut dyn Scorer,
) -> Result<(Score, Option<Recording>, ResumeStats), CoreError> {
    let limit = scene.tick_limit;
    let start = match parent {
        Some(p) => p.start.clone(),
        None => Arc::new(crate::state::SimState::new(scene).world),
    };
    let mut own = Recording::for_executor(&exec, start.clone());
    let mut progress = Progress {
        exec,
        rule: EndRule::new(limit),
        end: None,
        running: None,
        previous: None,
        first_failure: None,
    };
    let mut stats = ResumeStats::default();
    let mut started = BTreeMap::new();
    let mut world = None;
    if let Some(parent) = parent {
        let initial = progress.clone();
        match replay(
            scene,
            parent,
            &mut progress,
            &mut own,
            limit,
            scorer,
            &mut stats,
        ) {
            None => return Ok(finish(progress, own, record, scorer, stats)),
            Some(snapshot) => world = snapshot.and_then(|s| restore(&s, &own, &mut started)),
        }
        own.truncate(progress.exec.report().tick);
        if world.is_none() && progress.exec.report().tick > 0 {
            // A running skill whose start is not in this recording (snapshots are taken
            // only when every one is, so this should not happen): the whole episode in
            // physics instead, the observations given so far dropped by `finish`, after
            // which a scorer is ready for a new episode.
            let _ = scorer.finish();
            stats = ResumeStats::default();
            progress = initial;
            own = Recording::for_executor(&progress.exec, start);
            started.clear();
        }
    }
    let mut world =
        world.unwrap_or_else(|| PhysicsWorld::with_geometry(scene.clone(), geometry.clone()));
    let steps_before = world.physics_steps();
    while progress.end.is_none() {
        if record {
            let mut rec = Recorder {
                world: &mut world,
                recording: &mut own,
                started: &mut started,
            };
            progress.exec.tick(&mut rec)?;
        } else {
            progress.exec.tick(&mut world)?;
        }
        stats.simulated += 1;
        let travel = world.end_tick();
        progress.after_tick();
        let checks = Checks(world.checks());
        scorer.observe(
            &progress
                .seen()
                .observation(world.state(), travel, limit, checks),
        );
        if record {
            own.end_tick(world.state(), travel);
            let tick = progress.exec.report().tick;
            if tick.is_multiple_of(SNAPSHOT_EVERY) && progress.end.is_none() {
                own.snapshots
                    .extend(snapshot(tick, world.clone(), &started).map(Arc::new));
            }
        }
    }
    stats.steps = world.physics_steps() - steps_before;
    if record {
        // The end too, so that a child running longer than this tree goes on from here.
        let tick = progress.exec.report().tick;
        if own.snapshots.last().is_none_or(|s| s.tick < tick) {
            own.snapshots
                .extend(snapshot(tick, world, &started).map(Arc::new));
        }
    }
    Ok(finish(progress, own, record, scorer, stats))
}

/// The snapshot of `world` after tick `tick`; `None` if a running skill's start call is
/// not known (a child could not find it again).
fn snapshot(tick: u64, world: PhysicsWorld, started: &BTreeMap<NodeId, usize>) -> Option<Snapshot> {
    let started = world
        .running_nodes()
        .map(|id| started.get(&id).map(|&j| (id, j)))
        .collect::<Option<Vec<_>>>()?;
    Some(Snapshot {
        tick,
        world,
        started,
    })
}

/// The world of `s` with its running skills under the child's node ids (the ids of the
/// calls that started them), filling `started`; `None` if a skill's call is unknown.
fn restore(
    s: &Snapshot,
    own: &Recording,
    started: &mut BTreeMap<NodeId, usize>,
) -> Option<PhysicsWorld> {
    let mut world = s.world.clone();
    let mut map = Vec::new();
    for &(old, j) in &s.started {
        let new = own.calls.get(j)?.id;
        map.push((old, new));
        started.insert(new, j);
    }
    world.remap_running(|id| map.iter().find(|(o, _)| *o == id).map(|&(_, n)| n))?;
    Some(world)
}

/// Ticks `progress`'s executor against `parent`'s recording. `None`: the episode ended in
/// the replay (every observation given to `scorer`). Otherwise the replay diverged:
/// `progress` is back at the last snapshot passed (observations given up to it) and the
/// snapshot is returned (`None` inside: tick 0, a fresh world).
fn replay(
    scene: &Scene,
    parent: &Recording,
    progress: &mut Progress,
    own: &mut Recording,
    limit: u64,
    scorer: &mut dyn Scorer,
    stats: &mut ResumeStats,
) -> Option<Option<Arc<Snapshot>>> {
    let mut checkpoint = (progress.clone(), None::<Arc<Snapshot>>);
    let mut pending: Vec<Seen> = Vec::new();
    let (mut leaf_map, mut ids) = (Vec::new(), Vec::new());
    let flush = |pending: &mut Vec<Seen>, scorer: &mut dyn Scorer| {
        for p in pending.drain(..) {
            let rec = &parent.ticks[p.tick as usize - 1];
            // No checks, as in physics: `PhysicsWorld` offers none (`ObservedWorld::checks`).
            scorer.observe(&p.observation(&rec.state, rec.travel, limit, Checks::none()));
        }
    };
    loop {
        let tick = progress.exec.report().tick + 1;
        let Some(calls) = parent.tick_calls(tick) else {
            break;
        };
        let mut world = Replay {
            scene,
            parent,
            state: parent.state_before(tick),
            next: calls.start,
            end: calls.end,
            own: &mut *own,
            leaf_map: &mut leaf_map,
            ids: &mut ids,
            diverged: false,
        };
        let ticked = progress.exec.tick(&mut world).is_ok();
        if !ticked || world.diverged || world.next != calls.end {
            break;
        }
        progress.after_tick();
        let rec = &parent.ticks[tick as usize - 1];
        own.ticks.push(crate::recording::TickRecord {
            calls_end: own.calls.len(),
            ..rec.clone()
        });
        stats.replayed += 1;
        // Observations wait until the next snapshot: a divergence before it takes them back.
        pending.push(progress.seen());
        if let Some(s) = parent.snapshots.iter().find(|s| s.tick == tick) {
            flush(&mut pending, scorer);
            own.snapshots.push(s.clone());
            if progress.end.is_none() {
                checkpoint = (progress.clone(), Some(s.clone()));
            }
        }
        if progress.end.is_some() {
            flush(&mut pending, scorer);
            return None;
        }
    }
    stats.replayed -= pending.len() as u64;
    stats.rewound = pending.len() as u64;
    stats.diverged_at = progress.exec.report().tick + 1;
    *progress = checkpoint.0;
    Some(checkpoint.1)
}

/// The score of an ended episode, and its recording when `record`.
fn finish(
    progress: Progress,
    own: Recording,
    record: bool,
    scorer: &mut dyn Scorer,
    stats: ResumeStats,
) -> (Score, Option<Recording>, ResumeStats) {
    let mut score = scorer.finish();
    score.first_failure = score.first_failure.or(progress.first_failure);
    (score, record.then_some(own), stats)
}
