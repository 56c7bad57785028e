//! Episodes: a tree ticked in the physics world every 0.2 s under the study's end rules,
//! each tick's observation streamed to a scorer; and the step-by-step session for editors.

use crate::binding::{check_leaf, goals_of_tree, true_goals};
use crate::error::SimError;
use crate::recording::Recording;
use crate::resume::{self, ResumeStats};
use crate::scene::Scene;
use crate::state::Geometry;
use crate::worlds::PhysicsWorld;
use bt_core::prelude::*;
use bt_core::scenes::{Aggregate, MultiSceneSimulator};
use bt_core::world_episode::WorldEpisode;
use bt_score::{Goal, Normaliser, StudyScorer, study_best};
use std::sync::Arc;

/// Runs trees in one task's physics world.
#[derive(Debug, Clone)]
pub struct TaskSimulator {
    scene: Arc<Scene>,
    library: NodeLibrary,
    geometry: Arc<Geometry>,
    /// The ground truth, parsed once: every episode's scorer needs it.
    truth: Arc<Vec<Goal>>,
}

impl TaskSimulator {
    /// A simulator for `scene` with the task's node library ([`Scene::library`]: the
    /// study's, restricted to the scene's skills; a checked scene names only known ones).
    pub fn new(scene: Scene) -> Self {
        let scene = Arc::new(scene);
        TaskSimulator {
            geometry: Arc::new(Geometry::new(&scene)),
            truth: Arc::new(true_goals(&scene)),
            library: scene.library().unwrap_or_else(|_| NodeLibrary::study()),
            scene,
        }
    }

    /// A simulator for a shipped task or a scene file.
    pub fn load(name_or_path: &str) -> Result<Self, SimError> {
        Ok(Self::new(Scene::load(name_or_path)?))
    }

    /// The scene.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The node library trees are checked against.
    pub fn library(&self) -> &NodeLibrary {
        &self.library
    }

    /// The task's ground-truth goals as score goals.
    pub fn true_goals(&self) -> Vec<Goal> {
        self.truth.to_vec()
    }

    /// A scorer whose user goals are `goals` (a tree of conditions); `None` scores against
    /// the ground truth.
    pub fn scorer(&self, goals: Option<&BehaviorTree>) -> StudyScorer {
        let truth = self.true_goals();
        let user = goals.map_or_else(|| truth.clone(), |g| goals_of_tree(&self.scene, g));
        StudyScorer::new(
            user,
            truth,
            self.scene.score.weights,
            self.scene.score.tolerances,
        )
    }

    /// The study's normalisation for this task: "worst" recomputed here (a two-node tree
    /// failing at once), "best" the study's figure. `None` for tasks without a study figure.
    pub fn normaliser(&self) -> Option<Normaliser> {
        let best = study_best(&self.scene.name).or(self.scene.best_score)?;
        let worst = self.worst_score()?;
        Some(Normaliser { worst, best })
    }

    /// The simulator trees of `scene` are scored in: one per scene of [`Scene::samples`]
    /// (the scene alone when it asks for no sampling), combined by the sampling's aggregate.
    pub fn sampled(scene: &Scene) -> Result<MultiSceneSimulator<TaskSimulator>, SimError> {
        let aggregate = scene.sampling.map_or(Aggregate::Mean, |s| s.aggregate);
        let sims = scene
            .samples()?
            .into_iter()
            .map(TaskSimulator::new)
            .collect();
        Ok(MultiSceneSimulator::new(sims, aggregate)?)
    }

    /// The true score of a two-node tree that fails on its first tick, over the scenes
    /// trees are scored in (the assistant's, [`TaskSimulator::sampled`]).
    pub fn worst_score(&self) -> Option<f64> {
        let name = self.scene.objects.iter().find(|o| o.movable)?.name.clone();
        let leaf = Leaf::condition("grasped", [("target_object", ParamValue::Object(name))]);
        let tree = BehaviorTree::new(Node::sequence(vec![Node::leaf(leaf)])).ok()?;
        let scenes = Self::sampled(&self.scene).ok()?;
        let score = scenes.episode(&tree, &mut self.scorer(None)).ok()?;
        Some(score.true_score())
    }

