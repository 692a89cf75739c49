//! k-means clustering with k-means++ seeding.
//!
//! Seeding follows Arthur & Vassilvitskii (SODA 2007): the first centre is a uniformly random
//! sample, each next one a sample drawn with probability proportional to its squared distance
//! to the nearest centre chosen so far. Lloyd iterations follow until no assignment changes or
//! [`KMeansParams::max_iter`] is reached. A cluster left empty is repaired by moving its centre
//! to the sample farthest from its own centre (each such sample used once).
//!
//! Distances are Euclidean. Assignments run in parallel over samples (each one computed
//! independently, ties to the lowest centre index); centre sums run sequentially in sample
//! order, in `f64`; the random stream comes from the seed only. So the model is the same bit for
//! bit whatever the thread count. The VPC paper uses K = 50 per sub-window (Sec. V-C).

use placekit_core::{Error, Result, SplitMix64};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// k-means settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct KMeansParams {
    /// Number of clusters. By default, 50 (VPC, Sec. V-C).
    pub k: usize,
    /// Cap on Lloyd iterations. By default, 100.
    pub max_iter: usize,
    /// Random seed for k-means++. By default, 0.
    pub seed: u64,
}

impl Default for KMeansParams {
    fn default() -> Self {
        KMeansParams {
            k: 50,
            max_iter: 100,
            seed: 0,
        }
    }
}

/// A trained codebook: `k` centres of dimension `dim`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct KMeans {
    dim: usize,
    centroids: Vec<f32>,
    /// Lloyd iterations run.
    pub iterations: usize,
    /// Sum of squared distances of the training samples to their centres.
    pub inertia: f64,
}

/// Samples per parallel task in the assignment step.
const ASSIGN_CHUNK: usize = 256;

#[inline]
fn squared_distance(a: &[f32], b: &[f32]) -> f32 {
    // Eight independent accumulators let the compiler vectorise the loop.
    let mut acc = [0f32; 8];
    let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for i in 0..8 {
            let d = x[i] - y[i];
            acc[i] += d * d;
        }
    }
    let mut s: f32 = acc.iter().sum();
    for (x, y) in ra.iter().zip(rb) {
        s += (x - y) * (x - y);
    }
    s
}

impl KMeans {
    /// Clusters `data` (`n` rows of `dim` values, row-major).
    pub fn fit(params: &KMeansParams, data: &[f32], dim: usize) -> Result<KMeans> {
        if params.k == 0 {
            return Err(Error::param(
                "k",
                "the number of clusters must be at least 1",
            ));
        }
        if dim == 0 || data.len() % dim != 0 {
            return Err(Error::InvalidData(format!(
                "{} values do not form rows of dimension {dim}",
                data.len()
            )));
        }
        if data.iter().any(|v| !v.is_finite()) {
            return Err(Error::InvalidData(
                "k-means input contains NaN or infinite values".into(),
            ));
        }
        let n = data.len() / dim;
        if n < params.k {
            return Err(Error::InvalidData(format!(
                "k-means with k = {} needs at least {} samples, got {n}",
                params.k, params.k
            )));
        }
        let row = |i: usize| &data[i * dim..(i + 1) * dim];
        let mut rng = SplitMix64::new(params.seed);
        let mut centroids = seed_plus_plus(data, dim, params.k, &mut rng);
        let mut assign = vec![usize::MAX; n];
        let mut dist = vec![0f32; n];
        let mut iterations = 0;
        loop {
            let changed = assign_all(data, dim, &centroids, &mut assign, &mut dist);
            if changed == 0 || iterations >= params.max_iter {
                break;
            }
            iterations += 1;
            // Update step, sequential in sample order (deterministic).
            let k = params.k;
            let mut sums = vec![0f64; k * dim];
            let mut counts = vec![0usize; k];
            for (x, &c) in data.chunks_exact(dim).zip(&assign) {
                counts[c] += 1;
                for (s, &v) in sums[c * dim..(c + 1) * dim].iter_mut().zip(x) {
                    *s += v as f64;
                }
            }
            // Empty-cluster repair: farthest samples first, each used once.
            let empty: Vec<usize> = (0..k).filter(|&c| counts[c] == 0).collect();
            if !empty.is_empty() {
                let mut order: Vec<usize> = (0..n).collect();
                order.sort_by(|&a, &b| dist[b].total_cmp(&dist[a]).then(a.cmp(&b)));
                for (&c, &i) in empty.iter().zip(&order) {
                    counts[c] = 1;
                    for (s, &v) in sums[c * dim..(c + 1) * dim].iter_mut().zip(row(i)) {
                        *s = v as f64;
                    }
                }
            }
            for c in 0..k {
                let inv = 1.0 / counts[c] as f64;
                for (dst, &s) in centroids[c * dim..(c + 1) * dim]
                    .iter_mut()
                    .zip(&sums[c * dim..(c + 1) * dim])
                {
                    *dst = (s * inv) as f32;
                }
            }
        }
        let inertia = dist.iter().map(|&d| d as f64).sum();
        Ok(KMeans {
            dim,
            centroids,
            iterations,
            inertia,
        })
    }

