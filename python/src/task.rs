//! `betr.Task` and `betr.Score`: one of the study's tasks (or a scene file) in rigid-body
//! physics, its episodes scored as the `simulate` example scores them, one at a time or in
//! batches on threads of their own with the GIL released.

use crate::errors::{SimulationError, TaskError, tree_error};
use crate::tree::{Library, Tree};
use bt_assistant::StudyTask;
use bt_core::format::string::leaf_to_string;
use bt_core::param_vector::{Decoding, decode, encode, variables};
use bt_core::prelude::*;
use bt_sim::TaskSimulator;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::collections::BTreeMap;
use std::sync::Arc;

/// Episodes run between two looks for Ctrl-C in a batch: KeyboardInterrupt ends a batch
/// within about 0.1 s (cubes_and_bowl) to 0.6 s (tableware) on two threads, and a batch of
/// up to 256 runs in one go.
const BATCH_CHUNK: usize = 256;

/// One optimisable parameter component: node id, parameter, component, lower and upper
/// bound, coarse grid (0 when continuous).
pub(crate) type VariableRow = (u32, String, usize, f64, f64, f64);

/// `vars` as rows for Python.
pub(crate) fn variable_rows(vars: &[bt_core::param_vector::Variable]) -> Vec<VariableRow> {
    vars.iter()
        .map(|v| {
            (
                v.node.0,
                v.param.clone(),
                v.component,
                v.lower,
                v.upper,
                v.grid,
            )
        })
        .collect()
}

/// How one episode did, as `simulate --json` reports it.
#[pyclass(module = "betr._betr", frozen, get_all)]
#[derive(Clone)]
pub struct Score {
    /// The score optimisers maximise (against the goals scored, the task's by default).
    score: f64,
    /// The score against the task's ground-truth goals.
    true_score: f64,
    /// The true score on the study's scale (0: a two-node tree failing at once, 100: the
    /// study's best), None for tasks without a study figure.
    normalised: Option<f64>,
    /// Whether every goal scored (the user's in a session, the task's own otherwise)
    /// holds at the end.
    success: bool,
    /// Ticks run.
    ticks: u64,
    /// How the episode ended: "success", "failure" or "timeout".
    end: Option<String>,
    /// The score's terms, by name, summing to `score`.
    breakdown: BTreeMap<String, f64>,
    /// Other figures of the episode (e.g. "net_score").
    metrics: BTreeMap<String, f64>,
    /// Per goal scored (string form), whether it holds at the end.
    goals: Vec<(String, bool)>,
    /// Per goal of the task's own ground truth, whether it holds at the end (the same as
    /// `goals` outside a session with goals of the user's own).
    true_goals: Vec<(String, bool)>,
    /// The world's message for the first action that failed, if one did (`Task` episodes).
    failure: Option<String>,
    /// That action in the string form.
    failed_action: Option<String>,
}

impl Score {
    pub(crate) fn new(
        s: &bt_core::score::Score,
        normaliser: Option<&bt_score::Normaliser>,
    ) -> Score {
        let truth = s.truth.as_ref().map_or(&s.goals, |t| &t.goals);
        let pairs = |gs: &[bt_core::score::GoalStatus]| -> Vec<(String, bool)> {
            gs.iter().map(|g| (g.goal.clone(), g.holds)).collect()
        };
        Score {
            score: s.value,
            true_score: s.true_score(),
            normalised: normaliser.and_then(|n| n.normalise(s.true_score())),
            success: !s.goals.is_empty() && s.goals.iter().all(|g| g.holds),
            ticks: s.ticks,
            end: s
                .end
                .and_then(|e| serde_json::to_value(e).ok())
                .and_then(|v| v.as_str().map(str::to_owned)),
            breakdown: s.breakdown.clone(),
            metrics: s.metrics.clone(),
            goals: pairs(&s.goals),
            true_goals: pairs(truth),
            failure: None,
            failed_action: None,
        }
    }
}

#[pymethods]
impl Score {
    /// The number of goals scored that hold at the end.
    #[getter]
    fn goals_reached(&self) -> usize {
        self.goals.iter().filter(|g| g.1).count()
    }

