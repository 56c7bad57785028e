//! The BO step (surrogate fit plus EI maximisation) in 10 and 28 dimensions (the tasks'
//! perturbed solutions have 21 to 28 variables) on a fixed random data set, as `Bo::step` takes it: the surrogate trained on the 256 samples nearest the best
//! (`train_samples`), a refit fitting its hyperparameters on the nearest 96
//! (`fit_samples`). At 200, 1,000 and 5,000 samples: a step that refits (1 in 5 by default)
//! and one that reuses the last fit. The `all_samples` rows are the exact GP on every
//! sample, as the surrogate used to be. `fit` compares the hyperparameter fit on 96 samples done
//! by friedrich's `fit_kernel()` and by bt-bo's own fit (the same ADAM steps).
//!
//! `cargo bench -p bt-bo --bench step`

use bt_bo::BoParams;
use bt_bo::internals::{
    CHOLESKY_EPSILON, EiSearch, Fit, FitSettings, Matern52, SampleLimits, Surrogate,
    fit_hyperparameters, maximise_ei,
};
use bt_core::params::ParamGuard;
use criterion::{Criterion, criterion_group, criterion_main};
use friedrich::gaussian_process::GaussianProcess;
use friedrich::prior::ConstantPrior;
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

fn step(c: &mut Criterion) {
    for d in [10, 28] {
        step_in(c, d);
    }
}

fn step_in(c: &mut Criterion, d: usize) {
    let Ok(defaults) = BoParams::default().check() else {
        return;
    };
    let limits = SampleLimits {
        train: defaults.train_samples(),
        fit: defaults.fit_samples(),
    };
    for n in [200, 1_000, 5_000] {
        let (xs, ys) = data(n, d);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(n as u64 + 1);
        let best = ys
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map_or(0, |(i, _)| i);
        let centre = xs[best].clone();
        let (lo, hi) = (vec![0.0; d], vec![1.0; d]);
        let mut candidates = || -> Vec<Vec<f64>> {
            (0..100)
                .map(|_| (0..d).map(|_| rng.random::<f64>()).collect())
                .collect()
        };
        let settings = FitSettings {
            noise: 1e-4,
            iterations: 60,
            ard: true,
        };
        let search = EiSearch {
            xi: 1e-4,
            starts: 5,
            iterations: 40,
            lower: &lo,
            upper: &hi,
        };
        let fit = |start: Fit| Surrogate::fit_near(&xs, &ys, &centre, limits, settings, start);
        c.bench_function(&format!("bo/step_{n}_samples_{d}d_refit"), |b| {
            b.iter(|| {
                let s = fit(Fit::Fresh);
                maximise_ei(&s, candidates(), search)
            })
        });
        let hyper = fit(Fit::Fresh).hyper();
        c.bench_function(&format!("bo/step_{n}_samples_{d}d_reuse"), |b| {
            b.iter(|| {
                let s = fit(Fit::Reuse(hyper.clone()));
                maximise_ei(&s, candidates(), search)
            })
        });
        if n == 200 && d == 10 {
            c.bench_function("bo/step_200_samples_10d_refit_all_samples", |b| {
                b.iter(|| {
                    let s = Surrogate::fit(&xs, &ys, settings, Fit::Fresh);
                    maximise_ei(&s, candidates(), search)
                })
            });
        }
    }
}

/// `n` seeded points in [0, 1]^d and a smooth score peaking at 0.3 in every coordinate.
fn data(n: usize, d: usize) -> (Vec<Vec<f64>>, Vec<f64>) {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(n as u64);
    let xs: Vec<Vec<f64>> = (0..n)
        .map(|_| (0..d).map(|_| rng.random::<f64>()).collect())
        .collect();
    let ys = xs
        .iter()
        .map(|x| -x.iter().map(|v| (v - 0.3).powi(2)).sum::<f64>() * 1000.0)
        .collect();
    (xs, ys)
}

fn fit(c: &mut Criterion) {
    for d in [10, 28] {
        let (xs, raw) = data(96, d);
        let mean = raw.iter().sum::<f64>() / raw.len() as f64;
        let sd = (raw.iter().map(|y| (y - mean).powi(2)).sum::<f64>() / raw.len() as f64).sqrt();
        let ys: Vec<f64> = raw.iter().map(|y| (y - mean) / sd).collect();
        c.bench_function(&format!("bo/fit_96_samples_{d}d_friedrich"), |b| {
            b.iter(|| {
                GaussianProcess::builder(xs.clone(), ys.clone())
                    .set_cholesky_epsilon(Some(CHOLESKY_EPSILON))
                    .set_prior(ConstantPrior::new(0.0))
                    .set_noise(1e-4)
                    .set_kernel(Matern52::ard(d))
                    .set_fit_parameters(60, 0.05)
                    .fit_kernel()
                    .train()
                    .noise
            })
        });
        c.bench_function(&format!("bo/fit_96_samples_{d}d_ours"), |b| {
            b.iter(|| fit_hyperparameters(&xs, &ys, 1e-4, 60, true))
        });
    }
}

criterion_group! { name = benches; config = Criterion::default().sample_size(10); targets = step, fit }
criterion_main!(benches);
