//! A (1+1) evolution strategy over a tree's parameters: a researcher's own optimiser, built
//! only on bt-core's `Suggester` and parameter vector, that a session runs in place of GP or
//! BO (the `custom_optimiser` example).
//!
//! Each step mutates the current point (every coordinate with probability 1/d, at least
//! one, by a Gaussian step of `sigma` in the unit cube), evaluates the decoded tree and
//! keeps it when it is no worse; `sigma` follows the 1/5 success rule (grows on success,
//! shrinks on failure, so that about one step in five succeeds).

use bt_assistant::OptimiserContext;
use bt_core::param_vector::{Decoding, Variable, decode, encode, variables};
use bt_core::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// The strategy's state over one seed.
pub struct OnePlusOne<'a> {
    context: OptimiserContext<'a>,
    rng: Xoshiro256PlusPlus,
    sigma: f64,
    seed: Option<BehaviorTree>,
    vars: Vec<Variable>,
    x: Vec<f64>,
    best: Option<Candidate>,
}

/// The first step length in the unit cube.
const SIGMA: f64 = 0.1;

impl<'a> OnePlusOne<'a> {
    /// A strategy evaluating through the session's context.
    pub fn new(context: OptimiserContext<'a>) -> Self {
        let rng = Xoshiro256PlusPlus::seed_from_u64(context.seed);
        OnePlusOne {
            context,
            rng,
            sigma: SIGMA,
            seed: None,
            vars: Vec::new(),
            x: Vec::new(),
            best: None,
        }
    }

    /// A standard normal sample (Box-Muller).
    fn normal(&mut self) -> f64 {
        let u: f64 = 1.0 - self.rng.random::<f64>();
        let v: f64 = self.rng.random::<f64>();
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }

    fn child(&mut self) -> Vec<f64> {
        let d = self.x.len();
        let forced = self.rng.random_range(0..d);
        let mut y = self.x.clone();
        for (i, yi) in y.iter_mut().enumerate() {
            if i == forced || self.rng.random_bool(1.0 / d as f64) {
                *yi = (*yi + self.sigma * self.normal()).clamp(0.0, 1.0);
            }
        }
        y
    }
}

impl Suggester for OnePlusOne<'_> {
    fn init(&mut self, seed: &BehaviorTree) -> Result<(), CoreError> {
        self.vars = variables(seed, self.context.library);
        self.x = encode(seed, &self.vars);
        self.seed = Some(seed.clone());
        self.best = None;
        self.sigma = SIGMA;
        Ok(())
    }

    fn step(&mut self) -> Result<StepReport, CoreError> {
        let seed = self
            .seed
            .clone()
            .ok_or(CoreError::NotInitialised { method: "(1+1)-ES" })?;
        let mut report = StepReport::default();
        let Some(best) = &self.best else {
            // The first step evaluates the seed as it is.
            let score = (self.context.evaluate)(&seed)?;
            self.best = Some(Candidate { tree: seed, score });
            report.evaluations = 1;
            report.finished = self.vars.is_empty();
            return Ok(report);
        };
        let incumbent = best.score.value;
        let y = self.child();
        let how = Decoding {
            decimals: Some(2),
            snap_coarse: false,
        };
        let tree = decode(&seed, &self.vars, &y, how, self.context.library);
        let score = (self.context.evaluate)(&tree)?;
        report.evaluations = 1;
        let success = score.value >= incumbent;
        self.sigma = (self.sigma * if success { 1.5 } else { 1.5f64.powf(-0.25) }).clamp(1e-3, 0.5);
        if success {
            self.x = y;
            self.best = Some(Candidate { tree, score });
        }
        report.metrics.insert("sigma".into(), self.sigma);
        report.metrics.insert(
            "best".into(),
            incumbent.max(self.best.as_ref().map_or(incumbent, |b| b.score.value)),
        );
        Ok(report)
    }

    fn best(&self) -> Option<&Candidate> {
        self.best.as_ref()
    }
}
