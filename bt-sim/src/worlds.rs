//! The two leaf-execution worlds: the physics world (skills take ticks, objects fall) and
//! the kinematic planning world (skills complete at once when feasible).

use crate::binding::{goal_of, true_goals};
use crate::physics::Physics;
use crate::scene::Scene;
use crate::skills::{Progress, Skill};
use crate::state::{Geometry, SimState};
use bt_core::prelude::*;
use bt_core::world_episode::ObservedWorld;
use std::collections::BTreeMap;
use std::sync::Arc;

/// Whether condition `leaf` (of node `id`) holds in `world`: a function of the objects and
/// the robot alone, which is why a replay may answer any condition from a recorded state.
pub(crate) fn check(
    scene: &Scene,
    world: &WorldState,
    id: NodeId,
    leaf: &Leaf,
) -> Result<bool, WorldError> {
    let goal = goal_of(scene, leaf, false).ok_or_else(|| WorldError {
        message: format!(
            "node {id}: {:?} is not a condition of this world",
            leaf.behavior
        ),
    })?;
    if let Some(missing) = goal
        .objects()
        .into_iter()
        .find(|o| world.object(o).is_none())
    {
        return Err(WorldError {
            message: format!(
                "node {id}: {missing:?} is not an object of scene {:?}",
                scene.name
            ),
        });
    }
    Ok(goal.holds(world, &scene.conditions))
}

fn outcome(p: Progress) -> ActionOutcome {
    match p {
        Progress::Running => ActionOutcome::Running,
        Progress::Done => ActionOutcome::Success,
        Progress::Failed(m) => ActionOutcome::Failure(m),
    }
}

/// The simulated world in rigid-body physics; a clone continues exactly as the original.
#[derive(Debug, Clone)]
pub struct PhysicsWorld {
    pub(crate) scene: Arc<Scene>,
    pub(crate) geometry: Arc<Geometry>,
    state: SimState,
    pub(crate) physics: Physics,
    running: BTreeMap<NodeId, Skill>,
    /// Why physics stopped (a panic inside rapier or parry3d); every later leaf call fails
    /// with it, so a step-by-step episode reports it instead of going on or unwinding.
    failed: Option<String>,
}

/// The text of a panic's payload.
pub(crate) fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    let text = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "no message".into());
    text.chars().take(200).collect()
}

impl PhysicsWorld {
    /// The start of `scene`.
    pub fn new(scene: Arc<Scene>) -> Self {
        let geometry = Arc::new(Geometry::new(&scene));
        Self::with_geometry(scene, geometry)
    }

    pub(crate) fn with_geometry(scene: Arc<Scene>, geometry: Arc<Geometry>) -> Self {
        PhysicsWorld {
            state: SimState::new(&scene),
            physics: Physics::new(&scene),
            geometry,
            scene,
            running: BTreeMap::new(),
            failed: None,
        }
    }

    /// The scene.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    fn refuse_if_failed(&self) -> Result<(), WorldError> {
        match &self.failed {
            Some(why) => Err(WorldError {
                message: format!("physics panicked in an earlier tick: {why}"),
            }),
            None => Ok(()),
        }
    }

    /// The robot and the objects now, as rapier last left them.
    pub fn sim_state(&self) -> &SimState {
        &self.state
    }

    /// A top-down picture of this moment, with the task's goals as outlines.
    pub fn picture(&self, label: &str) -> String {
        crate::picture::scene_svg(&self.scene, &self.state, &true_goals(&self.scene), label)
    }

    /// Whether the skill of node `id` runs.
    pub(crate) fn is_running(&self, id: NodeId) -> bool {
        self.running.contains_key(&id)
    }

    /// The nodes whose skills run.
    pub(crate) fn running_nodes(&self) -> impl Iterator<Item = NodeId> + '_ {
        self.running.keys().copied()
    }

    /// Moves each running skill to the node `map` gives it (a resumed episode's tree numbers
    /// its nodes its own way); `None`, and nothing moved, if `map` has no node for one.
    pub(crate) fn remap_running(&mut self, map: impl Fn(NodeId) -> Option<NodeId>) -> Option<()> {
        let moved = self
            .running
            .iter()
            .map(|(id, skill)| Some((map(*id)?, skill.clone())))
            .collect::<Option<BTreeMap<_, _>>>()?;
        self.running = moved;
        Some(())
    }

    /// Heap bytes of a copy of this world, roughly (rapier's sets by element).
    pub(crate) fn approximate_bytes(&self) -> usize {
        std::mem::size_of::<Self>() + self.physics.approximate_bytes()
    }

    /// Physics steps run so far.
    pub fn physics_steps(&self) -> u64 {
        self.physics.steps
    }
}