    fn __repr__(&self) -> String {
        format!(
            "Score(score={:.2}, true_score={:.2}, goals {}/{}, ticks={}, end={})",
            self.score,
            self.true_score,
            self.goals_reached(),
            self.goals.len(),
            self.ticks,
            self.end.as_deref().unwrap_or("none")
        )
    }
}

/// One of the study's tasks (a shipped name such as "cubes_and_bowl", or a scene file):
/// its physics world, goals and scorer.
#[pyclass(module = "betr._betr", frozen)]
pub struct Task {
    sim: TaskSimulator,
    study: StudyTask,
    normaliser: Option<bt_score::Normaliser>,
    library: Arc<NodeLibrary>,
}

/// `tree` as a tree of `task`: a `Tree`, or text in the string form read against the
/// task's library.
fn tree_of(task: &Task, tree: &Bound<'_, PyAny>) -> PyResult<BehaviorTree> {
    if let Ok(t) = tree.cast::<Tree>() {
        return Ok(t.get().tree.clone());
    }
    if let Ok(text) = tree.extract::<String>() {
        let t = Tree::read(
            tree.py(),
            &text,
            Format::StringForm,
            task.library.clone(),
            &Origin::Text("string form".into()),
        )?;
        return Ok(t.tree);
    }
    Err(PyValueError::new_err(format!(
        "a tree is a betr.Tree or a string form, not {}",
        tree.get_type().name()?
    )))
}

impl Task {
    /// `score` for Python, its first failed action in the string form.
    fn score(&self, tree: &BehaviorTree, score: &bt_core::score::Score) -> Score {
        let mut out = Score::new(score, self.normaliser.as_ref());
        if let Some(f) = &score.first_failure {
            out.failed_action = tree
                .find(f.id)
                .and_then(Node::as_leaf)
                .map(|l| leaf_to_string(l, &self.library));
            out.failure = Some(f.message.clone());
        }
        out
    }
}

#[pymethods]
impl Task {
    /// Loads a task by name ("cubes_and_bowl", "tableware", "trashpicking", ...) or a scene
    /// file (JSON or TOML).
    #[new]
    fn new(name_or_path: &str) -> PyResult<Task> {
        let sim = TaskSimulator::load(name_or_path)
            .map_err(|e| TaskError::new_err(format!("{name_or_path}: {e}")))?;
        let study = StudyTask::new(sim.scene().clone());
        Ok(Task {
            normaliser: sim.normaliser(),
            library: Arc::new(sim.library().clone()),
            study,
            sim,
        })
    }

    /// The task's name.
    #[getter]
    fn name(&self) -> String {
        self.sim.scene().name.clone()
    }

    /// The task's goals as the study told them to people.
    #[getter]
    fn goal_text(&self) -> String {
        self.sim.scene().goal_text.clone()
    }

    /// The task's node library (what its robot can do).
    #[getter]
    fn library(&self) -> Library {
        Library {
            inner: self.library.clone(),
        }
    }

    /// Reads a tree in `format` against the task's library.
    #[pyo3(signature = (text, format = "string"))]
    fn parse(&self, py: Python<'_>, text: &str, format: &str) -> PyResult<Tree> {
        let format = crate::tree::format_named(format)?;
        Tree::read(
            py,
            text,
            format,
            self.library.clone(),
            &Origin::Text("tree".into()),
        )
    }

    /// One episode of `tree` (a `Tree` or a string form), scored: the figures `cargo run
    /// --example simulate -- --json` prints for it.
    fn simulate(&self, py: Python<'_>, tree: &Bound<'_, PyAny>) -> PyResult<Score> {
        let tree = tree_of(self, tree)?;
        self.sim
            .check_tree(&tree)
            .map_err(|e| tree_error(py, &e.into()))?;
        py.detach(|| self.sim.episode(&tree, &mut self.sim.scorer(None)))
            .map(|s| self.score(&tree, &s))
            .map_err(|e| SimulationError::new_err(e.to_string()))
    }

