//! Probability outputs of an SVM, as libsvm computes them (Chang & Lin 2011, Sec. 8):
//!
//! - **Platt scaling** of each binary machine, P(+1 | f) = 1 / (1 + exp(A f + B)), with A and
//!   B fitted on decision values from an internal 5-fold cross-validation by the Newton method
//!   with backtracking of Lin, Lin & Weng (Machine Learning 2007), targets smoothed to
//!   (N₊ + 1) / (N₊ + 2) and 1 / (N₋ + 2);
//! - **pairwise coupling** of the k(k-1)/2 pairwise probabilities r_ij into one distribution
//!   p, by the second method of Wu, Lin & Weng (JMLR 2004), min ½ Σ (r_ji p_i - r_ij p_j)²
//!   subject to Σ p = 1, solved by the fixed-point iteration libsvm uses.

use serde::{Deserialize, Serialize};

/// A fitted sigmoid.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sigmoid {
    /// Slope (negative when larger decision values mean the positive class).
    pub a: f64,
    /// Offset.
    pub b: f64,
}

impl Sigmoid {
    /// Whether A and B are finite numbers (a model file's NaN would make every probability
    /// NaN, or coupling would spread them evenly).
    pub fn is_finite(&self) -> bool {
        self.a.is_finite() && self.b.is_finite()
    }

    /// Fits A and B on decision values and their labels (+1 / -1).
    pub fn fit(decision: &[f64], positive: &[bool]) -> Sigmoid {
        let prior1 = positive.iter().filter(|&&p| p).count() as f64;
        let prior0 = positive.len() as f64 - prior1;
        let (max_iter, min_step, sigma, eps) = (100, 1e-10, 1e-12, 1e-5);
        let hi = (prior1 + 1.0) / (prior1 + 2.0);
        let lo = 1.0 / (prior0 + 2.0);
        let t: Vec<f64> = positive.iter().map(|&p| if p { hi } else { lo }).collect();
        let objective = |a: f64, b: f64| -> f64 {
            decision
                .iter()
                .zip(&t)
                .map(|(&f, &t)| {
                    let z = f * a + b;
                    if z >= 0.0 {
                        t * z + (-z).exp().ln_1p()
                    } else {
                        (t - 1.0) * z + z.exp().ln_1p()
                    }
                })
                .sum()
        };
        let (mut a, mut b) = (0.0, ((prior0 + 1.0) / (prior1 + 1.0)).ln());
        let mut fval = objective(a, b);
        for _ in 0..max_iter {
            let (mut h11, mut h22, mut h21, mut g1, mut g2) = (sigma, sigma, 0.0, 0.0, 0.0);
            for (&f, &t) in decision.iter().zip(&t) {
                let z = f * a + b;
                let (p, q) = if z >= 0.0 {
                    let e = (-z).exp();
                    (e / (1.0 + e), 1.0 / (1.0 + e))
                } else {
                    let e = z.exp();
                    (1.0 / (1.0 + e), e / (1.0 + e))
                };
                let d2 = p * q;
                h11 += f * f * d2;
                h22 += d2;
                h21 += f * d2;
                let d1 = t - p;
                g1 += f * d1;
                g2 += d1;
            }
            if g1.abs() < eps && g2.abs() < eps {
                break;
            }
            let det = h11 * h22 - h21 * h21;
            let da = -(h22 * g1 - h21 * g2) / det;
            let db = -(-h21 * g1 + h11 * g2) / det;
            let gd = g1 * da + g2 * db;
            let mut step = 1.0;
            while step >= min_step {
                let (na, nb) = (a + step * da, b + step * db);
                let nf = objective(na, nb);
                if nf < fval + 1e-4 * step * gd {
                    (a, b, fval) = (na, nb, nf);
                    break;
                }
                step /= 2.0;
            }
            if step < min_step {
                break;
            }
        }
        Sigmoid { a, b }
    }

    /// P(+1 | f).
    pub fn probability(&self, f: f64) -> f64 {
        let z = f * self.a + self.b;
        if z >= 0.0 {
            (-z).exp() / (1.0 + (-z).exp())
        } else {
            1.0 / (1.0 + z.exp())
        }
    }
}

/// Couples pairwise probabilities `r[i][j]` = P(i | i or j) (k x k, r_ji = 1 - r_ij) into
/// class probabilities summing to 1.
pub fn couple(r: &[Vec<f64>]) -> Vec<f64> {
    let k = r.len();
    if k == 1 {
        return vec![1.0];
    }
    let mut q = vec![vec![0.0; k]; k];
    for t in 0..k {
        for j in 0..k {
            if j != t {
                q[t][t] += r[j][t] * r[j][t];
                q[t][j] = -r[j][t] * r[t][j];
            }
        }
    }
    let mut p = vec![1.0 / k as f64; k];
    let mut qp = vec![0.0; k];
    let eps = 0.005 / k as f64;
    for _ in 0..k.max(100) {
        let mut pqp = 0.0;
        for t in 0..k {
            qp[t] = (0..k).map(|j| q[t][j] * p[j]).sum();
            pqp += p[t] * qp[t];
        }
        let max_error = qp.iter().map(|&v| (v - pqp).abs()).fold(0.0, f64::max);
        if max_error < eps {
            break;
        }
        for t in 0..k {
            let diff = (-qp[t] + pqp) / q[t][t];
            p[t] += diff;
            pqp = (pqp + diff * (diff * q[t][t] + 2.0 * qp[t])) / (1.0 + diff) / (1.0 + diff);
            for j in 0..k {
                qp[j] = (qp[j] + diff * q[t][j]) / (1.0 + diff);
                p[j] /= 1.0 + diff;
            }
        }
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sigmoid_is_monotone_and_calibrated_on_separable_scores() {
        let f: Vec<f64> = (0..200).map(|i| (i as f64 - 100.0) / 20.0).collect();
        let pos: Vec<bool> = f.iter().map(|&v| v > 0.0).collect();
        let s = Sigmoid::fit(&f, &pos);
        assert!(s.a < 0.0);
        assert!(s.probability(3.0) > 0.95 && s.probability(-3.0) < 0.05);
        assert!((s.probability(0.0) - 0.5).abs() < 0.1);
        // Overlapping scores: a flatter sigmoid.
        let noisy: Vec<bool> = (0..200).map(|i| (i * 7919) % 3 != 0).collect();
        let flat = Sigmoid::fit(&f, &noisy);
        assert!(flat.a.abs() < s.a.abs());
    }

    #[test]
    fn coupling_sums_to_one_and_recovers_consistent_pairs() {
        let truth = [0.5, 0.3, 0.2];
        let r: Vec<Vec<f64>> = (0..3)
            .map(|i| {
                (0..3)
                    .map(|j| {
                        if i == j {
                            0.0
                        } else {
                            truth[i] / (truth[i] + truth[j])
                        }
                    })
                    .collect()
            })
            .collect();
        let p = couple(&r);
        assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-9);
        for (a, b) in p.iter().zip(truth) {
            assert!((a - b).abs() < 5e-3, "{p:?}");
        }
        assert_eq!(couple(&[vec![0.0]]), vec![1.0]);
    }
}
