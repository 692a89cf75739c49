//! The C-SVC dual,
//!
//! min_α ½ αᵀQα - eᵀα  subject to  0 <= α_i <= C,  yᵀα = 0,  Q_ij = y_i y_j K(x_i, x_j),
//!
//! solved by sequential minimal optimization with the second-order working-set selection of
//! Fan, Chen & Lin (JMLR 2005, WSS 2), the rule libsvm uses: i maximises -y_i ∇_i over the
//! indices that may increase, j minimises -(b_ij)² / a_ij over those that may decrease with
//! b_ij > 0; stop when the maximal violation m(α) - M(α) falls below ε (default 1e-3). The
//! two-variable update and the bias (the mean of y_i ∇_i over free vectors, else the middle of
//! the feasible interval) follow libsvm. Kernel rows are computed on demand and kept in a
//! bounded LRU cache (size in MB), never as a dense n x n matrix.

use std::collections::{HashMap, VecDeque};

use placekit_core::{Error, Result};
use serde::{Deserialize, Serialize};

use super::kernel::Kernel;

/// libsvm's floor for a non-positive curvature.
const TAU: f64 = 1e-12;

/// Solver settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SmoParams {
    /// The kernel. By default, χ² with γ = 1.
    pub kernel: Kernel,
    /// The box constraint C. By default, 100 (Pronobis et al. 2006).
    pub c: f64,
    /// Stopping tolerance on the maximal KKT violation. By default, 1e-3 (libsvm).
    pub eps: f64,
    /// Kernel-row cache size in MB. By default, 100.
    pub cache_mb: f64,
    /// Iteration cap. By default, 10 000 000.
    pub max_iter: usize,
}

impl Default for SmoParams {
    fn default() -> Self {
        SmoParams {
            kernel: Kernel::ChiSquare { gamma: 1.0 },
            c: 100.0,
            eps: 1e-3,
            cache_mb: 100.0,
            max_iter: 10_000_000,
        }
    }
}

/// A trained two-class machine: f(x) = Σ coef_i K(sv_i, x) - rho, class +1 where f > 0.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BinarySvm {
    kernel: Kernel,
    dim: usize,
    /// Support vectors, row-major.
    sv: Vec<f32>,
    /// α_i y_i of each support vector.
    coef: Vec<f64>,
    /// The bias (libsvm's rho).
    pub rho: f64,
    /// SMO iterations run.
    pub iterations: usize,
    /// The dual objective at the solution.
    pub objective: f64,
}

/// Kernel rows Q_i = y_i y_j K(x_i, x_j), cached up to a byte budget (least recently used out).
struct RowCache<'a> {
    x: &'a [f32],
    y: &'a [f64],
    dim: usize,
    kernel: Kernel,
    capacity: usize,
    rows: HashMap<usize, Vec<f64>>,
    order: VecDeque<usize>,
}

impl RowCache<'_> {
    fn row(&mut self, i: usize) -> &[f64] {
        if !self.rows.contains_key(&i) {
            if self.rows.len() >= self.capacity {
                if let Some(old) = self.order.pop_front() {
                    self.rows.remove(&old);
                }
            }
            let n = self.y.len();
            let xi = &self.x[i * self.dim..(i + 1) * self.dim];
            let r: Vec<f64> = (0..n)
                .map(|j| {
                    self.y[i]
                        * self.y[j]
                        * self
                            .kernel
                            .eval(xi, &self.x[j * self.dim..(j + 1) * self.dim])
                })
                .collect();
            self.rows.insert(i, r);
        } else if let Some(p) = self.order.iter().position(|&k| k == i) {
            self.order.remove(p);
        }
        self.order.push_back(i);
        &self.rows[&i]
    }
}

