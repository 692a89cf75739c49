//! Where the solver's kernel values come from: K(x_i, x_j) for the training vectors of one
//! binary problem, given as indices into the whole training set.
//!
//! Either straight from the vectors, or from precomputed matrices of the whole training set:
//! kernel *distances* (χ² or squared Euclidean), from which K = exp(-γ d) for any γ, or the
//! kernel values of the kernels without γ; a sum of kernels keeps one matrix per part.
//! The one-vs-one machines, the folds of the probability fit and every point of a γ grid
//! then share one pass of distance evaluations: with sparse 6-D receptive-field histograms a
//! distance costs tens of thousands of operations, and a 15-class, 5-fold, 9-γ search would
//! otherwise evaluate each pair hundreds of times. Matrices are only built within the memory
//! budget (n² `f32` each); a sum of kernels that does not fit keeps matrices for its most
//! expensive parts and evaluates the others.

use rayon::prelude::*;

use super::kernel::{Kernel, SumPart};
use super::sparse_index::SparseIndex;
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
/// (exponential kernels) or the kernel value (linear, intersection). When the budget does not
/// hold every part's matrix, the most expensive parts to evaluate (the most stored values per
/// vector in their coordinates: a sparse histogram's thousands of cells before a 320-value
/// dense part) get matrices and the others are evaluated on the vectors.
#[derive(Clone, Debug, PartialEq)]
pub struct DistanceMatrix {
    n: usize,
    /// The kernel's parts (one for a single kernel), each with its matrix when it has one.
    parts: Vec<(SumPart, Option<Vec<f32>>)>,
}

/// Rows sampled to estimate a part's evaluation cost.
const COST_SAMPLE: usize = 64;

impl DistanceMatrix {
    /// Pairwise values of `x` (in parallel, by rows) for as many kernel parts as `max_mb`
    /// holds (n² `f32` each), the most expensive parts first; `None` when not even one fits.
    pub fn new(kernel: Kernel, x: &Vectors, max_mb: f64) -> Option<DistanceMatrix> {
        let n = x.len();
        let parts = kernel.as_parts(x.dim());
        let fits = (max_mb * 1024.0 * 1024.0 / (n * n * 4).max(1) as f64).floor() as usize;
        if fits == 0 || n == 0 {
            return None;
        }
        // Parts by decreasing cost (stored values per sampled row), ties in part order.
        let cost = |p: &SumPart| -> usize {
            (0..n.min(COST_SAMPLE))
                .map(|i| p.stored_values(x.row(i)))
                .sum()
        };
        let mut order: Vec<usize> = (0..parts.len()).collect();
        let costs: Vec<usize> = parts.iter().map(cost).collect();
        order.sort_by_key(|&i| std::cmp::Reverse(costs[i]));
        let mut stored_parts = vec![false; parts.len()];
        order
            .iter()
            .take(fits)
            .for_each(|&i| stored_parts[i] = true);
        let parts = parts
            .into_iter()
            .zip(stored_parts)
            .map(|(p, keep)| (p, keep.then(|| matrix(&p, x))))
            .collect();
        Some(DistanceMatrix { n, parts })
    }

    /// How many of the kernel's parts have a matrix.
    pub fn stored_parts(&self) -> usize {
        self.parts.iter().filter(|(_, m)| m.is_some()).count()
    }

    /// K(x_i, x_j) for `kernel`: the kernel the matrix was built for, with any γ (the parts'
    /// weights and γ factors are those it was built with); `x` is the training set, read for
    /// the parts without a matrix.
    pub fn kernel(&self, kernel: Kernel, x: &Vectors, i: usize, j: usize) -> f64 {
        let gamma = kernel.gamma().unwrap_or(1.0);
        self.parts
            .iter()
            .map(|(p, m)| {
                let v = match m {
                    Some(m) => m[i * self.n + j] as f64,
                    None => p.raw_sum(x.row(i), x.row(j)),
                };
                p.weight * p.value_of_sum(v, gamma)
            })
            .sum()
    }
}

/// The n x n matrix of part `p` over `x`: the lower triangle by rows, sparse rows through an
/// inverted index of the set (one pass over a row's cells gives its sums with every earlier
/// row), dense rows pair by pair.
fn matrix(p: &SumPart, x: &Vectors) -> Vec<f32> {
    let n = x.len();
    let index = SparseIndex::new(p, x);
    let rows: Vec<Vec<f32>> = (0..n)
        .into_par_iter()
        .map_init(
            || vec![0f64; n],
            |buf, i| match &index {
                Some(index) => {
                    let row = &mut buf[..=i];
                    index.raw_sums_into(x.row(i), row);
                    row.iter().map(|&v| v as f32).collect()
                }
                None => (0..=i)
                    .map(|j| p.raw_sum(x.row(i), x.row(j)) as f32)
                    .collect(),
            },
        )
        .collect();
    symmetric_from_lower(n, &rows)
}

