//! Where the solver's kernel values come from: K(x_i, x_j) for the training vectors of one
//! binary problem, given as indices into the whole training set.
//!
//! Either straight from the vectors, or from precomputed matrices of the whole training set:
//! kernel *distances* (χ² or squared Euclidean), from which K = exp(-γ d) for any γ, or the
//! kernel values of the kernels without γ; a sum of kernels keeps one matrix per part.
//! The one-vs-one machines, the folds of the probability fit and every point of a γ grid
//! then share one pass of distance evaluations: with sparse 6-D receptive-field histograms a
//! distance costs tens of thousands of operations, and a 15-class, 5-fold, 9-γ search would
//! otherwise evaluate each pair hundreds of times. The matrix is only built when it fits the
//! memory budget (n² `f32`).

use rayon::prelude::*;

use super::kernel::{Kernel, SumPart};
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

/// The whole training set's pairwise values, n x n, symmetric: per kernel part, the distance
/// (exponential kernels) or the kernel value (linear, intersection).
#[derive(Clone, Debug, PartialEq)]
pub struct DistanceMatrix {
    n: usize,
    /// The kernel's parts (one for a single kernel) and the matrix of each.
    parts: Vec<(SumPart, Vec<f32>)>,
}

impl DistanceMatrix {
    /// All pairwise values of `x` (in parallel, by rows), or `None` when the matrices
    /// (n² `f32` per kernel part) exceed `max_mb`.
    pub fn new(kernel: Kernel, x: &Vectors, max_mb: f64) -> Option<DistanceMatrix> {
        let n = x.len();
        let parts = kernel.as_parts(x.dim());
        if (n * n * 4 * parts.len()) as f64 > max_mb * 1024.0 * 1024.0 || n == 0 {
            return None;
        }
        let stored = |p: &SumPart, a, b| match p.distance(a, b) {
            Some(d) => d,
            None => p.value(a, b, 1.0),
        };
        let parts = parts
            .into_iter()
            .map(|p| {
                let rows: Vec<Vec<f32>> = (0..n)
                    .into_par_iter()
                    .map(|i| {
                        (0..=i)
                            .map(|j| stored(&p, x.row(i), x.row(j)) as f32)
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
                (p, d)
            })
            .collect();
        Some(DistanceMatrix { n, parts })
    }

    /// K(x_i, x_j) for `kernel`: the kernel the matrix was built for, with any γ (the parts'
    /// weights and γ factors are those it was built with).
    pub fn kernel(&self, kernel: Kernel, i: usize, j: usize) -> f64 {
        let gamma = kernel.gamma().unwrap_or(1.0);
        self.parts
            .iter()
            .map(|(p, m)| {
                let v = m[i * self.n + j] as f64;
                p.weight
                    * if p.is_exponential() {
                        (-gamma * p.base_gamma * v).exp()
                    } else {
                        v
                    }
            })
            .sum()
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
            Source::Distances(d) => d.kernel(kernel, a, b),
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
    use crate::svm::kernel::PartKernel;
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
        assert!(DistanceMatrix::new(Kernel::Rbf { gamma: 1.0 }, &x, 1e-6).is_none());
        // Kernels without γ store their values; a sum stores one matrix per part.
        let part = |k, w, g, a, b| Some(SumPart::new(k, w, g, a, b));
        let sum = Kernel::Sum {
            parts: [
                part(PartKernel::ChiSquare, 2.0, 0.5, 0, 3),
                part(PartKernel::Intersection, 1.0, 1.0, 3, 5),
                part(PartKernel::Rbf, 0.5, 3.0, 5, 7),
                None,
            ],
            gamma: 1.5,
        };
        for kernel in [Kernel::Linear, Kernel::Intersection, sum] {
            let d = DistanceMatrix::new(kernel, &x, 1.0).unwrap();
            for i in 0..10 {
                for j in 0..10 {
                    let want = kernel.eval(x.row(i), x.row(j));
                    assert!((d.kernel(kernel, i, j) - want).abs() < 1e-5, "{kernel:?}");
                }
            }
            // Another γ for the sum: the same matrices.
            let other = kernel.with_gamma(0.3);
            assert!((d.kernel(other, 2, 7) - other.eval(x.row(2), x.row(7))).abs() < 1e-5);
        }
    }
}
