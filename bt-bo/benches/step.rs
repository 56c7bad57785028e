//! The BO step (surrogate fit plus EI maximisation) at 50, 100 and 200 samples in 10
//! dimensions, on a fixed random data set: a step that refits the hyperparameters (ARD, the
//! default, and isotropic) and one that reuses the last fit.
//!
//! `cargo bench -p bt-bo --bench step`

use bt_bo::surrogate::{Fit, Surrogate, maximise_ei};
use criterion::{Criterion, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

fn step(c: &mut Criterion) {
    let d = 10;
    for n in [50, 100, 200] {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(n as u64);
        let xs: Vec<Vec<f64>> = (0..n)
            .map(|_| (0..d).map(|_| rng.random::<f64>()).collect())
            .collect();
        let ys: Vec<f64> = xs
            .iter()
            .map(|x| -x.iter().map(|v| (v - 0.3).powi(2)).sum::<f64>() * 1000.0)
            .collect();
        let (lo, hi) = (vec![0.0; d], vec![1.0; d]);
        let mut candidates = || -> Vec<Vec<f64>> {
            (0..100)
                .map(|_| (0..d).map(|_| rng.random::<f64>()).collect())
                .collect()
        };
        for (kernel, ard) in [("ard", true), ("isotropic", false)] {
            c.bench_function(&format!("bo/step_{n}_samples_10d_refit_{kernel}"), |b| {
                b.iter(|| {
                    let s = Surrogate::fit(&xs, &ys, 1e-4, (60, ard), Fit::Fresh);
                    maximise_ei(&s, 1e-4, candidates(), (5, 40), (&lo, &hi))
                })
            });
        }
        // The steps between refits (4 of 5 by default) reuse the last hyperparameters.
        let hyper = Surrogate::fit(&xs, &ys, 1e-4, (60, true), Fit::Fresh).hyper();
        c.bench_function(&format!("bo/step_{n}_samples_10d_reuse_ard"), |b| {
            b.iter(|| {
                let s = Surrogate::fit(&xs, &ys, 1e-4, (60, true), Fit::Reuse(hyper.clone()));
                maximise_ei(&s, 1e-4, candidates(), (5, 40), (&lo, &hi))
            })
        });
    }
}

criterion_group! { name = benches; config = Criterion::default().sample_size(10); targets = step }
criterion_main!(benches);
