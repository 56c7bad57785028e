//! What a simulator observes each tick: the vocabulary the score is defined over (docs/score.md).

use crate::status::Status;
use serde::{Deserialize, Serialize};

/// One object's state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ObjectState {
    /// Object name as used in leaves.
    pub name: String,
    /// Centre position, metres (x, y, z), world frame.
    pub position: [f64; 3],
    /// Yaw, radians.
    pub yaw: f64,
}

impl ObjectState {
    /// Object `name` at `position`, yaw 0.
    pub fn at(name: &str, position: [f64; 3]) -> Self {
        ObjectState {
            name: name.to_string(),
            position,
            yaw: 0.0,
        }
    }
}

/// Where the robot's base stands on the floor: a position in the plane and a heading.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
pub struct BasePose {
    /// Metres, world frame.
    pub x: f64,
    /// Metres, world frame.
    pub y: f64,
    /// Heading, radians, counter-clockwise from +x.
    pub yaw: f64,
}

impl BasePose {
    /// As `[x, y, yaw]`, the form pose arithmetic and scene files use.
    pub fn to_array(self) -> [f64; 3] {
        [self.x, self.y, self.yaw]
    }
}

impl From<[f64; 3]> for BasePose {
    fn from([x, y, yaw]: [f64; 3]) -> Self {
        BasePose { x, y, yaw }
    }
}

/// The robot and the objects after a tick.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct WorldState {
    /// The base's pose.
    pub base: BasePose,
    /// Every object of the scene, in scene order.
    pub objects: Vec<ObjectState>,
    /// The object in the gripper.
    pub held: Option<String>,
}

impl WorldState {
    /// The robot's base at `base`, the objects and what the gripper holds.
    pub fn new(base: impl Into<BasePose>, objects: Vec<ObjectState>, held: Option<String>) -> Self {
        WorldState {
            base: base.into(),
            objects,
            held,
        }
    }

    /// The state of object `name`.
    pub fn object(&self, name: &str) -> Option<&ObjectState> {
        self.objects.iter().find(|o| o.name == name)
    }
}

/// How an episode ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum EpisodeEnd {
    /// The root succeeded on two ticks in a row.
    Success,
    /// The root failed.
    Failure,
    /// The tick limit was reached.
    Timeout,
}

/// Everything a [`crate::score::Scorer`] sees of one tick.
#[derive(Debug, Clone, PartialEq)]
pub struct Observation<'a> {
    /// Tick number from 1.
    pub tick: u64,
    /// The task's tick limit.
    pub tick_limit: u64,
    /// The root's status this tick.
    pub root: Status,
    /// Number of nodes of the tree.
    pub size: usize,
    /// Depth of the tree.
    pub depth: usize,
    /// Actions that failed this tick.
    pub failed_actions: usize,
    /// Pre-order index of the action running this tick.
    pub running_action: Option<usize>,
    /// Pre-order index of the action that ran before it (the previous one different from
    /// `running_action` that returned Running).
    pub previous_action: Option<usize>,
    /// TCP travel this tick in the base frame, metres.
    pub tcp_travel: f64,
    /// Base travel this tick, metres.
    pub base_travel: f64,
    /// The world after the tick.
    pub world: &'a WorldState,
    /// Set on the last tick of the episode.
    pub end: Option<EpisodeEnd>,
    /// The world's own condition checks, where it offers them
    /// ([`crate::world_episode::ObservedWorld::checks`]).
    pub checks: crate::world::Checks<'a>,
}
