//! Support vector machines, written for placekit (Pronobis et al., IROS 2006, use a χ²-kernel
//! SVM with C = 100; libsvm has no χ² kernel but its precomputed mode, and a dense n x n kernel
//! matrix does not scale).
//!
//! - [`vectors`]: dense or sparse training vectors;
//! - [`kernel`]: linear, RBF, χ² (`exp(-γ Σ (x-y)² / (x+y))`) and histogram intersection;
//! - [`smo`]: the C-SVC dual by SMO with Fan-Chen-Lin working sets, shrinking and a bounded
//!   kernel-row cache, as libsvm does;
//! - [`linear`]: dual coordinate descent for linear models (liblinear's algorithm);
//! - [`probability`]: Platt scaling and pairwise coupling;
//! - [`cross_validation`]: stratified k-fold cross-validation and the parallel grid search of
//!   C and γ;
//! - [`Svm`]: multi-class by one-vs-one voting (libsvm's order of pairs and its tie rule: the
//!   lowest class index), per-class weights on C, optional probability outputs. Support
//!   vectors are stored once for all pairwise machines, so a prediction evaluates the kernel
//!   once per support vector, as libsvm does.
//!
//! The pairwise machines train in parallel; each is a pure function of its data and the seed,
//! so the model is the same whatever the thread count.

pub mod cross_validation;
pub mod gram;
pub mod kernel;
pub mod linear;
pub mod probability;
pub mod smo;
pub mod vectors;

use placekit_core::{ClassSet, Error, Result, SplitMix64};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use gram::{DistanceMatrix, Source, SubsetGram};
pub use kernel::{Kernel, PartKernel, SumPart};
pub use probability::Sigmoid;
pub use smo::SmoParams;
pub use vectors::{VectorRef, Vectors};

/// Which solver trains the binary machines.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Solver {
    /// SMO on the dual with the chosen kernel (libsvm's C-SVC).
    Smo,
    /// Dual coordinate descent, linear kernel only (liblinear's L1-loss SVM with a bias
    /// feature).
    LinearDualCd {
        /// Stopping tolerance on the projected-gradient spread (liblinear: 0.1).
        eps: f64,
        /// Epoch cap.
        max_epochs: usize,
    },
}

/// Everything a multi-class SVM's training needs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SvmParams {
    /// Kernel, C, tolerance, cache, shrinking.
    pub smo: SmoParams,
    /// The solver. By default, SMO.
    pub solver: Solver,
    /// Per-class weights on C (libsvm's `-wi`); empty = all 1.
    pub class_weights: Vec<f64>,
    /// Fit Platt sigmoids for probability outputs (libsvm's `-b 1`). By default, on.
    pub probability: bool,
    /// Seed of the internal cross-validation of the probability fit and of the linear solver.
    pub seed: u64,
}

impl Default for SvmParams {
    fn default() -> Self {
        SvmParams {
            smo: SmoParams::default(),
            solver: Solver::Smo,
            class_weights: Vec::new(),
            probability: true,
            seed: 1,
        }
    }
}

/// Largest dimension for which a linear-kernel model stores each machine as dense weights.
const MAX_COLLAPSED_DIM: usize = 1 << 20;

/// One pairwise machine: f(x) = Σ coef_s K(sv_s, x) - rho, class `a` where f > 0.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Machine {
    /// The class on the positive side.
    pub a: usize,
    /// The class on the negative side (a < b).
    pub b: usize,
    /// The decision function's form.
    pub decision: Decision,
    /// The bias (libsvm's rho).
    pub rho: f64,
    /// The Platt sigmoid, when probabilities were fitted.
    pub sigmoid: Option<Sigmoid>,
    /// Solver iterations (SMO) or epochs (linear).
    pub iterations: usize,
}

/// How a machine computes its decision value.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Decision {
    /// Σ coef K(sv, x) over the model's shared support vectors.
    Kernel {
        /// Indices into the model's support vectors.
        sv: Vec<u32>,
        /// α_i y_i of each.
        coef: Vec<f64>,
    },
    /// w · x (the linear solver; rho = -bias).
    Linear {
        /// The weights.
        w: Vec<f64>,
    },
}