impl BinarySvm {
    /// Trains on `x` (`n` rows of `dim`) with labels `y` in {+1, -1}.
    pub fn fit(params: &SmoParams, x: &[f32], dim: usize, y: &[f64]) -> Result<BinarySvm> {
        let n = y.len();
        if dim == 0 || x.len() != n * dim {
            return Err(Error::InvalidData(format!(
                "{} values for {n} rows of {dim}",
                x.len()
            )));
        }
        if !(params.c > 0.0 && params.c.is_finite() && params.eps > 0.0) {
            return Err(Error::param("C", "C and eps must be positive and finite"));
        }
        if y.iter().any(|&v| v != 1.0 && v != -1.0) || !y.contains(&1.0) || !y.contains(&-1.0) {
            return Err(Error::InvalidData(
                "binary SVM labels must be +1 and -1, both present".into(),
            ));
        }
        if x.iter().any(|v| !v.is_finite()) {
            return Err(Error::InvalidData(
                "SVM input contains NaN or infinite values".into(),
            ));
        }
        let c = params.c;
        let row_bytes = (8 * n).max(1) as f64;
        let capacity = ((params.cache_mb * 1024.0 * 1024.0 / row_bytes) as usize).max(2);
        let mut cache = RowCache {
            x,
            y,
            dim,
            kernel: params.kernel,
            capacity,
            rows: HashMap::new(),
            order: VecDeque::new(),
        };
        let qd: Vec<f64> = (0..n)
            .map(|i| {
                params
                    .kernel
                    .eval(&x[i * dim..(i + 1) * dim], &x[i * dim..(i + 1) * dim])
            })
            .collect();
        let mut alpha = vec![0f64; n];
        let mut g = vec![-1f64; n];
        let mut iterations = 0;
        while iterations < params.max_iter {
            // WSS 2: i maximises -y_t G_t over I_up.
            let (mut gmax, mut i) = (f64::NEG_INFINITY, usize::MAX);
            for t in 0..n {
                let up = if y[t] > 0.0 {
                    alpha[t] < c
                } else {
                    alpha[t] > 0.0
                };
                if up && -y[t] * g[t] >= gmax {
                    gmax = -y[t] * g[t];
                    i = t;
                }
            }
            if i == usize::MAX {
                break;
            }
            let qi = cache.row(i).to_vec();
            let (mut gmax2, mut j, mut best) = (f64::NEG_INFINITY, usize::MAX, f64::INFINITY);
            for t in 0..n {
                let low = if y[t] > 0.0 {
                    alpha[t] > 0.0
                } else {
                    alpha[t] < c
                };
                if !low {
                    continue;
                }
                let yg = -y[t] * g[t];
                if -yg >= gmax2 {
                    gmax2 = -yg;
                }
                let b = gmax - yg;
                if b > 0.0 {
                    let a = (qd[i] + qd[t] - 2.0 * y[i] * qi[t]).max(TAU);
                    let obj = -(b * b) / a;
                    if obj <= best {
                        best = obj;
                        j = t;
                    }
                }
            }
            if gmax + gmax2 < params.eps || j == usize::MAX {
                break;
            }
            iterations += 1;
            let qj = cache.row(j).to_vec();
            let (oi, oj) = (alpha[i], alpha[j]);
            if y[i] != y[j] {
                let quad = (qd[i] + qd[j] + 2.0 * qi[j]).max(TAU);
                let delta = (-g[i] - g[j]) / quad;
                let diff = alpha[i] - alpha[j];
                alpha[i] += delta;
                alpha[j] += delta;
                if diff > 0.0 {
                    if alpha[j] < 0.0 {
                        alpha[j] = 0.0;
                        alpha[i] = diff;
                    }
                } else if alpha[i] < 0.0 {
                    alpha[i] = 0.0;
                    alpha[j] = -diff;
                }
                if diff > 0.0 {
                    if alpha[i] > c {
                        alpha[i] = c;
                        alpha[j] = c - diff;
                    }
                } else if alpha[j] > c {
                    alpha[j] = c;
                    alpha[i] = c + diff;
                }
            } else {
                let quad = (qd[i] + qd[j] - 2.0 * qi[j]).max(TAU);
                let delta = (g[i] - g[j]) / quad;
                let sum = alpha[i] + alpha[j];
                alpha[i] -= delta;
                alpha[j] += delta;
                if sum > c {
                    if alpha[i] > c {
                        alpha[i] = c;
                        alpha[j] = sum - c;
                    }
                } else if alpha[j] < 0.0 {
                    alpha[j] = 0.0;
                    alpha[i] = sum;
                }
                if sum > c {
                    if alpha[j] > c {
                        alpha[j] = c;
                        alpha[i] = sum - c;
                    }
                } else if alpha[i] < 0.0 {
                    alpha[i] = 0.0;
                    alpha[j] = sum;
                }
            }
            let (di, dj) = (alpha[i] - oi, alpha[j] - oj);
            for t in 0..n {
                g[t] += qi[t] * di + qj[t] * dj;
            }
        }
        // Bias: mean of y G over free vectors, else the middle of [lb, ub].
        let (mut ub, mut lb, mut sum, mut free) = (f64::INFINITY, f64::NEG_INFINITY, 0.0, 0usize);
        for t in 0..n {
            let yg = y[t] * g[t];
            if alpha[t] >= c {
                if y[t] < 0.0 {
                    ub = ub.min(yg);
                } else {
                    lb = lb.max(yg);
                }
            } else if alpha[t] <= 0.0 {
                if y[t] > 0.0 {
                    ub = ub.min(yg);
                } else {
                    lb = lb.max(yg);
                }
            } else {
                free += 1;
                sum += yg;
            }
        }
        let rho = if free > 0 {
            sum / free as f64
        } else {
            (ub + lb) / 2.0
        };
        let objective = (0..n).map(|t| alpha[t] * (g[t] - 1.0)).sum::<f64>() / 2.0;
        let mut sv = Vec::new();
        let mut coef = Vec::new();
        for t in 0..n {
            if alpha[t] > 0.0 {
                sv.extend_from_slice(&x[t * dim..(t + 1) * dim]);
                coef.push(alpha[t] * y[t]);
            }
        }
        Ok(BinarySvm {
            kernel: params.kernel,
            dim,
            sv,
            coef,
            rho,
            iterations,
            objective,
        })
    }

