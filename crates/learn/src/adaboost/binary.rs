//! Discrete AdaBoost with decision stumps (Freund & Schapire 1997), as Mozos, Stachniss &
//! Burgard (2005, Sec. III, Algorithm 1) use it, after Viola & Jones (2001):
//!
//! 1. weights `w_i = 1 / (2 m)` for the `m` positives and `1 / (2 l)` for the `l` negatives
//!    (balanced, the paper's initialisation; or `1 / n` each);
//! 2. for `t = 1..T`: normalise the weights; take the stump `h_t` of smallest weighted error
//!    `e_t`; stop if `e_t >= 1/2` (no weak classifier better than chance is left: the
//!    weighted-error stopping rule); `alpha_t = 1/2 ln((1 - e_t) / e_t)`; multiply each weight
//!    by `exp(-alpha_t y_i h_t(x_i))`; stop after this round if `e_t = 0` (the training set is
//!    separated; `e_t` is floored at 1e-10 in `alpha_t`);
//! 3. the strong classifier is `sign(sum alpha_t h_t(x))`; its normalised margin
//!    `f(x) = sum alpha_t h_t(x) / sum alpha_t` lies in [-1, 1].
//!
//! The margin of the first `T'` rounds is the margin of the classifier trained with `T'`
//! rounds, so one training serves every `T' <= T` ([`BinaryBoost::margin_prefix`]).

use serde::{Deserialize, Serialize};

use super::stump::{SortedColumns, Stump};

/// Floor on the weighted error inside the log of `alpha`.
const MIN_ERROR: f64 = 1e-10;

/// A boosted binary classifier.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BinaryBoost {
    /// The weak classifiers in training order.
    pub stumps: Vec<Stump>,
    /// Their weights `alpha_t`.
    pub alphas: Vec<f64>,
    /// Each round's weighted training error.
    pub errors: Vec<f64>,
}

impl BinaryBoost {
    /// Trains on the samples `members` of `rows` (row-major, `dim` values each) with labels
    /// `positive[i]` (indexed by sample), for at most `rounds` rounds.
    pub fn fit(
        rows: &[f32],
        dim: usize,
        members: &[usize],
        positive: &dyn Fn(usize) -> bool,
        rounds: usize,
        balanced: bool,
    ) -> BinaryBoost {
        let n = rows.len().checked_div(dim).unwrap_or(0);
        let columns = SortedColumns::new(rows, dim, Some(members));
        let mut y = vec![0.0; n];
        let mut w = vec![0.0; n];
        let pos = members.iter().filter(|&&i| positive(i)).count();
        let neg = members.len() - pos;
        for &i in members {
            y[i] = if positive(i) { 1.0 } else { -1.0 };
            w[i] = match (balanced && pos > 0 && neg > 0, positive(i)) {
                (true, true) => 1.0 / (2.0 * pos as f64),
                (true, false) => 1.0 / (2.0 * neg as f64),
                (false, _) => 1.0 / members.len().max(1) as f64,
            };
        }
        let mut out = BinaryBoost {
            stumps: Vec::new(),
            alphas: Vec::new(),
            errors: Vec::new(),
        };
        if pos == 0 || neg == 0 {
            // One class only: a single stump that says it everywhere.
            let polarity = if pos > 0 { 1 } else { -1 };
            out.stumps.push(Stump {
                feature: 0,
                threshold: f32::NEG_INFINITY,
                polarity,
            });
            out.alphas.push(1.0);
            out.errors.push(0.0);
            return out;
        }
        for _ in 0..rounds {
            let total: f64 = members.iter().map(|&i| w[i]).sum();
            if !(total > 0.0 && total.is_finite()) {
                break;
            }
            for &i in members {
                w[i] /= total;
            }
            let (stump, err) = columns.best_stump(&y, &w);
            if err >= 0.5 {
                break;
            }
            let alpha = 0.5 * ((1.0 - err) / err.max(MIN_ERROR)).ln();
            for &i in members {
                let h = stump.predict(&rows[i * dim..(i + 1) * dim]);
                w[i] *= (-alpha * y[i] * h).exp();
            }
            out.stumps.push(stump);
            out.alphas.push(alpha);
            out.errors.push(err);
            if err <= 0.0 {
                break;
            }
        }
        out
    }