/// The n x n row-major symmetric matrix whose lower triangle is `rows` (row i: j = 0..=i).
fn symmetric_from_lower<T: Copy + Default>(n: usize, rows: &[Vec<T>]) -> Vec<T> {
    let mut m = vec![T::default(); n * n];
    for (i, row) in rows.iter().enumerate() {
        for (j, &v) in row.iter().enumerate() {
            m[i * n + j] = v;
            m[j * n + i] = v;
        }
    }
    m
}

/// The kernel values of a whole training set for one kernel (one γ), n x n `f64`, from its
/// distance matrix: the exponentials computed once, where otherwise every fold of a
/// cross-validation and every pairwise machine would recompute its rows. The values are
/// those [`DistanceMatrix::kernel`] gives, bit for bit.
#[derive(Clone, Debug, PartialEq)]
pub struct KernelMatrix {
    n: usize,
    kernel: Kernel,
    values: Vec<f64>,
}

impl KernelMatrix {
    /// The matrix of `kernel` from `d` (built for the same kernel, any γ) when every part has
    /// a distance matrix and n² `f64` fit in `max_mb`; `None` otherwise.
    pub fn new(
        d: &DistanceMatrix,
        kernel: Kernel,
        x: &Vectors,
        max_mb: f64,
    ) -> Option<KernelMatrix> {
        let n = d.n;
        let bytes = (n * n * 8) as f64;
        if n == 0 || d.stored_parts() < d.parts.len() || bytes > max_mb * 1024.0 * 1024.0 {
            return None;
        }
        let rows: Vec<Vec<f64>> = (0..n)
            .into_par_iter()
            .map(|i| (0..=i).map(|j| d.kernel(kernel, x, i, j)).collect())
            .collect();
        let values = symmetric_from_lower(n, &rows);
        Some(KernelMatrix { n, kernel, values })
    }
}

/// The training set seen by one binary problem.
pub enum Source<'a> {
    /// Evaluate the kernel on the vectors.
    Vectors(&'a Vectors),
    /// Look the distances up (the vectors serve the parts without a matrix).
    Distances(&'a DistanceMatrix, &'a Vectors),
    /// Look the kernel values up (for the matrix's kernel only).
    Kernel(&'a KernelMatrix),
}

impl<'a> Source<'a> {
    /// The fastest source there is: the kernel values, else the distances, else the vectors.
    pub fn best(
        kernel: Option<&'a KernelMatrix>,
        distances: Option<&'a DistanceMatrix>,
        x: &'a Vectors,
    ) -> Source<'a> {
        match (kernel, distances) {
            (Some(k), _) => Source::Kernel(k),
            (None, Some(d)) => Source::Distances(d, x),
            (None, None) => Source::Vectors(x),
        }
    }

    /// K(x_a, x_b) for vectors a and b of the set.
    pub fn k(&self, kernel: Kernel, a: usize, b: usize) -> f64 {
        match self {
            Source::Vectors(x) => kernel.eval(x.row(a), x.row(b)),
            Source::Distances(d, x) => d.kernel(kernel, x, a, b),
            Source::Kernel(m) => {
                debug_assert_eq!(m.kernel, kernel);
                m.values[a * m.n + b]
            }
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
            let (sv, sd) = (Source::Vectors(&x), Source::Distances(&d, &x));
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
                    assert!(
                        (d.kernel(kernel, &x, i, j) - want).abs() < 1e-5,
                        "{kernel:?}"
                    );
                }
            }
            // A budget for one matrix: the sum keeps the part with the most values per
            // vector (the χ² part, 3 coordinates) and evaluates the others.
            if let Kernel::Sum { .. } = kernel {
                let one = (10 * 10 * 4) as f64 / (1024.0 * 1024.0);
                let partial = DistanceMatrix::new(kernel, &x, one * 1.5).unwrap();
                assert_eq!(partial.stored_parts(), 1);
                assert!(partial.parts[0].1.is_some());
                for i in 0..10 {
                    for j in 0..10 {
                        let want = kernel.eval(x.row(i), x.row(j));
                        assert!((partial.kernel(kernel, &x, i, j) - want).abs() < 1e-5);
                    }
                }
                assert_eq!(d.stored_parts(), 3);
            }
            // Another γ for the sum: the same matrices.
            let other = kernel.with_gamma(0.3);
            assert!((d.kernel(other, &x, 2, 7) - other.eval(x.row(2), x.row(7))).abs() < 1e-5);
        }
    }
}
