//! Support vector machines, written for placekit (Pronobis et al., IROS 2006, use a χ²-kernel
//! SVM with C = 100; libsvm has no χ² kernel but its precomputed mode, and a dense n x n kernel
//! matrix does not scale).
//!
//! - [`vectors`]: dense or sparse training vectors;
//! - [`kernel`]: linear, RBF, χ² (`exp(-γ Σ (x-y)² / (x+y))`) and histogram intersection;
//! - [`smo`]: the C-SVC dual by SMO with Fan-Chen-Lin working sets, shrinking and a bounded
//!   kernel-row cache, as libsvm does;
//! - [`sparse_index`]: exact kernels of a sparse vector against many (support vectors, the
//!   rows of a training kernel matrix) through an inverted index of their occupied cells;
//! - [`kernel_map`]: explicit feature maps of the additive χ² and intersection kernels
//!   (Vedaldi & Zisserman 2012), for linear machines that approximate them;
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
mod dense_block;
mod dense_columns;
pub mod gram;
pub mod kernel;
pub mod kernel_map;
pub mod linear;
pub mod probability;
pub mod smo;
pub mod sparse_index;
mod support_values;
pub mod vectors;

use placekit_core::{ClassSet, Error, Result, SplitMix64};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

pub use gram::DistanceMatrix;
use gram::{KernelMatrix, Source, SubsetGram};
pub use kernel::{Kernel, PartKernel, SumPart};
pub use probability::Sigmoid;
pub use smo::SmoParams;
use support_values::SupportIndex;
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
    /// The inverted index of sparse support vectors, built on first prediction (not saved).
    #[serde(skip)]
    index: SupportIndex,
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

/// Errors unless there is one label per vector.
pub(crate) fn check_labels(x: &Vectors, labels: &[usize]) -> Result<()> {
    if x.len() != labels.len() {
        return Err(Error::InvalidData(format!(
            "{} vectors for {} labels",
            x.len(),
            labels.len()
        )));
    }
    Ok(())
}

/// For a [`Kernel::Map`]: the same settings with the linear kernel, and `x` mapped (what its
/// machine trains on); `None` for the other kernels.
pub(crate) fn on_mapped_vectors(
    params: &SvmParams,
    x: &Vectors,
) -> Result<Option<(SvmParams, Vectors)>> {
    let Some(map) = params.smo.kernel.feature_map() else {
        return Ok(None);
    };
    params.smo.kernel.check()?;
    let mut linear = params.clone();
    linear.smo.kernel = Kernel::Linear;
    Ok(Some((linear, map.map_vectors(x)?)))
}

