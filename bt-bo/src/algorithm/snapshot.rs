//! BO's checkpoint: every sample (points and scores), the queue, the last fit,
//! the trust region, the generator's state and the best tree. The best tree's score is not
//! saved (it may hold non-finite numbers JSON cannot carry): the first step after a restore
//! simulates it again, counted as an evaluation; the samples go on as they were.

use super::Bo;
use crate::surrogate::Hyper;
use crate::trust_region::TrustRegion;
use bt_core::prelude::*;
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// What [`Suggester::snapshot`] saves for BO.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct BoSnapshot {
    /// The seed's structure: a restore refuses a snapshot of another.
    structure: String,
    rng: Xoshiro256PlusPlus,
    xs: Vec<Vec<f64>>,
    ys: Vec<f64>,
    queue: VecDeque<Vec<f64>>,
    /// The string forms of the trees simulated.
    simulated: Vec<String>,
    hyper: Option<(Hyper, usize)>,
    region: TrustRegion,
    initial: usize,
    repeats: usize,
    /// Absent in checkpoints written before the trust region's restart on repeats.
    #[serde(default)]
    restarted: bool,
    best: Option<BehaviorTree>,
    /// The tree the run optimises and the subtrees it is confined to: a restore after an
    /// `init` with another seed (the planned tree, where the run had moved to GP's best
    /// since) goes on from them. Absent in checkpoints written before the focus.
    #[serde(default)]
    seed: Option<BehaviorTree>,
    #[serde(default)]
    focus: Vec<NodeId>,
    /// Absent in checkpoints written before the focused design.
    #[serde(default)]
    design: usize,
}

fn refused(message: String) -> CoreError {
    CoreError::Method {
        method: "BO",
        message,
    }
}

impl<S, F, Sc> Bo<'_, S, F>
where
    S: Simulator,
    F: Fn() -> Sc,
    Sc: Scorer,
{
    pub(super) fn save(&self) -> Option<serde_json::Value> {
        let snapshot = BoSnapshot {
            structure: self.structure.clone(),
            rng: self.rng.clone(),
            xs: self.xs.clone(),
            ys: self.ys.clone(),
            queue: self.queue.clone(),
            simulated: self.cache.iter().cloned().collect(),
            hyper: self.hyper.clone(),
            region: self.region,
            initial: self.initial,
            repeats: self.repeats,
            restarted: self.restarted,
            best: self.best.as_ref().map(|b| b.tree.clone()),
            seed: self.seed.clone(),
            focus: self.focus.clone(),
            design: self.design,
        };
        serde_json::to_value(snapshot).ok()
    }

    pub(super) fn load(&mut self, value: &serde_json::Value) -> Result<(), CoreError> {
        let s: BoSnapshot = serde_json::from_value(value.clone())
            .map_err(|e| refused(format!("the checkpoint is not a BO snapshot: {e}")))?;
        if let Some(seed) = s.seed.as_ref().filter(|_| s.structure != self.structure) {
            self.init_focused(seed, &s.focus)?;
        }
        if s.structure != self.structure {
            return Err(refused(format!(
                "the checkpoint optimises the structure {:?}, not {:?}",
                s.structure, self.structure
            )));
        }
        let d = self.vars.len();
        if s.xs.len() != s.ys.len() || s.xs.iter().chain(&s.queue).any(|x| x.len() != d) {
            return Err(refused(format!(
                "the checkpoint's samples do not fit {d} variables and one score each"
            )));
        }
        if let Some(t) = &s.best {
            bt_core::validate::validate(t, &self.library)?;
        }
        self.rng = s.rng;
        self.xs = s.xs;
        self.ys = s.ys;
        self.queue = s.queue;
        self.cache = s.simulated.into_iter().collect();
        self.hyper = s.hyper;
        self.region = s.region;
        self.initial = s.initial;
        self.repeats = s.repeats;
        self.restarted = s.restarted;
        self.design = s.design;
        self.best = None;
        self.restored_best = s.best;
        Ok(())
    }
}
