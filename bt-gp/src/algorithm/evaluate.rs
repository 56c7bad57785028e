//! GP's evaluation of a generation: each tree keyed once by its canonical string form, the
//! trees not in the fitness cache simulated as one parallel batch, members built from the
//! fresh and the cached scores.

use super::{Gp, Member};
use crate::cache;
use bt_core::prelude::*;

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

    /// Scores trees, simulating only those not in the cache, as one parallel batch; tree
    /// `i`'s episode resumes from the trace of `parents[i]` (a cache key) where one is held.
    pub(super) fn evaluate(
        &mut self,
        keyed: Vec<(BehaviorTree, String)>,
        parents: Vec<Option<cache::Key>>,
    ) -> Result<(Vec<Member>, u64, u64), CoreError> {
        let (trees, keys): (Vec<BehaviorTree>, Vec<String>) = keyed.into_iter().unzip();
        let hashes: Vec<cache::Key> = keys.iter().map(|k| cache::key_of(k)).collect();
        let mut todo: Vec<usize> = Vec::new();
        let mut seen = std::collections::HashSet::new();
        for (i, h) in hashes.iter().enumerate() {
            if !self.cache.contains(*h) && seen.insert(*h) {
                todo.push(i);
            }
        }
        // The last generation of a budget evaluates only what is left of it; children left
        // unevaluated are dropped (`--evaluations 400` used to make 413).
        if let Some(left) = self.remaining {
            todo.truncate(usize::try_from(left).unwrap_or(usize::MAX));
        }
        let batch: Vec<BehaviorTree> = todo.iter().map(|&i| trees[i].clone()).collect();
        let resume = self.params.resume;
        let traces: Vec<Option<Trace>> = todo
            .iter()
            .map(|&i| {
                let parent = parents.get(i).copied().flatten().filter(|_| resume)?;
                self.traces.get(&parent).cloned()
            })
            .collect();
        let results = self.sim.run_traced_batch(
            &batch,
            &traces,
            resume,
            &self.make_scorer,
            self.params.threads,
        );
        // This batch's scores stay here until the members are built: a small cache may
        // evict them at once.
        let mut fresh = std::collections::HashMap::new();
        for (&i, run) in todo.iter().zip(results) {
            if let Some(trace) = run.trace {
                self.traces.insert(hashes[i], trace);
            }
            let score = run.score.unwrap_or_else(|e| {
                // A tree the world cannot run (an unknown object, say) is the worst possible.
                let mut s = Score {
                    value: f64::NEG_INFINITY,
                    ..Score::default()
                };
                s.metrics.insert("error".into(), 1.0);
                let _ = e;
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
        Ok((members, evaluations, hits))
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
