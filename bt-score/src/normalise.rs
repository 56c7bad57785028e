//! The study's normalisation: `100 x (true - worst) / (best - worst)`.

use serde::{Deserialize, Serialize};

/// The best true score any study participant reached, per task (docs/score.md): the bar to beat.
pub fn study_best(task: &str) -> Option<f64> {
    match task {
        "cubes_and_bowl" => Some(-4394.17),
        "tableware" => Some(-7906.11),
        "trashpicking" => Some(-9717.45),
        _ => None,
    }
}

/// The study's worst anchor (a two-node tree failing at once) in the study's own world.
pub fn study_worst(task: &str) -> Option<f64> {
    match task {
        "cubes_and_bowl" => Some(-21950.88),
        "tableware" => Some(-33808.72),
        "trashpicking" => Some(-24994.42),
        _ => None,
    }
}

/// Anchors of one task.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Normaliser {
    /// The worst score (0 on the scale), recomputed in our world.
    pub worst: f64,
    /// The best score (100 on the scale).
    pub best: f64,
}

impl Normaliser {
    /// `100 x (true - worst) / (best - worst)`; `None` when the anchors coincide.
    pub fn normalise(&self, true_score: f64) -> Option<f64> {
        let span = self.best - self.worst;
        (span.abs() > f64::EPSILON).then(|| 100.0 * (true_score - self.worst) / span)
    }
}
