//! A trust region around the best sample (after TuRBO, Eriksson et al. 2019): candidates
//! change a random subset of the best point's coordinates within a box of side `length`,
//! which doubles after a run of improvements and halves after a run of failures.
//!
//! Why: the parameters BO is asked to repair are mostly right already. Uniform points in
//! [0, 1]^d (21-28 variables on the study's tasks) land almost surely on a failing tree, so
//! uniform EI candidates and a uniform initial design spend the budget on the cliffs.

use rand::{Rng, RngExt};

/// The region's state.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub(crate) struct TrustRegion {
    /// Side of the box, in unit-cube coordinates.
    pub length: f64,
    successes: u32,
    failures: u32,
}

/// Side at the start and after a restart.
const START: f64 = 0.8;
/// Below this the region restarts at `START` (the 2-decimal grid is 0.01 in most variables).
const MIN: f64 = 0.8 / 128.0;
/// Largest side.
const MAX: f64 = 1.6;
/// Improvements in a row that double the side.
const SUCCESSES: u32 = 3;
/// Failures in a row that halve it.
const FAILURES: u32 = 5;

impl Default for TrustRegion {
    fn default() -> Self {
        TrustRegion {
            length: START,
            successes: 0,
            failures: 0,
        }
    }
}

impl TrustRegion {
    /// A candidate around `centre`: each coordinate moved with probability
    /// `min(1, perturbed / d)` (at least one), uniformly within the box, clamped to [0, 1].
    pub(crate) fn candidate(&self, centre: &[f64], perturbed: f64, rng: &mut impl Rng) -> Vec<f64> {
        let d = centre.len();
        let p = (perturbed / d.max(1) as f64).min(1.0);
        let mut x = centre.to_vec();
        let mut moved = false;
        for v in x.iter_mut() {
            if rng.random::<f64>() < p {
                *v = (*v + self.length * (rng.random::<f64>() - 0.5)).clamp(0.0, 1.0);
                moved = true;
            }
        }
        if !moved && d > 0 {
            let k = rng.random_range(0..d);
            x[k] = (x[k] + self.length * (rng.random::<f64>() - 0.5)).clamp(0.0, 1.0);
        }
        x
    }

    /// The box around `centre`, per coordinate.
    pub(crate) fn bounds(&self, centre: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let h = self.length / 2.0;
        (
            centre.iter().map(|c| (c - h).max(0.0)).collect(),
            centre.iter().map(|c| (c + h).min(1.0)).collect(),
        )
    }

    /// Records whether the last sample improved on the best.
    pub(crate) fn update(&mut self, improved: bool) {
        if improved {
            (self.successes, self.failures) = (self.successes + 1, 0);
        } else {
            (self.successes, self.failures) = (0, self.failures + 1);
        }
        if self.successes >= SUCCESSES {
            self.length = (self.length * 2.0).min(MAX);
            self.successes = 0;
        } else if self.failures >= FAILURES {
            self.length /= 2.0;
            self.failures = 0;
        }
        if self.length < MIN {
            *self = TrustRegion::default();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn the_region_grows_on_success_shrinks_on_failure_and_restarts() {
        let mut t = TrustRegion::default();
        (0..3).for_each(|_| t.update(true));
        assert_eq!(t.length, 1.6);
        (0..5).for_each(|_| t.update(false));
        assert_eq!(t.length, 0.8);
        (0..35).for_each(|_| t.update(false));
        assert_eq!(t.length, 0.8 / 128.0, "seven halvings");
        (0..5).for_each(|_| t.update(false));
        assert_eq!(t.length, 0.8, "restarted below the minimum");
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(1);
        let centre = vec![0.5; 40];
        let (lo, hi) = t.bounds(&centre);
        for _ in 0..200 {
            let x = t.candidate(&centre, 3.0, &mut rng);
            let moved = x.iter().zip(&centre).filter(|(a, b)| a != b).count();
            assert!((1..=20).contains(&moved), "a sparse move: {moved}");
            assert!(
                x.iter()
                    .zip(lo.iter().zip(&hi))
                    .all(|(v, (l, h))| l <= v && v <= h)
            );
        }
    }
}
