//! GP's checkpoint: the generation, the generator's state, the population and
//! the best tree. Scores are not saved (a score may hold non-finite numbers JSON cannot
//! carry): the first step after a restore simulates the saved trees again, counted as
//! evaluations, and then breeds as the run would have. The cache starts empty; its size at
//! the checkpoint is kept for the record.

use super::Gp;
use bt_core::prelude::*;
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};

/// What [`Suggester::snapshot`] saves for GP.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct GpSnapshot {
    /// The seed's string form: a restore refuses a snapshot of another seed.
    seed: String,
    generation: u64,
    rng: Xoshiro256PlusPlus,
    population: Vec<BehaviorTree>,
    best: Option<BehaviorTree>,
    injected_taken: u64,
    cache_size: usize,
}

fn refused(message: String) -> CoreError {
    CoreError::Method {
        method: "GP",
        message,
    }
}

impl<S: Simulator, F> Gp<'_, S, F> {
    pub(super) fn save(&self) -> Option<serde_json::Value> {
        let snapshot = GpSnapshot {
            seed: self.seed_key.clone(),
            generation: self.generation,
            rng: self.rng.clone(),
            population: self.population.iter().map(|m| m.tree.clone()).collect(),
            best: self.best.as_ref().map(|b| b.tree.clone()),
            injected_taken: self.injected_taken,
            cache_size: self.cache.len(),
        };
        serde_json::to_value(snapshot).ok()
    }

    pub(super) fn load(&mut self, value: &serde_json::Value) -> Result<(), CoreError> {
        let s: GpSnapshot = serde_json::from_value(value.clone())
            .map_err(|e| refused(format!("the checkpoint is not a GP snapshot: {e}")))?;
        if s.seed != self.seed_key {
            return Err(refused(format!(
                "the checkpoint continues the seed {:?}, not {:?}",
                s.seed, self.seed_key
            )));
        }
        for t in s.population.iter().chain(&s.best) {
            bt_core::validate::validate(t, &self.library)?;
        }
        self.generation = s.generation;
        self.rng = s.rng;
        self.injected_taken = s.injected_taken;
        self.restored = s.population.into_iter().chain(s.best).collect();
        Ok(())
    }
}
