#![doc = include_str!("../README.md")]

pub mod error;
pub mod format;
pub mod goals;
pub mod grammar;
pub mod library;
pub mod observation;
pub mod score;
pub mod simulator;
pub mod status;
pub mod suggester;
#[cfg(feature = "testing")]
pub mod testing;
pub mod tick;
pub mod tree;
pub mod validate;
pub mod value;
pub mod world;
pub mod world_session;

pub use error::{CoreError, Origin};
pub use library::NodeLibrary;

/// The names most users need, in one import.
pub mod prelude {
    pub use crate::error::{CoreError, Origin};
    pub use crate::format::{Format, export, import};
    pub use crate::goals::{
        GoalTranslator, PlanFailure, Proposal, Rejected, Resolver, SceneInfo, SceneObject,
    };
    pub use crate::grammar::{Grammar, Rule, Violation};
    pub use crate::library::{
        Behavior, ConditionTemplate, LeafKind, NodeLibrary, ObjectDomain, ParamSpec, ParamType,
    };
    pub use crate::observation::{EpisodeEnd, ObjectState, Observation, WorldState};
    pub use crate::score::{GoalStatus, Score, Scorer};
    pub use crate::simulator::{EndRule, SimSession, Simulator};
    pub use crate::status::Status;
    pub use crate::suggester::{
        Budget, CancelToken, Candidate, Driver, DriverEvent, Observer, RunSummary, StepReport,
        StopReason, Suggester,
    };
    pub use crate::tick::{Executor, TickReport};
    pub use crate::tree::{
        BehaviorTree, Control, Decorator, Leaf, Node, NodeId, NodeInfo, NodeKind, NodeKindRef, Tree,
    };
    pub use crate::value::ParamValue;
    pub use crate::world::{ActionOutcome, World, WorldError};
    pub use crate::world_session::{ObservedWorld, WorldSession};
}
