//! Kernels on dense or sparse `f32` vectors, summed in eight `f32` lanes and finished in `f64`
//! (the lanes let the compiler vectorise the dense loops; the order is fixed, so results do
//! not depend on the thread count).
//!
//! χ² follows Pronobis et al. (2006): `K(x, y) = exp(-γ Σ_i (x_i - y_i)² / (x_i + y_i))`,
//! terms with `x_i + y_i = 0` contributing 0 (histograms are non-negative). Histogram
//! intersection is `Σ_i min(x_i, y_i)`. On sparse vectors an index stored in one vector only
//! contributes the term with 0 for the other, so dense and sparse give the same value.

use placekit_core::{Error, Result};
use serde::{Deserialize, Serialize};

use super::kernel_map::KernelMap;
use super::vectors::{VectorRef, Vectors};

/// The kernel of one part of a [`Kernel::Sum`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum PartKernel {
    /// `x · y`.
    Linear,
    /// `exp(-γ |x - y|²)`.
    Rbf,
    /// `exp(-γ χ²(x, y))`.
    ChiSquare,
    /// `Σ min(x_i, y_i)`.
    Intersection,
}

impl PartKernel {
    /// The histogram kernels (χ², intersection): they read raw, non-negative values.
    pub fn is_histogram(self) -> bool {
        matches!(self, PartKernel::ChiSquare | PartKernel::Intersection)
    }

    /// The per-coordinate term the kernel sums.
    pub(crate) fn term(self) -> Term {
        match self {
            PartKernel::Linear => Term::Product,
            PartKernel::Rbf => Term::SquaredDifference,
            PartKernel::ChiSquare => Term::ChiSquare,
            PartKernel::Intersection => Term::Minimum,
        }
    }
}

/// One term of a sum of kernels: `weight K(x[start..end], y[start..end])`, with the exponential
/// kernels at γ = `base_gamma` times the sum's γ.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SumPart {
    /// The kernel.
    pub kernel: PartKernel,
    /// Its weight in the sum.
    pub weight: f64,
    /// Its γ before the sum's shared factor (typically 1 / the part's mean distance).
    pub base_gamma: f64,
    /// First coordinate of the part.
    pub start: u32,
    /// One past its last coordinate.
    pub end: u32,
}

impl SumPart {
    /// A part on coordinates [start, end).
    pub fn new(kernel: PartKernel, weight: f64, base_gamma: f64, start: u32, end: u32) -> Self {
        SumPart {
            kernel,
            weight,
            base_gamma,
            start,
            end,
        }
    }

    /// True for the parts whose kernel is exp(-γ d) (RBF, χ²).
    pub fn is_exponential(&self) -> bool {
        matches!(self.kernel, PartKernel::Rbf | PartKernel::ChiSquare)
    }

    /// How many values of `x` lie in the part's coordinates (its cost to evaluate).
    pub fn stored_values(&self, x: VectorRef) -> usize {
        segment(x, self.start, self.end).values().len()
    }

    /// The part's kernel value on its coordinates, unweighted, its γ being `base_gamma` times
    /// the sum's `gamma`.
    pub fn value(&self, x: VectorRef, y: VectorRef, gamma: f64) -> f64 {
        self.value_of_sum(self.raw_sum(x, y), gamma)
    }

    /// The sum of the part's per-coordinate terms over its coordinates: the distance of an
    /// exponential kernel, the value of the others.
    pub fn raw_sum(&self, x: VectorRef, y: VectorRef) -> f64 {
        let (a, b) = (
            segment(x, self.start, self.end),
            segment(y, self.start, self.end),
        );
        sum_from(self.kernel.term(), a, b, self.start)
    }

    /// The part's kernel value, unweighted, from its [`SumPart::raw_sum`]: `exp(-γ s)` for
    /// the exponential kernels (γ = `base_gamma` times the sum's `gamma`), `s` for the others.
    #[inline]
    pub fn value_of_sum(&self, s: f64, gamma: f64) -> f64 {
        if self.is_exponential() {
            (-gamma * self.base_gamma * s).exp()
        } else {
            s
        }
    }

    /// The distance inside the part's exponential kernel (χ² or squared Euclidean) on its
    /// coordinates, `None` for the linear and intersection parts.
    pub fn distance(&self, x: VectorRef, y: VectorRef) -> Option<f64> {
        self.is_exponential().then(|| self.raw_sum(x, y))
    }
}

