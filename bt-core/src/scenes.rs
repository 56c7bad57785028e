//! One tree scored over many scenes: a [`Simulator`] over K simulators, e.g. K
//! seeded variations of one scene, whose score is the mean or a quantile of the K
//! episodes' scores, so an optimiser looks for a tree that works in all of them. Batches
//! run every (tree, scene) pair in parallel; results do not depend on the thread count.

use crate::error::CoreError;
use crate::score::{GoalStatus, Score, Scorer, Truth};
use crate::simulator::{Simulator, TracedRun, panicked, run_parallel};
use crate::trace::{SceneTraces, Trace};
use crate::tree::{BehaviorTree, Leaf};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// How the K episodes' scores make one.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Aggregate {
    /// The mean of every term; a goal holds when it holds in every scene.
    Mean,
    /// The episode at this quantile of the values (0 = the worst scene, 0.5 the median,
    /// nearest rank), reported whole.
    Quantile(f64),
}

/// A simulator over several scenes; see the module's documentation and
/// `tests/it/scenes.rs` (K noisy variations of a task's scene).
#[derive(Debug, Clone)]
pub struct MultiSceneSimulator<S> {
    scenes: Vec<S>,
    aggregate: Aggregate,
}

impl<S: Simulator> MultiSceneSimulator<S> {
    /// Scores over `scenes` (at least one) combined by `aggregate` (a quantile in [0, 1]).
    pub fn new(scenes: Vec<S>, aggregate: Aggregate) -> Result<Self, CoreError> {
        let bad = |message: String| CoreError::Invalid {
            path: "scenes".into(),
            message,
        };
        if scenes.is_empty() {
            return Err(bad(
                "a multi-scene simulator needs at least one scene".into()
            ));
        }
        if let Aggregate::Quantile(q) = aggregate
            && !(q.is_finite() && (0.0..=1.0).contains(&q))
        {
            return Err(bad(format!("quantile {q} is not a number from 0 to 1")));
        }
        Ok(MultiSceneSimulator { scenes, aggregate })
    }

    /// One scene: scores exactly as `sim` scores.
    pub fn single(sim: S) -> Self {
        MultiSceneSimulator {
            scenes: vec![sim],
            aggregate: Aggregate::Mean,
        }
    }

    /// The scenes, in order.
    pub fn scenes(&self) -> &[S] {
        &self.scenes
    }

    /// One tree's runs in every scene as one run: the scores combined (the first error
    /// wins), the traces kept per scene when `record`.
    fn combine_runs(&self, runs: Vec<TracedRun>, record: bool) -> TracedRun {
        let mut traces = Vec::with_capacity(runs.len());
        let mut scores = Vec::with_capacity(runs.len());
        for r in runs {
            traces.push(r.trace);
            scores.push(r.score);
        }
        TracedRun {
            score: scores
                .into_iter()
                .collect::<Result<Vec<_>, _>>()
                .map(|s| self.combine(s)),
            trace: (record && traces.iter().any(Option::is_some))
                .then(|| Trace::new(SceneTraces(traces))),
        }
    }

    /// One score from one per scene, in scene order (one scene: that score unchanged).
    pub fn combine(&self, mut scores: Vec<Score>) -> Score {
        if scores.len() == 1 {
            // One scene: its score as it is (no scene metrics).
            return scores.pop().unwrap_or_default();
        }
        let values: Vec<f64> = scores.iter().map(|s| s.value).collect();
        let k = values.len().max(1) as f64;
        let mean = values.iter().sum::<f64>() / k;
        let min = values.iter().copied().fold(f64::INFINITY, f64::min);
        let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let mut out = match self.aggregate {
            Aggregate::Mean => mean_score(&scores),
            Aggregate::Quantile(q) => {
                let mut order: Vec<usize> = (0..scores.len()).collect();
                order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
                let rank = ((q * k).ceil() as usize).clamp(1, scores.len().max(1)) - 1;
                order
                    .get(rank)
                    .and_then(|&i| scores.get(i).cloned())
                    .unwrap_or_default()
            }
        };
        for (key, v) in [
            ("scenes", k),
            ("scenes_mean", mean),
            ("scenes_min", min),
            ("scenes_max", max),
        ] {
            out.metrics.insert(key.to_string(), v);
        }
        out
    }
}

fn mean_of(maps: &[&BTreeMap<String, f64>]) -> BTreeMap<String, f64> {
    let mut sum: BTreeMap<String, f64> = BTreeMap::new();
    for m in maps {
        for (key, v) in m.iter() {
            *sum.entry(key.clone()).or_default() += v;
        }
    }
    let k = maps.len().max(1) as f64;
    sum.values_mut().for_each(|v| *v /= k);
    sum
}