    /// One episode of each tree, on `threads` threads (all cores by default; bt-sim's
    /// `run_batch`) with the GIL released; the scores in input order, each the one
    /// `simulate` gives. Ctrl-C ends the
    /// batch with KeyboardInterrupt within one chunk of episodes.
    #[pyo3(signature = (trees, threads = None))]
    fn simulate_batch(
        &self,
        py: Python<'_>,
        trees: Vec<Bound<'_, PyAny>>,
        threads: Option<usize>,
    ) -> PyResult<Vec<Score>> {
        let threads = threads.unwrap_or_else(|| {
            std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
        });
        let mut parsed = Vec::with_capacity(trees.len());
        for (i, t) in trees.iter().enumerate() {
            let tree = tree_of(self, t).map_err(|e| prefixed(py, e, i))?;
            self.sim
                .check_tree(&tree)
                .map_err(|e| prefixed(py, tree_error(py, &e.into()), i))?;
            parsed.push(tree);
        }
        let mut scores = Vec::with_capacity(parsed.len());
        for (c, chunk) in parsed.chunks(BATCH_CHUNK).enumerate() {
            py.check_signals()?;
            let results =
                py.detach(|| self.sim.run_batch(chunk, || self.sim.scorer(None), threads));
            for (k, (r, tree)) in results.into_iter().zip(chunk).enumerate() {
                let s = r.map_err(|e| {
                    SimulationError::new_err(format!("tree {}: {e}", c * BATCH_CHUNK + k))
                })?;
                scores.push(self.score(tree, &s));
            }
        }
        Ok(scores)
    }

    /// The episode tick by tick as JSON (every `every`-th tick and the last): what the
    /// editor replays. `betr.Task.replay` turns it into frames.
    #[pyo3(signature = (tree, every = 1))]
    fn replay_json(&self, py: Python<'_>, tree: &Bound<'_, PyAny>, every: u64) -> PyResult<String> {
        let tree = tree_of(self, tree)?;
        let replay = py
            .detach(|| bt_assistant::replay(&self.study, &tree, every))
            .map_err(|e| match e {
                CoreError::Invalid { .. } | CoreError::Param(_) => tree_error(py, &e),
                _ => SimulationError::new_err(e.to_string()),
            })?;
        serde_json::to_string(&replay).map_err(|e| SimulationError::new_err(e.to_string()))
    }

    /// The tree's optimisable parameters (neither locked nor goal conditions), in tree
    /// order: (node id, parameter, component, lower, upper, grid) each.
    fn variables(&self, tree: &Bound<'_, PyAny>) -> PyResult<Vec<VariableRow>> {
        let tree = tree_of(self, tree)?;
        Ok(variable_rows(&variables(&tree, &self.library)))
    }

    /// The tree's parameter vector, each variable scaled to [0, 1] by its bounds.
    fn encode(&self, tree: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
        let tree = tree_of(self, tree)?;
        Ok(encode(&tree, &variables(&tree, &self.library)))
    }

    /// The tree with the parameter vector `x` put back (moved values rounded to `decimals`
    /// and snapped to coarse grids such as the study's quarter-turn angles, as BO does).
    #[pyo3(signature = (tree, x, decimals = Some(2), snap = true))]
    fn decode(
        &self,
        py: Python<'_>,
        tree: &Bound<'_, PyAny>,
        x: Vec<f64>,
        decimals: Option<i32>,
        snap: bool,
    ) -> PyResult<Tree> {
        let tree = tree_of(self, tree)?;
        let vars = variables(&tree, &self.library);
        if x.len() != vars.len() {
            return Err(PyValueError::new_err(format!(
                "x has {} values; the tree has {} variables",
                x.len(),
                vars.len()
            )));
        }
        if let Some((i, v)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "x[{i}] is {v}: not a number"
            )));
        }
        let decoding = Decoding {
            decimals,
            snap_coarse: snap,
        };
        let out = decode(&tree, &vars, &x, decoding, &self.library);
        bt_core::validate::validate(&out, &self.library).map_err(|e| tree_error(py, &e))?;
        Ok(Tree::new(out, self.library.clone()))
    }

    fn __repr__(&self) -> String {
        format!("Task({:?})", self.sim.scene().name)
    }
}

/// `e` with "tree `i`: " before its message, keeping its type.
fn prefixed(py: Python<'_>, e: PyErr, i: usize) -> PyErr {
    let message = format!("tree {i}: {}", e.value(py));
    let value = e.value(py);
    let _ = value.setattr("args", (message,));
    e
}