/// A trained multi-class SVM.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Svm {
    classes: usize,
    kernel: Kernel,
    /// The support vectors of all machines, once each, in training order (none when every
    /// machine is collapsed into weights: prediction does not read them).
    sv: Vectors,
    /// One machine per pair (a, b), a < b, in libsvm's order.
    machines: Vec<Machine>,
    /// The number of distinct support vectors training found (kept when `sv` is dropped).
    support_count: usize,
}

/// One binary problem: rows `idx` of the training set, labels `y`, bounds `upper`.
struct Binary<'a> {
    x: &'a Vectors,
    source: &'a Source<'a>,
    idx: &'a [usize],
    y: &'a [f64],
    upper: &'a [f64],
}

impl Binary<'_> {
    /// Trains: the decision (support vectors as positions in `idx`), rho, iterations.
    fn fit(&self, params: &SvmParams, seed: u64) -> Result<(Decision, f64, usize)> {
        match params.solver {
            Solver::Smo => {
                let gram = SubsetGram {
                    source: self.source,
                    kernel: params.smo.kernel,
                    idx: self.idx,
                };
                let s = smo::solve_gram(&params.smo, &gram, self.y, self.upper)?;
                let sv: Vec<u32> = (0..self.y.len())
                    .filter(|&t| s.alpha[t] > 0.0)
                    .map(|t| t as u32)
                    .collect();
                let coef = sv
                    .iter()
                    .map(|&t| s.alpha[t as usize] * self.y[t as usize])
                    .collect();
                Ok((Decision::Kernel { sv, coef }, s.rho, s.iterations))
            }
            Solver::LinearDualCd { eps, max_epochs } => {
                let s = linear::solve(
                    &self.x.select(self.idx),
                    self.y,
                    self.upper,
                    eps,
                    max_epochs,
                    seed,
                )?;
                Ok((Decision::Linear { w: s.w }, -s.bias, s.epochs))
            }
        }
    }

    /// The decision value at vector `t` of the set of a machine trained on `self`.
    fn decision_at(&self, params: &SvmParams, d: &Decision, rho: f64, t: usize) -> f64 {
        match d {
            Decision::Kernel { sv, coef } => {
                sv.iter()
                    .zip(coef)
                    .map(|(&s, &c)| c * self.source.k(params.smo.kernel, self.idx[s as usize], t))
                    .sum::<f64>()
                    - rho
            }
            Decision::Linear { w } => linear::linear_decision(w, -rho, self.x.row(t)),
        }
    }

    /// Decision values from an internal 5-fold cross-validation, for the Platt fit (libsvm's
    /// `svm_binary_svc_probability`; the folds come from `seed`).
    fn held_out_decisions(&self, params: &SvmParams, seed: u64) -> Result<Vec<f64>> {
        let n = self.y.len();
        let mut perm: Vec<usize> = (0..n).collect();
        SplitMix64::new(seed).shuffle(&mut perm);
        let folds = 5.min(n);
        let mut out = vec![0.0; n];
        for f in 0..folds {
            let (lo, hi) = (f * n / folds, (f + 1) * n / folds);
            let test = &perm[lo..hi];
            let train: Vec<usize> = perm[..lo].iter().chain(&perm[hi..]).copied().collect();
            let ty: Vec<f64> = train.iter().map(|&t| self.y[t]).collect();
            let (has_pos, has_neg) = (ty.contains(&1.0), ty.contains(&-1.0));
            if !(has_pos && has_neg) {
                // libsvm's rule for a one-class fold: the constant decision of that class.
                let v = if has_pos { 1.0 } else { -1.0 };
                test.iter().for_each(|&t| out[t] = v);
                continue;
            }
            let idx: Vec<usize> = train.iter().map(|&t| self.idx[t]).collect();
            let tu: Vec<f64> = train.iter().map(|&t| self.upper[t]).collect();
            let sub = Binary {
                x: self.x,
                source: self.source,
                idx: &idx,
                y: &ty,
                upper: &tu,
            };
            let (decision, rho, _) = sub.fit(params, seed ^ f as u64)?;
            for &t in test {
                out[t] = sub.decision_at(params, &decision, rho, self.idx[t]);
            }
        }
        Ok(out)
    }
}