    /// Number of support vectors.
    pub fn support_vectors(&self) -> usize {
        self.coef.len()
    }

    /// The decision value f(x) (class +1 where positive).
    pub fn decision(&self, x: &[f32]) -> f64 {
        self.sv
            .chunks_exact(self.dim)
            .zip(&self.coef)
            .map(|(s, &a)| a * self.kernel.eval(s, x))
            .sum::<f64>()
            - self.rho
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use placekit_core::SplitMix64;

    /// Two overlapping Gaussian-ish clouds of non-negative 3-D histograms.
    fn problem(n: usize, seed: u64) -> (Vec<f32>, Vec<f64>) {
        let mut g = SplitMix64::new(seed);
        let mut x = Vec::new();
        let mut y = Vec::new();
        for i in 0..n {
            let pos = i % 2 == 0;
            let base = if pos {
                [0.6, 0.3, 0.1]
            } else {
                [0.3, 0.3, 0.4]
            };
            for b in base {
                x.push((b + (g.next_f64() - 0.5) * 0.4).max(0.0) as f32);
            }
            y.push(if pos { 1.0 } else { -1.0 });
        }
        (x, y)
    }

    fn dual_objective(k: Kernel, x: &[f32], y: &[f64], alpha: &[f64]) -> f64 {
        let n = y.len();
        let mut obj = -alpha.iter().sum::<f64>();
        for i in 0..n {
            for j in 0..n {
                obj += 0.5
                    * alpha[i]
                    * alpha[j]
                    * y[i]
                    * y[j]
                    * k.eval(&x[i * 3..i * 3 + 3], &x[j * 3..j * 3 + 3]);
            }
        }
        obj
    }

    /// An independent solver: projected gradient on {0 <= α <= C, yᵀα = 0}, the projection by
    /// bisection on the multiplier of the equality.
    fn brute_force(k: Kernel, c: f64, x: &[f32], y: &[f64]) -> Vec<f64> {
        let n = y.len();
        let q: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| y[i] * y[j] * k.eval(&x[i * 3..i * 3 + 3], &x[j * 3..j * 3 + 3]))
                    .collect()
            })
            .collect();
        let project = |v: &[f64]| -> Vec<f64> {
            let at = |lam: f64| -> (Vec<f64>, f64) {
                let a: Vec<f64> = v
                    .iter()
                    .zip(y)
                    .map(|(&vi, &yi)| (vi - lam * yi).clamp(0.0, c))
                    .collect();
                let s = a.iter().zip(y).map(|(a, y)| a * y).sum();
                (a, s)
            };
            let (mut lo, mut hi) = (-1e6, 1e6);
            for _ in 0..200 {
                let mid = (lo + hi) / 2.0;
                if at(mid).1 > 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            at((lo + hi) / 2.0).0
        };
        let mut a = vec![0.0; n];
        let lr = 1.0 / (n as f64 * 2.0);
        for _ in 0..60_000 {
            let grad: Vec<f64> = (0..n)
                .map(|i| q[i].iter().zip(&a).map(|(q, a)| q * a).sum::<f64>() - 1.0)
                .collect();
            let v: Vec<f64> = a.iter().zip(&grad).map(|(a, g)| a - lr * g).collect();
            a = project(&v);
        }
        a
    }

    #[test]
    fn reaches_the_kkt_conditions() {
        let (x, y) = problem(60, 1);
        for kernel in [
            Kernel::Linear,
            Kernel::Rbf { gamma: 2.0 },
            Kernel::ChiSquare { gamma: 1.0 },
            Kernel::Intersection,
        ] {
            let p = SmoParams {
                kernel,
                c: 10.0,
                ..SmoParams::default()
            };
            let m = BinarySvm::fit(&p, &x, 3, &y).unwrap();
            // Rebuild α from the support vectors: y_i f(x_i) >= 1 - tol where α = 0, = 1 on free
            // vectors, <= 1 + tol at the bound.
            let tol = 2e-3 * 2.0;
            for i in 0..60 {
                let xi = &x[i * 3..i * 3 + 3];
                let yf = y[i] * m.decision(xi);
                let alpha =
                    m.sv.chunks_exact(3)
                        .zip(&m.coef)
                        .find(|(s, _)| *s == xi)
                        .map(|(_, c)| c.abs())
                        .unwrap_or(0.0);
                if alpha == 0.0 {
                    assert!(yf >= 1.0 - tol, "{kernel:?}: point {i} α=0 but y f = {yf}");
                } else if alpha < p.c - 1e-9 {
                    assert!(
                        (yf - 1.0).abs() <= tol,
                        "{kernel:?}: free point {i} y f = {yf}"
                    );
                } else {
                    assert!(yf <= 1.0 + tol, "{kernel:?}: bound point {i} y f = {yf}");
                }
            }
        }
    }

    #[test]
    fn agrees_with_a_brute_force_solution_on_tiny_problems() {
        for seed in 0..3 {
            let (x, y) = problem(8, seed + 10);
            for kernel in [Kernel::ChiSquare { gamma: 0.5 }, Kernel::Rbf { gamma: 1.0 }] {
                let p = SmoParams {
                    kernel,
                    c: 5.0,
                    eps: 1e-6,
                    ..SmoParams::default()
                };
                let m = BinarySvm::fit(&p, &x, 3, &y).unwrap();
                let a = brute_force(kernel, 5.0, &x, &y);
                let brute = dual_objective(kernel, &x, &y, &a);
                assert!(
                    (m.objective - brute).abs() < 1e-4 * (1.0 + brute.abs()),
                    "{kernel:?}: {} vs {brute}",
                    m.objective
                );
            }
        }
    }

    #[test]
    fn a_tiny_cache_gives_the_same_machine() {
        let (x, y) = problem(40, 3);
        let big = SmoParams::default();
        let small = SmoParams {
            cache_mb: 0.0,
            ..SmoParams::default()
        };
        assert_eq!(
            BinarySvm::fit(&big, &x, 3, &y).unwrap(),
            BinarySvm::fit(&small, &x, 3, &y).unwrap()
        );
    }

    #[test]
    fn bad_inputs_are_errors() {
        let p = SmoParams::default();
        assert!(BinarySvm::fit(&p, &[0.0; 6], 3, &[1.0, 1.0]).is_err());
        assert!(BinarySvm::fit(&p, &[0.0; 6], 3, &[1.0, 2.0]).is_err());
        assert!(BinarySvm::fit(&p, &[0.0; 5], 3, &[1.0, -1.0]).is_err());
        assert!(BinarySvm::fit(&SmoParams { c: 0.0, ..p }, &[0.0; 6], 3, &[1.0, -1.0]).is_err());
    }
}
