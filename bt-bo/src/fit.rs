//! The surrogate's hyperparameter fit: friedrich's scaled ADAM ascent of the marginal
//! likelihood (the same start, steps, rescaling and stopping rule as `fit_kernel()` with
//! our [`Matern52`]), computed on squared distances taken once.
//!
//! Why our own loop: friedrich builds one n x n gradient matrix per parameter
//! every iteration, from one allocated gradient vector per pair of samples; with 28 length
//! scales that was most of BO's step. Here a parameter's gradient is one pass over the
//! pairs, `Σ W_ij ∂K_ij` with `W = αα'/s - K⁻¹`. The test checks it lands where friedrich's
//! fit does.

use crate::kernel::Matern52;
use crate::surrogate::Hyper;
use nalgebra::{DMatrix, DVector};

/// ADAM's constants and friedrich's stopping rule: stop once no parameter moves by more
/// than this fraction of itself.
const BETA1: f64 = 0.9;
const BETA2: f64 = 0.999;
const EPSILON: f64 = 1e-8;
const LEARNING_RATE: f64 = 0.1;
const CONVERGENCE: f64 = 0.05;
/// Added to a pivot that is not positive, as `set_cholesky_epsilon` does for predictions.
pub const CHOLESKY_EPSILON: f64 = 1e-9;

/// The squared per-input differences of every pair of samples `i < j`, pair-major.
struct Pairs {
    n: usize,
    d: usize,
    squared: Vec<f64>,
}

impl Pairs {
    fn new(xs: &[Vec<f64>]) -> Pairs {
        let n = xs.len();
        let d = xs.first().map_or(0, Vec::len);
        let mut squared = Vec::with_capacity(n * n.saturating_sub(1) / 2 * d);
        for i in 0..n {
            for j in i + 1..n {
                squared.extend(xs[i].iter().zip(&xs[j]).map(|(a, b)| (a - b).powi(2)));
            }
        }
        Pairs { n, d, squared }
    }

    fn each(&self) -> impl Iterator<Item = ((usize, usize), &[f64])> {
        let n = self.n;
        let pairs = (0..n).flat_map(move |i| (i + 1..n).map(move |j| (i, j)));
        pairs.zip(self.squared.chunks_exact(self.d.max(1)))
    }
}

/// The kernel's state during the fit: parameters as friedrich orders them (length scales,
/// then the amplitude) and the noise.
struct State {
    parameters: Vec<f64>,
    noise: f64,
}

impl State {
    fn scales(&self) -> &[f64] {
        &self.parameters[..self.parameters.len() - 1]
    }

    fn amplitude(&self) -> f64 {
        self.parameters[self.parameters.len() - 1]
    }

    /// Input `k`'s length scale as the kernel uses it (|l|, at least 1e-9) and its slot.
    fn scale_of(&self, k: usize) -> (usize, f64) {
        let slot = k % self.scales().len();
        (slot, self.scales()[slot].abs().max(1e-9))
    }
}

/// Covariance of the samples, the per-pair factors of the gradients, and its Cholesky
/// factor's inverse, for one state; `None` when the factorisation fails.
struct Evaluated {
    inverse: DMatrix<f64>,
    /// Per pair: `(1 + x + x²/3) e^-x` (∂K/∂a up to sign) and `(5/3)(1 + x) e^-x`.
    factors: Vec<(f64, f64)>,
}

fn evaluate(pairs: &Pairs, state: &State) -> Option<Evaluated> {
    let a = state.amplitude().abs();
    let inv_l2: Vec<f64> = (0..pairs.d).map(|k| state.scale_of(k).1.powi(-2)).collect();
    let mut cov = DMatrix::zeros(pairs.n, pairs.n);
    let mut factors = Vec::with_capacity(pairs.squared.len() / pairs.d.max(1));
    for ((i, j), sq) in pairs.each() {
        let r2: f64 = sq.iter().zip(&inv_l2).map(|(s, w)| s * w).sum();
        let x = (5.0 * r2).sqrt();
        let e = (-x).exp();
        let poly = (1.0 + x + x * x / 3.0) * e;
        cov[(j, i)] = a * poly;
        factors.push((poly, 5.0 / 3.0 * (1.0 + x) * e));
    }
    for i in 0..pairs.n {
        cov[(i, i)] = a + state.noise * state.noise;
    }
    let chol = nalgebra::Cholesky::new_with_substitute(cov, CHOLESKY_EPSILON)?;
    Some(Evaluated {
        inverse: chol.inverse(),
        factors,
    })
}

