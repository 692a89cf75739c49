//! The C-SVC dual,
//!
//! min_α ½ αᵀQα - eᵀα  subject to  0 <= α_i <= C_i,  yᵀα = 0,  Q_ij = y_i y_j K(x_i, x_j),
//!
//! solved by sequential minimal optimization as libsvm does (Chang & Lin 2011, Sec. 4):
//! the second-order working-set selection of Fan, Chen & Lin (JMLR 2005, WSS 2): i maximises
//! -y_i ∇_i over the indices that may increase, j minimises -(b_ij)² / a_ij over those that may
//! decrease with b_ij > 0; stop when the maximal violation m(α) - M(α) falls below ε (default
//! 1e-3). The two-variable update, the bias (the mean of y_i ∇_i over free vectors, else the
//! middle of the feasible interval) and **shrinking** follow libsvm: every min(n, 1000)
//! iterations, bounded variables that cannot move are set aside; once the violation falls under
//! 10 ε the gradient is rebuilt (from Ḡ, the bounded part kept up to date) and everything is
//! checked again, so the solution is that of the whole problem. Per-sample bounds C_i carry the
//! per-class weights. Kernel rows are computed on demand, only at the active indices, and kept
//! in a bounded least-recently-used cache (size in MB, rows of `f32` as libsvm's `Qfloat`),
//! never as a dense n x n matrix.

use placekit_core::{Error, Result};
use serde::{Deserialize, Serialize};

use super::gram::{Gram, Source, SubsetGram};
use super::kernel::Kernel;
use super::vectors::Vectors;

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
    /// Kernel-row cache size in MB. By default, 100 (libsvm's default).
    pub cache_mb: f64,
    /// Shrinking heuristics. By default, on (libsvm's `-h 1`).
    pub shrinking: bool,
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
            shrinking: true,
            max_iter: 10_000_000,
        }
    }
}

impl SmoParams {
    /// Checks C, ε and the kernel.
    pub fn check(&self) -> Result<()> {
        if !(self.c > 0.0 && self.c.is_finite()) {
            return Err(Error::param("C", "C must be positive and finite"));
        }
        if !(self.eps > 0.0 && self.eps.is_finite()) {
            return Err(Error::param("eps", "the tolerance must be positive"));
        }
        if self.cache_mb.is_nan() || self.cache_mb < 0.0 {
            return Err(Error::param("cache", "the cache size must be >= 0 MB"));
        }
        self.kernel.check()
    }
}

/// The solved dual.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// α_i, one per training vector.
    pub alpha: Vec<f64>,
    /// The bias: f(x) = Σ α_i y_i K(x_i, x) - rho.
    pub rho: f64,
    /// The dual objective at the solution.
    pub objective: f64,
    /// SMO iterations run.
    pub iterations: usize,
}

/// Kernel rows Q_i = y_i y_j K(x_i, x_j), filled lazily (NaN = not computed yet) and cached
/// up to a row budget, the least recently used row dropped first.
struct RowCache<'a> {
    gram: &'a dyn Gram,
    y: &'a [f64],
    capacity: usize,
    rows: Vec<Option<Vec<f32>>>,
    last_used: Vec<u64>,
    held: usize,
    clock: u64,
}

impl<'a> RowCache<'a> {
    fn new(gram: &'a dyn Gram, y: &'a [f64], cache_mb: f64) -> Self {
        let n = y.len();
        let row_bytes = (4 * n).max(1) as f64;
        let capacity = ((cache_mb * 1024.0 * 1024.0 / row_bytes) as usize).max(2);
        RowCache {
            gram,
            y,
            capacity,
            rows: vec![None; n],
            last_used: vec![0; n],
            held: 0,
            clock: 0,
        }
    }

    /// Row i, with at least the entries at `at` computed.
    fn row(&mut self, i: usize, at: &[usize]) -> &[f32] {
        self.clock += 1;
        self.last_used[i] = self.clock;
        if self.rows[i].is_none() {
            if self.held >= self.capacity {
                let victim = (0..self.rows.len())
                    .filter(|&r| r != i && self.rows[r].is_some())
                    .min_by_key(|&r| self.last_used[r]);
                if let Some(v) = victim {
                    self.rows[v] = None;
                    self.held -= 1;
                }
            }
            self.rows[i] = Some(vec![f32::NAN; self.y.len()]);
            self.held += 1;
        }
        let (gram, y) = (self.gram, self.y);
        let row = self.rows[i].get_or_insert_with(Vec::new);
        for &j in at {
            if row[j].is_nan() {
                row[j] = (y[i] * y[j] * gram.k(i, j)) as f32;
            }
        }
        row
    }
}

