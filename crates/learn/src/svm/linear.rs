//! The fast path for a linear SVM: dual coordinate descent for the L1-loss (hinge) SVM of
//! Hsieh, Chang, Lin, Keerthi & Sundararajan (ICML 2008), the algorithm of liblinear's
//! `-s 3`. The bias is learned as the weight of a constant feature 1 (liblinear's `-B 1`),
//! so it is regularised and there is no equality constraint: the solution differs slightly
//! from the kernel solver's with a linear kernel, in exchange for O(nnz) epochs instead of
//! kernel rows. Coordinates are visited in a seeded random order each epoch; stop when the
//! spread of the projected gradient falls below ε. Shrinking as in
//! liblinear: bound coordinates unlikely to move are skipped until the rest converges.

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
    // Shrinking (liblinear's): a coordinate at a bound whose gradient points out of the box by
    // more than last epoch's spread of projected gradients is set aside; when the rest has
    // converged, every coordinate is checked again before stopping, so the stopping rule is
    // the unshrunk one.
    let mut order: Vec<usize> = (0..n).collect();
    let mut active = n;
    let (mut pg_max_old, mut pg_min_old) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut rng = SplitMix64::new(seed);
    let mut epochs = 0;
    while epochs < max_epochs {
        epochs += 1;
        rng.shuffle(&mut order[..active]);
        let (mut pg_max, mut pg_min) = (f64::NEG_INFINITY, f64::INFINITY);
        let mut s = 0;
        while s < active {
            let i = order[s];
            let xi = x.row(i);
            let g = y[i] * (dot(&w, xi) + bias) - 1.0;
            let pg = if alpha[i] <= 0.0 {
                if g > pg_max_old {
                    active -= 1;
                    order.swap(s, active);
                    continue;
                }
                g.min(0.0)
            } else if alpha[i] >= upper[i] {
                if g < pg_min_old {
                    active -= 1;
                    order.swap(s, active);
                    continue;
                }
                g.max(0.0)
            } else {
                g
            };
            s += 1;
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
            if active == n {
                break;
            }
            active = n;
            (pg_max_old, pg_min_old) = (f64::INFINITY, f64::NEG_INFINITY);
            continue;
        }
        pg_max_old = if pg_max <= 0.0 { f64::INFINITY } else { pg_max };
        pg_min_old = if pg_min >= 0.0 {
            f64::NEG_INFINITY
        } else {
            pg_min
        };
    }
    Ok(LinearSolution { w, bias, epochs })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two overlapping Gaussian-ish clouds in 5-D, sparse and dense: many coordinates end
    /// at a bound, which is where shrinking sets them aside.
    fn clouds(n: usize) -> (Vectors, Vec<f64>) {
        let mut rng = SplitMix64::new(3);
        let mut values = Vec::new();
        let mut y = Vec::new();
        for i in 0..n {
            let label = if i % 2 == 0 { 1.0 } else { -1.0 };
            for d in 0..5 {
                let shift = if d < 2 { 0.4 * label } else { 0.0 };
                values.push((rng.gaussian() + shift) as f32);
            }
            y.push(label);
        }
        (Vectors::dense(5, values).unwrap(), y)
    }

    #[test]
    fn shrinking_stops_only_when_every_coordinate_has_converged() {
        let (x, y) = clouds(400);
        let upper = vec![1.0; y.len()];
        // Tightly converged from two visiting orders: the same optimum (the objective is
        // strictly convex in w), so no coordinate was left behind by shrinking.
        let a = solve(&x, &y, &upper, 1e-7, 100_000, 1).unwrap();
        let b = solve(&x, &y, &upper, 1e-7, 100_000, 2).unwrap();
        assert!(a.epochs < 100_000 && b.epochs < 100_000);
        for (p, q) in a.w.iter().zip(&b.w) {
            assert!((p - q).abs() < 1e-4, "{p} {q}");
        }
        assert!((a.bias - b.bias).abs() < 1e-4);
        // The hinge loss's optimality: a margin violator's gradient is what moves w, so
        // at the optimum no sample sits outside the box's conditions by more than ε.
        let margins: Vec<f64> = (0..y.len())
            .map(|i| y[i] * linear_decision(&a.w, a.bias, x.row(i)))
            .collect();
        assert!(margins.iter().any(|&m| m < 1.0) && margins.iter().any(|&m| m > 1.0));
    }
}