/// The distance matrix of `x` when the kernel has one and it fits in the cache budget.
pub(crate) fn distances(params: &SvmParams, x: &Vectors) -> Option<DistanceMatrix> {
    match params.solver {
        Solver::Smo => DistanceMatrix::new(params.smo.kernel, x, params.smo.cache_mb),
        Solver::LinearDualCd { .. } => None,
    }
}

impl SvmParams {
    /// Checks the settings against a number of classes.
    pub fn check(&self, classes: usize) -> Result<()> {
        self.smo.check()?;
        if !self.class_weights.is_empty() && self.class_weights.len() != classes {
            return Err(Error::param(
                "class-weights",
                format!("{} weights for {classes} classes", self.class_weights.len()),
            ));
        }
        if self
            .class_weights
            .iter()
            .any(|&w| !(w > 0.0 && w.is_finite()))
        {
            return Err(Error::param("class-weights", "weights must be positive"));
        }
        if let Solver::LinearDualCd { eps, max_epochs } = self.solver {
            if self.smo.kernel != Kernel::Linear {
                return Err(Error::param(
                    "solver",
                    "the coordinate-descent path is for the linear kernel only",
                ));
            }
            if eps.is_nan() || eps <= 0.0 || max_epochs == 0 {
                return Err(Error::param(
                    "solver",
                    "tolerance and epochs must be positive",
                ));
            }
        }
        Ok(())
    }

    fn weight(&self, class: usize) -> f64 {
        self.class_weights.get(class).copied().unwrap_or(1.0)
    }
}

impl Svm {
    /// Trains on `x` with class indices `labels` (every class needs at least one vector).
    pub fn fit(
        params: &SvmParams,
        classes: &ClassSet,
        x: &Vectors,
        labels: &[usize],
    ) -> Result<Svm> {
        if x.len() != labels.len() {
            return Err(Error::InvalidData(format!(
                "{} vectors for {} labels",
                x.len(),
                labels.len()
            )));
        }
        let dm = distances(params, x);
        let source = match &dm {
            Some(d) => Source::Distances(d, x),
            None => Source::Vectors(x),
        };
        let rows: Vec<usize> = (0..x.len()).collect();
        Ok(Svm::fit_rows(params, classes, x, &source, &rows, labels)?.0)
    }