/// Up to this many parts in a sum (fixed, so that kernels stay `Copy`).
pub const MAX_SUM_PARTS: usize = 4;

/// A kernel and its parameter.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Kernel {
    /// `x · y`.
    Linear,
    /// `exp(-γ |x - y|²)`.
    Rbf {
        /// γ > 0.
        gamma: f64,
    },
    /// `exp(-γ χ²(x, y))`.
    ChiSquare {
        /// γ > 0.
        gamma: f64,
    },
    /// `Σ min(x_i, y_i)`.
    Intersection,
    /// `Σ_d w_d K_d(x_d, y_d)` over coordinate ranges: one kernel per concatenated descriptor
    /// (Pronobis et al. combine cues this way in later work; a sum of kernels is a kernel).
    Sum {
        /// The parts (the first `Some` ones are used).
        parts: [Option<SumPart>; MAX_SUM_PARTS],
        /// The shared factor on every part's γ (what a γ grid searches).
        gamma: f64,
    },
    /// `ψ(x) · ψ(y)`: an additive histogram kernel (χ², intersection) approximated by an
    /// explicit feature map ([`super::kernel_map`], Vedaldi & Zisserman 2012). The SVM maps
    /// its training vectors once and trains a linear machine on them (one dot product per
    /// machine at prediction, each frame mapped first); seen from mapped vectors it is the
    /// linear kernel ([`Kernel::on_mapped`]).
    Map(KernelMap),
}

/// The coordinates [start, end) of a vector.
pub(crate) fn segment(x: VectorRef<'_>, start: u32, end: u32) -> VectorRef<'_> {
    match x {
        VectorRef::Dense(v) => VectorRef::Dense(&v[start as usize..end as usize]),
        VectorRef::Sparse { indices, values } => {
            let a = indices.partition_point(|&i| i < start);
            let b = indices.partition_point(|&i| i < end);
            VectorRef::Sparse {
                indices: &indices[a..b],
                values: &values[a..b],
            }
        }
    }
}

/// The per-coordinate term each kernel sums (computed in `f32`, summed in `f64`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Term {
    /// `a b`.
    Product,
    /// `(a - b)²`.
    SquaredDifference,
    /// `(a - b)² / (a + b)`, 0 where `a + b = 0`.
    ChiSquare,
    /// `min(a, b)`.
    Minimum,
}

impl Term {
    /// The term of one coordinate.
    #[inline(always)]
    pub(crate) fn of(self, a: f32, b: f32) -> f32 {
        match self {
            Term::Product => a * b,
            Term::SquaredDifference => (a - b) * (a - b),
            Term::ChiSquare => {
                let s = a + b;
                if s > 0.0 {
                    (a - b) * (a - b) / s
                } else {
                    0.0
                }
            }
            Term::Minimum => a.min(b),
        }
    }
}

#[inline(always)]
fn dense_sum(term: Term, x: &[f32], y: &[f32]) -> f64 {
    let mut lanes = [0f32; 8];
    let (xc, yc) = (x.chunks_exact(8), y.chunks_exact(8));
    let (xr, yr) = (xc.remainder(), yc.remainder());
    for (a, b) in xc.zip(yc) {
        for l in 0..8 {
            lanes[l] += term.of(a[l], b[l]);
        }
    }
    let tail: f64 = xr.iter().zip(yr).map(|(&a, &b)| term.of(a, b) as f64).sum();
    lanes.iter().map(|&v| v as f64).sum::<f64>() + tail
}

/// Sums the terms over the union of two sorted index lists.
fn merged_sum(term: Term, (xi, xv): (&[u32], &[f32]), (yi, yv): (&[u32], &[f32])) -> f64 {
    let (mut p, mut q, mut s) = (0, 0, 0f64);
    while p < xi.len() && q < yi.len() {
        let t = match xi[p].cmp(&yi[q]) {
            std::cmp::Ordering::Equal => {
                let t = term.of(xv[p], yv[q]);
                p += 1;
                q += 1;
                t
            }
            std::cmp::Ordering::Less => {
                p += 1;
                term.of(xv[p - 1], 0.0)
            }
            std::cmp::Ordering::Greater => {
                q += 1;
                term.of(0.0, yv[q - 1])
            }
        };
        s += t as f64;
    }
    s += xv[p..].iter().map(|&a| term.of(a, 0.0) as f64).sum::<f64>();
    s += yv[q..].iter().map(|&b| term.of(0.0, b) as f64).sum::<f64>();
    s
}

