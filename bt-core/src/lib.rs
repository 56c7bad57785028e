#![doc = include_str!("../README.md")]

// The modules in layers: each uses only those above it (ARCHITECTURE.md, "bt-core in layers").
// 1. values
pub mod error;
pub mod params;
pub mod status;
pub mod text;
pub mod value;
// 2. the tree model
pub mod tree;
// 3. the node library
pub mod library;
// 4. checks and formats
pub mod format;
pub mod grammar;
pub mod param_vector;
pub mod validate;
// 5. running trees
pub mod tick;
pub mod world;
// 6. the roles around a run
pub mod goals;
pub mod observation;
pub mod scenes;
pub mod score;
pub mod simulator;
pub mod suggester;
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

/// The names most users need, in one import.
pub mod prelude {
    pub use crate::error::{CoreError, Origin};
    pub use crate::format::{Format, Imported, export, import};
    pub use crate::goal_scorer::{GoalScorer, GoalWeights};
    pub use crate::goals::{
        GoalTranslator, PlanFailure, Proposal, Rejected, Resolver, SceneInfo, SceneObject,
    };
    pub use crate::grammar::{Grammar, Rule, Violation};
    pub use crate::library::{
        Behavior, ConditionTemplate, NodeLibrary, ObjectDomain, ParamSpec, ParamType,
    };
    pub use crate::observation::{BasePose, EpisodeEnd, ObjectState, Observation, WorldState};
    pub use crate::params::{ParamError, ParamGuard};
    pub use crate::robot::{Robot, RobotSimulator, RobotWorld};
    pub use crate::score::{GoalStatus, Score, Scorer, Truth};
    pub use crate::simulator::{EndRule, Episode, Simulator};
    pub use crate::status::Status;
    pub use crate::suggester::{
        Budget, CancelToken, Candidate, Driver, DriverEvent, Observer, Progress, RunState,
        RunSummary, StepReport, StopReason, Suggester,
    };
    pub use crate::symbolic::SymbolicWorld;
    pub use crate::tick::{Executor, TickReport};
    pub use crate::tree::{
        BehaviorTree, Control, Decorator, Leaf, LeafKind, Node, NodeId, NodeInfo, NodeKind,
        NodeKindRef, Tree,
    };
    pub use crate::value::ParamValue;
    pub use crate::world::{ActionOutcome, Checks, Conditions, World, WorldError};
    pub use crate::world_episode::{ObservedWorld, WorldEpisode};
}
