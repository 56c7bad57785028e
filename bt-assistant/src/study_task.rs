//! The study's tasks as a [`Domain`]: bt-sim's physics world and bt-score's scorer
//! (feature `study-tasks`).

use crate::domain::{Domain, GoalPreview};
use bt_core::goals::SceneInfo;
use bt_core::prelude::*;
use bt_core::scenes::MultiSceneSimulator;
use bt_score::{Normaliser, StudyScorer};
use bt_sim::scene_svg;
use bt_sim::{PlanningWorld, Scene, TaskSimulator};
use bt_sim::{planned_defaults, scene_info};
use std::sync::Arc;

/// One of the study's tasks (or any scene file bt-sim reads).
pub struct StudyTask {
    scene: Arc<Scene>,
    sim: TaskSimulator,
    /// What trees are scored in: the scene's sampled variations, or the scene alone.
    scenes: MultiSceneSimulator<TaskSimulator>,
    info: SceneInfo,
    defaults: Box<dyn Fn(&mut Leaf) + Send + Sync>,
    normaliser: Option<Normaliser>,
}

impl std::fmt::Debug for StudyTask {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StudyTask")
            .field("task", &self.scene.name)
            .finish()
    }
}

impl StudyTask {
    /// A shipped task by name, or a scene file (JSON or TOML).
    pub fn load(name_or_path: &str) -> Result<Self, CoreError> {
        Ok(Self::new(
            Scene::load(name_or_path).map_err(CoreError::from)?,
        ))
    }

    /// The task of `scene`.
    pub fn new(scene: Scene) -> Self {
        let sim = TaskSimulator::new(scene.clone());
        // A checked scene always has its samples (Scene::check draws them); an unchecked
        // one whose variations cannot be drawn is scored in itself.
        let scenes = TaskSimulator::sampled(&scene)
            .unwrap_or_else(|_| MultiSceneSimulator::single(TaskSimulator::new(scene.clone())));
        StudyTask {
            scenes,
            info: scene_info(&scene),
            defaults: Box::new(planned_defaults(&scene)),
            normaliser: sim.normaliser(),
            scene: Arc::new(scene),
            sim,
        }
    }

    /// The scene.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The physics simulator (for pictures and step-by-step runs).
    pub fn task_simulator(&self) -> &TaskSimulator {
        &self.sim
    }
}

impl Domain for StudyTask {
    type Simulator = MultiSceneSimulator<TaskSimulator>;
    type Scorer = StudyScorer;
    type PlanningWorld = PlanningWorld;

    fn name(&self) -> &str {
        &self.scene.name
    }
    fn library(&self) -> &NodeLibrary {
        self.sim.library()
    }
    fn simulator(&self) -> &MultiSceneSimulator<TaskSimulator> {
        &self.scenes
    }
    fn scorer(&self, goals: Option<&BehaviorTree>) -> StudyScorer {
        self.sim.scorer(goals)
    }
    fn planning_world(&self) -> PlanningWorld {
        PlanningWorld::new(self.scene.clone())
    }
    fn held(&self, world: &PlanningWorld) -> Option<String> {
        world.sim_state().world.held.clone()
    }
    fn scene_info(&self) -> SceneInfo {
        self.info.clone()
    }
    fn planned_defaults(&self, action: &mut Leaf) {
        (self.defaults)(action)
    }
    fn has_benchmark(&self) -> bool {
        true
    }
    fn normalise(&self, true_score: f64) -> Option<f64> {
        self.normaliser.and_then(|n| n.normalise(true_score))
    }
    fn picture(&self, tree: &BehaviorTree, tick: u64) -> Result<Option<String>, CoreError> {
        let mut episode = self.sim.start(tree)?;
        while episode.observation().tick < tick && episode.end().is_none() {
            episode.tick()?;
        }
        let at = episode.observation().tick;
        let label = format!("tick {at}");
        let state = episode.world().sim_state();
        Ok(Some(scene_svg(
            &self.scene,
            state,
            &self.sim.true_goals(),
            &label,
        )))
    }
    fn preview(&self, goals: &BehaviorTree) -> Result<Option<GoalPreview>, CoreError> {
        let leaves: Vec<Leaf> = goals
            .root()
            .preorder()
            .iter()
            .filter_map(|n| n.as_leaf())
            .filter(|l| l.kind == LeafKind::Condition)
            .cloned()
            .collect();
        let p = bt_sim::goal_preview(&self.scene, &leaves)?;
        let pose = |(name, position, yaw): &(String, [f64; 3], f64)| ObjectState {
            name: name.clone(),
            position: *position,
            yaw: *yaw,
        };
        Ok(Some(GoalPreview {
            moved: p.moved.iter().map(pose).collect(),
            objects: p.state.world.objects.clone(),
            svg: Some(p.svg),
        }))
    }
}