    /// Trains on the rows `rows` of `x` (labels indexed like `x`), with kernel values from
    /// `source`; also returns the support vectors' indices in `x`.
    pub(crate) fn fit_rows(
        params: &SvmParams,
        classes: &ClassSet,
        x: &Vectors,
        source: &Source,
        rows: &[usize],
        labels: &[usize],
    ) -> Result<(Svm, Vec<usize>)> {
        let k = classes.len();
        params.check(k)?;
        params.smo.kernel.check_input(x)?;
        let mut members: Vec<Vec<usize>> = vec![Vec::new(); k];
        for &i in rows {
            let l = labels[i];
            if l >= k {
                return Err(Error::InvalidData(format!("label {l} outside {k} classes")));
            }
            members[l].push(i);
        }
        if let Some(c) = members.iter().position(|m| m.is_empty()) {
            return Err(Error::InvalidData(format!(
                "class `{}` has no training examples",
                classes.name(c)
            )));
        }
        let pairs: Vec<(usize, usize)> = (0..k)
            .flat_map(|a| (a + 1..k).map(move |b| (a, b)))
            .collect();
        let trained: Vec<(Machine, Vec<usize>)> = pairs
            .par_iter()
            .enumerate()
            .map(|(p, &(a, b))| -> Result<(Machine, Vec<usize>)> {
                let idx: Vec<usize> = members[a].iter().chain(&members[b]).copied().collect();
                let y: Vec<f64> = idx
                    .iter()
                    .map(|&i| if labels[i] == a { 1.0 } else { -1.0 })
                    .collect();
                let upper: Vec<f64> = idx
                    .iter()
                    .map(|&i| params.smo.c * params.weight(labels[i]))
                    .collect();
                let problem = Binary {
                    x,
                    source,
                    idx: &idx,
                    y: &y,
                    upper: &upper,
                };
                let seed = SplitMix64::derive(params.seed, p as u64).next_u64();
                let (decision, rho, iterations) = problem.fit(params, seed)?;
                let sigmoid = if params.probability {
                    let f = problem.held_out_decisions(params, seed)?;
                    let pos: Vec<bool> = y.iter().map(|&v| v > 0.0).collect();
                    Some(Sigmoid::fit(&f, &pos))
                } else {
                    None
                };
                // Map local support vectors to training indices.
                let global = match &decision {
                    Decision::Kernel { sv, .. } => sv.iter().map(|&s| idx[s as usize]).collect(),
                    Decision::Linear { .. } => Vec::new(),
                };
                Ok((
                    Machine {
                        a,
                        b,
                        decision,
                        rho,
                        sigmoid,
                        iterations,
                    },
                    global,
                ))
            })
            .collect::<Result<_>>()?;
        // One shared, sorted set of support vectors.
        let n = x.len();
        let mut used = vec![false; n];
        trained
            .iter()
            .flat_map(|(_, g)| g)
            .for_each(|&i| used[i] = true);
        let shared: Vec<usize> = (0..n).filter(|&i| used[i]).collect();
        let mut position = vec![u32::MAX; n];
        shared
            .iter()
            .enumerate()
            .for_each(|(p, &i)| position[i] = p as u32);
        // A linear kernel's machine is w · x - rho with w = Σ coef_s sv_s: one dot product
        // per machine at prediction instead of one per support vector (dense weights, so only
        // for dimensions that fit); the support vectors themselves are then not stored.
        let collapse = params.smo.kernel == Kernel::Linear && x.dim() <= MAX_COLLAPSED_DIM;
        let sv = x.select(if collapse { &[] } else { &shared });
        let machines = trained
            .into_iter()
            .map(|(mut m, global)| {
                let mut weights = None;
                if let Decision::Kernel { sv: local, coef } = &mut m.decision {
                    if collapse {
                        let mut w = vec![0f64; sv.dim()];
                        for (&i, &c) in global.iter().zip(coef.iter()) {
                            linear::axpy(&mut w, c, x.row(i));
                        }
                        weights = Some(w);
                    } else {
                        *local = global.iter().map(|&i| position[i]).collect();
                    }
                }
                if let Some(w) = weights {
                    m.decision = Decision::Linear { w };
                }
                m
            })
            .collect();
        Ok((
            Svm {
                classes: k,
                kernel: params.smo.kernel,
                sv,
                machines,
                support_count: shared.len(),
            },
            shared,
        ))
    }

    /// A model from its parts (e.g. read from an older model file): `sv` holds the support
    /// vectors the machines' `Decision::Kernel` indices point into. When every machine is
    /// `Decision::Linear`, the vectors are counted and not kept. Checked as [`Svm::validate`].
    pub fn from_parts(
        classes: usize,
        kernel: Kernel,
        sv: Vectors,
        machines: Vec<Machine>,
    ) -> Result<Svm> {
        let support_count = sv.len();
        let collapsed = machines
            .iter()
            .all(|m| matches!(m.decision, Decision::Linear { .. }));
        let sv = if collapsed { sv.select(&[]) } else { sv };
        let svm = Svm {
            classes,
            kernel,
            sv,
            machines,
            support_count,
        };
        svm.validate()?;
        Ok(svm)
    }

    /// The stored support vectors (none for a model whose machines are all weights).
    pub fn stored_support_vectors(&self) -> &Vectors {
        &self.sv
    }

    /// The number of classes.
    pub fn classes(&self) -> usize {
        self.classes
    }

    /// The kernel.
    pub fn kernel(&self) -> Kernel {
        self.kernel
    }

    /// The pairwise machines, in libsvm's order.
    pub fn machines(&self) -> &[Machine] {
        &self.machines
    }

    /// The number of distinct support vectors training found (also for a linear model,
    /// which stores weights instead of them).
    pub fn support_vectors(&self) -> usize {
        self.support_count
    }

    /// The input dimension.
    pub fn dim(&self) -> usize {
        match self.machines.first().map(|m| &m.decision) {
            Some(Decision::Linear { w }) => w.len(),
            _ => self.sv.dim(),
        }
    }