/// The kernel's optimal scale and the gradient of the scaled marginal likelihood for each
/// parameter (friedrich's `scaled_gradient_marginal_likelihood`).
fn gradient(pairs: &Pairs, state: &State, ys: &DVector<f64>, at: &Evaluated) -> (f64, Vec<f64>) {
    let alpha = &at.inverse * ys;
    let scale = ys.dot(&alpha) / pairs.n as f64;
    let w = |i: usize, j: usize| alpha[i] * alpha[j] / scale - at.inverse[(i, j)];
    let (a, a_sign) = (state.amplitude().abs(), state.amplitude().signum());
    let slots = state.scales().len();
    let mut by_input = vec![0.0; pairs.d];
    let mut amplitude = 0.0;
    // Each pair stands for (i, j) and (j, i); the diagonal adds only to the amplitude.
    for (((i, j), sq), (poly, common)) in pairs.each().zip(&at.factors) {
        let wij = 2.0 * w(i, j);
        amplitude += wij * poly;
        let c = wij * a * common;
        by_input.iter_mut().zip(sq).for_each(|(g, s)| *g += c * s);
    }
    amplitude += (0..pairs.n).map(|i| w(i, i)).sum::<f64>();
    let mut grads = vec![0.0; slots + 1];
    for (k, g) in by_input.iter().enumerate() {
        let (slot, l) = state.scale_of(k);
        grads[slot] += g / (l * l * l);
    }
    for (g, l) in grads.iter_mut().zip(state.scales()) {
        *g *= 0.5 * l.signum();
    }
    grads[slots] = 0.5 * a_sign * amplitude;
    (scale, grads)
}

/// Fits a Matern 5/2 kernel (one length scale per input when `ard`) and the noise to `xs`,
/// `ys` from friedrich's heuristics with at most `iterations` ADAM steps, as
/// `GaussianProcess::builder(..).set_noise(noise).fit_kernel()` does; `None` when a
/// covariance cannot be factorised even with the epsilon (friedrich panics there).
pub fn fit_hyperparameters(
    xs: &[Vec<f64>],
    ys: &[f64],
    noise: f64,
    iterations: usize,
    ard: bool,
) -> Option<Hyper> {
    let pairs = Pairs::new(xs);
    let start = heuristic(&pairs, ys, if ard { pairs.d.max(1) } else { 1 });
    let mut state = State {
        parameters: start.get_parameters_nonzero(),
        noise,
    };
    let ys = DVector::from_column_slice(ys);
    let mut mean_grad = vec![0.0; state.parameters.len()];
    let mut var_grad = mean_grad.clone();
    let mut at = evaluate(&pairs, &state)?;
    // No sample, no likelihood to climb.
    let iterations = if pairs.n == 0 { 0 } else { iterations };
    for i in 1..=iterations {
        let (scale, grads) = gradient(&pairs, &state, &ys, &at);
        let mut moved = false;
        for (p, g) in grads.iter().enumerate() {
            mean_grad[p] = BETA1 * mean_grad[p] + (1.0 - BETA1) * g;
            var_grad[p] = BETA2 * var_grad[p] + (1.0 - BETA2) * g * g;
            let mean = mean_grad[p] / (1.0 - BETA1.powi(i as i32));
            let var = var_grad[p] / (1.0 - BETA2.powi(i as i32));
            let delta = LEARNING_RATE * mean / (var.sqrt() + EPSILON);
            moved |= delta.abs() > CONVERGENCE;
            state.parameters[p] *= 1.0 + delta;
        }
        let last = state.parameters.len() - 1;
        state.parameters[last] *= scale;
        state.noise *= scale;
        at = evaluate(&pairs, &state)?;
        if !moved {
            break;
        }
    }
    Some(Hyper {
        length_scales: state.scales().to_vec(),
        amplitude: state.amplitude(),
        noise: state.noise,
    })
}

