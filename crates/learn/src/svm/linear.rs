//! The fast path for a linear SVM: dual coordinate descent for the L1-loss (hinge) SVM of
//! Hsieh, Chang, Lin, Keerthi & Sundararajan (ICML 2008), the algorithm of liblinear's
//! `-s 3`. The bias is learned as the weight of a constant feature 1 (liblinear's `-B 1`),
//! so it is regularised and there is no equality constraint: the solution differs slightly
//! from the kernel solver's with a linear kernel, in exchange for O(nnz) epochs instead of
//! kernel rows. Coordinates are visited in a seeded random order each epoch; stop when the
//! spread of the projected gradient falls below ε.

use placekit_core::{Result, SplitMix64};

use super::vectors::{VectorRef, Vectors};

/// The result: f(x) = w · x + bias.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearSolution {
    /// The weights, one per dimension.
    pub w: Vec<f64>,
    /// The bias.
    pub bias: f64,
    /// Epochs run.
    pub epochs: usize,
}

/// w · x. Dense vectors use eight independent accumulators: one is a serial chain of
/// dependent additions (the compiler may not reorder float sums), eight let it vectorise.
fn dot(w: &[f64], x: VectorRef) -> f64 {
    match x {
        VectorRef::Dense(v) => {
            let n = v.len().min(w.len());
            let (v, w) = (&v[..n], &w[..n]);
            let mut acc = [0f64; 8];
            for (vc, wc) in v.chunks_exact(8).zip(w.chunks_exact(8)) {
                for ((a, &x), &y) in acc.iter_mut().zip(vc).zip(wc) {
                    *a += x as f64 * y;
                }
            }
            let tail: f64 = v[n / 8 * 8..]
                .iter()
                .zip(&w[n / 8 * 8..])
                .map(|(&a, &b)| a as f64 * b)
                .sum();
            acc.iter().sum::<f64>() + tail
        }
        VectorRef::Sparse { indices, values } => indices
            .iter()
            .zip(values)
            .map(|(&i, &v)| w[i as usize] * v as f64)
            .sum(),
    }
}

/// `w += d x`.
pub(crate) fn axpy(w: &mut [f64], d: f64, x: VectorRef) {
    match x {
        VectorRef::Dense(v) => w.iter_mut().zip(v).for_each(|(w, &a)| *w += d * a as f64),
        VectorRef::Sparse { indices, values } => {
            for (&i, &v) in indices.iter().zip(values) {
                w[i as usize] += d * v as f64;
            }
        }
    }
}

/// w · x for dense weights.
pub fn linear_decision(w: &[f64], bias: f64, x: VectorRef) -> f64 {
    dot(w, x) + bias
}

/// Solves for `x` with labels `y` (+1 / -1) and per-sample bounds `upper`.
pub fn solve(
    x: &Vectors,
    y: &[f64],
    upper: &[f64],
    eps: f64,
    max_epochs: usize,
    seed: u64,
) -> Result<LinearSolution> {
    let n = y.len();
    let mut w = vec![0f64; x.dim()];
    let mut bias = 0f64;
    let mut alpha = vec![0f64; n];
    let qd: Vec<f64> = (0..n)
        .map(|i| {
            x.row(i)
                .values()
                .iter()
                .map(|&v| (v as f64).powi(2))
                .sum::<f64>()
                + 1.0
        })
        .collect();
    let mut order: Vec<usize> = (0..n).collect();
    let mut rng = SplitMix64::new(seed);
    let mut epochs = 0;
    while epochs < max_epochs {
        epochs += 1;
        rng.shuffle(&mut order);
        let (mut pg_max, mut pg_min) = (f64::NEG_INFINITY, f64::INFINITY);
        for &i in &order {
            let xi = x.row(i);
            let g = y[i] * (dot(&w, xi) + bias) - 1.0;
            let pg = if alpha[i] <= 0.0 {
                g.min(0.0)
            } else if alpha[i] >= upper[i] {
                g.max(0.0)
            } else {
                g
            };
            pg_max = pg_max.max(pg);
            pg_min = pg_min.min(pg);
            if pg.abs() > 1e-12 {
                let old = alpha[i];
                alpha[i] = (alpha[i] - g / qd[i]).clamp(0.0, upper[i]);
                let d = (alpha[i] - old) * y[i];
                axpy(&mut w, d, xi);
                bias += d;
            }
        }
        if pg_max - pg_min <= eps {
            break;
        }
    }
    Ok(LinearSolution { w, bias, epochs })
}
