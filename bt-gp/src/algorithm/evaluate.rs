//! GP's evaluation of a generation: each tree keyed once by its canonical string form, the
//! trees not in the fitness cache simulated while the rest of the generation is still being
//! bred (`Simulator::run_traced_pipelined`), members built from the fresh and the cached
//! scores.

use super::{Gp, Member};
use crate::cache;
use bt_core::prelude::*;
use bt_core::simulator::TracedRun;

/// Hands a bred tree, its key and the cache key of the parent it resumes from to the
/// evaluation.
pub(super) type Emit<'a, G> = dyn FnMut(&mut G, BehaviorTree, String, Option<cache::Key>) + 'a;

/// The trees of one evaluation in the order they were bred, and which of them run.
#[derive(Default)]
struct Bred {
    trees: Vec<BehaviorTree>,
    keys: Vec<String>,
    hashes: Vec<cache::Key>,
    /// Indices of the trees simulated, in the order they were handed to the threads.
    todo: Vec<usize>,
    seen: std::collections::HashSet<cache::Key>,
}

impl<S, F, Sc> Gp<'_, S, F>
where
    S: Simulator,
    F: Fn() -> Sc + Sync,
    Sc: Scorer,
{
    /// Trees with their keys.
    pub(super) fn keyed(&self, trees: Vec<BehaviorTree>) -> Vec<(BehaviorTree, String)> {
        trees
            .into_iter()
            .map(|t| {
                let key = self.key(&t);
                (t, key)
            })
            .collect()
    }

    /// Scores trees already made; tree `i`'s episode resumes from the trace of
    /// `parents[i]` (a cache key) where one is held.
    pub(super) fn evaluate(
        &mut self,
        keyed: Vec<(BehaviorTree, String)>,
        parents: Vec<Option<cache::Key>>,
    ) -> Result<(Vec<Member>, u64, u64), CoreError> {
        let parents = parents.into_iter().chain(std::iter::repeat(None));
        Ok(self.evaluate_bred(|gp, emit| {
            for ((tree, key), parent) in keyed.into_iter().zip(parents) {
                emit(gp, tree, key, parent);
            }
        }))
    }

    /// Scores the trees `breed` hands over, each simulated on the batch threads as soon as
    /// it is handed over when it is not in the cache (nor handed over before, nor past the
    /// budget), so breeding the rest overlaps the episodes. The same trees get the same
    /// scores in the same order as one batch after breeding: nothing breeding reads changes
    /// before it ends.
    pub(super) fn evaluate_bred(
        &mut self,
        breed: impl FnOnce(&mut Self, &mut Emit<'_, Self>),
    ) -> (Vec<Member>, u64, u64) {
        let sim = self.sim;
        let make_scorer = std::sync::Arc::clone(&self.make_scorer);
        let resume = self.params.resume;
        let threads = self.params.threads;
        let mut bred = Bred::default();
        let results = sim.run_traced_pipelined(
            |hand_over| {
                breed(self, &mut |gp, tree, key, parent| {
                    let h = cache::key_of(&key);
                    // The last generation of a budget evaluates only what is left of it;
                    // children left unevaluated are dropped (`--evaluations 400` used to
                    // make 413).
                    let runs = !gp.cache.contains(h)
                        && gp
                            .remaining
                            .is_none_or(|left| (bred.todo.len() as u64) < left)
                        && bred.seen.insert(h);
                    if runs {
                        let trace = parent
                            .filter(|_| resume)
                            .and_then(|p| gp.traces.get(&p).cloned());
                        bred.todo.push(bred.trees.len());
                        hand_over(tree.clone(), trace);
                    }
                    bred.trees.push(tree);
                    bred.keys.push(key);
                    bred.hashes.push(h);
                });
            },
            resume,
            &*make_scorer,
            threads,
        );
        self.members(bred, results)
    }

    /// The members of an evaluation from its fresh runs and the cache.
    fn members(&mut self, bred: Bred, results: Vec<TracedRun>) -> (Vec<Member>, u64, u64) {
        let Bred {
            trees,
            keys,
            hashes,
            todo,
            ..
        } = bred;
        // This batch's scores stay here until the members are built: a small cache may
        // evict them at once.
        let mut fresh = std::collections::HashMap::new();
        for (&i, run) in todo.iter().zip(results) {
            if let Some(trace) = run.trace {
                self.traces.insert(hashes[i], trace);
            }
            let score = run.score.unwrap_or_else(|_| {
                // A tree the world cannot run (an unknown object, say) is the worst possible.
                let mut s = Score {
                    value: f64::NEG_INFINITY,
                    ..Score::default()
                };
                s.metrics.insert("error".into(), 1.0);
                s
            });
            self.cache.insert(hashes[i], score.clone());
            fresh.insert(hashes[i], score);
        }
        let evaluations = todo.len() as u64;
        if let Some(left) = &mut self.remaining {
            *left = left.saturating_sub(evaluations);
        }
        let mut members = Vec::with_capacity(trees.len());
        for ((tree, key), h) in trees.into_iter().zip(keys).zip(hashes) {
            let score = match fresh.get(&h) {
                Some(s) => Some(s.clone()),
                None => self.cache.get(h),
            };
            if let Some(score) = score {
                members.push(Member { tree, key, score });
            }
        }
        let hits = members.len() as u64 - evaluations;
        self.cache.record(members.len() as u64, hits);
        (members, evaluations, hits)
    }

    /// Drops the traces of trees that left the population (on the dropping thread): what
    /// is held is bounded by the population and one generation's children.
    pub(super) fn keep_traces(&mut self) {
        let kept: std::collections::HashSet<cache::Key> = self
            .population
            .iter()
            .map(|m| cache::key_of(&m.key))
            .collect();
        let gone: Vec<Trace> = self
            .traces
            .extract_if(|k, _| !kept.contains(k))
            .map(|(_, trace)| trace)
            .collect();
        self.dropper.drop_later(gone);
    }
}
