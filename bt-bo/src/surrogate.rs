//! The surrogate (a friedrich Gaussian process with our Matern 5/2 kernel, isotropic or
//! ARD) and expected improvement, maximised over candidates plus Nelder-Mead (argmin) from
//! the best few.

use crate::kernel::Matern52;
use argmin::core::{CostFunction, Executor};
use argmin::solver::neldermead::NelderMead;
use friedrich::gaussian_process::GaussianProcess;
use friedrich::prior::ConstantPrior;
use statrs::distribution::{Continuous, ContinuousCDF, Normal};
use statrs::statistics::Statistics;

/// Fitted hyperparameters, reused between refits.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Hyper {
    /// Kernel length scales (one, or one per input).
    pub length_scales: Vec<f64>,
    /// Kernel amplitude.
    pub amplitude: f64,
    /// Observation noise.
    pub noise: f64,
}

/// A fitted surrogate over inputs in [0, 1]^d and standardised outputs.
pub struct Surrogate {
    gp: GaussianProcess<Matern52, ConstantPrior>,
    mean: f64,
    std: f64,
    /// Best standardised observation.
    best: f64,
}

impl std::fmt::Debug for Surrogate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Surrogate")
            .field("length_scales", &self.gp.kernel.length_scales)
            .field("noise", &self.gp.noise)
            .finish()
    }
}

/// Where a fit starts.
#[derive(Debug, Clone, PartialEq)]
pub enum Fit {
    /// From friedrich's heuristics (mean distance, output variance).
    Fresh,
    /// With these hyperparameters, not refitted (one Cholesky, no ADAM).
    Reuse(Hyper),
}

/// How a surrogate's hyperparameters are fitted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitSettings {
    /// The observation noise to start from (standardised units).
    pub noise: f64,
    /// At most this many ADAM steps on a fresh fit.
    pub iterations: usize,
    /// One length scale per input (else one for all).
    pub ard: bool,
}

impl Surrogate {
    /// Fits kernel and prior to `xs`, `ys` (maximised) with `settings`, starting as
    /// `start` says.
    pub fn fit(xs: &[Vec<f64>], ys: &[f64], settings: FitSettings, start: Fit) -> Surrogate {
        let FitSettings {
            noise,
            iterations: fit_iterations,
            ard,
        } = settings;
        let (mean, var) = if ys.is_empty() {
            (0.0, 0.0)
        } else {
            (ys.mean(), ys.population_variance())
        };
        let std = if var > 1e-12 { var.sqrt() } else { 1.0 };
        let zs: Vec<f64> = ys.iter().map(|y| (y - mean) / std).collect();
        let fitted = |h: Hyper| Matern52 {
            length_scales: h.length_scales,
            amplitude: h.amplitude,
        };
        let builder = GaussianProcess::builder(xs.to_vec(), zs.clone())
            .set_cholesky_epsilon(Some(crate::fit::CHOLESKY_EPSILON))
            .set_prior(ConstantPrior::new(0.0));
        // ADAM may drive the noise through zero; friedrich refuses (panics on) a negative one.
        let sane = |h: &Hyper| h.noise.abs().max(1e-9);
        let gp = match start {
            Fit::Reuse(h) => builder.set_noise(sane(&h)).set_kernel(fitted(h)).train(),
            // friedrich's own fit (`fit_kernel()`) lands on the same hyperparameters, but
            // slower (fit.rs); on a covariance that cannot be factorised, the start stays.
            Fit::Fresh => {
                let h = crate::fit::fit_hyperparameters(xs, &zs, noise, fit_iterations, ard)
                    .unwrap_or_else(|| Hyper {
                        length_scales: vec![
                            1.0;
                            if ard {
                                xs.first().map_or(1, Vec::len)
                            } else {
                                1
                            }
                        ],
                        amplitude: 1.0,
                        noise,
                    });
                builder.set_noise(sane(&h)).set_kernel(fitted(h)).train()
            }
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
            length_scales: self.gp.kernel.length_scales.clone(),
            amplitude: self.gp.kernel.amplitude,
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

/// How many samples a surrogate sees: the exact GP's fit is cubic in them, so
/// past a few hundred samples a step would take seconds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SampleLimits {
    /// Samples nearest the centre that train the surrogate (its Cholesky and predictions).
    pub train: usize,
    /// The nearest of those that fit the hyperparameters (ADAM), on a refit.
    pub fit: usize,
}

/// The indices of the `k` samples nearest `centre` (Euclidean, in the unit cube), nearest
/// first; ties keep sample order, so the choice is deterministic.
pub(crate) fn nearest(xs: &[Vec<f64>], centre: &[f64], k: usize) -> Vec<usize> {
    let dist = |x: &[f64]| -> f64 { x.iter().zip(centre).map(|(a, b)| (a - b).powi(2)).sum() };
    let mut order: Vec<(f64, usize)> = xs.iter().enumerate().map(|(i, x)| (dist(x), i)).collect();
    if order.len() > k {
        order.select_nth_unstable_by(k, |a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        order.truncate(k);
    }
    order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    order.into_iter().map(|(_, i)| i).collect()
}

impl Surrogate {
    /// [`Surrogate::fit`] on the samples nearest `centre` only (TuRBO's local model): a
    /// fresh fit finds the hyperparameters on the nearest `limits.fit`, then trains on the
    /// nearest `limits.train` with them; a reused fit trains on the nearest `limits.train`.
    /// A step's cost is so bounded at any sample count.
    pub fn fit_near(
        xs: &[Vec<f64>],
        ys: &[f64],
        centre: &[f64],
        limits: SampleLimits,
        settings: FitSettings,
        start: Fit,
    ) -> Surrogate {
        let near = nearest(xs, centre, limits.train.max(limits.fit));
        let pick = |k: usize| -> (Vec<Vec<f64>>, Vec<f64>) {
            let idx = &near[..k.min(near.len())];
            (
                idx.iter().map(|&i| xs[i].clone()).collect(),
                idx.iter().map(|&i| ys[i]).collect(),
            )
        };
        let (train_x, train_y) = pick(limits.train);
        let hyper = match start {
            Fit::Reuse(h) => h,
            Fit::Fresh if limits.fit >= train_x.len() => {
                return Surrogate::fit(&train_x, &train_y, settings, Fit::Fresh);
            }
            Fit::Fresh => {
                let (fit_x, fit_y) = pick(limits.fit);
                Surrogate::fit(&fit_x, &fit_y, settings, Fit::Fresh).hyper()
            }
        };
        Surrogate::fit(&train_x, &train_y, settings, Fit::Reuse(hyper))
    }
}

struct NegEi<'a> {
    s: &'a Surrogate,
    xi: f64,
    lower: &'a [f64],
    upper: &'a [f64],
}

impl CostFunction for NegEi<'_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, x: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        // Nelder-Mead is unbounded: points outside the box are clamped.
        Ok(-self
            .s
            .expected_improvement(&clamp_to_box(x, self.lower, self.upper), self.xi))
    }
}

