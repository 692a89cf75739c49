//! Self-organizing maps (Kohonen 1982) as the visual vocabulary of Temporal Bag-of-Words
//! (Guillaume et al. 2011, Sec. 3.2): a square S x S map (5x5 to 20x20 in the paper),
//! toroidal (the grid wraps around, so no unit sits on an edge), Gaussian neighbourhood.
//!
//! - **Online** training: samples in a seeded random order each epoch; unit j moves by
//!   `lr(t) h(j, bmu) (x - w_j)` with `h = exp(-d² / (2 σ(t)²))`, `d` the toroidal grid
//!   distance; `lr` and `σ` decay exponentially from their start to their end value over all
//!   steps.
//! - **Batch** training: per epoch, each unit becomes the neighbourhood-weighted mean of the
//!   samples, `w_j = Σ_i h(j, bmu_i) x_i / Σ_i h(j, bmu_i)`; `σ` decays per epoch.
//! - **Initialisation**: random training samples, or the plane of the first two principal
//!   components (spanning ±2 standard deviations).
//!
//! The best-matching unit is the closest by Euclidean distance, the lowest index on ties.
//! Training is deterministic for a seed whatever the thread count (online training is
//! sequential; batch assignments are independent per sample and summed in sample order).
//! After training, the quantization error (mean distance to the BMU) and the topographic error
//! (fraction of samples whose two best units are not neighbours on the torus) are reported.

use placekit_core::{Error, Result, SplitMix64};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::pca::{Components, Pca};

/// How the map is trained.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum SomTraining {
    /// Sample by sample (Kohonen's rule). The default.
    #[default]
    Online,
    /// Epoch by epoch (batch map).
    Batch,
}

/// How the units start.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum SomInit {
    /// Random training samples. The default.
    #[default]
    Samples,
    /// The plane of the first two principal components.
    Pca,
}

impl std::str::FromStr for SomTraining {
    type Err = placekit_core::ParseError;

    fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
        match s {
            "online" => Ok(SomTraining::Online),
            "batch" => Ok(SomTraining::Batch),
            _ => Err(placekit_core::ParseError::new(s, "online or batch")),
        }
    }
}

impl std::fmt::Display for SomTraining {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            SomTraining::Online => "online",
            SomTraining::Batch => "batch",
        })
    }
}

impl std::str::FromStr for SomInit {
    type Err = placekit_core::ParseError;

    fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
        match s {
            "samples" => Ok(SomInit::Samples),
            "pca" => Ok(SomInit::Pca),
            _ => Err(placekit_core::ParseError::new(s, "samples or pca")),
        }
    }
}

impl std::fmt::Display for SomInit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            SomInit::Samples => "samples",
            SomInit::Pca => "pca",
        })
    }
}

/// SOM settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SomParams {
    /// Units per side. By default, 10.
    pub side: usize,
    /// Passes over the data. By default, 20.
    pub epochs: usize,
    /// Online or batch. By default, online.
    pub training: SomTraining,
    /// Initialisation. By default, random samples.
    pub init: SomInit,
    /// Start and end learning rate (online). By default, 0.5 and 0.01.
    pub learning_rate: (f64, f64),
    /// Start and end neighbourhood width σ in grid units; `None` starts at side / 2.
    /// By default, side / 2 down to 0.5.
    pub radius: Option<(f64, f64)>,
    /// Random seed. By default, 0.
    pub seed: u64,
}

impl Default for SomParams {
    fn default() -> Self {
        SomParams {
            side: 10,
            epochs: 20,
            training: SomTraining::Online,
            init: SomInit::Samples,
            learning_rate: (0.5, 0.01),
            radius: None,
            seed: 0,
        }
    }
}

/// A trained map.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Som {
    side: usize,
    dim: usize,
    /// side² x dim, unit (row r, column c) at r * side + c.
    weights: Vec<f32>,
    /// Mean Euclidean distance of the training samples to their BMU.
    pub quantization_error: f64,
    /// Fraction of training samples whose first and second BMUs are not torus neighbours.
    pub topographic_error: f64,
}