struct Solver<'a> {
    y: &'a [f64],
    upper: &'a [f64],
    qd: Vec<f64>,
    alpha: Vec<f64>,
    g: Vec<f64>,
    g_bar: Vec<f64>,
    active: Vec<usize>,
    all: Vec<usize>,
    cache: RowCache<'a>,
    eps: f64,
    unshrink: bool,
}

impl Solver<'_> {
    fn is_upper(&self, t: usize) -> bool {
        self.alpha[t] >= self.upper[t]
    }
    fn is_lower(&self, t: usize) -> bool {
        self.alpha[t] <= 0.0
    }

    /// WSS 2 over the active set; `None` when optimal within ε.
    fn select(&mut self) -> Option<(usize, usize)> {
        let (y, g) = (self.y, &self.g);
        let (mut gmax, mut i) = (f64::NEG_INFINITY, usize::MAX);
        for &t in &self.active {
            if y[t] > 0.0 {
                if !self.is_upper(t) && -g[t] >= gmax {
                    gmax = -g[t];
                    i = t;
                }
            } else if !self.is_lower(t) && g[t] >= gmax {
                gmax = g[t];
                i = t;
            }
        }
        if i == usize::MAX {
            return None;
        }
        let active = std::mem::take(&mut self.active);
        let qi = self.cache.row(i, &active);
        let (mut gmax2, mut j, mut best) = (f64::NEG_INFINITY, usize::MAX, f64::INFINITY);
        for &t in &active {
            let (may, grad_diff, yg) = if y[t] > 0.0 {
                (self.alpha[t] > 0.0, gmax + g[t], g[t])
            } else {
                (self.alpha[t] < self.upper[t], gmax - g[t], -g[t])
            };
            if !may {
                continue;
            }
            if yg >= gmax2 {
                gmax2 = yg;
            }
            if grad_diff > 0.0 {
                let quad = self.qd[i] + self.qd[t] - 2.0 * y[i] * y[t] * qi[t] as f64;
                let obj = -(grad_diff * grad_diff) / if quad > 0.0 { quad } else { TAU };
                if obj <= best {
                    best = obj;
                    j = t;
                }
            }
        }
        self.active = active;
        if gmax + gmax2 < self.eps || j == usize::MAX {
            None
        } else {
            Some((i, j))
        }
    }

    /// libsvm's two-variable update, then the gradient and Ḡ.
    fn update(&mut self, i: usize, j: usize) {
        let (y, ci, cj) = (self.y, self.upper[i], self.upper[j]);
        let active = std::mem::take(&mut self.active);
        let qij = self.cache.row(i, &active)[j] as f64;
        let (oi, oj) = (self.alpha[i], self.alpha[j]);
        let (ui, uj) = (self.is_upper(i), self.is_upper(j));
        let a = &mut self.alpha;
        let g = &self.g;
        if y[i] != y[j] {
            let quad = self.qd[i] + self.qd[j] + 2.0 * qij;
            let delta = (-g[i] - g[j]) / if quad > 0.0 { quad } else { TAU };
            let diff = a[i] - a[j];
            a[i] += delta;
            a[j] += delta;
            if diff > 0.0 {
                if a[j] < 0.0 {
                    a[j] = 0.0;
                    a[i] = diff;
                }
            } else if a[i] < 0.0 {
                a[i] = 0.0;
                a[j] = -diff;
            }
            if diff > ci - cj {
                if a[i] > ci {
                    a[i] = ci;
                    a[j] = ci - diff;
                }
            } else if a[j] > cj {
                a[j] = cj;
                a[i] = cj + diff;
            }
        } else {
            let quad = self.qd[i] + self.qd[j] - 2.0 * qij;
            let delta = (g[i] - g[j]) / if quad > 0.0 { quad } else { TAU };
            let sum = a[i] + a[j];
            a[i] -= delta;
            a[j] += delta;
            if sum > ci {
                if a[i] > ci {
                    a[i] = ci;
                    a[j] = sum - ci;
                }
            } else if a[j] < 0.0 {
                a[j] = 0.0;
                a[i] = sum;
            }
            if sum > cj {
                if a[j] > cj {
                    a[j] = cj;
                    a[i] = sum - cj;
                }
            } else if a[i] < 0.0 {
                a[i] = 0.0;
                a[j] = sum;
            }
        }
        let (di, dj) = (a[i] - oi, a[j] - oj);
        {
            let qi = self.cache.row(i, &active).to_vec();
            let qj = self.cache.row(j, &active);
            for &t in &active {
                self.g[t] += qi[t] as f64 * di + qj[t] as f64 * dj;
            }
        }
        self.active = active;
        for (k, was_upper) in [(i, ui), (j, uj)] {
            if was_upper != self.is_upper(k) {
                let ck = self.upper[k];
                let all = std::mem::take(&mut self.all);
                let qk = self.cache.row(k, &all);
                let sign = if was_upper { -1.0 } else { 1.0 };
                for (gb, &q) in self.g_bar.iter_mut().zip(qk) {
                    *gb += sign * ck * q as f64;
                }
                self.all = all;
            }
        }
    }

    /// G at the inactive indices, from Ḡ and the free variables.
    fn reconstruct_gradient(&mut self) {
        let n = self.y.len();
        if self.active.len() == n {
            return;
        }
        let mut is_active = vec![false; n];
        self.active.iter().for_each(|&t| is_active[t] = true);
        let inactive: Vec<usize> = (0..n).filter(|&t| !is_active[t]).collect();
        for &t in &inactive {
            self.g[t] = self.g_bar[t] - 1.0;
        }
        let free: Vec<usize> = self
            .active
            .iter()
            .copied()
            .filter(|&t| !self.is_upper(t) && !self.is_lower(t))
            .collect();
        for f in free {
            let af = self.alpha[f];
            let qf = self.cache.row(f, &inactive);
            for &t in &inactive {
                self.g[t] += af * qf[t] as f64;
            }
        }
        self.active = self.all.clone();
    }

    fn be_shrunk(&self, t: usize, gmax1: f64, gmax2: f64) -> bool {
        let (y, g) = (self.y[t], self.g[t]);
        if self.is_upper(t) {
            if y > 0.0 {
                -g > gmax1
            } else {
                -g > gmax2
            }
        } else if self.is_lower(t) {
            if y > 0.0 {
                g > gmax2
            } else {
                g > gmax1
            }
        } else {
            false
        }
    }

    fn shrink(&mut self) {
        let (mut gmax1, mut gmax2) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
        for &t in &self.active {
            let (g, up, low) = (self.g[t], !self.is_upper(t), !self.is_lower(t));
            if self.y[t] > 0.0 {
                if up {
                    gmax1 = gmax1.max(-g);
                }
                if low {
                    gmax2 = gmax2.max(g);
                }
            } else {
                if up {
                    gmax2 = gmax2.max(-g);
                }
                if low {
                    gmax1 = gmax1.max(g);
                }
            }
        }
        if !self.unshrink && gmax1 + gmax2 <= self.eps * 10.0 {
            self.unshrink = true;
            self.reconstruct_gradient();
        }
        let active = std::mem::take(&mut self.active);
        self.active = active
            .into_iter()
            .filter(|&t| !self.be_shrunk(t, gmax1, gmax2))
            .collect();
    }

    fn rho(&self) -> f64 {
        let (mut ub, mut lb, mut sum, mut free) = (f64::INFINITY, f64::NEG_INFINITY, 0.0, 0usize);
        for t in 0..self.y.len() {
            let yg = self.y[t] * self.g[t];
            if self.is_upper(t) {
                if self.y[t] < 0.0 {
                    ub = ub.min(yg);
                } else {
                    lb = lb.max(yg);
                }
            } else if self.is_lower(t) {
                if self.y[t] > 0.0 {
                    ub = ub.min(yg);
                } else {
                    lb = lb.max(yg);
                }
            } else {
                free += 1;
                sum += yg;
            }
        }
        if free > 0 {
            sum / free as f64
        } else {
            (ub + lb) / 2.0
        }
    }
}

