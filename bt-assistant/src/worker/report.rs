//! What the worker reports of a tree it evaluated: the seed's `evaluated` event, and
//! `improved` when a tree becomes the session's best, each with its benchmark.

use super::{Context, Worker};
use crate::Domain;
use crate::events::{Event, RunId};
use crate::session::lock;
use bt_core::prelude::*;

impl<D: Domain> Worker<D> {
    /// `tree` on the task's benchmark goals ([`crate::benchmark::benchmark_of`]); `None`
    /// when that episode failed (a warning says so).
    fn benchmark(
        &self,
        run: RunId,
        tree: &BehaviorTree,
        score: &Score,
        cx: &Context<'_>,
    ) -> Option<Option<crate::Benchmark>> {
        crate::benchmark::benchmark_of(&*self.domain, tree, score, cx.goals.is_some())
            .map_err(|e| {
                let message = format!("{e} (the benchmark episode)");
                self.warning(Some(run), "simulator", message);
            })
            .ok()
    }

    /// The seed's [`Event::Evaluated`], better than the best or not, then its
    /// [`Event::Improved`] when it is the new best: one benchmark episode for both.
    pub(super) fn seed_evaluated(
        &self,
        run: RunId,
        seed: &BehaviorTree,
        score: &Score,
        cx: &Context<'_>,
    ) {
        let benchmark = self.benchmark(run, seed, score, cx);
        let (success, goals_reached) = crate::benchmark::reached(&score.goals);
        self.emitter.emit(Event::Evaluated {
            run,
            tree: seed.clone(),
            text: self.text(seed),
            score: score.value,
            success,
            goals_reached,
            goals: score.goals.clone(),
            end: score.end,
            ticks: score.ticks,
            benchmark: benchmark.clone().flatten(),
        });
        if self.take_best(seed, score, "seed")
            && let Some(b) = benchmark
        {
            self.improved(run, seed, score, "seed", 1, b);
        }
    }

    /// Reports `tree` when it beats the session's best (against the user's goals).
    pub(super) fn consider(
        &self,
        run: RunId,
        tree: &BehaviorTree,
        score: &Score,
        method: &str,
        evaluations: u64,
        cx: &Context<'_>,
    ) {
        if self.take_best(tree, score, method)
            && let Some(b) = self.benchmark(run, tree, score, cx)
        {
            self.improved(run, tree, score, method, evaluations, b);
        }
    }

    /// Makes `tree` the session's best when it beats it; whether it did.
    fn take_best(&self, tree: &BehaviorTree, score: &Score, method: &str) -> bool {
        let mut best = lock(&self.shared.best);
        // A run's seed replaces an equally good best: it is the user's latest version of
        // it (with the locks they just set); an optimiser's tree has to be better.
        let replaces = |b: &Candidate| {
            score.value > b.score.value || (method == "seed" && score.value == b.score.value)
        };
        if best.as_ref().is_some_and(|b| !replaces(b)) {
            return false;
        }
        *best = Some(Candidate {
            tree: tree.clone(),
            score: score.clone(),
        });
        true
    }

    fn improved(
        &self,
        run: RunId,
        tree: &BehaviorTree,
        score: &Score,
        method: &str,
        evaluations: u64,
        benchmark: Option<crate::Benchmark>,
    ) {
        let (success, goals_reached) = crate::benchmark::reached(&score.goals);
        self.emitter.emit(Event::Improved {
            run,
            tree: tree.clone(),
            text: self.text(tree),
            method: method.into(),
            score: score.value,
            size: tree.size(),
            success,
            goals_reached,
            goals: score.goals.clone(),
            benchmark,
            evaluations,
        });
    }
}
