//! Where the solver's kernel values come from: K(x_i, x_j) for the training vectors of one
//! binary problem, given as indices into the whole training set.
//!
//! Either straight from the vectors, or from a precomputed matrix of kernel *distances*
//! (χ² or squared Euclidean) of the whole training set, from which K = exp(-γ d) for any γ.
//! The one-vs-one machines, the folds of the probability fit and every point of a γ grid
//! then share one pass of distance evaluations: with sparse 6-D receptive-field histograms a
//! distance costs tens of thousands of operations, and a 15-class, 5-fold, 9-γ search would
//! otherwise evaluate each pair hundreds of times. The matrix is only built when it fits the
//! memory budget (n² `f32`).

use rayon::prelude::*;

use super::kernel::Kernel;
use super::vectors::Vectors;

/// Kernel values of a training set.
pub trait Gram: Sync {
    /// The number of vectors.
    fn len(&self) -> usize;
    /// True without vectors.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// K(x_i, x_j).
    fn k(&self, i: usize, j: usize) -> f64;
}

/// The whole training set's kernel distances, n x n, symmetric.
#[derive(Clone, Debug, PartialEq)]
pub struct DistanceMatrix {
    n: usize,
    d: Vec<f32>,
}

impl DistanceMatrix {
    /// All pairwise distances of `x` (in parallel, by rows), or `None` for a kernel without a
    /// distance (linear, intersection) or when n² `f32` exceed `max_mb`.
    pub fn new(kernel: Kernel, x: &Vectors, max_mb: f64) -> Option<DistanceMatrix> {
        let n = x.len();
        if (n * n * 4) as f64 > max_mb * 1024.0 * 1024.0 {
            return None;
        }
        kernel.distance(x.row(0), x.row(0))?;
        let rows: Vec<Vec<f32>> = (0..n)
            .into_par_iter()
            .map(|i| {
                (0..i)
                    .map(|j| kernel.distance(x.row(i), x.row(j)).unwrap_or(0.0) as f32)
                    .collect()
            })
            .collect();
        let mut d = vec![0f32; n * n];
        for (i, row) in rows.iter().enumerate() {
            for (j, &v) in row.iter().enumerate() {
                d[i * n + j] = v;
                d[j * n + i] = v;
            }
        }
        Some(DistanceMatrix { n, d })
    }

    /// The distance of vectors i and j.
    pub fn get(&self, i: usize, j: usize) -> f32 {
        self.d[i * self.n + j]
    }
}

/// The training set seen by one binary problem.
pub enum Source<'a> {
    /// Evaluate the kernel on the vectors.
    Vectors(&'a Vectors),
    /// Look the distance up.
    Distances(&'a DistanceMatrix),
}

impl Source<'_> {
    /// K(x_a, x_b) for vectors a and b of the set.
    pub fn k(&self, kernel: Kernel, a: usize, b: usize) -> f64 {
        match self {
            Source::Vectors(x) => kernel.eval(x.row(a), x.row(b)),
            Source::Distances(d) => (-kernel.gamma().unwrap_or(1.0) * d.get(a, b) as f64).exp(),
        }
    }
}

/// A subset (by indices into the whole set) with a kernel.
pub struct SubsetGram<'a> {
    /// The whole training set.
    pub source: &'a Source<'a>,
    /// The kernel (its γ is used with distances).
    pub kernel: Kernel,
    /// Row i of the problem is vector `idx[i]` of the set.
    pub idx: &'a [usize],
}

impl Gram for SubsetGram<'_> {
    fn len(&self) -> usize {
        self.idx.len()
    }

    fn k(&self, i: usize, j: usize) -> f64 {
        self.source.k(self.kernel, self.idx[i], self.idx[j])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use placekit_core::SplitMix64;

    #[test]
    fn distances_give_the_kernel_values() {
        let mut g = SplitMix64::new(5);
        let x = Vectors::dense(7, (0..70).map(|_| g.next_f64() as f32).collect()).unwrap();
        let idx: Vec<usize> = vec![9, 2, 4, 4];
        for kernel in [Kernel::ChiSquare { gamma: 0.7 }, Kernel::Rbf { gamma: 2.0 }] {
            let d = DistanceMatrix::new(kernel, &x, 1.0).unwrap();
            let (sv, sd) = (Source::Vectors(&x), Source::Distances(&d));
            let a = SubsetGram {
                source: &sv,
                kernel,
                idx: &idx,
            };
            let b = SubsetGram {
                source: &sd,
                kernel,
                idx: &idx,
            };
            for i in 0..4 {
                for j in 0..4 {
                    assert!((a.k(i, j) - b.k(i, j)).abs() < 1e-6);
                }
            }
        }
        assert!(DistanceMatrix::new(Kernel::Linear, &x, 1.0).is_none());
        assert!(DistanceMatrix::new(Kernel::Rbf { gamma: 1.0 }, &x, 1e-6).is_none());
    }
}