impl ObservedWorld for PhysicsWorld {
    fn state(&self) -> &WorldState {
        &self.state.world
    }

    /// Ends a tick: applies grasps and releases to physics, steps it while needed, and
    /// returns this tick's (TCP travel, base travel), resetting them.
    fn end_tick(&mut self) -> (f64, f64) {
        if self.failed.is_some() {
            return (0.0, 0.0);
        }
        let (physics, state) = (&mut self.physics, &mut self.state);
        let step = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| physics.sync(state)));
        if let Err(payload) = step {
            self.failed = Some(panic_message(payload.as_ref()));
            return (0.0, 0.0);
        }
        let travel = (self.state.tcp_travel, self.state.base_travel);
        self.state.tcp_travel = 0.0;
        self.state.base_travel = 0.0;
        travel
    }

    /// Rebuilds the start from the shared scene and geometry (cheaper than keeping a clone
    /// of a rapier world per episode).
    fn reset(&mut self) {
        *self = PhysicsWorld::with_geometry(self.scene.clone(), self.geometry.clone());
    }
}

impl World for PhysicsWorld {
    fn check(&mut self, id: NodeId, condition: &Leaf) -> Result<bool, WorldError> {
        self.refuse_if_failed()?;
        check(&self.scene, &self.state.world, id, condition)
    }

    fn start(&mut self, id: NodeId, action: &Leaf) -> Result<ActionOutcome, WorldError> {
        self.refuse_if_failed()?;
        match Skill::plan(action, &self.state, &self.geometry) {
            Ok(skill) => {
                self.running.insert(id, skill);
                self.resume(id, action)
            }
            Err(message) => Ok(ActionOutcome::Failure(message)),
        }
    }

    fn resume(&mut self, id: NodeId, action: &Leaf) -> Result<ActionOutcome, WorldError> {
        self.refuse_if_failed()?;
        let Some(skill) = self.running.get_mut(&id) else {
            return self.start(id, action);
        };
        let p = skill.tick(&mut self.state, &self.geometry, self.scene.timing.tick);
        if p != Progress::Running {
            self.running.remove(&id);
        }
        Ok(outcome(p))
    }

    fn halt(&mut self, id: NodeId, _: &Leaf) {
        self.running.remove(&id);
    }
}

/// The kinematic planning world: skills complete at once when feasible and fail with the
/// same messages as in physics otherwise (reach, blocked object, held object, base path).
#[derive(Debug, Clone)]
pub struct PlanningWorld {
    scene: Arc<Scene>,
    geometry: Arc<Geometry>,
    state: SimState,
}

impl PlanningWorld {
    /// The start of `scene`.
    pub fn new(scene: Arc<Scene>) -> Self {
        PlanningWorld {
            state: SimState::new(&scene),
            geometry: Arc::new(Geometry::new(&scene)),
            scene,
        }
    }

    /// The robot and the objects now.
    pub fn sim_state(&self) -> &SimState {
        &self.state
    }
}

impl World for PlanningWorld {
    fn check(&mut self, id: NodeId, condition: &Leaf) -> Result<bool, WorldError> {
        check(&self.scene, &self.state.world, id, condition)
    }

    fn start(&mut self, _: NodeId, action: &Leaf) -> Result<ActionOutcome, WorldError> {
        Ok(match Skill::plan(action, &self.state, &self.geometry) {
            Ok(mut skill) => outcome(skill.complete(&mut self.state, &self.geometry)),
            Err(message) => ActionOutcome::Failure(message),
        })
    }
}