/// friedrich's start (our kernel's `heuristic_fit`): every length scale the mean distance
/// between samples, the amplitude the outputs' variance.
fn heuristic(pairs: &Pairs, ys: &[f64], scales: usize) -> Matern52 {
    let mut kernel = Matern52 {
        length_scales: vec![1.0; scales],
        amplitude: 1.0,
    };
    let distances: Vec<f64> = pairs
        .each()
        .map(|(_, sq)| sq.iter().sum::<f64>().sqrt())
        .collect();
    let sum: f64 = distances.iter().sum();
    if !distances.is_empty() && sum > 0.0 {
        kernel.length_scales.fill(sum / distances.len() as f64);
    }
    let v = DVector::from_column_slice(ys).variance();
    if v > 0.0 {
        kernel.amplitude = v;
    }
    kernel
}

impl Matern52 {
    /// The parameters in friedrich's order, a zero replaced by ADAM's epsilon (a zero could
    /// never move under multiplicative steps).
    fn get_parameters_nonzero(&self) -> Vec<f64> {
        self.length_scales
            .iter()
            .chain([&self.amplitude])
            .map(|&p| if p == 0.0 { EPSILON } else { p })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use friedrich::gaussian_process::GaussianProcess;
    use friedrich::prior::ConstantPrior;
    use rand::{RngExt, SeedableRng};
    use rand_xoshiro::Xoshiro256PlusPlus;

    /// Our fit against friedrich's `fit_kernel()` on the same data, ARD and isotropic.
    #[test]
    fn lands_where_friedrichs_fit_does() {
        let check = |n: usize, d: usize, ard: bool, seed: u64| {
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
            let xs: Vec<Vec<f64>> = (0..n)
                .map(|_| (0..d).map(|_| rng.random::<f64>()).collect())
                .collect();
            let raw: Vec<f64> = xs
                .iter()
                .map(|x| (3.0 * x[0]).sin() + x.iter().sum::<f64>() * 0.3)
                .collect();
            let (m, sd) = (
                raw.iter().sum::<f64>() / n as f64,
                (raw.iter().map(|y| y * y).sum::<f64>() / n as f64
                    - (raw.iter().sum::<f64>() / n as f64).powi(2))
                .sqrt(),
            );
            let ys: Vec<f64> = raw.iter().map(|y| (y - m) / sd).collect();
            let kernel = if ard {
                Matern52::ard(d)
            } else {
                Matern52::isotropic()
            };
            let theirs = GaussianProcess::builder(xs.clone(), ys.clone())
                .set_cholesky_epsilon(Some(CHOLESKY_EPSILON))
                .set_prior(ConstantPrior::new(0.0))
                .set_noise(1e-4)
                .set_kernel(kernel)
                .set_fit_parameters(60, CONVERGENCE)
                .fit_kernel()
                .train();
            let ours = fit_hyperparameters(&xs, &ys, 1e-4, 60, ard).expect("factorises");
            // Not bit for bit: sums run in another order, and K is ill-conditioned once the
            // noise falls to 1e-5 of an amplitude of 18 (amplitude and noise then differ by
            // about 2e-6 relative).
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-4 * a.abs().max(b.abs()).max(1e-3);
            let same = ours.length_scales.len() == theirs.kernel.length_scales.len()
                && ours
                    .length_scales
                    .iter()
                    .zip(&theirs.kernel.length_scales)
                    .all(|(a, b)| close(*a, *b))
                && close(ours.amplitude, theirs.kernel.amplitude)
                && close(ours.noise, theirs.noise);
            assert!(
                same,
                "n {n}, d {d}, ard {ard}: ours {ours:?}, friedrich's {:?} {} {}",
                theirs.kernel.length_scales, theirs.kernel.amplitude, theirs.noise
            );
        };
        for (n, d, ard, seed) in [
            (30, 3, true, 1),
            (30, 3, false, 2),
            (96, 10, true, 3),
            (60, 28, true, 4),
            (2, 1, true, 5),
        ] {
            check(n, d, ard, seed);
        }
    }

    #[test]
    fn one_sample_or_none_fits_without_panicking() {
        assert!(fit_hyperparameters(&[vec![0.5, 0.5]], &[0.0], 1e-4, 60, true).is_some());
        assert!(fit_hyperparameters(&[], &[], 1e-4, 60, true).is_some());
    }
}
