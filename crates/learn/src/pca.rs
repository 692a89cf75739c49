//! Principal component analysis: mean-centred, by the eigendecomposition of the covariance
//! matrix (nalgebra's symmetric eigensolver, in `f64`).
//!
//! Temporal Bag-of-Words reduces GIST to 80 dimensions this way before the SOM (Guillaume et
//! al. 2011, Sec. 3.1). Keep a fixed number of components (default 80) or the fewest that
//! explain a fraction of the variance. Each component's sign is fixed (its largest-magnitude
//! coefficient is positive) so that a model is the same whatever the solver's choice.

use nalgebra::{DMatrix, SymmetricEigen};
use placekit_core::{Error, Result};
use serde::{Deserialize, Serialize};

/// How many components to keep.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Components {
    /// Exactly this many (at most the dimension).
    Count(usize),
    /// The fewest components whose variance reaches this fraction of the total (0 < f <= 1).
    VarianceFraction(f64),
}

impl Default for Components {
    /// 80 components (Guillaume et al. 2011).
    fn default() -> Self {
        Components::Count(80)
    }
}

/// A fitted projection.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Pca {
    dim: usize,
    mean: Vec<f32>,
    /// k x dim, row-major: component i is row i.
    components: Vec<f32>,
    /// Variance along each kept component, decreasing.
    pub explained_variance: Vec<f64>,
    /// Total variance of the training data.
    pub total_variance: f64,
}

impl Pca {
    /// Fits on `data` (`n` rows of `dim`).
    pub fn fit(components: Components, data: &[f32], dim: usize) -> Result<Pca> {
        if dim == 0 || data.len() % dim != 0 || data.len() < 2 * dim.min(1) {
            return Err(Error::InvalidData(format!(
                "{} values do not form rows of dimension {dim}",
                data.len()
            )));
        }
        let n = data.len() / dim;
        if n < 2 {
            return Err(Error::InvalidData("PCA needs at least two samples".into()));
        }
        if data.iter().any(|v| !v.is_finite()) {
            return Err(Error::InvalidData(
                "PCA input contains NaN or infinite values".into(),
            ));
        }
        let mut mean = vec![0f64; dim];
        for row in data.chunks_exact(dim) {
            for (m, &v) in mean.iter_mut().zip(row) {
                *m += v as f64;
            }
        }
        mean.iter_mut().for_each(|m| *m /= n as f64);
        let x = DMatrix::<f64>::from_fn(n, dim, |i, j| data[i * dim + j] as f64 - mean[j]);
        let cov = (x.transpose() * &x) / (n - 1) as f64;
        let eig = SymmetricEigen::new(cov);
        let mut order: Vec<usize> = (0..dim).collect();
        order.sort_by(|&a, &b| {
            eig.eigenvalues[b]
                .total_cmp(&eig.eigenvalues[a])
                .then(a.cmp(&b))
        });
        let total_variance: f64 = eig.eigenvalues.iter().map(|v| v.max(0.0)).sum();
        let k = match components {
            Components::Count(k) => {
                if k == 0 {
                    return Err(Error::param("pca", "keep at least one component"));
                }
                k.min(dim)
            }
            Components::VarianceFraction(f) => {
                if !(f > 0.0 && f <= 1.0) {
                    return Err(Error::param(
                        "pca",
                        format!("variance fraction {f} must be in (0, 1]"),
                    ));
                }
                let mut acc = 0.0;
                let mut k = 0;
                for &i in &order {
                    acc += eig.eigenvalues[i].max(0.0);
                    k += 1;
                    if acc >= f * total_variance {
                        break;
                    }
                }
                k
            }
        };
        let mut comps = Vec::with_capacity(k * dim);
        let mut explained = Vec::with_capacity(k);
        for &i in &order[..k] {
            let col = eig.eigenvectors.column(i);
            let big = col
                .iter()
                .copied()
                .fold(0f64, |m, v| if v.abs() > m.abs() { v } else { m });
            let sign = if big < 0.0 { -1.0 } else { 1.0 };
            comps.extend(col.iter().map(|&v| (v * sign) as f32));
            explained.push(eig.eigenvalues[i].max(0.0));
        }
        Ok(Pca {
            dim,
            mean: mean.iter().map(|&m| m as f32).collect(),
            components: comps,
            explained_variance: explained,
            total_variance,
        })
    }

    /// Input dimension.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Output dimension (kept components).
    pub fn k(&self) -> usize {
        self.components.len().checked_div(self.dim).unwrap_or(0)
    }

    /// Checks a projection read from a file: a mean of the input dimension, at least one
    /// component and at most as many as dimensions, finite values.
    pub fn validate(&self) -> Result<()> {
        let k = crate::stored::rows("the PCA components", &self.components, self.dim)?;
        crate::stored::length("the PCA mean", self.mean.len(), self.dim)?;
        crate::stored::finite("the PCA mean", &self.mean)?;
        if k > self.dim {
            return Err(Error::InvalidData(format!(
                "the PCA keeps {k} components of {} dimensions",
                self.dim
            )));
        }
        Ok(())
    }

    /// Component `i` (unit length).
    pub fn component(&self, i: usize) -> &[f32] {
        &self.components[i * self.dim..(i + 1) * self.dim]
    }

