//! Episodes: a tree ticked in the physics world every 0.2 s under the study's end rules,
//! each tick's observation streamed to a scorer; and the step-by-step session for editors.

use crate::error::SimError;
use crate::resolve::{check_leaf, goals_of_tree, true_goals};
use crate::scene::Scene;
use crate::state::Geometry;
use crate::worlds::PhysicsWorld;
use bt_core::prelude::*;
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
    /// A simulator for `scene` with the study's node library.
    pub fn new(scene: Scene) -> Self {
        let scene = Arc::new(scene);
        TaskSimulator {
            geometry: Arc::new(Geometry::new(&scene)),
            truth: Arc::new(true_goals(&scene)),
            scene,
            library: NodeLibrary::study(),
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
        let best = study_best(&self.scene.name)?;
        let worst = self.worst_score()?;
        Some(Normaliser { worst, best })
    }

    /// The true score of a two-node tree that fails on its first tick.
    pub fn worst_score(&self) -> Option<f64> {
        let name = self.scene.objects.iter().find(|o| o.movable)?.name.clone();
        let leaf = Leaf::condition("grasped", [("target_object", ParamValue::Object(name))]);
        let tree = BehaviorTree::new(Node::sequence(vec![Node::leaf(leaf)])).ok()?;
        let mut scorer = self.scorer(None);
        self.episode(&tree, &mut scorer).ok()?;
        scorer.last_report().map(|r| r.true_score)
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

/// One episode, tick by tick.
#[derive(Debug)]
pub struct Episode {
    scene: Arc<Scene>,
    geometry: Arc<Geometry>,
    world: PhysicsWorld,
    fresh: Executor,
    exec: Executor,
    rule: EndRule,
    limit: u64,
    end: Option<EpisodeEnd>,
    size: usize,
    depth: usize,
    travel: (f64, f64),
    running: Option<usize>,
    previous: Option<usize>,
}

impl Episode {
    /// The world now.
    pub fn world(&self) -> &PhysicsWorld {
        &self.world
    }

    /// Ticks run.
    pub fn ticks(&self) -> u64 {
        self.exec.report().tick
    }

    /// A top-down picture of this moment, with the task's goals as outlines.
    pub fn picture(&self, label: &str) -> String {
        crate::picture::scene_svg(
            &self.scene,
            &self.world.state,
            &true_goals(&self.scene),
            label,
        )
    }
}

impl Simulator for TaskSimulator {
    type Session = Episode;

    fn session(&self, tree: &BehaviorTree) -> Result<Episode, CoreError> {
        // Executor::new validates against the library; only the objects are left to check.
        let exec = Executor::new(tree, &self.library)?;
        self.check_objects(tree)?;
        Ok(Episode {
            scene: self.scene.clone(),
            geometry: self.geometry.clone(),
            world: PhysicsWorld::with_geometry(self.scene.clone(), self.geometry.clone()),
            fresh: exec.clone(),
            exec,
            rule: EndRule::new(self.scene.tick_limit),
            limit: self.scene.tick_limit,
            end: None,
            size: tree.size(),
            depth: tree.depth(),
            travel: (0.0, 0.0),
            running: None,
            previous: None,
        })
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

impl SimSession for Episode {
    fn reset(&mut self) {
        self.world = PhysicsWorld::with_geometry(self.scene.clone(), self.geometry.clone());
        self.exec = self.fresh.clone();
        self.rule = EndRule::new(self.limit);
        self.end = None;
        self.travel = (0.0, 0.0);
        (self.running, self.previous) = (None, None);
    }

    fn tick(&mut self) -> Result<(), CoreError> {
        if self.end.is_some() {
            return Ok(());
        }
        let report = self.exec.tick(&mut self.world)?;
        let root = report.root.unwrap_or(Status::Failure);
        let tick = report.tick;
        self.previous = self.running;
        self.running = report.running_action;
        self.travel = self.world.end_tick();
        self.end = self.rule.update(tick, root);
        Ok(())
    }

    fn observation(&self) -> Observation<'_> {
        let r = self.exec.report();
        Observation {
            tick: r.tick,
            tick_limit: self.limit,
            root: r.root.unwrap_or(Status::Failure),
            size: self.size,
            depth: self.depth,
            failed_actions: r.failures.len(),
            running_action: self.running,
            previous_action: self.previous,
            tcp_travel: self.travel.0,
            base_travel: self.travel.1,
            world: &self.world.state.world,
            end: self.end,
        }
    }

    fn report(&self) -> &TickReport {
        self.exec.report()
    }

    fn end(&self) -> Option<EpisodeEnd> {
        self.end
    }
}