/// Squared toroidal distance between units `a` and `b` of a `side x side` map.
pub fn toroidal_distance_sq(side: usize, a: usize, b: usize) -> f64 {
    let wrap = |p: usize, q: usize| {
        let d = p.abs_diff(q);
        d.min(side - d) as f64
    };
    let (dr, dc) = (wrap(a / side, b / side), wrap(a % side, b % side));
    dr * dr + dc * dc
}

fn sq_dist(a: &[f32], b: &[f32]) -> f32 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// The largest map side accepted (256 x 256 = 65 536 units; the TBoW paper uses 5x5 to 20x20).
/// A map of S x S units of dimension d holds 4·S²·d bytes of weights and its training costs
/// S² distances per sample and step, so a mistyped `som:3000x3000` (9 million units, 2.9 GB at
/// d = 80) is refused before anything is allocated.
pub const MAX_SIDE: usize = 256;

impl SomParams {
    /// Checks the settings: a side of 1 ..= [`MAX_SIDE`], at least one epoch, positive
    /// learning rates and neighbourhood widths.
    pub fn check(&self) -> Result<()> {
        if self.side == 0 {
            return Err(Error::param("som", "the map needs at least 1x1 units"));
        }
        if self.side > MAX_SIDE {
            return Err(Error::param(
                "som",
                format!(
                    "a {s}x{s} map has {} units ({:.1} GB of weights per 100 dimensions); the most is {MAX_SIDE}x{MAX_SIDE}",
                    self.side.saturating_mul(self.side),
                    (self.side as f64).powi(2) * 400.0 / 1e9,
                    s = self.side
                ),
            ));
        }
        if self.epochs == 0 {
            return Err(Error::param("som-epochs", "train for at least one epoch"));
        }
        if self.epochs > MAX_EPOCHS {
            return Err(Error::param(
                "som-epochs",
                format!(
                    "{} epochs; at most {MAX_EPOCHS} (TBoW's maps converge in tens; a mistyped count would run for days)",
                    self.epochs
                ),
            ));
        }
        let (l0, l1) = self.learning_rate;
        let radius_ok = self.radius.is_none_or(|(r0, r1)| r0 > 0.0 && r1 > 0.0);
        if !(radius_ok && l0 > 0.0 && l1 > 0.0) {
            return Err(Error::param(
                "som",
                "radius and learning rate must be positive",
            ));
        }
        Ok(())
    }
}

/// The most training epochs accepted (issue 29: an unbounded count ran for ever).
pub const MAX_EPOCHS: usize = 100_000;

