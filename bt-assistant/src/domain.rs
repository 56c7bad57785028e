//! What a session needs to know about a robot and its world: the seam where an integrator
//! plugs in their own robot (see the `custom_robot` example).

use bt_core::goals::SceneInfo;
use bt_core::prelude::*;
use serde::{Deserialize, Serialize};

/// The goal state of a set of goals ([`Domain::preview`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct GoalPreview {
    /// The objects the goals move, at their goal poses.
    pub moved: Vec<ObjectState>,
    /// Every object at the goal state.
    pub objects: Vec<ObjectState>,
    /// The goal state as an SVG picture, where the domain draws one.
    pub svg: Option<String>,
}

/// A robot, its behaviours and its simulated world, as the assistant sees them.
///
/// The session evaluates trees through [`Domain::simulator`] and [`Domain::scorer`], plans in
/// [`Domain::planning_world`] (feature `planner`), and translates goals and resolves failed
/// plans against [`Domain::scene_info`]. Only the simulator and the scorer are needed for GP and
/// BO; the others have defaults (no resolver hints, no scene for translators, no
/// parameter defaults, no normalisation).
pub trait Domain: Send + Sync + 'static {
    /// Runs trees.
    type Simulator: Simulator + Send + Sync + 'static;
    /// Scores episodes.
    type Scorer: Scorer + Send + 'static;
    /// The world the planner ticks trees in (often a fast kinematic copy of the simulator).
    type PlanningWorld: World;

    /// A name for logs and events.
    fn name(&self) -> &str;
    /// The behaviours (with pre- and postconditions for the planner).
    fn library(&self) -> &NodeLibrary;
    /// The simulator.
    fn simulator(&self) -> &Self::Simulator;
    /// A scorer against the user's goals (`None`: the domain's own goals).
    fn scorer(&self, goals: Option<&BehaviorTree>) -> Self::Scorer;
    /// A planning world at the start of the episode. The planner ticks each candidate tree
    /// once in a fresh one, so its actions must finish within the tick they start in (a
    /// kinematic copy of the simulator: feasible skills succeed at once, others fail with
    /// the simulator's messages).
    fn planning_world(&self) -> Self::PlanningWorld;
    /// The object in the gripper of a planning world, told to the resolver.
    fn held(&self, world: &Self::PlanningWorld) -> Option<String> {
        let _ = world;
        None
    }
    /// The objects and words goal translators and resolvers see.
    fn scene_info(&self) -> SceneInfo {
        SceneInfo::default()
    }
    /// Fills in the parameters of an action the planner adds (e.g. a collision-free offset).
    fn planned_defaults(&self, action: &mut Leaf) {
        let _ = action;
    }
    /// Whether the domain ships ground-truth goals of its own (a benchmark, as the study's
    /// tasks do): reports then carry a [`crate::Benchmark`] against them beside the user's
    /// goals, scored by `scorer(None)`. False by default.
    fn has_benchmark(&self) -> bool {
        false
    }
    /// The normalised score (the study's 0-100 scale) of a true score, where one exists.
    fn normalise(&self, true_score: f64) -> Option<f64> {
        let _ = true_score;
        None
    }
    /// The scene as an SVG picture after `tick` ticks of `tree` (0: the start), for
    /// editors; `Ok(None)` when the domain draws no pictures (the default).
    fn picture(&self, tree: &BehaviorTree, tick: u64) -> Result<Option<String>, CoreError> {
        let _ = (tree, tick);
        Ok(None)
    }
    /// The world state `goals` (a Sequence of goal conditions) describe, before anything is
    /// planned, or why they cannot all hold (two goals for one object, a circular
    /// reference, colliding poses); `Ok(None)` when the domain has no preview (the default).
    fn preview(&self, goals: &BehaviorTree) -> Result<Option<GoalPreview>, CoreError> {
        let _ = goals;
        Ok(None)
    }
}