    /// A codebook from explicit centres (`k` rows of `dim`).
    pub fn from_centroids(dim: usize, centroids: Vec<f32>) -> Result<KMeans> {
        if dim == 0 || centroids.is_empty() || centroids.len() % dim != 0 {
            return Err(Error::InvalidData(
                "centroids do not form rows of the given dimension".into(),
            ));
        }
        Ok(KMeans {
            dim,
            centroids,
            iterations: 0,
            inertia: 0.0,
        })
    }

    /// Number of centres.
    pub fn k(&self) -> usize {
        self.centroids.len().checked_div(self.dim).unwrap_or(0)
    }

    /// Checks a codebook read from a file: at least one centre, whole rows of finite values.
    pub fn validate(&self) -> Result<()> {
        crate::stored::rows("the k-means centres", &self.centroids, self.dim).map(|_| ())
    }

    /// Dimension of the centres.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Centre `c`.
    pub fn centroid(&self, c: usize) -> &[f32] {
        &self.centroids[c * self.dim..(c + 1) * self.dim]
    }

    /// The nearest centre to `x` and its squared distance (lowest index on ties).
    ///
    /// `x` must have `dim` values (checked by the caller's pipeline; a mismatch panics).
    pub fn nearest(&self, x: &[f32]) -> (usize, f32) {
        nearest(&self.centroids, self.dim, x)
    }
}

fn nearest(centroids: &[f32], dim: usize, x: &[f32]) -> (usize, f32) {
    assert_eq!(x.len(), dim, "vector dimension does not match the codebook");
    let mut best = (0, f32::INFINITY);
    for (c, centre) in centroids.chunks_exact(dim).enumerate() {
        let d = squared_distance(x, centre);
        if d < best.1 {
            best = (c, d);
        }
    }
    best
}

/// Assigns every sample to its nearest centre; returns how many assignments changed.
fn assign_all(
    data: &[f32],
    dim: usize,
    centroids: &[f32],
    assign: &mut [usize],
    dist: &mut [f32],
) -> usize {
    data.par_chunks(dim * ASSIGN_CHUNK)
        .zip(assign.par_chunks_mut(ASSIGN_CHUNK))
        .zip(dist.par_chunks_mut(ASSIGN_CHUNK))
        .map(|((rows, a), d)| {
            let mut changed = 0;
            for ((x, a), d) in rows.chunks_exact(dim).zip(a.iter_mut()).zip(d.iter_mut()) {
                let (c, dd) = nearest(centroids, dim, x);
                if *a != c {
                    changed += 1;
                    *a = c;
                }
                *d = dd;
            }
            changed
        })
        .sum()
}

