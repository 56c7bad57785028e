//! The surrogate's kernel: Matern 5/2 with one length scale per input (ARD) or one shared,
//! as a friedrich [`Kernel`].
//!
//! Why our own: friedrich's kernels are isotropic, and its `Matern2` reports a length-scale
//! gradient that is not the derivative of its kernel (at distance 0 it is `a(2l/3 + 1)`
//! instead of 0), so its ADAM fit moves the length scale on a wrong slope. The test below
//! checks our gradients against finite differences.

use friedrich::kernel::Kernel;
use friedrich::{SMatrix, SRowVector, SVector};
use nalgebra::{Dyn, Storage, U1};

/// `a (1 + x + x²/3) exp(-x)` with `x = √5 r`, `r² = Σ ((x_i - y_i) / l_i)²`. With one length
/// scale it is shared by every input.
#[derive(Debug, Clone, PartialEq)]
pub struct Matern52 {
    /// Length scales: one per input, or a single shared one.
    pub length_scales: Vec<f64>,
    /// Amplitude.
    pub amplitude: f64,
}

impl Default for Matern52 {
    fn default() -> Self {
        Matern52::isotropic()
    }
}

impl Matern52 {
    /// One length scale for every input (fitted from 1).
    pub fn isotropic() -> Self {
        Matern52 {
            length_scales: vec![1.0],
            amplitude: 1.0,
        }
    }

    /// One length scale per input, `d` inputs (fitted from 1).
    pub fn ard(d: usize) -> Self {
        Matern52 {
            length_scales: vec![1.0; d.max(1)],
            amplitude: 1.0,
        }
    }

    /// Which length scale input `i` uses (none for an empty list, which means 1).
    fn slot(&self, i: usize) -> Option<usize> {
        match self.length_scales.len() {
            0 => None,
            1 => Some(0),
            n => Some(i % n),
        }
    }

    fn scale(&self, i: usize) -> f64 {
        // Parameters may turn negative during the fit; friedrich asks kernels to use |l|.
        self.slot(i)
            .map_or(1.0, |j| self.length_scales[j].abs().max(1e-9))
    }

    /// `x = √5 r`, calling `each(i, (Δ_i / l_i)², l_i)` on the way.
    fn scaled_distance<S1: Storage<f64, U1, Dyn>, S2: Storage<f64, U1, Dyn>>(
        &self,
        x1: &SRowVector<S1>,
        x2: &SRowVector<S2>,
        mut each: impl FnMut(usize, f64, f64),
    ) -> f64 {
        let mut r2 = 0.0;
        for i in 0..x1.len() {
            let l = self.scale(i);
            let t = ((x1[i] - x2[i]) / l).powi(2);
            each(i, t, l);
            r2 += t;
        }
        (5.0 * r2).sqrt()
    }
}

impl Kernel for Matern52 {
    fn nb_parameters(&self) -> usize {
        self.length_scales.len() + 1
    }

    fn is_scalable(&self) -> bool {
        true
    }

    fn rescale(&mut self, scale: f64) {
        self.amplitude *= scale;
    }

    fn kernel<S1: Storage<f64, U1, Dyn>, S2: Storage<f64, U1, Dyn>>(
        &self,
        x1: &SRowVector<S1>,
        x2: &SRowVector<S2>,
    ) -> f64 {
        let x = self.scaled_distance(x1, x2, |_, _, _| {});
        self.amplitude.abs() * (1.0 + x + x * x / 3.0) * (-x).exp()
    }

