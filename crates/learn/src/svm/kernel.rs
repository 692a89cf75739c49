//! Kernels on dense `f32` vectors, evaluated in `f64`.
//!
//! χ² follows Pronobis et al. (2006): `K(x, y) = exp(-γ Σ_i (x_i - y_i)² / (x_i + y_i))`,
//! terms with `x_i + y_i = 0` contributing 0 (histograms are non-negative). Histogram
//! intersection is `Σ_i min(x_i, y_i)`.

use serde::{Deserialize, Serialize};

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
}

impl Kernel {
    /// K(x, y).
    pub fn eval(&self, x: &[f32], y: &[f32]) -> f64 {
        match *self {
            Kernel::Linear => x.iter().zip(y).map(|(&a, &b)| a as f64 * b as f64).sum(),
            Kernel::Rbf { gamma } => {
                let d: f64 = x
                    .iter()
                    .zip(y)
                    .map(|(&a, &b)| (a as f64 - b as f64).powi(2))
                    .sum();
                (-gamma * d).exp()
            }
            Kernel::ChiSquare { gamma } => {
                let d: f64 = x
                    .iter()
                    .zip(y)
                    .map(|(&a, &b)| {
                        let s = a as f64 + b as f64;
                        if s > 0.0 {
                            (a as f64 - b as f64).powi(2) / s
                        } else {
                            0.0
                        }
                    })
                    .sum();
                (-gamma * d).exp()
            }
            Kernel::Intersection => x.iter().zip(y).map(|(&a, &b)| (a.min(b)) as f64).sum(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use placekit_core::SplitMix64;

    #[test]
    fn kernels_are_symmetric_with_the_right_diagonal() {
        let mut g = SplitMix64::new(2);
        let v: Vec<Vec<f32>> = (0..6)
            .map(|_| (0..9).map(|_| g.next_f64() as f32).collect())
            .collect();
        for k in [
            Kernel::Linear,
            Kernel::Rbf { gamma: 0.7 },
            Kernel::ChiSquare { gamma: 1.3 },
            Kernel::Intersection,
        ] {
            for a in &v {
                for b in &v {
                    assert!((k.eval(a, b) - k.eval(b, a)).abs() < 1e-12);
                }
                assert!(k.eval(a, a) > 0.0);
            }
        }
        // exp-kernels are 1 on the diagonal; intersection gives the L1 mass.
        assert!((Kernel::ChiSquare { gamma: 2.0 }.eval(&v[0], &v[0]) - 1.0).abs() < 1e-12);
        let s: f64 = v[1].iter().map(|&x| x as f64).sum();
        assert!((Kernel::Intersection.eval(&v[1], &v[1]) - s).abs() < 1e-6);
        assert_eq!(
            Kernel::ChiSquare { gamma: 1.0 }.eval(&[0.0, 1.0], &[0.0, 1.0]),
            1.0
        );
    }
}
