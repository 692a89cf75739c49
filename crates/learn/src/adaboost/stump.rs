//! Decision stumps, the weak classifiers of Mozos et al. (2005, Sec. III: "the weak
//! classifiers are ... thresholds on single features"), and the exact search for the stump of
//! smallest weighted error.
//!
//! A stump on feature `j` with threshold `t` and polarity `p` (+1 or -1) says `p` when
//! `x_j > t` and `-p` otherwise. The search presorts every feature once ([`SortedColumns`])
//! and then, for each round's weights, sweeps each feature's values in increasing order
//! keeping the weight of positives and negatives at or below the threshold: both polarities'
//! errors at every threshold between two distinct values (and below all of them) in one pass,
//! O(n d) per round. Thresholds are midpoints between neighbouring distinct values. Ties go to
//! the lowest feature, then the lowest threshold, then polarity +1, so the result does not
//! depend on how features are spread over threads.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// A decision stump.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stump {
    /// The feature it reads.
    pub feature: u32,
    /// The threshold.
    pub threshold: f32,
    /// +1: positive above the threshold; -1: positive at or below it.
    pub polarity: i8,
}

impl Stump {
    /// +1 or -1 for the sample `x`.
    pub fn predict(&self, x: &[f32]) -> f64 {
        let above = x[self.feature as usize] > self.threshold;
        if above == (self.polarity > 0) {
            1.0
        } else {
            -1.0
        }
    }
}

/// Every feature's values in increasing order, with the sample each came from.
#[derive(Clone, Debug)]
pub struct SortedColumns {
    /// Per feature, (value, sample) in increasing value (ties by sample index).
    columns: Vec<Vec<(f32, u32)>>,
}

impl SortedColumns {
    /// Sorts the columns of `rows` (row-major, `dim` values per sample) restricted to the
    /// samples in `members` (all samples when `None`).
    pub fn new(rows: &[f32], dim: usize, members: Option<&[usize]>) -> SortedColumns {
        let n = rows.len().checked_div(dim).unwrap_or(0);
        let all: Vec<usize>;
        let members = match members {
            Some(m) => m,
            None => {
                all = (0..n).collect();
                &all
            }
        };
        let columns = (0..dim)
            .into_par_iter()
            .map(|j| {
                let mut c: Vec<(f32, u32)> = members
                    .iter()
                    .map(|&i| (rows[i * dim + j], i as u32))
                    .collect();
                c.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                c
            })
            .collect();
        SortedColumns { columns }
    }

    /// Number of features.
    pub fn dim(&self) -> usize {
        self.columns.len()
    }

    /// The stump of smallest weighted error for labels `y` (+1 / -1 per sample, indexed by
    /// sample) and weights `w`, and that error (weights need not sum to 1; the error is in
    /// their units).
    pub fn best_stump(&self, y: &[f64], w: &[f64]) -> (Stump, f64) {
        let (mut total_pos, mut total_neg) = (0.0, 0.0);
        if let Some(col) = self.columns.first() {
            for &(_, i) in col {
                if y[i as usize] > 0.0 {
                    total_pos += w[i as usize];
                } else {
                    total_neg += w[i as usize];
                }
            }
        }
        let best = self
            .columns
            .par_iter()
            .enumerate()
            .map(|(j, col)| best_on_column(j, col, y, w, total_pos, total_neg))
            .reduce_with(|a, b| {
                if b.1 < a.1 || (b.1 == a.1 && b.0.feature < a.0.feature) {
                    b
                } else {
                    a
                }
            });
        best.unwrap_or((
            Stump {
                feature: 0,
                threshold: 0.0,
                polarity: 1,
            },
            total_neg.min(total_pos),
        ))
    }
}

