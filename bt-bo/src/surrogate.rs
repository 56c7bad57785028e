//! The surrogate (a Gaussian process with a Matern 5/2 kernel, friedrich) and expected
//! improvement, maximised by random points plus Nelder-Mead (argmin) from the best few.

use argmin::core::{CostFunction, Executor};
use argmin::solver::neldermead::NelderMead;
use friedrich::gaussian_process::GaussianProcess;
use friedrich::kernel::Matern2;
use friedrich::prior::ConstantPrior;
use rand::{Rng, RngExt};
use statrs::distribution::{Continuous, ContinuousCDF, Normal};

/// Fitted hyperparameters, reused between refits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hyper {
    /// Kernel length scale.
    pub length_scale: f64,
    /// Kernel amplitude.
    pub amplitude: f64,
    /// Observation noise.
    pub noise: f64,
}

/// A fitted surrogate over inputs in [0, 1]^d and standardised outputs.
pub struct Surrogate {
    gp: GaussianProcess<Matern2, ConstantPrior>,
    mean: f64,
    std: f64,
    /// Best standardised observation.
    best: f64,
}

impl std::fmt::Debug for Surrogate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Surrogate")
            .field("length_scale", &self.gp.kernel.ls)
            .field("noise", &self.gp.noise)
            .finish()
    }
}

impl Surrogate {
    /// Fits kernel and prior to `xs`, `ys` (maximised), `fit_iterations` ADAM steps; with
    /// `reuse`, trains on those hyperparameters without refitting (one Cholesky, no ADAM).
    pub fn fit(
        xs: &[Vec<f64>],
        ys: &[f64],
        noise: f64,
        fit_iterations: usize,
        reuse: Option<Hyper>,
    ) -> Surrogate {
        let n = ys.len().max(1) as f64;
        let mean = ys.iter().sum::<f64>() / n;
        let var = ys.iter().map(|y| (y - mean).powi(2)).sum::<f64>() / n;
        let std = if var > 1e-12 { var.sqrt() } else { 1.0 };
        let zs: Vec<f64> = ys.iter().map(|y| (y - mean) / std).collect();
        let gp = match reuse {
            Some(h) => GaussianProcess::builder(xs.to_vec(), zs.clone())
                .set_kernel(Matern2 {
                    ls: h.length_scale,
                    ampl: h.amplitude,
                })
                .set_noise(h.noise)
                .set_prior(ConstantPrior::new(0.0))
                .set_cholesky_epsilon(Some(1e-9))
                .train(),
            None => GaussianProcess::builder(xs.to_vec(), zs.clone())
                .set_kernel(Matern2::default())
                .set_noise(noise)
                .set_cholesky_epsilon(Some(1e-9))
                .set_fit_parameters(fit_iterations, 0.05)
                .fit_kernel()
                .fit_prior()
                .train(),
        };
        let best = zs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Surrogate {
            gp,
            mean,
            std,
            best,
        }
    }

    /// The hyperparameters in use.
    pub fn hyper(&self) -> Hyper {
        Hyper {
            length_scale: self.gp.kernel.ls,
            amplitude: self.gp.kernel.ampl,
            noise: self.gp.noise,
        }
    }

    /// Predicted mean and standard deviation at `x`, in score units.
    pub fn predict(&self, x: &[f64]) -> (f64, f64) {
        let (m, v) = self.gp.predict_mean_variance(&x.to_vec());
        (m * self.std + self.mean, v.max(0.0).sqrt() * self.std)
    }

    /// Expected improvement over the best observation (maximisation), standardised units.
    pub fn expected_improvement(&self, x: &[f64], xi: f64) -> f64 {
        let (m, v) = self.gp.predict_mean_variance(&x.to_vec());
        let sigma = v.max(0.0).sqrt();
        let imp = m - self.best - xi;
        if sigma < 1e-12 {
            return imp.max(0.0);
        }
        let z = imp / sigma;
        let unit = Normal::standard();
        (imp * unit.cdf(z) + sigma * unit.pdf(z)).max(0.0)
    }
}

fn normal(rng: &mut impl Rng) -> f64 {
    let u1: f64 = rng.random::<f64>().max(f64::MIN_POSITIVE);
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

struct NegEi<'a> {
    s: &'a Surrogate,
    xi: f64,
}

impl CostFunction for NegEi<'_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, x: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        // Nelder-Mead is unbounded: points outside [0, 1]^d are clamped.
        let c: Vec<f64> = x.iter().map(|v| v.clamp(0.0, 1.0)).collect();
        Ok(-self.s.expected_improvement(&c, self.xi))
    }
}

/// The point of [0, 1]^d with the highest EI found by `candidates` random points and
/// Nelder-Mead from the best `starts` of them; returns the point and its EI. With
/// `incumbent`, half of the random points are drawn around it (a Gaussian of standard
/// deviation 0.1 in the unit cube).
#[allow(
    clippy::too_many_arguments,
    reason = "the acquisition's settings, each independent"
)]
pub fn maximise_ei(
    s: &Surrogate,
    d: usize,
    xi: f64,
    candidates: usize,
    starts: usize,
    iterations: u64,
    incumbent: Option<&[f64]>,
    rng: &mut impl Rng,
) -> (Vec<f64>, f64) {
    let mut points: Vec<(f64, Vec<f64>)> = (0..candidates)
        .map(|k| {
            let x: Vec<f64> = match incumbent {
                Some(best) if k % 2 == 1 => best
                    .iter()
                    .map(|b| (b + 0.1 * normal(rng)).clamp(0.0, 1.0))
                    .collect(),
                _ => (0..d).map(|_| rng.random::<f64>()).collect(),
            };
            (s.expected_improvement(&x, xi), x)
        })
        .collect();
    points.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut best = points.first().cloned().unwrap_or((0.0, vec![0.5; d]));
    for (_, start) in points.iter().take(starts) {
        let mut simplex = vec![start.clone()];
        for k in 0..d {
            let mut p = start.clone();
            p[k] = if p[k] > 0.5 { p[k] - 0.05 } else { p[k] + 0.05 };
            simplex.push(p);
        }
        let Ok(nm) = NelderMead::new(simplex).with_sd_tolerance(1e-6) else {
            continue;
        };
        let problem = NegEi { s, xi };
        let found = Executor::new(problem, nm)
            .configure(|st| st.max_iters(iterations))
            .run()
            .ok()
            .and_then(|r| r.state().best_param.clone());
        if let Some(x) = found {
            let x: Vec<f64> = x.iter().map(|v| v.clamp(0.0, 1.0)).collect();
            let ei = s.expected_improvement(&x, xi);
            if ei > best.0 {
                best = (ei, x);
            }
        }
    }
    (best.1, best.0)
}