fn seed_plus_plus(data: &[f32], dim: usize, k: usize, rng: &mut SplitMix64) -> Vec<f32> {
    let n = data.len() / dim;
    let row = |i: usize| &data[i * dim..(i + 1) * dim];
    let mut centroids = Vec::with_capacity(k * dim);
    let first = rng.below(n);
    centroids.extend_from_slice(row(first));
    let mut d2: Vec<f64> = data
        .par_chunks(dim)
        .map(|x| squared_distance(x, row(first)) as f64)
        .collect();
    for _ in 1..k {
        let total: f64 = d2.iter().sum();
        let pick = if total > 0.0 {
            let target = rng.next_f64() * total;
            let mut acc = 0.0;
            let mut pick = n - 1;
            for (i, &d) in d2.iter().enumerate() {
                acc += d;
                if acc > target {
                    pick = i;
                    break;
                }
            }
            pick
        } else {
            // Fewer distinct samples than k: any sample (a duplicate centre is repaired later).
            rng.below(n)
        };
        let centre = row(pick).to_vec();
        d2.par_iter_mut()
            .zip(data.par_chunks(dim))
            .for_each(|(d, x)| {
                let nd = squared_distance(x, &centre) as f64;
                if nd < *d {
                    *d = nd;
                }
            });
        centroids.extend_from_slice(&centre);
    }
    centroids
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three tight, well-separated blobs in 4-D.
    fn blobs(per: usize, seed: u64) -> (Vec<f32>, Vec<usize>) {
        let centres = [
            [0.0, 0.0, 0.0, 0.0],
            [10.0, 0.0, 5.0, 0.0],
            [0.0, 10.0, 0.0, -5.0],
        ];
        let mut g = SplitMix64::new(seed);
        let mut data = Vec::new();
        let mut labels = Vec::new();
        for i in 0..per * 3 {
            let c = i % 3;
            for &v in &centres[c] {
                data.push(v + (g.next_f64() as f32 - 0.5) * 0.5);
            }
            labels.push(c);
        }
        (data, labels)
    }

    #[test]
    fn recovers_separated_blobs() {
        let (data, labels) = blobs(50, 1);
        let p = KMeansParams {
            k: 3,
            ..KMeansParams::default()
        };
        let km = KMeans::fit(&p, &data, 4).unwrap();
        // Each blob maps to one cluster, and different blobs to different clusters.
        let mut map = [usize::MAX; 3];
        for (i, &l) in labels.iter().enumerate() {
            let (c, _) = km.nearest(&data[i * 4..i * 4 + 4]);
            if map[l] == usize::MAX {
                map[l] = c;
            }
            assert_eq!(map[l], c);
        }
        assert!(map[0] != map[1] && map[1] != map[2] && map[0] != map[2]);
        assert!(km.inertia < 150.0 * 4.0 * 0.25);
    }

    #[test]
    fn same_model_whatever_the_thread_count() {
        let (data, _) = blobs(400, 2);
        let p = KMeansParams {
            k: 7,
            seed: 11,
            ..KMeansParams::default()
        };
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let four = rayon::ThreadPoolBuilder::new()
            .num_threads(4)
            .build()
            .unwrap();
        let a = one.install(|| KMeans::fit(&p, &data, 4).unwrap());
        let b = four.install(|| KMeans::fit(&p, &data, 4).unwrap());
        assert_eq!(a, b);
    }

    #[test]
    fn duplicates_and_empty_clusters_are_repaired() {
        // 10 samples, only 2 distinct, k = 4: every centre must still be a sample.
        let mut data = vec![0f32; 10 * 2];
        for i in 5..10 {
            data[i * 2] = 1.0;
        }
        let p = KMeansParams {
            k: 4,
            ..KMeansParams::default()
        };
        let km = KMeans::fit(&p, &data, 2).unwrap();
        assert_eq!(km.k(), 4);
        assert!(km.inertia.abs() < 1e-9);
        for c in 0..4 {
            assert!(km.centroid(c).iter().all(|v| v.is_finite()));
        }
    }

    #[test]
    fn bad_inputs_are_errors() {
        let p = KMeansParams::default();
        assert!(KMeans::fit(&p, &[0.0; 10], 2).is_err()); // 5 samples < 50
        assert!(KMeans::fit(&p, &[0.0; 7], 2).is_err()); // ragged
        let p1 = KMeansParams {
            k: 1,
            ..KMeansParams::default()
        };
        assert!(KMeans::fit(&p1, &[f32::NAN, 0.0], 2).is_err());
        assert!(KMeans::fit(
            &KMeansParams {
                k: 0,
                ..KMeansParams::default()
            },
            &[0.0; 4],
            2
        )
        .is_err());
    }

    #[test]
    fn squared_distance_matches_naive_sum() {
        let a: Vec<f32> = (0..19).map(|i| i as f32 * 0.5).collect();
        let b: Vec<f32> = (0..19).map(|i| (i * i) as f32 * 0.1).collect();
        let naive: f32 = a.iter().zip(&b).map(|(x, y)| (x - y) * (x - y)).sum();
        assert!((squared_distance(&a, &b) - naive).abs() < 1e-3 * naive);
    }

    #[test]
    fn validate_accepts_a_fit_and_refuses_damaged_centres() {
        let (data, _) = blobs(20, 3);
        let km = KMeans::fit(
            &KMeansParams {
                k: 3,
                ..Default::default()
            },
            &data,
            4,
        )
        .unwrap();
        km.validate().unwrap();
        let mut ragged = km.clone();
        ragged.centroids.pop();
        let mut dimensionless = km.clone();
        dimensionless.dim = 0;
        let mut nan = km.clone();
        nan.centroids[5] = f32::NAN;
        for bad in [ragged, dimensionless.clone(), nan] {
            assert!(bad.validate().is_err());
        }
        assert_eq!(dimensionless.k(), 0);
    }
}
