//! Homogeneous kernel maps (Vedaldi & Zisserman, "Efficient additive kernels via explicit
//! feature maps", PAMI 2012): a finite feature map ψ with ψ(x) · ψ(y) ≈ K(x, y) for an
//! additive histogram kernel, so that a linear SVM on ψ(x) approximates the kernel SVM and
//! predicts with one dot product per machine instead of one kernel per support vector.
//!
//! For a 1-homogeneous kernel `k(x, y) = sqrt(x y) 𝒦(log y - log x)` with spectrum κ (the
//! Fourier transform of 𝒦), sampling κ with step `L` and keeping `order` = n frequencies
//! gives, per coordinate `x > 0`, the 2n + 1 values (the paper's Eq. 13, uniform window)
//!
//! ```text
//! ψ_0(x)    = sqrt(x L κ(0))
//! ψ_2j-1(x) = sqrt(2 x L κ(j L)) cos(j L log x)
//! ψ_2j(x)   = sqrt(2 x L κ(j L)) sin(j L log x),   j = 1..n
//! ```
//!
//! and ψ(0) = 0. The kernels (their Table 1): additive χ², `k(x, y) = 2 x y / (x + y)`,
//! κ(λ) = sech(π λ); intersection, `k(x, y) = min(x, y)`, κ(λ) = 2 / (π (1 + 4 λ²)).
//! The step is `L = 2π / period`, with the period VLFeat's heuristic for the uniform window
//! (`vl_homogeneouskernelmap_new`): χ² `5.86 sqrt(n) + 3.65`, intersection
//! `2.38 ln(n + 0.8) + 5.6`.
//!
//! Note the kernel approximated is the *additive* χ², not the exponential `exp(-γ χ²)` of
//! Pronobis et al.; docs/experiments.md reports both against the exact kernels.

use placekit_core::{Error, Result};
use serde::{Deserialize, Serialize};

use super::vectors::{VectorRef, Vectors};

/// Which additive kernel a map approximates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum MappedKernel {
    /// `Σ 2 x_i y_i / (x_i + y_i)`.
    ChiSquare,
    /// `Σ min(x_i, y_i)`.
    Intersection,
}

/// A homogeneous kernel map.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct KernelMap {
    /// The kernel approximated.
    pub kernel: MappedKernel,
    /// Frequencies kept, n (each coordinate becomes 2n + 1 values).
    pub order: u32,
    /// The sampling step L of the spectrum.
    pub step: f64,
}

/// Largest order accepted (2n + 1 = 21 values per coordinate).
pub const MAX_ORDER: u32 = 10;

impl KernelMap {
    /// The map of `order` with VLFeat's period for the uniform window.
    pub fn new(kernel: MappedKernel, order: u32) -> KernelMap {
        let n = order as f64;
        let period = match kernel {
            MappedKernel::ChiSquare => 5.86 * n.sqrt() + 3.65,
            MappedKernel::Intersection => 2.38 * (n + 0.8).ln() + 5.6,
        };
        KernelMap {
            kernel,
            order,
            step: 2.0 * std::f64::consts::PI / period,
        }
    }

    /// Checks the order and the step.
    pub fn check(&self) -> Result<()> {
        if self.order > MAX_ORDER {
            return Err(Error::param(
                "kernel map",
                format!("order {} above {MAX_ORDER}", self.order),
            ));
        }
        if !(self.step > 0.0 && self.step.is_finite()) {
            return Err(Error::param("kernel map", "the step must be positive"));
        }
        Ok(())
    }

    /// Values per input coordinate, 2n + 1.
    pub fn values_per_coordinate(&self) -> usize {
        2 * self.order as usize + 1
    }

    /// The spectrum κ(λ).
    fn spectrum(&self, lambda: f64) -> f64 {
        match self.kernel {
            MappedKernel::ChiSquare => 1.0 / (std::f64::consts::PI * lambda).cosh(),
            MappedKernel::Intersection => {
                2.0 / (std::f64::consts::PI * (1.0 + 4.0 * lambda * lambda))
            }
        }
    }

    /// The exact kernel value of one coordinate pair, `k(x, y)`, for tests and reports.
    pub fn exact(&self, x: f64, y: f64) -> f64 {
        match self.kernel {
            MappedKernel::ChiSquare if x + y > 0.0 => 2.0 * x * y / (x + y),
            MappedKernel::ChiSquare => 0.0,
            MappedKernel::Intersection => x.min(y),
        }
    }

    /// ψ(x) of one coordinate into `out` (2n + 1 values). Errors on negative or non-finite x.
    fn map_value(&self, x: f32, out: &mut [f32]) {
        if x <= 0.0 {
            out.fill(0.0);
            return;
        }
        let (x, l) = (x as f64, self.step);
        let lx = x.ln();
        out[0] = (x * l * self.spectrum(0.0)).sqrt() as f32;
        for j in 1..=self.order as usize {
            let a = (2.0 * x * l * self.spectrum(j as f64 * l)).sqrt();
            let (s, c) = (j as f64 * l * lx).sin_cos();
            out[2 * j - 1] = (a * c) as f32;
            out[2 * j] = (a * s) as f32;
        }
    }