impl Som {
    /// Trains a map on `data` (`n` rows of `dim`).
    pub fn fit(params: &SomParams, data: &[f32], dim: usize) -> Result<Som> {
        params.check()?;
        if dim == 0 || data.len() % dim != 0 || data.is_empty() {
            return Err(Error::InvalidData(format!(
                "{} values do not form rows of dimension {dim}",
                data.len()
            )));
        }
        if data.iter().any(|v| !v.is_finite()) {
            return Err(Error::InvalidData(
                "SOM input contains NaN or infinite values".into(),
            ));
        }
        let n = data.len() / dim;
        let units = params.side * params.side;
        let mut rng = SplitMix64::new(params.seed);
        let mut som = Som {
            side: params.side,
            dim,
            weights: Vec::with_capacity(units * dim),
            quantization_error: 0.0,
            topographic_error: 0.0,
        };
        match params.init {
            SomInit::Samples => {
                for _ in 0..units {
                    let i = rng.below(n);
                    som.weights.extend_from_slice(&data[i * dim..(i + 1) * dim]);
                }
            }
            SomInit::Pca => {
                let pca = Pca::fit(Components::Count(2.min(dim)), data, dim)?;
                let mean: Vec<f32> = (0..dim)
                    .map(|j| {
                        data.chunks_exact(dim).map(|r| r[j] as f64).sum::<f64>() as f32 / n as f32
                    })
                    .collect();
                let sd: Vec<f64> = pca.explained_variance.iter().map(|v| v.sqrt()).collect();
                let s = params.side;
                let coord = |i: usize| {
                    if s == 1 {
                        0.0
                    } else {
                        4.0 * i as f64 / (s - 1) as f64 - 2.0
                    }
                };
                for r in 0..s {
                    for c in 0..s {
                        for (j, &m) in mean.iter().enumerate() {
                            let mut v = m as f64 + coord(r) * sd[0] * pca.component(0)[j] as f64;
                            if pca.k() > 1 {
                                v += coord(c) * sd[1] * pca.component(1)[j] as f64;
                            }
                            som.weights.push(v as f32);
                        }
                    }
                }
            }
        }
        let (r0, r1) = params.radius.unwrap_or((params.side as f64 / 2.0, 0.5));
        let (l0, l1) = params.learning_rate;
        let decay = |start: f64, end: f64, t: f64| start * (end / start).powf(t);
        // Neighbourhood table per grid distance², computed per σ.
        let grid_d2: Vec<f64> = (0..units)
            .map(|u| toroidal_distance_sq(params.side, 0, u))
            .collect();
        let offset = |a: usize, b: usize| -> usize {
            // Index into grid_d2 of the displacement from a to b (the torus is translation-invariant).
            let s = params.side;
            let dr = (b / s + s - a / s) % s;
            let dc = (b % s + s - a % s) % s;
            dr * s + dc
        };
        match params.training {
            SomTraining::Online => {
                let steps = (params.epochs * n).max(1);
                let mut order: Vec<usize> = (0..n).collect();
                let mut t = 0usize;
                for _ in 0..params.epochs {
                    rng.shuffle(&mut order);
                    for &i in &order {
                        let f = t as f64 / steps as f64;
                        let (lr, sigma) = (decay(l0, l1, f), decay(r0, r1, f));
                        let x = &data[i * dim..(i + 1) * dim];
                        let b = som.bmu(x).0;
                        let inv = -1.0 / (2.0 * sigma * sigma);
                        for u in 0..units {
                            let h = (grid_d2[offset(b, u)] * inv).exp() * lr;
                            if h < 1e-6 {
                                continue;
                            }
                            let h = h as f32;
                            for (w, &v) in som.weights[u * dim..(u + 1) * dim].iter_mut().zip(x) {
                                *w += h * (v - *w);
                            }
                        }
                        t += 1;
                    }
                }
            }
            SomTraining::Batch => {
                for e in 0..params.epochs {
                    let f = if params.epochs > 1 {
                        e as f64 / (params.epochs - 1) as f64
                    } else {
                        1.0
                    };
                    let sigma = decay(r0, r1, f);
                    let inv = -1.0 / (2.0 * sigma * sigma);
                    let bmus: Vec<usize> = data.par_chunks(dim).map(|x| som.bmu(x).0).collect();
                    let mut sums = vec![0f64; units * dim];
                    let mut counts = vec![0f64; units];
                    for (x, &b) in data.chunks_exact(dim).zip(&bmus) {
                        counts[b] += 1.0;
                        for (s, &v) in sums[b * dim..(b + 1) * dim].iter_mut().zip(x) {
                            *s += v as f64;
                        }
                    }
                    let new: Vec<Vec<f32>> = (0..units)
                        .into_par_iter()
                        .map(|u| {
                            let mut acc = vec![0f64; dim];
                            let mut den = 0f64;
                            for b in 0..units {
                                if counts[b] == 0.0 {
                                    continue;
                                }
                                let h = (grid_d2[offset(b, u)] * inv).exp();
                                den += h * counts[b];
                                for (a, &s) in acc.iter_mut().zip(&sums[b * dim..(b + 1) * dim]) {
                                    *a += h * s;
                                }
                            }
                            if den > 0.0 {
                                acc.iter().map(|a| (a / den) as f32).collect()
                            } else {
                                som.weights[u * dim..(u + 1) * dim].to_vec()
                            }
                        })
                        .collect();
                    for (u, w) in new.into_iter().enumerate() {
                        som.weights[u * dim..(u + 1) * dim].copy_from_slice(&w);
                    }
                }
            }
        }
        // Per-sample figures in parallel, summed in sample order (float sums are order-dependent).
        let per_sample: Vec<(f64, bool)> = data
            .par_chunks(dim)
            .map(|x| {
                let (b1, b2, d1) = som.two_best(x);
                ((d1 as f64).sqrt(), toroidal_chebyshev(som.side, b1, b2) > 1)
            })
            .collect();
        let qe: f64 = per_sample.iter().map(|p| p.0).sum();
        let te = per_sample.iter().filter(|p| p.1).count();
        som.quantization_error = qe / n as f64;
        som.topographic_error = te as f64 / n as f64;
        Ok(som)
    }

