//! A scripted part for the tests of `bt_assistant::Together`: its best score follows a
//! script, and it records what it was told (inits, focus, injected trees).

#![allow(dead_code, reason = "each test crate uses a part of the helpers")]
#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_assistant::{Together, TogetherParams};
use bt_core::params::ParamGuard;
use bt_core::prelude::*;
use bt_core::score::GoalStatus;
use std::sync::{Arc, Mutex};

/// What a scripted part was told from outside.
#[derive(Debug, Default)]
pub(crate) struct Told {
    pub(crate) inits: Vec<String>,
    pub(crate) init_trees: Vec<BehaviorTree>,
    /// The subtrees each init confined the part to (empty: the whole tree).
    pub(crate) focus: Vec<Vec<String>>,
    pub(crate) injected: Vec<String>,
}

/// A part whose best score after its k-th step is `scores[k]` (the last one repeated), its
/// tree a one-leaf Sequence naming its score.
pub(crate) struct Scripted {
    name: &'static str,
    scores: Vec<f64>,
    /// The work each step reports besides its one episode.
    work: f64,
    steps: usize,
    best: Option<Candidate>,
    told: Arc<Mutex<Told>>,
    /// The tree and goals of every best instead of a leaf naming the score.
    shape: Option<(BehaviorTree, Vec<GoalStatus>)>,
}

pub(crate) fn tree(label: &str) -> BehaviorTree {
    BehaviorTree::new(Node::sequence(vec![Node::leaf(Leaf::action(label, []))])).unwrap()
}

pub(crate) fn label(t: &BehaviorTree) -> String {
    format!("{t:?}")
}

impl Suggester for Scripted {
    fn init(&mut self, seed: &BehaviorTree) -> Result<(), CoreError> {
        let mut told = self.told.lock().unwrap();
        told.inits.push(label(seed));
        told.init_trees.push(seed.clone());
        told.focus.push(Vec::new());
        Ok(())
    }
    fn init_focused(&mut self, seed: &BehaviorTree, focus: &[NodeId]) -> Result<(), CoreError> {
        self.init(seed)?;
        let shown = focus
            .iter()
            .map(|id| show(&BehaviorTree::new(seed.find(*id).unwrap().clone()).unwrap()))
            .collect();
        *self.told.lock().unwrap().focus.last_mut().unwrap() = shown;
        Ok(())
    }
    fn step(&mut self) -> Result<StepReport, CoreError> {
        let score = self.scores[self.steps.min(self.scores.len() - 1)];
        self.steps += 1;
        if self.best.as_ref().is_none_or(|b| score > b.score.value) {
            let (tree, goals) = match &self.shape {
                Some((t, g)) => (t.clone(), g.clone()),
                None => (tree(&format!("{}_{score}", self.name)), vec![]),
            };
            let score = Score {
                value: score,
                goals,
                ..Score::default()
            };
            self.best = Some(Candidate { tree, score });
        }
        let mut report = StepReport {
            evaluations: 1,
            work: self.work,
            ..StepReport::default()
        };
        report.metrics.insert("step".into(), self.steps as f64);
        Ok(report)
    }
    fn best(&self) -> Option<&Candidate> {
        self.best.as_ref()
    }
    fn inject(&mut self, tree: &BehaviorTree) -> Result<bool, CoreError> {
        self.told.lock().unwrap().injected.push(label(tree));
        Ok(true)
    }
    fn snapshot(&self) -> Option<serde_json::Value> {
        Some(serde_json::json!({ "steps": self.steps }))
    }
    fn restore(&mut self, snapshot: &serde_json::Value) -> Result<(), CoreError> {
        self.steps = snapshot["steps"].as_u64().unwrap() as usize;
        Ok(())
    }
}

pub(crate) type Parts = (bt_assistant::Part<'static>, Arc<Mutex<Told>>);

pub(crate) fn part(name: &'static str, scores: &[f64]) -> Parts {
    costly_part(name, scores, 0.0)
}

/// A part whose every step also reports `work` episodes' worth of computing.
pub(crate) fn costly_part(name: &'static str, scores: &[f64], work: f64) -> Parts {
    scripted(name, scores, work, None)
}

/// A part whose every best is `shape`'s tree and goals (with its own score).
pub(crate) fn shaped_part(
    name: &'static str,
    scores: &[f64],
    shape: (BehaviorTree, Vec<GoalStatus>),
) -> Parts {
    scripted(name, scores, 0.0, Some(shape))
}

pub(crate) fn scripted(
    name: &'static str,
    scores: &[f64],
    work: f64,
    shape: Option<(BehaviorTree, Vec<GoalStatus>)>,
) -> Parts {
    let told = Arc::new(Mutex::new(Told::default()));
    let s = Scripted {
        name,
        scores: scores.to_vec(),
        work,
        steps: 0,
        best: None,
        told: told.clone(),
        shape,
    };
    ((name.to_string(), Box::new(s)), told)
}

/// Runs `steps` steps; the part of each.
pub(crate) fn run(t: &mut Together<'_>, steps: usize) -> Vec<String> {
    t.init(&tree("seed")).unwrap();
    (0..steps)
        .map(|_| {
            t.step().unwrap();
            t.last_part().unwrap().to_string()
        })
        .collect()
}

/// Whether a BO of `bo`'s scores, patience 3, moves to `wanted` within 60 steps beside `gp`.
pub(crate) fn bo_moves_to(
    gp: bt_assistant::Part<'static>,
    bo: &[f64],
    params: TogetherParams,
    wanted: &BehaviorTree,
) -> bool {
    let (b, bo_told) = part("bo", bo);
    let mut t = Together::new(params.patience(3).check().unwrap(), gp, b);
    run(&mut t, 60);
    let inits = bo_told.lock().unwrap().inits.clone();
    inits.contains(&label(wanted))
}

/// Goal a holds, goal b as given.
pub(crate) fn goals_a_and(b_holds: bool) -> Vec<GoalStatus> {
    let goal = |goal: &str, holds| GoalStatus {
        goal: goal.into(),
        holds,
    };
    vec![
        goal("\"a\" in \"bowl\"?", true),
        goal("\"b\" in \"bowl\"?", b_holds),
    ]
}

pub(crate) fn study_tree(text: &str) -> BehaviorTree {
    let origin = Origin::Text("the test".into());
    bt_core::format::string::from_str(text, &NodeLibrary::study(), &origin).unwrap()
}

pub(crate) fn show(t: &BehaviorTree) -> String {
    bt_core::format::string::to_string(t, &NodeLibrary::study())
}