    /// True when every machine has a sigmoid.
    pub fn has_probabilities(&self) -> bool {
        self.machines.iter().all(|m| m.sigmoid.is_some())
    }

    /// The decision value of every pairwise machine, in libsvm's order. The kernel is
    /// evaluated once per support vector, whatever the number of machines.
    pub fn decision_values(&self, x: VectorRef) -> Vec<f64> {
        let needs_kernel = self
            .machines
            .iter()
            .any(|m| matches!(m.decision, Decision::Kernel { .. }));
        let kv: Vec<f64> = if needs_kernel {
            (0..self.sv.len())
                .map(|s| self.kernel.eval(self.sv.row(s), x))
                .collect()
        } else {
            Vec::new()
        };
        self.decision_values_from(&kv, x)
    }

    /// Decision values given K(sv_s, x) for every support vector (`kv`) and x itself (for the
    /// linear machines).
    pub(crate) fn decision_values_from(&self, kv: &[f64], x: VectorRef) -> Vec<f64> {
        self.machines
            .iter()
            .map(|m| match &m.decision {
                Decision::Kernel { sv, coef } => {
                    sv.iter()
                        .zip(coef)
                        .map(|(&s, &c)| c * kv[s as usize])
                        .sum::<f64>()
                        - m.rho
                }
                Decision::Linear { w } => linear::linear_decision(w, -m.rho, x),
            })
            .collect()
    }

    /// The vote winner from decision values (the lowest index on ties, as libsvm).
    pub fn winner(&self, decision_values: &[f64]) -> usize {
        let v = self.votes(decision_values);
        let mut best = 0;
        for (c, &n) in v.iter().enumerate() {
            if n > v[best] {
                best = c;
            }
        }
        best
    }

    /// Votes of each class (one per pairwise machine won) from decision values.
    pub fn votes(&self, decision_values: &[f64]) -> Vec<usize> {
        let mut v = vec![0usize; self.classes];
        for (m, &f) in self.machines.iter().zip(decision_values) {
            if f > 0.0 {
                v[m.a] += 1;
            } else {
                v[m.b] += 1;
            }
        }
        v
    }

    /// The class with the most votes (the lowest index on ties, as libsvm).
    pub fn predict(&self, x: VectorRef) -> usize {
        self.winner(&self.decision_values(x))
    }

    /// Class probabilities (Platt sigmoids, then pairwise coupling), summing to 1. Errors when
    /// the model was trained without probabilities.
    pub fn probabilities(&self, x: VectorRef) -> Result<Vec<f64>> {
        if !self.has_probabilities() {
            return Err(Error::InvalidData(
                "this SVM was trained without probability outputs".into(),
            ));
        }
        let f = self.decision_values(x);
        let k = self.classes;
        let mut r = vec![vec![0.0; k]; k];
        for (m, &v) in self.machines.iter().zip(&f) {
            let p = m
                .sigmoid
                .map(|s| s.probability(v))
                .unwrap_or(0.5)
                .clamp(1e-7, 1.0 - 1e-7);
            r[m.a][m.b] = p;
            r[m.b][m.a] = 1.0 - p;
        }
        Ok(probability::couple(&r))
    }