    /// ψ of one vector: dense stays dense (dim x (2n + 1)), sparse stays sparse (each stored
    /// value becomes 2n + 1 values, at `index x (2n + 1) + k`).
    pub fn map_vector(&self, x: VectorRef) -> Result<MappedVector> {
        let m = self.values_per_coordinate();
        let check = |v: &[f32]| -> Result<()> {
            match v.iter().find(|&&a| !(a >= 0.0 && a.is_finite())) {
                Some(a) => Err(Error::InvalidData(format!(
                    "a kernel map needs non-negative histogram values; got {a} (map the raw \
                     histograms: no PCA, standardisation or scaling before it)"
                ))),
                None => Ok(()),
            }
        };
        check(x.values())?;
        Ok(match x {
            VectorRef::Dense(v) => {
                let mut out = vec![0f32; v.len() * m];
                for (&a, o) in v.iter().zip(out.chunks_exact_mut(m)) {
                    self.map_value(a, o);
                }
                MappedVector::Dense(out)
            }
            VectorRef::Sparse { indices, values } => {
                let mut idx = Vec::with_capacity(indices.len() * m);
                let mut val = vec![0f32; indices.len() * m];
                for ((&i, &a), o) in indices.iter().zip(values).zip(val.chunks_exact_mut(m)) {
                    self.map_value(a, o);
                    idx.extend((0..m as u32).map(|k| i * m as u32 + k));
                }
                MappedVector::Sparse(idx, val)
            }
        })
    }

    /// ψ of every row. Errors when the mapped dimension does not fit 32-bit indices.
    pub fn map_vectors(&self, x: &Vectors) -> Result<Vectors> {
        let m = self.values_per_coordinate();
        let dim = x.dim().checked_mul(m).filter(|&d| d <= u32::MAX as usize);
        let Some(dim) = dim else {
            return Err(Error::InvalidData(format!(
                "a kernel map of order {} turns {} values into more than 2^32",
                self.order,
                x.dim()
            )));
        };
        match x {
            Vectors::Dense { .. } => {
                let mut values = Vec::with_capacity(x.len() * dim);
                for r in 0..x.len() {
                    if let MappedVector::Dense(v) = self.map_vector(x.row(r))? {
                        values.extend_from_slice(&v);
                    }
                }
                Vectors::dense(dim, values)
            }
            Vectors::Sparse { .. } => {
                let mut rows = Vec::with_capacity(x.len());
                for r in 0..x.len() {
                    if let MappedVector::Sparse(i, v) = self.map_vector(x.row(r))? {
                        rows.push(
                            i.into_iter()
                                .zip(v)
                                .filter(|p| p.1 != 0.0)
                                .collect::<Vec<_>>(),
                        );
                    }
                }
                Vectors::sparse(dim, rows.iter().map(|r| r.as_slice()))
            }
        }
    }
}

/// A mapped vector, owned.
#[derive(Clone, Debug, PartialEq)]
pub enum MappedVector {
    /// Dense values.
    Dense(Vec<f32>),
    /// Indices and values.
    Sparse(Vec<u32>, Vec<f32>),
}

impl MappedVector {
    /// Borrowed.
    pub fn as_ref(&self) -> VectorRef<'_> {
        match self {
            MappedVector::Dense(v) => VectorRef::Dense(v),
            MappedVector::Sparse(i, v) => VectorRef::Sparse {
                indices: i,
                values: v,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dot(a: &[f32], b: &[f32]) -> f64 {
        a.iter().zip(b).map(|(&x, &y)| x as f64 * y as f64).sum()
    }

    #[test]
    fn the_map_approximates_the_additive_kernels() {
        for kernel in [MappedKernel::ChiSquare, MappedKernel::Intersection] {
            let mut worst = [0f64; 4];
            for (o, order) in [0u32, 1, 2, 3].into_iter().enumerate() {
                let map = KernelMap::new(kernel, order);
                map.check().unwrap();
                let m = map.values_per_coordinate();
                let (mut a, mut b) = (vec![0f32; m], vec![0f32; m]);
                // Ratios y / x from 1/20 to 20 (the kernels are homogeneous: scale drops out).
                for x in [0.001f32, 0.01, 0.1, 0.5, 1.0] {
                    for r in [0.05f32, 0.2, 0.5, 1.0, 2.0, 5.0, 20.0] {
                        let y = x * r;
                        map.map_value(x, &mut a);
                        map.map_value(y, &mut b);
                        let exact = map.exact(x as f64, y as f64);
                        let err = (dot(&a, &b) - exact).abs() / (x as f64).max(y as f64);
                        worst[o] = worst[o].max(err);
                    }
                }
            }
            // The paper's Fig. 3: χ² within a few per cent with n = 1; the intersection
            // kernel (a kink at x = y) is approximated worse, and both improve with n.
            let bound = match kernel {
                MappedKernel::ChiSquare => [0.05, 0.02],
                MappedKernel::Intersection => [0.2, 0.11],
            };
            assert!(
                worst[1] < bound[0] && worst[3] < bound[1],
                "{kernel:?}: {worst:?}"
            );
            assert!(
                worst[3] < worst[1] && worst[1] < worst[0],
                "{kernel:?}: {worst:?}"
            );
        }
    }

    #[test]
    fn zero_maps_to_zero_and_negatives_are_refused() {
        let map = KernelMap::new(MappedKernel::ChiSquare, 2);
        let v = map.map_vector(VectorRef::Dense(&[0.0, 0.3])).unwrap();
        let MappedVector::Dense(v) = v else {
            panic!("dense in, dense out")
        };
        assert_eq!(v.len(), 10);
        assert!(v[..5].iter().all(|&a| a == 0.0));
        assert!(v[5] > 0.0);
        assert!(map.map_vector(VectorRef::Dense(&[-0.1])).is_err());
        assert!(map.map_vector(VectorRef::Dense(&[f32::NAN])).is_err());
        let s = map
            .map_vector(VectorRef::Sparse {
                indices: &[3],
                values: &[0.3],
            })
            .unwrap();
        let MappedVector::Sparse(i, w) = s else {
            panic!("sparse in, sparse out")
        };
        assert_eq!(i, vec![15, 16, 17, 18, 19]);
        assert_eq!(&w[..], &v[5..]);
        assert!(KernelMap::new(MappedKernel::ChiSquare, 11).check().is_err());
    }
}