fn sum(term: Term, x: VectorRef, y: VectorRef) -> f64 {
    sum_from(term, x, y, 0)
}

/// [`sum`] of two segments that start at coordinate `first` (a dense segment's values are
/// coordinates `first..`, a sparse one's indices are absolute).
fn sum_from(term: Term, x: VectorRef, y: VectorRef, first: u32) -> f64 {
    match (x, y) {
        (VectorRef::Dense(a), VectorRef::Dense(b)) => dense_sum(term, a, b),
        (
            VectorRef::Sparse { indices, values },
            VectorRef::Sparse {
                indices: i2,
                values: v2,
            },
        ) => merged_sum(term, (indices, values), (i2, v2)),
        (VectorRef::Dense(d), VectorRef::Sparse { indices, values })
        | (VectorRef::Sparse { indices, values }, VectorRef::Dense(d)) => {
            // Symmetric terms only, so the order of the two arguments does not matter.
            let all: Vec<u32> = (first..first + d.len() as u32).collect();
            merged_sum(term, (&all, d), (indices, values))
        }
    }
}

impl Kernel {
    /// K(x, y).
    pub fn eval(&self, x: VectorRef, y: VectorRef) -> f64 {
        match *self {
            Kernel::Linear => sum(Term::Product, x, y),
            Kernel::Rbf { gamma } => (-gamma * sum(Term::SquaredDifference, x, y)).exp(),
            Kernel::ChiSquare { gamma } => (-gamma * sum(Term::ChiSquare, x, y)).exp(),
            Kernel::Intersection => sum(Term::Minimum, x, y),
            Kernel::Sum { parts, gamma } => parts
                .iter()
                .flatten()
                .map(|p| p.weight * p.value(x, y, gamma))
                .sum(),
            Kernel::Map(m) => match (m.map_vector(x), m.map_vector(y)) {
                (Ok(a), Ok(b)) => sum(Term::Product, a.as_ref(), b.as_ref()),
                _ => f64::NAN,
            },
        }
    }

    /// The kernel the solver and the support vectors see once vectors are mapped: linear for
    /// [`Kernel::Map`], the kernel itself otherwise.
    pub fn on_mapped(&self) -> Kernel {
        match self {
            Kernel::Map(_) => Kernel::Linear,
            k => *k,
        }
    }

    /// The feature map of a [`Kernel::Map`].
    pub fn feature_map(&self) -> Option<KernelMap> {
        match self {
            Kernel::Map(m) => Some(*m),
            _ => None,
        }
    }

    /// The kernel as parts over coordinate ranges: a sum's parts, or one part covering all
    /// `dim` coordinates with weight 1 and base γ 1 (γ itself stays the kernel's); a map is
    /// its linear kernel on mapped vectors.
    pub fn as_parts(&self, dim: usize) -> Vec<SumPart> {
        let whole = |k| {
            vec![SumPart::new(
                k,
                1.0,
                1.0,
                0,
                u32::try_from(dim).unwrap_or(u32::MAX),
            )]
        };
        match *self {
            Kernel::Linear | Kernel::Map(_) => whole(PartKernel::Linear),
            Kernel::Rbf { .. } => whole(PartKernel::Rbf),
            Kernel::ChiSquare { .. } => whole(PartKernel::ChiSquare),
            Kernel::Intersection => whole(PartKernel::Intersection),
            Kernel::Sum { parts, .. } => parts.iter().flatten().copied().collect(),
        }
    }

    /// The distance inside an exponential kernel (χ² or squared Euclidean), `None` for the
    /// others: a scale for γ (γ ≈ 1 / the mean distance is a good centre for a grid).
    pub fn distance(&self, x: VectorRef, y: VectorRef) -> Option<f64> {
        match self {
            Kernel::Rbf { .. } => Some(sum(Term::SquaredDifference, x, y)),
            Kernel::ChiSquare { .. } => Some(sum(Term::ChiSquare, x, y)),
            _ => None,
        }
    }

    /// K(x, y) on dense slices.
    pub fn eval_dense(&self, x: &[f32], y: &[f32]) -> f64 {
        self.eval(VectorRef::Dense(x), VectorRef::Dense(y))
    }