/// Goals of the first score, each holding when it holds in every score.
fn all_hold(lists: &[&Vec<GoalStatus>]) -> Vec<GoalStatus> {
    let first = lists.first().map_or(&[][..], |l| l.as_slice());
    first
        .iter()
        .map(|g| GoalStatus {
            goal: g.goal.clone(),
            holds: lists
                .iter()
                .all(|l| l.iter().any(|h| h.goal == g.goal && h.holds)),
        })
        .collect()
}

fn mean_score(scores: &[Score]) -> Score {
    let k = scores.len().max(1) as f64;
    let worst = scores.iter().min_by(|a, b| a.value.total_cmp(&b.value));
    let truths: Vec<&Truth> = scores.iter().filter_map(|s| s.truth.as_ref()).collect();
    Score {
        value: scores.iter().map(|s| s.value).sum::<f64>() / k,
        breakdown: mean_of(&scores.iter().map(|s| &s.breakdown).collect::<Vec<_>>()),
        metrics: mean_of(&scores.iter().map(|s| &s.metrics).collect::<Vec<_>>()),
        ticks: (scores.iter().map(|s| s.ticks as f64).sum::<f64>() / k).round() as u64,
        end: worst.and_then(|s| s.end),
        goals: all_hold(&scores.iter().map(|s| &s.goals).collect::<Vec<_>>()),
        truth: (truths.len() == scores.len() && !truths.is_empty()).then(|| Truth {
            score: truths.iter().map(|t| t.score).sum::<f64>() / k,
            goals: all_hold(&truths.iter().map(|t| &t.goals).collect::<Vec<_>>()),
        }),
        // The worst scene's, as its end is.
        first_failure: worst.and_then(|s| s.first_failure.clone()),
    }
}

impl<S: Simulator> Simulator for MultiSceneSimulator<S> {
    type Episode = S::Episode;

    /// A step-by-step run in the first scene (what an editor shows).
    fn start(&self, tree: &BehaviorTree) -> Result<Self::Episode, CoreError> {
        self.scenes[0].start(tree)
    }

    fn check_leaf(&self, leaf: &Leaf) -> Result<(), CoreError> {
        self.scenes.iter().try_for_each(|s| s.check_leaf(leaf))
    }

    /// The tree in every scene in turn (the scorer is ready again after each episode).
    fn episode(&self, tree: &BehaviorTree, scorer: &mut dyn Scorer) -> Result<Score, CoreError> {
        let scores = self
            .scenes
            .iter()
            .map(|s| s.episode(tree, scorer))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(self.combine(scores))
    }

    /// The tree in every scene in turn, each scene resuming from its part of `parent`.
    fn traced_episode(
        &self,
        tree: &BehaviorTree,
        parent: Option<&Trace>,
        record: bool,
        scorer: &mut dyn Scorer,
    ) -> TracedRun {
        let parents = parent.and_then(|p| p.get::<SceneTraces>());
        let runs = self.scenes.iter().enumerate().map(|(s, sim)| {
            let p = parents.and_then(|p| p.0.get(s)).and_then(Option::as_ref);
            sim.traced_episode(tree, p, record, scorer)
        });
        self.combine_runs(runs.collect(), record)
    }

    /// Every (tree, scene) pair as one job, as in [`Simulator::run_batch`].
    fn run_traced_batch<Sc, F>(
        &self,
        trees: &[BehaviorTree],
        parents: &[Option<Trace>],
        record: bool,
        make_scorer: F,
        threads: usize,
    ) -> Vec<TracedRun>
    where
        Sc: Scorer,
        F: Fn() -> Sc + Sync,
    {
        let k = self.scenes.len();
        let scene_parent = |i: usize, s: usize| {
            let p = parents.get(i).and_then(Option::as_ref)?;
            p.get::<SceneTraces>()?.0.get(s)?.as_ref()
        };
        let mut results = run_parallel(trees.len() * k, threads, |j| {
            let (i, s) = (j / k, j % k);
            self.scenes[s].traced_episode(&trees[i], scene_parent(i, s), record, &mut make_scorer())
        })
        .into_iter();
        (0..trees.len())
            .map(|i| {
                // All k taken first: an error must not leave this tree's later scenes to
                // the next tree.
                let mine = results.by_ref().take(k).enumerate().map(|(s, r)| {
                    r.unwrap_or_else(|| {
                        TracedRun::failed(panicked(format!("tree {i} of the batch in scene {s}")))
                    })
                });
                self.combine_runs(mine.collect(), record)
            })
            .collect()
    }
}