    fn gradient<S1: Storage<f64, U1, Dyn>, S2: Storage<f64, U1, Dyn>>(
        &self,
        x1: &SRowVector<S1>,
        x2: &SRowVector<S2>,
    ) -> Vec<f64> {
        // dk/dl_j = a (5/3) (1 + x) exp(-x) Σ_i (Δ_i / l_j)² / l_j over the inputs i using l_j:
        // the sums first, the common factor once x is known.
        let n = self.length_scales.len();
        let mut grad = vec![0.0; n + 1];
        let x = self.scaled_distance(x1, x2, |i, t, l| {
            if let Some(j) = self.slot(i) {
                grad[j] += t / l;
            }
        });
        let common = self.amplitude.abs() * 5.0 / 3.0 * (1.0 + x) * (-x).exp();
        grad[..n].iter_mut().for_each(|g| *g *= common);
        for (g, l) in grad.iter_mut().zip(&self.length_scales) {
            *g *= l.signum();
        }
        grad[n] = self.amplitude.signum() * (1.0 + x + x * x / 3.0) * (-x).exp();
        grad
    }

    fn get_parameters(&self) -> Vec<f64> {
        let mut p = self.length_scales.clone();
        p.push(self.amplitude);
        p
    }

    fn set_parameters(&mut self, parameters: &[f64]) {
        let n = self.length_scales.len();
        if parameters.len() == n + 1 {
            self.length_scales.copy_from_slice(&parameters[..n]);
            self.amplitude = parameters[n];
        }
    }

    /// Every length scale starts at the mean distance between inputs (so ARD starts as the
    /// isotropic kernel), the amplitude at the outputs' variance.
    fn heuristic_fit<SM: Storage<f64, Dyn, Dyn>, SV: Storage<f64, Dyn, U1>>(
        &mut self,
        inputs: &SMatrix<SM>,
        outputs: &SVector<SV>,
    ) {
        let n = inputs.nrows();
        let (mut sum, mut pairs) = (0.0, 0usize);
        for i in 0..n {
            for j in i + 1..n {
                sum += (inputs.row(i) - inputs.row(j)).norm();
                pairs += 1;
            }
        }
        if pairs > 0 && sum > 0.0 {
            let l = sum / pairs as f64;
            self.length_scales.iter_mut().for_each(|x| *x = l);
        }
        let v = outputs.variance();
        if v > 0.0 {
            self.amplitude = v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::RowDVector;

    #[test]
    fn gradients_match_finite_differences() {
        let check = |k: Matern52, a: &[f64], b: &[f64]| {
            let (x1, x2) = (RowDVector::from_row_slice(a), RowDVector::from_row_slice(b));
            let g = k.gradient(&x1, &x2);
            let p = k.get_parameters();
            for i in 0..p.len() {
                let h = 1e-6;
                let (mut up, mut down) = (k.clone(), k.clone());
                let mut q = p.clone();
                q[i] += h;
                up.set_parameters(&q);
                q[i] -= 2.0 * h;
                down.set_parameters(&q);
                let fd = (up.kernel(&x1, &x2) - down.kernel(&x1, &x2)) / (2.0 * h);
                assert!(
                    (fd - g[i]).abs() < 1e-5,
                    "parameter {i} of {k:?}: {fd} vs {}",
                    g[i]
                );
            }
        };
        let ard = Matern52 {
            length_scales: vec![0.3, 1.2, 0.7],
            amplitude: 2.0,
        };
        let iso = Matern52 {
            length_scales: vec![0.4],
            amplitude: 0.5,
        };
        for (a, b) in [([0.1, 0.5, 0.9], [0.2, 0.1, 0.9]), ([0.3; 3], [0.3; 3])] {
            check(ard.clone(), &a, &b);
            check(iso.clone(), &a, &b);
        }
        // One shared scale is the same kernel as equal per-input scales.
        let x1 = RowDVector::from_row_slice(&[0.1, 0.5, 0.9]);
        let x2 = RowDVector::from_row_slice(&[0.6, 0.2, 0.3]);
        let same = Matern52 {
            length_scales: vec![0.4; 3],
            ..iso.clone()
        };
        assert!((iso.kernel(&x1, &x2) - same.kernel(&x1, &x2)).abs() < 1e-12);
        // No length scales at all (public fields): scale 1, no panic.
        let empty = Matern52 {
            length_scales: Vec::new(),
            amplitude: 1.0,
        };
        assert!(empty.kernel(&x1, &x2).is_finite());
        assert_eq!(empty.gradient(&x1, &x2).len(), 1);
    }
}