/// How expected improvement is maximised.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EiSearch<'a> {
    /// EI's exploration margin.
    pub xi: f64,
    /// The best candidates that Nelder-Mead refines.
    pub starts: usize,
    /// Nelder-Mead's iterations from each.
    pub iterations: u64,
    /// The box the point stays in, low corner.
    pub lower: &'a [f64],
    /// The box, high corner.
    pub upper: &'a [f64],
}

/// The point with the highest EI among `candidates` and the results of Nelder-Mead
/// (argmin) from the best `search.starts` of them, kept within the search's box; returns
/// the point and its EI.
pub fn maximise_ei(
    s: &Surrogate,
    candidates: Vec<Vec<f64>>,
    search: EiSearch<'_>,
) -> (Vec<f64>, f64) {
    let EiSearch {
        xi,
        starts,
        iterations,
        lower,
        upper,
    } = search;
    let d = lower.len();
    let mut points: Vec<(f64, Vec<f64>)> = candidates
        .into_iter()
        .map(|x| (s.expected_improvement(&x, xi), x))
        .collect();
    points.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut best = points.first().cloned().unwrap_or((0.0, vec![0.5; d]));
    for (_, start) in points.iter().take(starts) {
        let mut simplex = vec![start.clone()];
        for k in 0..d {
            let mut p = start.clone();
            let step = 0.05f64.min((upper[k] - lower[k]) / 2.0).max(1e-3);
            p[k] = if p[k] + step > upper[k] {
                p[k] - step
            } else {
                p[k] + step
            };
            simplex.push(p);
        }
        let Ok(nm) = NelderMead::new(simplex).with_sd_tolerance(1e-6) else {
            continue;
        };
        let problem = NegEi {
            s,
            xi,
            lower,
            upper,
        };
        let found = Executor::new(problem, nm)
            .configure(|st| st.max_iters(iterations))
            .run()
            .ok()
            .and_then(|r| r.state().best_param.clone());
        if let Some(x) = found {
            let x = clamp_to_box(&x, lower, upper);
            let ei = s.expected_improvement(&x, xi);
            if ei > best.0 {
                best = (ei, x);
            }
        }
    }
    (best.1, best.0)
}

fn clamp_to_box(x: &[f64], lower: &[f64], upper: &[f64]) -> Vec<f64> {
    x.iter()
        .zip(lower.iter().zip(upper))
        .map(|(v, (l, h))| v.clamp(*l, *h))
        .collect()
}
