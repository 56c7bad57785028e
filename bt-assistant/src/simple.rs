//! A ready-made [`Domain`] for a robot of one's own: from a node library (with
//! pre- and postconditions) and a [`Robot`], it assembles the simulator
//! ([`RobotSimulator`]), the scorer ([`GoalScorer`], through the robot's own condition
//! checks) and the planning world ([`SymbolicWorld`], from the library alone).

use crate::domain::Domain;
use bt_core::goal_scorer::{GoalScorer, GoalWeights};
use bt_core::goals::{SceneInfo, SceneObject};
use bt_core::prelude::*;
use bt_core::symbolic::SymbolicWorld;

/// A robot, its library and its goals as an assistant domain.
///
/// ```
/// # use bt_core::prelude::*;
/// # #[derive(Clone)] struct Idle;
/// # impl Robot for Idle {
/// #     fn holds(&self, _: &Leaf) -> Result<bool, WorldError> { Ok(false) }
/// #     fn act(&mut self, _: &Leaf, _: bool) -> Result<ActionOutcome, WorldError> { Ok(ActionOutcome::Success) }
/// #     fn state(&self) -> WorldState { WorldState::default() }
/// # }
/// let domain = bt_assistant::SimpleDomain::new("idler", NodeLibrary::study(), Idle).tick_limit(50);
/// assert_eq!(bt_assistant::Domain::name(&domain), "idler");
/// ```
#[derive(Debug, Clone)]
pub struct SimpleDomain<R> {
    name: String,
    sim: RobotSimulator<R>,
    goals: Option<BehaviorTree>,
    scene: SceneInfo,
    exclusive: Vec<String>,
    weights: GoalWeights,
}

impl<R: Robot> SimpleDomain<R> {
    /// `robot` at the start of every episode, with `library`'s behaviours; 100 ticks an
    /// episode, [`GoalWeights::default`].
    pub fn new(name: &str, library: NodeLibrary, robot: R) -> Self {
        SimpleDomain {
            name: name.to_string(),
            sim: RobotSimulator {
                start: robot,
                library,
                tick_limit: 100,
            },
            goals: None,
            scene: SceneInfo::default(),
            exclusive: Vec::new(),
            weights: GoalWeights::default(),
        }
    }

    /// The episode's tick limit.
    pub fn tick_limit(mut self, ticks: u64) -> Self {
        self.sim.tick_limit = ticks;
        self
    }

    /// The domain's own goals (a Sequence of conditions), scored when the user gave none.
    pub fn goals(mut self, goals: BehaviorTree) -> Self {
        self.goals = Some(goals);
        self
    }

    /// [`SimpleDomain::goals`] written in the string form over the domain's library, e.g.
    /// `s( "apple" on "shelf"? )`; a text that does not parse is an error naming it.
    pub fn goals_in_string_form(self, text: &str) -> Result<Self, CoreError> {
        let origin = Origin::Text(format!("{} goals", self.name));
        let goals = import(text, &self.sim.library, Format::StringForm, &origin)?;
        Ok(self.goals(goals.tree))
    }

    /// The objects and words goal translators and resolvers see (by default the robot's
    /// objects at the start).
    pub fn scene(mut self, scene: SceneInfo) -> Self {
        self.scene = scene;
        self
    }

    /// Conditions of which at most one instance holds, for the planning world
    /// ([`SymbolicWorld::exclusive`]): where the robot is, what it holds.
    pub fn exclusive<T: AsRef<str>>(mut self, behaviours: &[T]) -> Self {
        self.exclusive = behaviours.iter().map(|b| b.as_ref().to_string()).collect();
        self
    }

    /// The score's weights.
    pub fn weights(mut self, weights: GoalWeights) -> Self {
        self.weights = weights;
        self
    }

    /// The domain's own goals, when given.
    pub fn own_goals(&self) -> Option<&BehaviorTree> {
        self.goals.as_ref()
    }

    /// The robot at the start of every episode.
    pub fn robot(&self) -> &R {
        &self.sim.start
    }
}

impl<R: Robot> Domain for SimpleDomain<R> {
    type Simulator = RobotSimulator<R>;
    type Scorer = GoalScorer;
    type PlanningWorld = SymbolicWorld<RobotWorld<R>>;

    fn name(&self) -> &str {
        &self.name
    }
    fn library(&self) -> &NodeLibrary {
        &self.sim.library
    }
    fn simulator(&self) -> &RobotSimulator<R> {
        &self.sim
    }
    fn scorer(&self, goals: Option<&BehaviorTree>) -> GoalScorer {
        match goals.or(self.goals.as_ref()) {
            Some(g) => GoalScorer::new(g, &self.sim.library, self.weights),
            None => GoalScorer::without_goals(self.weights),
        }
    }
    fn planning_world(&self) -> Self::PlanningWorld {
        SymbolicWorld::new(
            self.sim.library.clone(),
            RobotWorld::new(self.sim.start.clone()),
        )
        .exclusive(&self.exclusive)
    }
    /// The scene given with [`SimpleDomain::scene`]; without one, the robot's objects at
    /// the start (names and positions; nothing said of which can move), so goal text can
    /// name them.
    fn scene_info(&self) -> SceneInfo {
        if !self.scene.objects.is_empty() {
            return self.scene.clone();
        }
        let objects = self
            .sim
            .start
            .state()
            .objects
            .into_iter()
            .map(|o| SceneObject {
                name: o.name,
                movable: false,
                container: false,
                position: o.position,
                half_extents: [0.0; 3],
            });
        SceneInfo {
            objects: objects.collect(),
            ..self.scene.clone()
        }
    }
}