    /// Projects `x` onto the kept components.
    pub fn transform(&self, x: &[f32]) -> Result<Vec<f32>> {
        if x.len() != self.dim {
            return Err(Error::InvalidData(format!(
                "PCA expects {} values, got {}",
                self.dim,
                x.len()
            )));
        }
        // (x - mean) once, then LANES components at a time: their independent sums overlap
        // instead of each waiting on its own previous addition.
        let centred: Vec<f64> = x
            .iter()
            .zip(&self.mean)
            .map(|(&v, &m)| (v - m) as f64)
            .collect();
        let mut out = Vec::with_capacity(self.k());
        let mut groups = self.components.chunks_exact(self.dim * LANES);
        for group in &mut groups {
            project::<LANES>(group, &centred, &mut out);
        }
        for component in groups.remainder().chunks_exact(self.dim) {
            project::<1>(component, &centred, &mut out);
        }
        Ok(out)
    }
}

/// Appends to `out` the projections of `centred` on the `L` consecutive components of
/// `rows`: `L` independent f64 sums, each in the order of the dimensions and started at
/// -0.0 like `Iterator::sum` for floats (the same result, to the bit, as one
/// `sum::<f64>()` per component, even for sums of negative zeros).
fn project<const L: usize>(rows: &[f32], centred: &[f64], out: &mut Vec<f32>) {
    let dim = centred.len();
    let c: [&[f32]; L] = std::array::from_fn(|l| &rows[l * dim..][..dim]);
    let mut acc = [-0.0f64; L];
    for (i, &d) in centred.iter().enumerate() {
        for l in 0..L {
            acc[l] += c[l][i] as f64 * d;
        }
    }
    out.extend(acc.iter().map(|&a| a as f32));
}

/// Components projected together by [`Pca::transform`].
const LANES: usize = 8;

#[cfg(test)]
mod tests {
    use super::*;
    use placekit_core::SplitMix64;

    /// Points stretched along (1, 1, 0) / sqrt 2, a little along (0, 0, 1), noise elsewhere.
    fn data(n: usize) -> Vec<f32> {
        let mut g = SplitMix64::new(4);
        let mut v = Vec::new();
        for _ in 0..n {
            let a = (g.next_f64() - 0.5) as f32 * 10.0;
            let b = (g.next_f64() - 0.5) as f32 * 2.0;
            let e = (g.next_f64() - 0.5) as f32 * 0.1;
            v.extend([a + 5.0, a - e, b]);
        }
        v
    }

    #[test]
    fn finds_the_principal_direction_and_orders_variances() {
        let d = data(500);
        let p = Pca::fit(Components::Count(2), &d, 3).unwrap();
        let c0 = p.component(0);
        assert!(
            (c0[0] - std::f32::consts::FRAC_1_SQRT_2).abs() < 0.01,
            "{c0:?}"
        );
        assert!((c0[1] - std::f32::consts::FRAC_1_SQRT_2).abs() < 0.01);
        assert!(p.explained_variance[0] > p.explained_variance[1]);
        // Components are orthonormal.
        let dot: f32 = p
            .component(0)
            .iter()
            .zip(p.component(1))
            .map(|(a, b)| a * b)
            .sum();
        assert!(dot.abs() < 1e-5);
        // The mean maps to the origin.
        let z = p.transform(&[5.0, 0.0, 0.0]).unwrap();
        assert!(z.iter().all(|v| v.abs() < 0.2));
    }

    #[test]
    fn transform_is_bit_identical_to_one_dot_product_per_component() {
        let reference = |p: &Pca, x: &[f32]| -> Vec<f32> {
            p.components
                .chunks_exact(p.dim)
                .map(|c| {
                    c.iter()
                        .zip(x)
                        .zip(&p.mean)
                        .map(|((&c, &v), &m)| c as f64 * (v - m) as f64)
                        .sum::<f64>() as f32
                })
                .collect()
        };
        let mut g = SplitMix64::new(9);
        for (dim, k) in [(3, 2), (20, 8), (37, 13), (254, 40)] {
            let data: Vec<f32> = (0..60 * dim).map(|_| g.next_f64() as f32).collect();
            let p = Pca::fit(Components::Count(k), &data, dim).unwrap();
            for x in data.chunks_exact(dim).take(5).chain([p.mean.as_slice()]) {
                let got: Vec<u32> = p
                    .transform(x)
                    .unwrap()
                    .iter()
                    .map(|v| v.to_bits())
                    .collect();
                let want: Vec<u32> = reference(&p, x).iter().map(|v| v.to_bits()).collect();
                assert_eq!(got, want, "dim {dim}, k {k}");
            }
        }
    }

    #[test]
    fn variance_fraction_and_errors() {
        let d = data(300);
        let p = Pca::fit(Components::VarianceFraction(0.9), &d, 3).unwrap();
        assert_eq!(p.k(), 1);
        let all = Pca::fit(Components::VarianceFraction(1.0), &d, 3).unwrap();
        assert_eq!(all.k(), 3);
        assert!(Pca::fit(Components::Count(0), &d, 3).is_err());
        assert!(Pca::fit(Components::Count(2), &d[..3], 3).is_err());
        assert!(p.transform(&[1.0]).is_err());
    }

    #[test]
    fn validate_accepts_a_fit_and_refuses_damaged_projections() {
        let p = Pca::fit(Components::Count(2), &data(50), 3).unwrap();
        p.validate().unwrap();
        let mut short_mean = p.clone();
        short_mean.mean.pop();
        let mut dimensionless = p.clone();
        dimensionless.dim = 0;
        let mut too_many = p.clone();
        too_many.components = vec![0.5; 12];
        let mut inf = p.clone();
        inf.components[0] = f32::INFINITY;
        for bad in [short_mean, dimensionless.clone(), too_many, inf] {
            assert!(bad.validate().is_err());
        }
        assert_eq!(dimensionless.k(), 0);
    }
}