    /// Checks γ (and a sum's parts).
    pub fn check(&self) -> Result<()> {
        let bad_gamma = |g: f64| !(g > 0.0 && g.is_finite());
        match *self {
            Kernel::Rbf { gamma } | Kernel::ChiSquare { gamma } if bad_gamma(gamma) => {
                Err(Error::param("gamma", "γ must be positive and finite"))
            }
            Kernel::Sum { parts, gamma } => {
                if bad_gamma(gamma) || parts.iter().flatten().next().is_none() {
                    return Err(Error::param("kernel", "a sum needs parts and a positive γ"));
                }
                for p in parts.iter().flatten() {
                    if bad_gamma(p.base_gamma) || bad_gamma(p.weight) || p.start >= p.end {
                        return Err(Error::param(
                            "kernel",
                            "every part of a sum needs a positive weight and γ, and coordinates",
                        ));
                    }
                }
                Ok(())
            }
            Kernel::Map(m) => m.check(),
            _ => Ok(()),
        }
    }

    /// Checks that `x` suits the kernel: histogram kernels (or parts) need non-negative values
    /// in their coordinates, a sum's parts must lie within the dimension.
    pub fn check_input(&self, x: &Vectors) -> Result<()> {
        let ranges: Vec<(u32, u32)> = match self {
            Kernel::ChiSquare { .. } | Kernel::Intersection | Kernel::Map(_) => {
                vec![(0, x.dim() as u32)]
            }
            Kernel::Sum { parts, .. } => {
                if parts.iter().flatten().any(|p| p.end as usize > x.dim()) {
                    return Err(Error::InvalidData(format!(
                        "a part of the kernel sum lies beyond the {} features",
                        x.dim()
                    )));
                }
                parts
                    .iter()
                    .flatten()
                    .filter(|p| p.kernel.is_histogram())
                    .map(|p| (p.start, p.end))
                    .collect()
            }
            _ => Vec::new(),
        };
        for i in 0..x.len() {
            for &(a, b) in &ranges {
                if segment(x.row(i), a, b).values().iter().any(|&v| v < 0.0) {
                    return Err(Error::InvalidData(format!(
                        "feature vector {i} has negative values where a histogram kernel (χ², \
                         intersection) reads: use RBF or linear for PCA-projected descriptors"
                    )));
                }
            }
        }
        Ok(())
    }

    /// The same kernel with another γ (kernels without γ are returned unchanged).
    pub fn with_gamma(&self, gamma: f64) -> Kernel {
        match *self {
            Kernel::Rbf { .. } => Kernel::Rbf { gamma },
            Kernel::ChiSquare { .. } => Kernel::ChiSquare { gamma },
            Kernel::Sum { parts, .. } => Kernel::Sum { parts, gamma },
            k => k,
        }
    }

