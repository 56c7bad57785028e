//! GP's survivors of a generation: the best `elites` of the population and the children,
//! the rest by rank selection among the children and the old population's best `elites`,
//! the planned seed always kept. Selection works on indices and moves the chosen members
//! out; it used to clone every member three times (1.7 s of a 30-s `solve` on
//! cubes_and_bowl, on the breeding thread while the batch threads waited).

use super::{Gp, Member};
use bt_core::prelude::*;
use std::collections::HashSet;

impl<S, F, Sc> Gp<'_, S, F>
where
    S: Simulator,
    F: Fn() -> Sc + Sync,
    Sc: Scorer,
{
    /// Replaces the population by the survivors among it and `children`, and drops the
    /// traces and members that left (on the dropping thread).
    pub(super) fn select_survivors(&mut self, children: Vec<Member>) {
        let old = self.population.len();
        let all: Vec<Member> = std::mem::take(&mut self.population)
            .into_iter()
            .chain(children)
            .collect();
        let sorted = |mut idx: Vec<usize>| {
            // Keys are unique (children are bred not `taken`), so no two indices tie.
            idx.sort_by(|&a, &b| self.order(&all[a], &all[b]));
            idx
        };
        let e = self.params.elites;
        let everyone = sorted((0..all.len()).collect());
        let mut next: Vec<usize> = everyone.into_iter().take(e).collect();
        let chosen: HashSet<&str> = next.iter().map(|&i| all[i].key.as_str()).collect();
        let mut pool = sorted(
            (0..old.min(e))
                .chain(old..all.len())
                .filter(|&i| !chosen.contains(all[i].key.as_str()))
                .collect(),
        );
        while next.len() < self.params.population && !pool.is_empty() {
            let i = Self::rank_pick(&mut self.rng, pool.len());
            next.push(pool.remove(i));
        }
        // The planned tree always stays.
        let kept = next.iter().any(|&i| all[i].key == self.seed_key);
        if let Some(seed) = (0..old).find(|&i| all[i].key == self.seed_key)
            && !kept
        {
            next.pop();
            next.push(seed);
        }
        let mut slots: Vec<Option<Member>> = all.into_iter().map(Some).collect();
        let mut survivors: Vec<Member> = next.iter().filter_map(|&i| slots[i].take()).collect();
        self.sort(&mut survivors);
        self.population = survivors;
        self.dropper.drop_later(slots);
        self.keep_traces();
    }
}
