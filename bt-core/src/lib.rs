#![doc = include_str!("../README.md")]

// The modules in layers: each uses only those above it (ARCHITECTURE.md, "bt-core in layers").
// 1. values
pub mod blackboard;
pub mod error;
pub mod params;
pub mod status;
/// Helpers for the workspace's own crates (error text, strict JSON and TOML reading):
/// not part of the API, hidden from the docs and free to change.
#[doc(hidden)]
pub mod text;
pub mod value;
// 2. the tree model
pub mod tree;
// 3. the node library
pub mod library;
// 4. checks and formats
pub mod format;
pub mod goals;
pub mod grammar;
pub mod param_vector;
pub mod script;
pub mod validate;
// 5. running trees
pub mod tick;
pub mod world;
// 6. the roles around a run
pub mod observation;
pub mod scenes;
pub mod score;
pub mod simulator;
pub mod suggester;
pub mod trace;
pub mod world_episode;
// 7. ready-made parts for a robot of one's own
pub mod goal_scorer;
pub mod robot;
pub mod symbolic;
// 8. test doubles
#[cfg(feature = "testing")]
pub mod testing;

pub use error::{CoreError, Origin};
pub use library::NodeLibrary;

/// What a first program needs, in one import: trees and their formats, ticking one in a
/// world, simulating and scoring an episode, a robot of one's own and running an optimiser.
/// Everything else is in its module (`bt_core::suggester::Progress`, say).
pub mod prelude {
    pub use crate::error::{CoreError, Origin};
    pub use crate::format::{Format, export, import};
    pub use crate::goals::{GoalTranslator, SceneInfo};
    pub use crate::library::{Behavior, NodeLibrary, ParamSpec, ParamType};
    pub use crate::observation::{EpisodeEnd, ObjectState, Observation, WorldState};
    pub use crate::params::ParamGuard;
    pub use crate::robot::{Robot, RobotSimulator, RobotWorld};
    pub use crate::score::{Score, Scorer};
    pub use crate::simulator::{Episode, Simulator, TracedRun};
    pub use crate::status::Status;
    pub use crate::suggester::{Budget, Candidate, Driver, StepReport, StopReason, Suggester};
    pub use crate::tick::{Executor, TickReport};
    pub use crate::trace::Trace;
    pub use crate::tree::{
        BehaviorTree, Control, Decorator, Leaf, LeafKind, Node, NodeId, NodeKind, Tree,
    };
    pub use crate::value::ParamValue;
    pub use crate::world::{ActionOutcome, Checks, Conditions, World, WorldError};
}
