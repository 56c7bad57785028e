//! A robot of one's own in one trait: its conditions, its actions and its state.
//! [`RobotWorld`] makes it a [`World`] and an [`ObservedWorld`] (with its checks offered to
//! scorers), [`RobotSimulator`] runs trees on it under the study's end rules, and
//! [`crate::symbolic::SymbolicWorld`] over it is its planning world.

use crate::error::CoreError;
use crate::library::NodeLibrary;
use crate::observation::WorldState;
use crate::simulator::Simulator;
use crate::tree::{BehaviorTree, Leaf, NodeId};
use crate::world::{ActionOutcome, Conditions, World, WorldError};
use crate::world_episode::{ObservedWorld, WorldEpisode};

/// What a robot integrator writes: the conditions (used for ticking, goal scoring and the
/// planner's start state), the actions, and the state scorers and pictures see. Cloning it
/// gives the start of a new episode.
pub trait Robot: Clone + Send + Sync + 'static {
    /// Whether `condition` holds now.
    fn holds(&self, condition: &Leaf) -> Result<bool, WorldError>;
    /// Starts `action` (`running`: false) or continues it after a tick where it returned
    /// Running (`running`: true).
    fn act(&mut self, action: &Leaf, running: bool) -> Result<ActionOutcome, WorldError>;
    /// The robot and its objects now.
    fn state(&self) -> WorldState;
    /// Called after every tick (move a carried object, say); returns that tick's (TCP,
    /// base) travel in metres. Default: nothing moves.
    fn end_tick(&mut self) -> (f64, f64) {
        (0.0, 0.0)
    }
    /// A running action was halted. Default: nothing to do.
    fn halt(&mut self, action: &Leaf) {
        let _ = action;
    }
}

/// A [`Robot`] as a world: its start kept for resets, its state cached for observers.
#[derive(Debug, Clone)]
pub struct RobotWorld<R> {
    start: R,
    robot: R,
    state: WorldState,
}

impl<R: Robot> RobotWorld<R> {
    /// The world at `start`.
    pub fn new(start: R) -> Self {
        let state = start.state();
        RobotWorld {
            robot: start.clone(),
            start,
            state,
        }
    }

    /// The robot now.
    pub fn robot(&self) -> &R {
        &self.robot
    }
}

impl<R: Robot> World for RobotWorld<R> {
    fn check(&mut self, _: NodeId, condition: &Leaf) -> Result<bool, WorldError> {
        self.robot.holds(condition)
    }
    fn start(&mut self, _: NodeId, action: &Leaf) -> Result<ActionOutcome, WorldError> {
        self.robot.act(action, false)
    }
    fn resume(&mut self, _: NodeId, action: &Leaf) -> Result<ActionOutcome, WorldError> {
        self.robot.act(action, true)
    }
    fn halt(&mut self, _: NodeId, action: &Leaf) {
        self.robot.halt(action);
    }
}

impl<R: Robot> Conditions for RobotWorld<R> {
    fn holds(&self, condition: &Leaf) -> Result<bool, WorldError> {
        self.robot.holds(condition)
    }
}

impl<R: Robot> ObservedWorld for RobotWorld<R> {
    fn state(&self) -> &WorldState {
        &self.state
    }
    fn end_tick(&mut self) -> (f64, f64) {
        let travel = self.robot.end_tick();
        self.state = self.robot.state();
        travel
    }
    fn reset(&mut self) {
        self.robot = self.start.clone();
        self.state = self.robot.state();
    }
    fn checks(&self) -> Option<&dyn Conditions> {
        Some(self)
    }
}

/// Runs trees on a [`Robot`] from its start, up to `tick_limit` ticks.
#[derive(Debug, Clone)]
pub struct RobotSimulator<R> {
    /// The robot at the start of every episode.
    pub start: R,
    /// The library trees are checked against.
    pub library: NodeLibrary,
    /// The episode's tick limit.
    pub tick_limit: u64,
}

impl<R: Robot> Simulator for RobotSimulator<R> {
    type Episode = WorldEpisode<RobotWorld<R>>;
    fn start(&self, tree: &BehaviorTree) -> Result<Self::Episode, CoreError> {
        WorldEpisode::new(
            tree,
            &self.library,
            RobotWorld::new(self.start.clone()),
            self.tick_limit,
        )
    }
}
