//! BO parameters: a consuming builder with the study's defaults, checked once.

use crate::error::BoError;

/// Unchecked settings; `Bo::params()` starts from the study's values.
#[derive(Debug, Clone, PartialEq)]
pub struct BoParams {
    pub(crate) xi: f64,
    pub(crate) random_candidates: usize,
    pub(crate) local_starts: usize,
    pub(crate) local_iterations: u64,
    pub(crate) min_initial: usize,
    pub(crate) decimals: i32,
    pub(crate) noise: f64,
    pub(crate) fit_iterations: usize,
    pub(crate) refit_every: usize,
    pub(crate) trust_region: bool,
    pub(crate) ard: bool,
    pub(crate) perturbed: f64,
    pub(crate) seed: u64,
}

impl Default for BoParams {
    fn default() -> Self {
        BoParams {
            xi: 1e-4,
            random_candidates: 100,
            local_starts: 5,
            local_iterations: 40,
            min_initial: 5,
            decimals: 2,
            noise: 1e-4,
            fit_iterations: 60,
            refit_every: 5,
            trust_region: true,
            ard: true,
            perturbed: 20.0,
            seed: 0,
        }
    }
}

impl BoParams {
    /// Exploration margin of expected improvement, in standardised units (1e-4; >= 0).
    pub fn xi(mut self, v: f64) -> Self {
        self.xi = v;
        self
    }
    /// Random points EI is evaluated at per step (100; >= 1).
    pub fn random_candidates(mut self, v: usize) -> Self {
        self.random_candidates = v;
        self
    }
    /// Local searches (Nelder-Mead, argmin) from the best random points (5).
    pub fn local_starts(mut self, v: usize) -> Self {
        self.local_starts = v;
        self
    }
    /// Iterations of each local search (40).
    pub fn local_iterations(mut self, v: u64) -> Self {
        self.local_iterations = v;
        self
    }
    /// Random points after the current values, at least this many and at least the number
    /// of variables (5).
    pub fn min_initial(mut self, v: usize) -> Self {
        self.min_initial = v;
        self
    }
    /// Decimals values are rounded to before simulating (2; 0 to 9).
    pub fn decimals(mut self, v: i32) -> Self {
        self.decimals = v;
        self
    }
    /// Observation noise of the surrogate, standardised units (1e-4; > 0; refitted).
    pub fn noise(mut self, v: f64) -> Self {
        self.noise = v;
        self
    }
    /// ADAM iterations of each hyperparameter refit (60).
    pub fn fit_iterations(mut self, v: usize) -> Self {
        self.fit_iterations = v;
        self
    }
    /// Refit the hyperparameters after this many new samples (5; 1 = every step); in between
    /// the surrogate is retrained on the last fit. Measured: the ADAM refit is most of a
    /// step (about 100 ms at 200 samples in 10-D against about 10 ms without it).
    pub fn refit_every(mut self, v: usize) -> Self {
        self.refit_every = v;
        self
    }
    /// Search in a trust region around the best sample (true): the initial points and the
    /// EI candidates move a random subset of its coordinates within a box that grows on
    /// improvements and shrinks on failures (`trust_region.rs`). False is the study's
    /// uniform draw over [0, 1]^d. Measured on the perturbed reference solutions
    /// (bt-bo/README.md).
    pub fn trust_region(mut self, v: bool) -> Self {
        self.trust_region = v;
        self
    }
    /// One kernel length scale per variable (ARD; true) instead of one shared (false, the
    /// study's isotropic kernel). Measured on the perturbed reference solutions
    /// (bt-bo/README.md).
    pub fn ard(mut self, v: bool) -> Self {
        self.ard = v;
        self
    }
    /// Expected number of coordinates a trust-region candidate moves (20, TuRBO's
    /// `min(1, 20/d)` per coordinate; > 0).
    pub fn perturbed(mut self, v: f64) -> Self {
        self.perturbed = v;
        self
    }
    /// Seed of the run's generator (0).
    pub fn seed(mut self, v: u64) -> Self {
        self.seed = v;
        self
    }
    /// Checks every value; the error names the parameter and its value.
    pub fn check(self) -> Result<CheckedBoParams, BoError> {
        let bad = |name: &'static str, value: String, message: &str| {
            Err(BoError::Param {
                name,
                value,
                message: message.into(),
            })
        };
        if !self.xi.is_finite() || self.xi < 0.0 {
            return bad("xi", self.xi.to_string(), "must be a finite number >= 0");
        }
        if !self.noise.is_finite() || self.noise <= 0.0 {
            return bad(
                "noise",
                self.noise.to_string(),
                "must be a finite number > 0",
            );
        }
        if !self.perturbed.is_finite() || self.perturbed <= 0.0 {
            return bad(
                "perturbed",
                self.perturbed.to_string(),
                "must be a finite number > 0",
            );
        }
        if self.random_candidates == 0 {
            return bad("random_candidates", "0".into(), "must be at least 1");
        }
        if self.refit_every == 0 {
            return bad("refit_every", "0".into(), "must be at least 1");
        }
        if !(0..=9).contains(&self.decimals) {
            return bad("decimals", self.decimals.to_string(), "must be 0 to 9");
        }
        Ok(CheckedBoParams(self))
    }
}

/// Checked settings, the only kind `Bo` accepts.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckedBoParams(pub(crate) BoParams);

impl std::ops::Deref for CheckedBoParams {
    type Target = BoParams;
    fn deref(&self) -> &BoParams {
        &self.0
    }
}