    /// An episode of `tree` that replays `parent`'s recording while its action calls match
    /// and simulates from the parent's last snapshot before they differ
    /// ([`Simulator::traced_episode`], `docs/resume.md`), with how many ticks it replayed.
    /// The score is [`Simulator::episode`]'s, bit for bit; a panic in physics is caught as
    /// there.
    ///
    /// ```
    /// use bt_core::prelude::*;
    /// use bt_sim::TaskSimulator;
    ///
    /// let sim = TaskSimulator::load("cubes_and_bowl")?;
    /// let tree = |text: &str| import(text, sim.library(), Format::StringForm, &Origin::Code).map(|t| t.tree);
    /// let parent = tree(r#"s( grasp "green cube"! place "green cube" in "bowl"! grasp "red cube"! )"#)?;
    /// let child = tree(r#"s( grasp "green cube"! place "green cube" in "bowl"! grasp "blue cube"! )"#)?;
    /// let (_, trace, _) = sim.resumed_episode(&parent, None, true, &mut sim.scorer(None))?;
    /// let (score, _, stats) = sim.resumed_episode(&child, trace.as_ref(), false, &mut sim.scorer(None))?;
    /// // The child's first two actions were the parent's: replayed, not simulated.
    /// assert!(stats.replayed > 0);
    /// assert_eq!(score, sim.episode(&child, &mut sim.scorer(None))?);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn resumed_episode(
        &self,
        tree: &BehaviorTree,
        parent: Option<&Trace>,
        record: bool,
        scorer: &mut dyn Scorer,
    ) -> Result<(Score, Option<Trace>, ResumeStats), CoreError> {
        let exec = self.executor(tree)?;
        let parent = parent.and_then(|p| p.get::<Recording>());
        let run = std::panic::AssertUnwindSafe(|| {
            resume::episode(&self.scene, &self.geometry, exec, parent, record, scorer)
        });
        let (score, recording, stats) =
            std::panic::catch_unwind(run).unwrap_or_else(|payload| Err(self.panicked(payload)))?;
        Ok((score, recording.map(Trace::new), stats))
    }

    /// The state a recording episode ended in ([`TaskSimulator::resumed_episode`] with
    /// `record`); `None` for another simulator's trace.
    pub fn recorded_end(trace: &Trace) -> Option<&WorldState> {
        Some(&trace.get::<Recording>()?.ticks.last()?.state)
    }

    /// `tree` as an executor, checked against the library and (each distinct leaf once, in
    /// pre-order: the same first error as a walk of the tree) the scene's objects.
    fn executor(&self, tree: &BehaviorTree) -> Result<Executor, CoreError> {
        let exec = Executor::new(tree, &self.library)?;
        for (id, leaf) in exec.distinct_leaves() {
            check_leaf(&self.scene, &self.library, id, leaf)?;
        }
        Ok(exec)
    }

    /// The error of an episode that panicked in physics.
    fn panicked(&self, payload: Box<dyn std::any::Any + Send>) -> CoreError {
        CoreError::Method {
            method: "physics",
            message: format!(
                "the episode panicked in scene {:?}: {}",
                self.scene.name,
                crate::worlds::panic_message(payload.as_ref())
            ),
        }
    }

    /// Checks `tree` against the library and this scene's objects.
    pub fn check_tree(&self, tree: &BehaviorTree) -> Result<(), SimError> {
        bt_core::validate::validate(tree, &self.library)?;
        self.check_objects(tree)
    }

    /// Checks the objects `tree`'s leaves name against this scene.
    fn check_objects(&self, tree: &BehaviorTree) -> Result<(), SimError> {
        for n in tree.root().preorder() {
            if let Some(leaf) = n.as_leaf() {
                check_leaf(&self.scene, &self.library, n.id(), leaf)?;
            }
        }
        Ok(())
    }
}

/// One episode in physics, tick by tick: bt-core's [`WorldEpisode`] over a
/// [`PhysicsWorld`] (reset rebuilds the world from the shared geometry).
pub type PhysicsEpisode = WorldEpisode<PhysicsWorld>;

impl Simulator for TaskSimulator {
    type Episode = PhysicsEpisode;

    fn check_leaf(&self, leaf: &Leaf) -> Result<(), CoreError> {
        Ok(check_leaf(&self.scene, &self.library, NodeId(0), leaf)?)
    }

    fn start(&self, tree: &BehaviorTree) -> Result<PhysicsEpisode, CoreError> {
        // Executor::new validates against the library; only the objects are left to check.
        let exec = self.executor(tree)?;
        let world = PhysicsWorld::with_geometry(self.scene.clone(), self.geometry.clone());
        Ok(WorldEpisode::from_executor(
            exec,
            world,
            self.scene.tick_limit,
        ))
    }

    /// One episode; a panic inside the physics engine (parry3d on extreme geometry, say)
    /// is caught and becomes this episode's error instead of ending the batch or the
    /// caller's thread.
    fn episode(&self, tree: &BehaviorTree, scorer: &mut dyn Scorer) -> Result<Score, CoreError> {
        let run =
            std::panic::AssertUnwindSafe(|| bt_core::simulator::run_episode(self, tree, scorer));
        std::panic::catch_unwind(run).unwrap_or_else(|payload| Err(self.panicked(payload)))
    }

    /// [`TaskSimulator::resumed_episode`].
    fn traced_episode(
        &self,
        tree: &BehaviorTree,
        parent: Option<&Trace>,
        record: bool,
        scorer: &mut dyn Scorer,
    ) -> TracedRun {
        match self.resumed_episode(tree, parent, record, scorer) {
            Ok((score, trace, _)) => TracedRun {
                score: Ok(score),
                trace,
            },
            Err(e) => TracedRun::failed(e),
        }
    }

    /// Episodes of many trees on a rayon pool of `threads` threads; the results are in
    /// input order and bit-identical to a sequential run (each episode owns its world).
    fn run_batch<S, F>(
        &self,
        trees: &[BehaviorTree],
        make_scorer: F,
        threads: usize,
    ) -> Vec<Result<Score, CoreError>>
    where
        S: Scorer,
        F: Fn() -> S + Sync,
    {
        use rayon::prelude::*;
        let run = || {
            trees
                .par_iter()
                .map(|t| self.episode(t, &mut make_scorer()))
                .collect()
        };
        match rayon::ThreadPoolBuilder::new()
            .num_threads(threads.max(1))
            .build()
        {
            Ok(pool) => pool.install(run),
            // No threads to be had: run here, one after another.
            Err(_) => trees
                .iter()
                .map(|t| self.episode(t, &mut make_scorer()))
                .collect(),
        }
    }
}