    /// Units per side.
    pub fn side(&self) -> usize {
        self.side
    }

    /// Number of units (side²).
    pub fn units(&self) -> usize {
        self.side * self.side
    }

    /// Input dimension.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Checks a map read from a file: a side of 1 ..= [`MAX_SIDE`] and side² whole units of
    /// finite weights.
    pub fn validate(&self) -> Result<()> {
        if self.side == 0 || self.side > MAX_SIDE {
            return Err(Error::InvalidData(format!(
                "a SOM of side {} (1 to {MAX_SIDE})",
                self.side
            )));
        }
        let units = crate::stored::rows("the SOM weights", &self.weights, self.dim)?;
        crate::stored::length("the SOM units", units, self.units())
    }

    /// Weight vector of unit `u`.
    pub fn unit(&self, u: usize) -> &[f32] {
        &self.weights[u * self.dim..(u + 1) * self.dim]
    }

    /// The best-matching unit of `x` and its squared distance (lowest index on ties).
    pub fn bmu(&self, x: &[f32]) -> (usize, f32) {
        let mut best = (0, f32::INFINITY);
        for (u, w) in self.weights.chunks_exact(self.dim).enumerate() {
            let d = sq_dist(x, w);
            if d < best.1 {
                best = (u, d);
            }
        }
        best
    }

    fn two_best(&self, x: &[f32]) -> (usize, usize, f32) {
        let (mut b1, mut d1, mut b2, mut d2) = (0, f32::INFINITY, usize::MAX, f32::INFINITY);
        for (u, w) in self.weights.chunks_exact(self.dim).enumerate() {
            let d = sq_dist(x, w);
            if d < d1 {
                (b2, d2) = (b1, d1);
                (b1, d1) = (u, d);
            } else if d < d2 {
                (b2, d2) = (u, d);
            }
        }
        (b1, if b2 == usize::MAX { b1 } else { b2 }, d1)
    }

    /// The U-matrix: per unit, the mean distance to its four torus neighbours (row-major).
    pub fn u_matrix(&self) -> Vec<f32> {
        let s = self.side;
        (0..self.units())
            .map(|u| {
                let (r, c) = (u / s, u % s);
                let nb = [
                    ((r + s - 1) % s, c),
                    ((r + 1) % s, c),
                    (r, (c + s - 1) % s),
                    (r, (c + 1) % s),
                ];
                nb.iter()
                    .map(|&(nr, nc)| sq_dist(self.unit(u), self.unit(nr * s + nc)).sqrt())
                    .sum::<f32>()
                    / 4.0
            })
            .collect()
    }
}