    /// γ, for the kernels that have one (a sum's shared factor).
    pub fn gamma(&self) -> Option<f64> {
        match *self {
            Kernel::Rbf { gamma } | Kernel::ChiSquare { gamma } | Kernel::Sum { gamma, .. } => {
                Some(gamma)
            }
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use placekit_core::SplitMix64;

    fn kernels() -> [Kernel; 4] {
        [
            Kernel::Linear,
            Kernel::Rbf { gamma: 0.7 },
            Kernel::ChiSquare { gamma: 1.3 },
            Kernel::Intersection,
        ]
    }

    #[test]
    fn kernels_are_symmetric_with_the_right_diagonal() {
        let mut g = SplitMix64::new(2);
        let v: Vec<Vec<f32>> = (0..6)
            .map(|_| (0..19).map(|_| g.next_f64() as f32).collect())
            .collect();
        for k in kernels() {
            for a in &v {
                for b in &v {
                    assert!((k.eval_dense(a, b) - k.eval_dense(b, a)).abs() < 1e-12);
                }
                assert!(k.eval_dense(a, a) > 0.0);
            }
        }
        // exp-kernels are 1 on the diagonal; intersection gives the L1 mass.
        assert!((Kernel::ChiSquare { gamma: 2.0 }.eval_dense(&v[0], &v[0]) - 1.0).abs() < 1e-12);
        let s: f64 = v[1].iter().map(|&x| x as f64).sum();
        assert!((Kernel::Intersection.eval_dense(&v[1], &v[1]) - s).abs() < 1e-5);
        assert_eq!(
            Kernel::ChiSquare { gamma: 1.0 }.eval_dense(&[0.0, 1.0], &[0.0, 1.0]),
            1.0
        );
        // χ² by hand: (0.5-0.1)²/0.6 + (0.5-0.9)²/1.4.
        let chi = (0.4f64 * 0.4 / 0.6) + (0.4 * 0.4 / 1.4);
        let k = Kernel::ChiSquare { gamma: 1.0 }.eval_dense(&[0.5, 0.5], &[0.1, 0.9]);
        assert!((k - (-chi).exp()).abs() < 1e-6);
    }

    #[test]
    fn sparse_and_mixed_vectors_give_the_dense_values() {
        let mut g = SplitMix64::new(9);
        let dense: Vec<Vec<f32>> = (0..5)
            .map(|_| {
                (0..23)
                    .map(|_| {
                        if g.next_f64() < 0.6 {
                            0.0
                        } else {
                            g.next_f64() as f32
                        }
                    })
                    .collect()
            })
            .collect();
        let sparse: Vec<(Vec<u32>, Vec<f32>)> = dense
            .iter()
            .map(|d| {
                let nz: Vec<usize> = (0..d.len()).filter(|&i| d[i] != 0.0).collect();
                (
                    nz.iter().map(|&i| i as u32).collect(),
                    nz.iter().map(|&i| d[i]).collect(),
                )
            })
            .collect();
        for k in kernels() {
            for a in 0..5 {
                for b in 0..5 {
                    let want = k.eval_dense(&dense[a], &dense[b]);
                    let sa = VectorRef::Sparse {
                        indices: &sparse[a].0,
                        values: &sparse[a].1,
                    };
                    let sb = VectorRef::Sparse {
                        indices: &sparse[b].0,
                        values: &sparse[b].1,
                    };
                    assert!((k.eval(sa, sb) - want).abs() < 1e-6, "{k:?}");
                    assert!((k.eval(VectorRef::Dense(&dense[a]), sb) - want).abs() < 1e-6);
                    assert!((k.eval(sa, VectorRef::Dense(&dense[b])) - want).abs() < 1e-6);
                }
            }
        }
    }

    #[test]
    fn a_sum_of_kernels_adds_the_parts_on_their_coordinates() {
        let x = [0.2f32, 0.8, 1.0, -2.0, 0.5];
        let y = [0.6f32, 0.4, 0.0, 1.0, 0.5];
        let part = |k, w, g, a, b| Some(SumPart::new(k, w, g, a, b));
        let k = Kernel::Sum {
            parts: [
                part(PartKernel::ChiSquare, 2.0, 0.5, 0, 2),
                part(PartKernel::Rbf, 1.0, 1.0, 2, 5),
                None,
                None,
            ],
            gamma: 2.0,
        };
        let want = 2.0 * Kernel::ChiSquare { gamma: 1.0 }.eval_dense(&x[..2], &y[..2])
            + Kernel::Rbf { gamma: 2.0 }.eval_dense(&x[2..], &y[2..]);
        assert!((k.eval_dense(&x, &y) - want).abs() < 1e-9);
        assert_eq!(k.with_gamma(1.0).gamma(), Some(1.0));
        k.check().unwrap();
        // The χ² part reads coordinates 0..2 only: the negative value at 3 is fine there.
        let v = Vectors::dense(5, [x, y].concat()).unwrap();
        k.check_input(&v).unwrap();
        assert!(Kernel::ChiSquare { gamma: 1.0 }.check_input(&v).is_err());
        // The same on sparse vectors.
        let sx = VectorRef::Sparse {
            indices: &[0, 1, 2, 3, 4],
            values: &x,
        };
        let sy = VectorRef::Sparse {
            indices: &[0, 1, 3, 4],
            values: &[0.6, 0.4, 1.0, 0.5],
        };
        assert!((k.eval(sx, sy) - want).abs() < 1e-6);
        let empty = Kernel::Sum {
            parts: [None; MAX_SUM_PARTS],
            gamma: 1.0,
        };
        assert!(empty.check().is_err());
    }

    #[test]
    fn gamma_is_checked() {
        assert!(Kernel::Rbf { gamma: 0.0 }.check().is_err());
        assert!(Kernel::ChiSquare { gamma: f64::NAN }.check().is_err());
        assert!(Kernel::Linear.check().is_ok());
        assert_eq!(Kernel::Linear.with_gamma(3.0), Kernel::Linear);
        assert_eq!(
            Kernel::Rbf { gamma: 1.0 }.with_gamma(3.0).gamma(),
            Some(3.0)
        );
    }
}
