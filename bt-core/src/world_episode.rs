//! A [`Episode`] for any world that can say what it looks like: the executor, the study's
//! end rules and the observation, so that a simulator of one's own only builds worlds.

use crate::error::CoreError;
use crate::library::NodeLibrary;
use crate::observation::{EpisodeEnd, Observation, WorldState};
use crate::simulator::{EndRule, Episode};
use crate::status::Status;
use crate::tick::{Executor, TickReport};
use crate::tree::BehaviorTree;
use crate::world::World;

/// A [`World`] a [`WorldEpisode`] can run: the leaf interface, what a scorer sees, and how
/// to go back to the start.
pub trait ObservedWorld: World {
    /// The robot and the objects now.
    fn state(&self) -> &WorldState;
    /// Called after every tick; returns that tick's (TCP, base) travel in metres.
    fn end_tick(&mut self) -> (f64, f64) {
        (0.0, 0.0)
    }
    /// Puts the world back where its episodes start ([`Episode::reset`]). A world that
    /// is cheap to clone can keep a copy of its start; a physics world rebuilds itself.
    fn reset(&mut self);
    /// The world's condition checks for scorers ([`crate::goal_scorer::GoalScorer`]); `None` (the
    /// default) when it offers none.
    fn checks(&self) -> Option<&dyn crate::world::Conditions> {
        None
    }
}

/// One episode of a tree in an [`ObservedWorld`] under the study's end rules ([`EndRule`]):
/// reset puts the world back through [`ObservedWorld::reset`].
#[derive(Debug, Clone)]
pub struct WorldEpisode<W> {
    world: W,
    exec: Executor,
    rule: EndRule,
    limit: u64,
    end: Option<EpisodeEnd>,
    travel: (f64, f64),
    size: usize,
    depth: usize,
    running: Option<usize>,
    previous: Option<usize>,
}

impl<W: ObservedWorld> WorldEpisode<W> {
    /// An episode of `tree` (checked against `library`) starting from `world`.
    pub fn new(
        tree: &BehaviorTree,
        library: &NodeLibrary,
        world: W,
        tick_limit: u64,
    ) -> Result<Self, CoreError> {
        let exec = Executor::new(tree, library)?;
        Ok(Self::from_executor(exec, world, tick_limit))
    }

    /// An episode of `tree` already turned into `exec` (which checked it against its
    /// library), for simulators that check more before they build the world.
    pub fn from_executor(exec: Executor, world: W, tick_limit: u64) -> Self {
        let (size, depth) = (exec.len(), exec.depth());
        WorldEpisode {
            world,
            exec,
            rule: EndRule::new(tick_limit),
            limit: tick_limit,
            end: None,
            travel: (0.0, 0.0),
            size,
            depth,
            running: None,
            previous: None,
        }
    }

    /// The world as the last tick left it.
    pub fn world(&self) -> &W {
        &self.world
    }

    /// Ticks run.
    pub fn ticks(&self) -> u64 {
        self.exec.report().tick
    }

    /// The executor, e.g. to record its transitions for a log (`bt-monitor`).
    pub fn executor_mut(&mut self) -> &mut Executor {
        &mut self.exec
    }
}

impl<W: ObservedWorld> Episode for WorldEpisode<W> {
    fn executor(&mut self) -> Option<&mut Executor> {
        Some(&mut self.exec)
    }

    fn reset(&mut self) {
        self.world.reset();
        self.exec.reset();
        self.rule = EndRule::new(self.limit);
        self.end = None;
        self.travel = (0.0, 0.0);
        (self.running, self.previous) = (None, None);
    }

    fn tick(&mut self) -> Result<(), CoreError> {
        if self.end.is_some() {
            return Ok(());
        }
        let report = self.exec.tick(&mut self.world)?;
        let (tick, root) = (report.tick, report.root.unwrap_or(Status::Failure));
        self.previous = self.running;
        self.running = report.running_action;
        self.travel = self.world.end_tick();
        self.end = self.rule.update(tick, root);
        Ok(())
    }

    fn observation(&self) -> Observation<'_> {
        let r = self.exec.report();
        Observation {
            tick: r.tick,
            tick_limit: self.limit,
            root: r.root.unwrap_or(Status::Failure),
            size: self.size,
            depth: self.depth,
            failed_actions: r.failures.len(),
            running_action: self.running,
            previous_action: self.previous,
            tcp_travel: self.travel.0,
            base_travel: self.travel.1,
            world: self.world.state(),
            end: self.end,
            checks: crate::world::Checks(self.world.checks()),
        }
    }

    fn report(&self) -> &TickReport {
        self.exec.report()
    }

    fn end(&self) -> Option<EpisodeEnd> {
        self.end
    }
}