/// Largest per-axis toroidal distance between units (1 means 8-neighbours).
fn toroidal_chebyshev(side: usize, a: usize, b: usize) -> usize {
    let wrap = |p: usize, q: usize| {
        let d = p.abs_diff(q);
        d.min(side - d)
    };
    wrap(a / side, b / side).max(wrap(a % side, b % side))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn toroidal_distance_is_symmetric_and_wraps() {
        let s = 5;
        for a in 0..25 {
            for b in 0..25 {
                assert_eq!(toroidal_distance_sq(s, a, b), toroidal_distance_sq(s, b, a));
            }
        }
        // (0,0) and (0,4) are neighbours across the edge; (0,0) and (2,2) are the farthest.
        assert_eq!(toroidal_distance_sq(s, 0, 4), 1.0);
        assert_eq!(toroidal_distance_sq(s, 0, 20), 1.0);
        assert_eq!(toroidal_distance_sq(s, 0, 12), 8.0);
    }

    #[test]
    fn neighbourhood_weights_sum_the_same_for_every_unit() {
        // On a torus every unit sees the same neighbourhood: the sum of h is unit-independent.
        let s = 7;
        let sigma: f64 = 1.3;
        let sums: Vec<f64> = (0..s * s)
            .map(|a| {
                (0..s * s)
                    .map(|b| (-toroidal_distance_sq(s, a, b) / (2.0 * sigma * sigma)).exp())
                    .sum()
            })
            .collect();
        assert!(sums.iter().all(|v| (v - sums[0]).abs() < 1e-12));
    }

    fn clusters() -> (Vec<f32>, Vec<usize>) {
        let centres = [
            [0.0f32, 0.0, 0.0],
            [10.0, 0.0, 0.0],
            [0.0, 10.0, 0.0],
            [0.0, 0.0, 10.0],
        ];
        let mut g = SplitMix64::new(8);
        let mut d = Vec::new();
        let mut l = Vec::new();
        for i in 0..400 {
            let c = i % 4;
            d.extend(
                centres[c]
                    .iter()
                    .map(|&v| v + (g.next_f64() as f32 - 0.5) * 0.5),
            );
            l.push(c);
        }
        (d, l)
    }

    #[test]
    fn separated_clusters_land_in_distinct_units_online_and_batch() {
        let (d, l) = clusters();
        for training in [SomTraining::Online, SomTraining::Batch] {
            for init in [SomInit::Samples, SomInit::Pca] {
                let p = SomParams {
                    side: 6,
                    epochs: 10,
                    training,
                    init,
                    ..SomParams::default()
                };
                let som = Som::fit(&p, &d, 3).unwrap();
                let mut unit_of = [usize::MAX; 4];
                for (x, &c) in d.chunks_exact(3).zip(&l) {
                    let u = som.bmu(x).0;
                    if unit_of[c] == usize::MAX {
                        unit_of[c] = u;
                    }
                }
                let mut distinct = unit_of.to_vec();
                distinct.sort_unstable();
                distinct.dedup();
                assert_eq!(distinct.len(), 4, "{training:?} {init:?}: {unit_of:?}");
                assert!(
                    som.quantization_error < 2.0,
                    "{training:?} {init:?} qe {}",
                    som.quantization_error
                );
                assert!((0.0..=1.0).contains(&som.topographic_error));
            }
        }
    }

    #[test]
    fn deterministic_whatever_the_thread_count() {
        let (d, _) = clusters();
        for training in [SomTraining::Online, SomTraining::Batch] {
            let p = SomParams {
                side: 5,
                epochs: 3,
                training,
                seed: 9,
                ..SomParams::default()
            };
            let one = rayon::ThreadPoolBuilder::new()
                .num_threads(1)
                .build()
                .unwrap();
            let three = rayon::ThreadPoolBuilder::new()
                .num_threads(3)
                .build()
                .unwrap();
            let a = one.install(|| Som::fit(&p, &d, 3).unwrap());
            let b = three.install(|| Som::fit(&p, &d, 3).unwrap());
            assert_eq!(a, b);
        }
    }

    #[test]
    fn u_matrix_and_errors() {
        let (d, _) = clusters();
        let som = Som::fit(
            &SomParams {
                side: 4,
                epochs: 2,
                ..SomParams::default()
            },
            &d,
            3,
        )
        .unwrap();
        assert_eq!(som.u_matrix().len(), 16);
        assert!(Som::fit(
            &SomParams {
                side: 0,
                ..SomParams::default()
            },
            &d,
            3
        )
        .is_err());
        assert!(Som::fit(&SomParams::default(), &[f32::NAN, 0.0, 0.0], 3).is_err());
    }

    #[test]
    fn validate_accepts_a_fit_and_refuses_damaged_maps() {
        let data: Vec<f32> = (0..60).map(|i| (i % 7) as f32).collect();
        let params = SomParams {
            side: 3,
            ..Default::default()
        };
        let som = Som::fit(&params, &data, 2).unwrap();
        som.validate().unwrap();
        let mut wrong_side = som.clone();
        wrong_side.side = 4;
        let mut huge_side = som.clone();
        huge_side.side = MAX_SIDE + 1;
        let mut ragged = som.clone();
        ragged.weights.pop();
        for bad in [wrong_side, huge_side, ragged] {
            assert!(bad.validate().is_err());
        }
    }
}