    /// Rounds actually trained.
    pub fn rounds(&self) -> usize {
        self.stumps.len()
    }

    /// The normalised margin in [-1, 1] (0 without rounds).
    pub fn margin(&self, x: &[f32]) -> f64 {
        self.margin_prefix(x, self.stumps.len())
    }

    /// The normalised margin of the first `rounds` rounds.
    pub fn margin_prefix(&self, x: &[f32], rounds: usize) -> f64 {
        let t = rounds.min(self.stumps.len());
        let (mut s, mut a) = (0.0, 0.0);
        for (st, &al) in self.stumps[..t].iter().zip(&self.alphas[..t]) {
            s += al * st.predict(x);
            a += al;
        }
        if a > 0.0 {
            s / a
        } else {
            0.0
        }
    }

    /// The margins of the first `1..=rounds()` rounds, in one pass.
    pub fn margins_all_prefixes(&self, x: &[f32]) -> Vec<f64> {
        let (mut s, mut a) = (0.0, 0.0);
        self.stumps
            .iter()
            .zip(&self.alphas)
            .map(|(st, &al)| {
                s += al * st.predict(x);
                a += al;
                if a > 0.0 {
                    s / a
                } else {
                    0.0
                }
            })
            .collect()
    }

    /// The highest feature index read, plus one (0 without stumps).
    pub fn dim_needed(&self) -> usize {
        self.stumps
            .iter()
            .map(|s| s.feature as usize + 1)
            .max()
            .unwrap_or(0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use placekit_core::SplitMix64;

    #[test]
    fn separable_data_is_learned_with_zero_training_error() {
        // Positives inside a square, negatives outside: no single stump separates them, a
        // handful of boosted stumps do.
        let mut g = SplitMix64::new(2);
        let n = 300;
        let rows: Vec<f32> = (0..2 * n).map(|_| g.next_f64() as f32).collect();
        let inside = |i: usize| {
            let (x, y) = (rows[2 * i], rows[2 * i + 1]);
            (0.3..0.7).contains(&x) && (0.3..0.7).contains(&y)
        };
        let members: Vec<usize> = (0..n).collect();
        let b = BinaryBoost::fit(&rows, 2, &members, &inside, 200, true);
        let wrong = (0..n)
            .filter(|&i| (b.margin(&rows[2 * i..2 * i + 2]) > 0.0) != inside(i))
            .count();
        assert_eq!(wrong, 0, "training error after {} rounds", b.rounds());
        assert!(b.errors.iter().all(|&e| e < 0.5));
        // Prefixes are the margins of shorter classifiers.
        let x = &rows[0..2];
        let all = b.margins_all_prefixes(x);
        assert!((all[2] - b.margin_prefix(x, 3)).abs() < 1e-12);
        assert!((all[all.len() - 1] - b.margin(x)).abs() < 1e-12);
    }

    #[test]
    fn training_is_deterministic_and_one_class_is_a_constant() {
        let rows: Vec<f32> = (0..40).map(|i| (i * 7 % 13) as f32).collect();
        let members: Vec<usize> = (0..20).collect();
        let odd = |i: usize| i % 2 == 1;
        let a = BinaryBoost::fit(&rows, 2, &members, &odd, 30, true);
        let b = BinaryBoost::fit(&rows, 2, &members, &odd, 30, true);
        assert_eq!(a, b);
        let all = BinaryBoost::fit(&rows, 2, &members, &|_| true, 30, true);
        assert!(all.margin(&rows[0..2]) > 0.0);
    }
}