/// Solves the dual for `x` with labels `y` in {+1, -1} and per-sample bounds `upper` (C_i).
pub fn solve(params: &SmoParams, x: &Vectors, y: &[f64], upper: &[f64]) -> Result<Solution> {
    let idx: Vec<usize> = (0..x.len()).collect();
    let source = Source::Vectors(x);
    let gram = SubsetGram {
        source: &source,
        kernel: params.kernel,
        idx: &idx,
    };
    solve_gram(params, &gram, y, upper)
}

/// [`solve`] with the kernel values from `gram` (its kernel is used; `params.kernel` is not).
pub fn solve_gram(
    params: &SmoParams,
    gram: &dyn Gram,
    y: &[f64],
    upper: &[f64],
) -> Result<Solution> {
    params.check()?;
    let n = y.len();
    if gram.len() != n || upper.len() != n {
        return Err(Error::InvalidData(format!(
            "{} vectors, {n} labels and {} bounds",
            gram.len(),
            upper.len()
        )));
    }
    if y.iter().any(|&v| v != 1.0 && v != -1.0) || !y.contains(&1.0) || !y.contains(&-1.0) {
        return Err(Error::InvalidData(
            "binary SVM labels must be +1 and -1, both present".into(),
        ));
    }
    if upper.iter().any(|&c| !(c > 0.0 && c.is_finite())) {
        return Err(Error::param("C", "every bound C_i must be positive"));
    }
    let qd: Vec<f64> = (0..n).map(|i| gram.k(i, i)).collect();
    let mut s = Solver {
        y,
        upper,
        qd,
        alpha: vec![0.0; n],
        g: vec![-1.0; n],
        g_bar: vec![0.0; n],
        active: (0..n).collect(),
        all: (0..n).collect(),
        cache: RowCache::new(gram, y, params.cache_mb),
        eps: params.eps,
        unshrink: false,
    };
    let mut iterations = 0;
    let mut counter = n.min(1000) + 1;
    while iterations < params.max_iter {
        counter -= 1;
        if counter == 0 {
            counter = n.min(1000);
            if params.shrinking {
                s.shrink();
            }
        }
        let (i, j) = match s.select() {
            Some(w) => w,
            None => {
                // Optimal on the active set: check the whole problem.
                s.reconstruct_gradient();
                match s.select() {
                    Some(w) => {
                        counter = 1;
                        w
                    }
                    None => break,
                }
            }
        };
        iterations += 1;
        s.update(i, j);
    }
    s.reconstruct_gradient();
    let rho = s.rho();
    let objective = (0..n).map(|t| s.alpha[t] * (s.g[t] - 1.0)).sum::<f64>() / 2.0;
    Ok(Solution {
        alpha: s.alpha,
        rho,
        objective,
        iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use placekit_core::SplitMix64;

    /// Two overlapping clouds of non-negative 3-D histograms.
    fn problem(n: usize, seed: u64) -> (Vectors, Vec<f64>) {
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
        (Vectors::dense(3, x).unwrap(), y)
    }

    fn decision(k: Kernel, x: &Vectors, y: &[f64], s: &Solution, at: usize) -> f64 {
        (0..y.len())
            .map(|t| s.alpha[t] * y[t] * k.eval(x.row(t), x.row(at)))
            .sum::<f64>()
            - s.rho
    }

    fn dual_objective(k: Kernel, x: &Vectors, y: &[f64], alpha: &[f64]) -> f64 {
        let n = y.len();
        let mut obj = -alpha.iter().sum::<f64>();
        for i in 0..n {
            for j in 0..n {
                obj += 0.5 * alpha[i] * alpha[j] * y[i] * y[j] * k.eval(x.row(i), x.row(j));
            }
        }
        obj
    }

    /// An independent solver: projected gradient on {0 <= α <= C_i, yᵀα = 0}, the projection
    /// by bisection on the multiplier of the equality.
    fn brute_force(k: Kernel, upper: &[f64], x: &Vectors, y: &[f64]) -> Vec<f64> {
        let n = y.len();
        let q: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| y[i] * y[j] * k.eval(x.row(i), x.row(j)))
                    .collect()
            })
            .collect();
        let project = |v: &[f64]| -> Vec<f64> {
            let at = |lam: f64| -> (Vec<f64>, f64) {
                let a: Vec<f64> = (0..n)
                    .map(|i| (v[i] - lam * y[i]).clamp(0.0, upper[i]))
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
    fn reaches_the_kkt_conditions_with_and_without_shrinking() {
        let (x, y) = problem(300, 1);
        for shrinking in [false, true] {
            for kernel in [
                Kernel::Linear,
                Kernel::Rbf { gamma: 2.0 },
                Kernel::ChiSquare { gamma: 1.0 },
                Kernel::Intersection,
            ] {
                let p = SmoParams {
                    kernel,
                    c: 10.0,
                    shrinking,
                    ..SmoParams::default()
                };
                let upper = vec![p.c; 300];
                let s = solve(&p, &x, &y, &upper).unwrap();
                let tol = 2e-3 * 2.0;
                let sum: f64 = s.alpha.iter().zip(&y).map(|(a, y)| a * y).sum();
                assert!(sum.abs() < 1e-9);
                for i in 0..300 {
                    let yf = y[i] * decision(kernel, &x, &y, &s, i);
                    let a = s.alpha[i];
                    assert!((0.0..=p.c).contains(&a));
                    if a == 0.0 {
                        assert!(yf >= 1.0 - tol, "{kernel:?}: point {i} α=0 but y f = {yf}");
                    } else if a < p.c {
                        assert!((yf - 1.0).abs() <= tol, "{kernel:?}: free {i} y f = {yf}");
                    } else {
                        assert!(yf <= 1.0 + tol, "{kernel:?}: bound {i} y f = {yf}");
                    }
                }
            }
        }
    }

    #[test]
    fn shrinking_reaches_the_same_objective() {
        let (x, y) = problem(400, 5);
        let p = SmoParams {
            kernel: Kernel::Rbf { gamma: 3.0 },
            c: 50.0,
            eps: 1e-5,
            ..SmoParams::default()
        };
        let upper = vec![p.c; 400];
        let with = solve(&p, &x, &y, &upper).unwrap();
        let without = solve(
            &SmoParams {
                shrinking: false,
                ..p.clone()
            },
            &x,
            &y,
            &upper,
        )
        .unwrap();
        assert!(
            (with.objective - without.objective).abs() < 1e-6 * with.objective.abs(),
            "{} vs {}",
            with.objective,
            without.objective
        );
        assert!((with.rho - without.rho).abs() < 1e-3);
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
                // Unequal bounds: the positive class weighs twice as much.
                let upper: Vec<f64> = y
                    .iter()
                    .map(|&v| if v > 0.0 { 10.0 } else { 5.0 })
                    .collect();
                let s = solve(&p, &x, &y, &upper).unwrap();
                let a = brute_force(kernel, &upper, &x, &y);
                let brute = dual_objective(kernel, &x, &y, &a);
                assert!(
                    (s.objective - brute).abs() < 1e-4 * (1.0 + brute.abs()),
                    "{kernel:?}: {} vs {brute}",
                    s.objective
                );
                let direct = dual_objective(kernel, &x, &y, &s.alpha);
                assert!((direct - s.objective).abs() < 1e-5 * (1.0 + brute.abs()));
            }
        }
    }

    #[test]
    fn a_tiny_cache_gives_the_same_solution() {
        let (x, y) = problem(120, 3);
        let upper = vec![100.0; 120];
        let big = SmoParams::default();
        let small = SmoParams {
            cache_mb: 0.0,
            ..SmoParams::default()
        };
        assert_eq!(
            solve(&big, &x, &y, &upper).unwrap(),
            solve(&small, &x, &y, &upper).unwrap()
        );
    }

    #[test]
    fn bad_inputs_are_errors() {
        let p = SmoParams::default();
        let x = Vectors::dense(3, vec![0.0; 6]).unwrap();
        assert!(solve(&p, &x, &[1.0, 1.0], &[1.0; 2]).is_err());
        assert!(solve(&p, &x, &[1.0, 2.0], &[1.0; 2]).is_err());
        assert!(solve(&p, &x, &[1.0, -1.0, 1.0], &[1.0; 3]).is_err());
        assert!(solve(&p, &x, &[1.0, -1.0], &[1.0, 0.0]).is_err());
        assert!(solve(&SmoParams { c: 0.0, ..p }, &x, &[1.0, -1.0], &[1.0; 2]).is_err());
    }
}