    /// Checks the model's internal consistency (after loading a file).
    pub fn validate(&self) -> Result<()> {
        let k = self.classes;
        if k < 2 || self.machines.len() != k * (k - 1) / 2 {
            return Err(Error::InvalidData(
                "an SVM needs one machine per pair of classes".into(),
            ));
        }
        let dim = self.dim();
        for m in &self.machines {
            let ok = m.a < m.b
                && m.b < k
                && match &m.decision {
                    Decision::Kernel { sv, coef } => {
                        sv.len() == coef.len() && sv.iter().all(|&s| (s as usize) < self.sv.len())
                    }
                    Decision::Linear { w } => w.len() == dim,
                };
            if !ok {
                return Err(Error::InvalidData("an SVM machine is malformed".into()));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_linear_kernel_model_is_collapsed_to_weights_with_the_same_decisions() {
        let (classes, x, l) = three_classes();
        let fit = |kernel| {
            let params = SvmParams {
                smo: SmoParams {
                    kernel,
                    c: 10.0,
                    ..SmoParams::default()
                },
                probability: false,
                ..SvmParams::default()
            };
            Svm::fit(&params, &classes, &x, &l).unwrap()
        };
        let linear = fit(Kernel::Linear);
        // The same kernel as a one-part sum is not collapsed: it keeps its support vectors.
        let mut parts = [None; kernel::MAX_SUM_PARTS];
        parts[0] = Some(SumPart::new(PartKernel::Linear, 1.0, 1.0, 0, 3));
        let sum = fit(Kernel::Sum { parts, gamma: 1.0 });
        assert!(linear
            .machines()
            .iter()
            .all(|m| matches!(m.decision, Decision::Linear { .. })));
        assert!(sum
            .machines()
            .iter()
            .all(|m| matches!(m.decision, Decision::Kernel { .. })));
        assert_eq!(linear.support_vectors(), sum.support_vectors());
        assert!(linear.support_vectors() > 0);
        // The weights replace the vectors: none are stored.
        assert_eq!(linear.stored_support_vectors().len(), 0);
        assert_eq!(sum.stored_support_vectors().len(), sum.support_vectors());
        linear.validate().unwrap();
        // Rebuilt from parts that still carry the vectors (as format-2 model files did), a
        // linear model counts them and drops them: the same model.
        let rebuilt = Svm::from_parts(
            linear.classes(),
            linear.kernel(),
            sum.stored_support_vectors().clone(),
            linear.machines().to_vec(),
        )
        .unwrap();
        assert_eq!(rebuilt, linear);
        // A kernel machine pointing past the vectors is refused.
        assert!(Svm::from_parts(
            sum.classes(),
            sum.kernel(),
            sum.stored_support_vectors().select(&[0]),
            sum.machines().to_vec(),
        )
        .is_err());
        for i in 0..x.len() {
            let (a, b) = (
                linear.decision_values(x.row(i)),
                sum.decision_values(x.row(i)),
            );
            // The two kernels round differently (f32 sums in the one-part sum): equal to
            // about 1e-7.
            for (a, b) in a.iter().zip(&b) {
                assert!((a - b).abs() < 1e-5, "{a} vs {b}");
            }
        }
    }

    fn three_classes() -> (ClassSet, Vectors, Vec<usize>) {
        let classes = ClassSet::new(vec!["a".into(), "b".into(), "c".into()]).unwrap();
        let centres = [[0.8f32, 0.1, 0.1], [0.1, 0.8, 0.1], [0.1, 0.1, 0.8]];
        let mut g = SplitMix64::new(4);
        let (mut x, mut l) = (Vec::new(), Vec::new());
        for i in 0..90 {
            let c = i % 3;
            x.extend(
                centres[c]
                    .iter()
                    .map(|&v| (v + (g.next_f64() as f32 - 0.5) * 0.3).max(0.0)),
            );
            l.push(c);
        }
        (classes, Vectors::dense(3, x).unwrap(), l)
    }

    #[test]
    fn one_vs_one_separates_three_classes_and_breaks_ties_low() {
        let (classes, x, l) = three_classes();
        let svm = Svm::fit(&SvmParams::default(), &classes, &x, &l).unwrap();
        svm.validate().unwrap();
        assert_eq!(svm.machines().len(), 3);
        let correct = (0..90).filter(|&i| svm.predict(x.row(i)) == l[i]).count();
        assert!(correct >= 88, "{correct}");
        for c in 0..3 {
            let mut centre = [0.1f32; 3];
            centre[c] = 0.8;
            let d = VectorRef::Dense(&centre);
            assert_eq!(svm.predict(d), c);
            let p = svm.probabilities(d).unwrap();
            assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-9);
            assert!(p[c] > 0.6, "{p:?}");
        }
        // A 1-1-1 tie goes to the lowest class.
        let f = svm.decision_values(VectorRef::Dense(&[1.0 / 3.0; 3]));
        let v = svm.votes(&f);
        let best = svm.predict(VectorRef::Dense(&[1.0 / 3.0; 3]));
        assert!(v[..best].iter().all(|&n| n < v[best]));
        let two = x.select(&[0, 1]);
        assert!(Svm::fit(&SvmParams::default(), &classes, &two, &[0, 1]).is_err());
    }

    #[test]
    fn probabilities_sum_to_one_everywhere() {
        let (classes, x, l) = three_classes();
        let svm = Svm::fit(&SvmParams::default(), &classes, &x, &l).unwrap();
        let mut g = SplitMix64::new(11);
        for _ in 0..50 {
            let v: Vec<f32> = (0..3).map(|_| g.next_f64() as f32).collect();
            let p = svm.probabilities(VectorRef::Dense(&v)).unwrap();
            assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-9);
            assert!(p.iter().all(|&q| (0.0..=1.0).contains(&q)));
        }
        let no = SvmParams {
            probability: false,
            ..SvmParams::default()
        };
        let svm = Svm::fit(&no, &classes, &x, &l).unwrap();
        assert!(svm.probabilities(x.row(0)).is_err());
    }

    #[test]
    fn class_weights_move_the_boundary_towards_the_light_class() {
        let classes = ClassSet::new(vec!["a".into(), "b".into()]).unwrap();
        // Overlapping 1-D classes: the heavier class claims more of the overlap.
        let mut g = SplitMix64::new(8);
        let (mut x, mut l) = (Vec::new(), Vec::new());
        for i in 0..200 {
            let c = i % 2;
            x.push(c as f32 + (g.next_f64() as f32 - 0.5) * 2.0);
            x.push(1.0);
            l.push(c);
        }
        let x = Vectors::dense(2, x).unwrap();
        let count_a = |w: Vec<f64>| {
            let p = SvmParams {
                smo: SmoParams {
                    kernel: Kernel::Rbf { gamma: 1.0 },
                    c: 1.0,
                    ..SmoParams::default()
                },
                class_weights: w,
                probability: false,
                ..SvmParams::default()
            };
            let svm = Svm::fit(&p, &classes, &x, &l).unwrap();
            (0..200).filter(|&i| svm.predict(x.row(i)) == 0).count()
        };
        assert!(count_a(vec![5.0, 1.0]) > count_a(vec![1.0, 1.0]));
        assert!(count_a(vec![1.0, 5.0]) < count_a(vec![1.0, 1.0]));
        let bad = SvmParams {
            class_weights: vec![1.0],
            ..SvmParams::default()
        };
        assert!(Svm::fit(&bad, &classes, &x, &l).is_err());
    }

    #[test]
    fn the_linear_path_agrees_with_the_linear_kernel() {
        let (classes, x, l) = three_classes();
        let kernel = SvmParams {
            smo: SmoParams {
                kernel: Kernel::Linear,
                c: 10.0,
                ..SmoParams::default()
            },
            probability: false,
            ..SvmParams::default()
        };
        let cd = SvmParams {
            solver: Solver::LinearDualCd {
                eps: 1e-3,
                max_epochs: 10_000,
            },
            ..kernel.clone()
        };
        let a = Svm::fit(&kernel, &classes, &x, &l).unwrap();
        let b = Svm::fit(&cd, &classes, &x, &l).unwrap();
        b.validate().unwrap();
        assert_eq!(b.support_vectors(), 0);
        let agree = (0..90)
            .filter(|&i| a.predict(x.row(i)) == b.predict(x.row(i)))
            .count();
        assert!(agree >= 87, "{agree}");
        let rbf_cd = SvmParams {
            smo: SmoParams {
                kernel: Kernel::Rbf { gamma: 1.0 },
                ..SmoParams::default()
            },
            ..cd
        };
        assert!(Svm::fit(&rbf_cd, &classes, &x, &l).is_err());
    }

    #[test]
    fn histogram_kernels_refuse_negative_features_and_training_is_thread_independent() {
        let (classes, x, l) = three_classes();
        let Vectors::Dense { dim, mut values } = x.clone() else {
            unreachable!()
        };
        values[0] = -1.0;
        let neg = Vectors::dense(dim, values).unwrap();
        assert!(Svm::fit(&SvmParams::default(), &classes, &neg, &l).is_err());
        let fit = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| Svm::fit(&SvmParams::default(), &classes, &x, &l).unwrap())
        };
        assert_eq!(fit(1), fit(3));
    }
}