/// The best stump on one sorted column.
fn best_on_column(
    j: usize,
    col: &[(f32, u32)],
    y: &[f64],
    w: &[f64],
    total_pos: f64,
    total_neg: f64,
) -> (Stump, f64) {
    // Threshold below every value: everything is "above".
    let first = col.first().map_or(0.0, |c| c.0);
    let below_all = first - 1.0_f32.max(first.abs() * 1e-3);
    let mut best = if total_neg <= total_pos {
        // Polarity +1 predicts +1 everywhere: the negatives are wrong.
        (
            Stump {
                feature: j as u32,
                threshold: below_all,
                polarity: 1,
            },
            total_neg,
        )
    } else {
        (
            Stump {
                feature: j as u32,
                threshold: below_all,
                polarity: -1,
            },
            total_pos,
        )
    };
    let (mut pos_below, mut neg_below) = (0.0, 0.0);
    for k in 0..col.len() {
        let (v, i) = col[k];
        if y[i as usize] > 0.0 {
            pos_below += w[i as usize];
        } else {
            neg_below += w[i as usize];
        }
        let Some(&(next, _)) = col.get(k + 1) else {
            break;
        };
        if next == v {
            continue;
        }
        let threshold = ((v as f64 + next as f64) / 2.0) as f32;
        // Midpoints of adjacent floats can round onto either neighbour: keep it strictly
        // below the next value so that every sample falls on the intended side.
        let threshold = if threshold >= next { v } else { threshold };
        let err_plus = pos_below + (total_neg - neg_below);
        let err_minus = neg_below + (total_pos - pos_below);
        if err_plus < best.1 {
            best = (
                Stump {
                    feature: j as u32,
                    threshold,
                    polarity: 1,
                },
                err_plus,
            );
        }
        if err_minus < best.1 {
            best = (
                Stump {
                    feature: j as u32,
                    threshold,
                    polarity: -1,
                },
                err_minus,
            );
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use placekit_core::SplitMix64;

    /// The weighted error of a stump.
    fn error(s: &Stump, rows: &[f32], dim: usize, y: &[f64], w: &[f64]) -> f64 {
        (0..y.len())
            .filter(|&i| s.predict(&rows[i * dim..(i + 1) * dim]) != y[i])
            .map(|i| w[i])
            .sum()
    }

    #[test]
    fn search_agrees_with_brute_force() {
        let mut g = SplitMix64::new(8);
        for trial in 0..20 {
            let (n, dim) = (40 + trial, 3);
            // Few distinct values, so that ties between values are common.
            let rows: Vec<f32> = (0..n * dim).map(|_| g.below(9) as f32 * 0.5).collect();
            let y: Vec<f64> = (0..n)
                .map(|_| if g.below(2) == 0 { 1.0 } else { -1.0 })
                .collect();
            let w: Vec<f64> = (0..n).map(|_| g.next_f64() + 0.01).collect();
            let (s, e) = SortedColumns::new(&rows, dim, None).best_stump(&y, &w);
            assert!((error(&s, &rows, dim, &y, &w) - e).abs() < 1e-9);
            // Brute force: every feature, every data value as a threshold, both polarities,
            // and a threshold below everything.
            let mut best = f64::INFINITY;
            for j in 0..dim {
                let mut ts: Vec<f32> = (0..n).map(|i| rows[i * dim + j]).collect();
                ts.push(-100.0);
                for &t in &ts {
                    for p in [1i8, -1] {
                        let st = Stump {
                            feature: j as u32,
                            threshold: t,
                            polarity: p,
                        };
                        best = best.min(error(&st, &rows, dim, &y, &w));
                    }
                }
            }
            assert!(
                (best - e).abs() < 1e-9,
                "trial {trial}: brute {best} vs search {e}"
            );
        }
    }

    #[test]
    fn a_separable_feature_is_found() {
        // Feature 1 separates: below 0.5 negative, above positive; feature 0 is noise.
        let rows = [0.3, 0.1, 0.9, 0.2, 0.1, 0.8, 0.5, 0.9, 0.7, 0.4];
        let y = [-1.0, -1.0, 1.0, 1.0, -1.0];
        let w = [0.2; 5];
        let (s, e) = SortedColumns::new(&rows, 2, None).best_stump(&y, &w);
        assert_eq!(e, 0.0);
        assert_eq!((s.feature, s.polarity), (1, 1));
        assert!(s.threshold > 0.2 && s.threshold < 0.8);
    }
}