/// The distance matrix of `x` for the kernel of `params` when it fits in the cache budget
/// (kernel-solver models only): what [`Svm::fit_prepared`] and
/// [`cross_validation::grid_search_prepared`] read.
pub fn distances(params: &SvmParams, x: &Vectors) -> Option<DistanceMatrix> {
    match (params.solver, params.smo.kernel) {
        // A map's linear machine trains on the mapped vectors, not on `x`.
        (_, Kernel::Map(_)) | (Solver::LinearDualCd { .. }, _) => None,
        (Solver::Smo, kernel) => DistanceMatrix::new(kernel, x, params.smo.cache_mb),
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
        // Before the distance matrix: a mismatch fails at once.
        check_labels(x, labels)?;
        let dm = distances(params, x);
        Svm::fit_prepared(params, classes, x, labels, dm.as_ref())
    }

    /// [`Svm::fit`] with the training set's distance matrix already computed (by
    /// [`distances`], for the same kernel at any γ: a grid search and the final fit share
    /// it); its kernel values are computed once when they fit in the cache budget.
    pub fn fit_prepared(
        params: &SvmParams,
        classes: &ClassSet,
        x: &Vectors,
        labels: &[usize],
        distances: Option<&DistanceMatrix>,
    ) -> Result<Svm> {
        check_labels(x, labels)?;
        if let Some((linear, mapped)) = on_mapped_vectors(params, x)? {
            // A linear machine on the mapped vectors, which then remembers the map.
            let mut svm = Svm::fit_prepared(&linear, classes, &mapped, labels, None)?;
            svm.kernel = params.smo.kernel;
            return Ok(svm);
        }
        let km =
            distances.and_then(|d| KernelMatrix::new(d, params.smo.kernel, x, params.smo.cache_mb));
        let source = Source::best(km.as_ref(), distances, x);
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
                index: SupportIndex::default(),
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
        sv.validate()?;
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
            index: SupportIndex::default(),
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

    /// Builds what prediction derives from the model (the inverted index of sparse support
    /// vectors) now, rather than at the first prediction: a robot loads its model before the
    /// first frame arrives. Predictions are the same either way.
    pub fn prepare(&self) {
        self.index.prepare(self.kernel.on_mapped(), &self.sv);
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
        let stored = match self.machines.first().map(|m| &m.decision) {
            Some(Decision::Linear { w }) => w.len(),
            _ => self.sv.dim(),
        };
        match self.kernel.feature_map() {
            Some(m) => stored / m.values_per_coordinate(),
            None => stored,
        }
    }

    /// True when every machine has a sigmoid.
    pub fn has_probabilities(&self) -> bool {
        self.machines.iter().all(|m| m.sigmoid.is_some())
    }

    /// The decision value of every pairwise machine, in libsvm's order. The kernel is
    /// evaluated once per support vector, whatever the number of machines: through an inverted
    /// index of sparse support vectors, or blocked over dense ones (the values are those of
    /// [`Svm::decision_values_pairwise`], to rounding in the order of a sum).
    pub fn decision_values(&self, x: VectorRef) -> Vec<f64> {
        self.decision_values_batch(&[x]).pop().unwrap_or_default()
    }

    /// [`Svm::decision_values`] of several frames: dense support vectors are then read once per
    /// tile of frames instead of once per frame.
    pub fn decision_values_batch(&self, xs: &[VectorRef]) -> Vec<Vec<f64>> {
        let needs_kernel = self
            .machines
            .iter()
            .any(|m| matches!(m.decision, Decision::Kernel { .. }));
        let n = self.sv.len();
        let mapped = self.map_frames(xs);
        let xs: Vec<VectorRef> = match &mapped {
            Some(m) => m.iter().map(|v| v.as_ref()).collect(),
            None => xs.to_vec(),
        };
        let kv = if needs_kernel {
            support_values::kernel_values(self.kernel.on_mapped(), &self.sv, &self.index, &xs)
        } else {
            Vec::new()
        };
        xs.iter()
            .enumerate()
            .map(|(f, &x)| {
                let k = if needs_kernel {
                    &kv[f * n..(f + 1) * n]
                } else {
                    &[][..]
                };
                self.decision_values_from(k, x)
            })
            .collect()
    }

    /// The frames through the kernel's feature map, when it has one (a frame the map refuses,
    /// with negative values, maps to zeros: the pipeline checks its features beforehand).
    fn map_frames(&self, xs: &[VectorRef]) -> Option<Vec<kernel_map::MappedVector>> {
        let map = self.kernel.feature_map()?;
        Some(
            xs.iter()
                .map(|&x| {
                    map.map_vector(x).unwrap_or_else(|_| match x {
                        VectorRef::Dense(v) => {
                            kernel_map::MappedVector::Dense(vec![
                                0.0;
                                v.len()
                                    * map.values_per_coordinate()
                            ])
                        }
                        VectorRef::Sparse { .. } => {
                            kernel_map::MappedVector::Sparse(Vec::new(), Vec::new())
                        }
                    })
                })
                .collect(),
        )
    }

    /// The decision values with the kernel evaluated pair by pair (one merge of two vectors
    /// per support vector): the reference the fast paths are tested against.
    pub fn decision_values_pairwise(&self, x: VectorRef) -> Vec<f64> {
        let needs_kernel = self
            .machines
            .iter()
            .any(|m| matches!(m.decision, Decision::Kernel { .. }));
        let mapped = self.map_frames(&[x]);
        let x = mapped.as_ref().map_or(x, |m| m[0].as_ref());
        let kernel = self.kernel.on_mapped();
        let kv: Vec<f64> = if needs_kernel {
            (0..self.sv.len())
                .map(|s| kernel.eval(self.sv.row(s), x))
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
        self.probabilities_from(&self.decision_values(x))
    }

    /// [`Svm::probabilities`] of several frames (their kernels computed as one batch).
    pub fn probabilities_batch(&self, xs: &[VectorRef]) -> Result<Vec<Vec<f64>>> {
        self.decision_values_batch(xs)
            .iter()
            .map(|f| self.probabilities_from(f))
            .collect()
    }

    /// Class probabilities from decision values.
    pub fn probabilities_from(&self, f: &[f64]) -> Result<Vec<f64>> {
        if !self.has_probabilities() {
            return Err(Error::InvalidData(
                "this SVM was trained without probability outputs".into(),
            ));
        }
        let k = self.classes;
        let mut r = vec![vec![0.0; k]; k];
        for (m, &v) in self.machines.iter().zip(f) {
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
        self.sv.validate()?;
        let k = self.classes;
        // A stored class count is untrusted: k (k - 1) / 2 must not overflow.
        let pairs = k.checked_mul(k.saturating_sub(1)).map(|p| p / 2);
        if k < 2 || pairs != Some(self.machines.len()) {
            return Err(Error::InvalidData(
                "an SVM needs one machine per pair of classes".into(),
            ));
        }
        self.kernel.check()?;
        let per = self
            .kernel
            .feature_map()
            .map_or(1, |m| m.values_per_coordinate());
        let dim = self.dim().saturating_mul(per);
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
            let finite = m.rho.is_finite()
                && m.sigmoid.is_none_or(|s| s.is_finite())
                && match &m.decision {
                    Decision::Kernel { coef, .. } => coef.iter().all(|c| c.is_finite()),
                    Decision::Linear { w } => w.iter().all(|c| c.is_finite()),
                };
            if !finite {
                return Err(Error::InvalidData(format!(
                    "SVM machine {} vs {}: a NaN or infinite coefficient, bias or sigmoid",
                    m.a, m.b
                )));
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

    /// Histograms of 40 cells, a few occupied, class-dependent, as sparse and dense rows.
    fn sparse_histograms() -> (ClassSet, Vectors, Vectors, Vec<usize>) {
        let classes = ClassSet::new(vec!["a".into(), "b".into(), "c".into()]).unwrap();
        let mut g = SplitMix64::new(12);
        let (mut rows, mut dense, mut l) = (Vec::new(), Vec::new(), Vec::new());
        for i in 0..120 {
            let c = i % 3;
            let mut row: Vec<(u32, f32)> = Vec::new();
            for k in 0..40u32 {
                let p = if k % 3 == c as u32 || k < 3 { 0.7 } else { 0.1 };
                if g.next_f64() < p {
                    row.push((k, g.next_f64() as f32 + 0.05));
                }
            }
            let mut d = vec![0f32; 40];
            row.iter().for_each(|&(k, v)| d[k as usize] = v);
            dense.extend(d);
            rows.push(row);
            l.push(c);
        }
        let sparse = Vectors::sparse(40, rows.iter().map(|r| r.as_slice())).unwrap();
        (classes, sparse, Vectors::dense(40, dense).unwrap(), l)
    }

    #[test]
    fn fast_paths_batches_and_shared_distances_give_the_pairwise_decisions() {
        let (classes, sparse, dense, l) = sparse_histograms();
        for kernel in [
            Kernel::ChiSquare { gamma: 0.8 },
            Kernel::Intersection,
            Kernel::Rbf { gamma: 0.5 },
        ] {
            let params = SvmParams {
                smo: SmoParams {
                    kernel,
                    c: 10.0,
                    ..SmoParams::default()
                },
                ..SvmParams::default()
            };
            for x in [&sparse, &dense] {
                let svm = Svm::fit(&params, &classes, x, &l).unwrap();
                assert!(svm.support_vectors() > 10);
                // One distance matrix for the grid and the fit: the same model.
                let d = distances(&params, x);
                assert!(d.is_some());
                let shared = Svm::fit_prepared(&params, &classes, x, &l, d.as_ref()).unwrap();
                assert_eq!(shared, svm);
                let rows: Vec<VectorRef> = (0..x.len()).map(|i| x.row(i)).collect();
                let batch = svm.decision_values_batch(&rows);
                for (i, row) in rows.iter().enumerate() {
                    let want = svm.decision_values_pairwise(*row);
                    let one = svm.decision_values(*row);
                    for ((a, b), w) in one.iter().zip(&batch[i]).zip(&want) {
                        assert!((a - w).abs() <= 1e-12 * (1.0 + w.abs()), "{kernel:?}");
                        assert_eq!(a.to_bits(), b.to_bits(), "batch and frame differ");
                    }
                }
                // Probabilities of a batch are those of the frames.
                let p = svm.probabilities_batch(&rows[..7]).unwrap();
                assert_eq!(p[3], svm.probabilities(rows[3]).unwrap());
                // A sparse frame against dense support vectors (pairwise, `f64` sums) agrees
                // with the dense frame (eight `f32` lanes) to `f32` rounding.
                if let Vectors::Dense { .. } = x {
                    let v = svm.decision_values(sparse.row(5));
                    let w = svm.decision_values(dense.row(5));
                    for (a, b) in v.iter().zip(&w) {
                        assert!((a - b).abs() < 1e-5 * (1.0 + b.abs()), "{a} {b}");
                    }
                }
            }
        }
    }

    #[test]
    fn a_kernel_map_model_is_a_linear_machine_on_mapped_vectors() {
        use kernel_map::{KernelMap, MappedKernel};
        let (classes, sparse, dense, l) = sparse_histograms();
        let map = KernelMap::new(MappedKernel::ChiSquare, 2);
        let params = |kernel| SvmParams {
            smo: SmoParams {
                kernel,
                c: 10.0,
                ..SmoParams::default()
            },
            solver: Solver::LinearDualCd {
                eps: 0.01,
                max_epochs: 2000,
            },
            probability: false,
            ..SvmParams::default()
        };
        let svm = Svm::fit(&params(Kernel::Map(map)), &classes, &dense, &l).unwrap();
        assert_eq!(svm.kernel(), Kernel::Map(map));
        assert_eq!(svm.dim(), 40);
        svm.validate().unwrap();
        // Every number of a machine is checked (issue 29, class 4).
        let mut nan_rho = svm.clone();
        nan_rho.machines[0].rho = f64::NAN;
        let mut nan_w = svm.clone();
        if let Decision::Linear { w } = &mut nan_w.machines[1].decision {
            w[3] = f64::NAN;
        }
        let mut nan_sigmoid = svm.clone();
        nan_sigmoid.machines[2].sigmoid = Some(Sigmoid {
            a: f64::NAN,
            b: 0.0,
        });
        for bad in [nan_rho, nan_w, nan_sigmoid] {
            let e = bad.validate().unwrap_err().to_string();
            assert!(e.contains("NaN or infinite"), "{e}");
        }
        assert!(svm
            .machines()
            .iter()
            .all(|m| matches!(m.decision, Decision::Linear { .. })));
        // The same machine as a linear SVM on vectors mapped by hand.
        let mapped = map.map_vectors(&dense).unwrap();
        let by_hand = Svm::fit(&params(Kernel::Linear), &classes, &mapped, &l).unwrap();
        for i in 0..dense.len() {
            let a = svm.decision_values(dense.row(i));
            let b = by_hand.decision_values(mapped.row(i));
            assert_eq!(a, b);
            // Sparse frames map to the same (their zeros map to zeros).
            let c = svm.decision_values(sparse.row(i));
            for (x, y) in a.iter().zip(&c) {
                assert!((x - y).abs() < 1e-9 * (1.0 + y.abs()));
            }
        }
        let right = (0..dense.len())
            .filter(|&i| svm.predict(dense.row(i)) == l[i])
            .count();
        assert!(right > 100, "{right} of 120");
        // Its grid search runs on the mapped vectors (C only: the map has no γ).
        let grid = cross_validation::grid_search(
            &params(Kernel::Map(map)),
            &[0.1, 10.0],
            &[1.0],
            &classes,
            &dense,
            &l,
            cross_validation::Folds::shuffled(3),
            1,
        )
        .unwrap();
        assert_eq!(grid.len(), 2);
        assert!(grid[1].accuracy > 0.8, "{grid:?}");
        // Negative features are refused by name.
        let neg = Vectors::dense(40, vec![-0.5; 40 * 3]).unwrap();
        let e = Svm::fit(&params(Kernel::Map(map)), &classes, &neg, &[0, 1, 2]).unwrap_err();
        assert!(e.to_string().contains("non-negative"), "{e}");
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
