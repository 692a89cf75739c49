//! Boosted decision stumps for several classes, as Mozos, Stachniss & Burgard (ICRA 2005,
//! Sec. III-B) classify places from single laser scans.
//!
//! - [`stump`]: decision stumps and their exact weighted-error search;
//! - [`binary`]: discrete AdaBoost (Viola & Jones' balanced start, weighted-error stopping);
//! - [`Boosted`]: K classes from binary classifiers, in one of two ways:
//!   - a **decision list** (Mozos et al.'s "sequential" multi-class classifier): binary
//!     classifier k separates class `c_k` from the classes after it in the list, trained only
//!     on the samples of `c_k..c_K`; a sample takes the first class whose classifier says yes,
//!     else the last. The order is given, or chosen by 4-fold cross-validation (every order
//!     scored on every fold, [`ORDER_FOLDS`]) among all K! orders (Mozos et al.: "the optimal order ... was determined"; on
//!     their data corridor, room, doorway; Uršič et al. 2013 Sec. 6.1.2: corridor, bathroom,
//!     living room), at most [`MAX_ORDER_SEARCH`] classes;
//!   - **one against the rest**: one binary classifier per class, the arg max of the margins.
//!
//! **Probabilities**, so that a boosted classifier can feed the Bayesian filter and the
//! windowed integration like any other frame classifier: each binary classifier's margin goes
//! through a logistic `P(yes | f) = 1 / (1 + exp(A f + B))` fitted by Platt's method (the
//! SVM's [`Sigmoid`]) on margins of a `calibration_folds`-fold cross-validation (default 3;
//! 0 fits on the training margins, which boosting drives to the extremes). A decision list
//! chains them, `P(c_k) = p_k prod_{j<k} (1 - p_j)` and `P(c_K) = prod_{j<K} (1 - p_j)`;
//! one-against-the-rest normalises the `p_k` to sum to one.
//!
//! **Rounds** `T`: by default 100; `rounds_search` picks T among candidates by stratified
//! k-fold cross-validation of the whole multi-class classifier (one training per fold with the
//! largest candidate serves every smaller one, as boosting's rounds are a prefix).
//!
//! Training is deterministic: every binary problem is a pure function of its samples, and
//! the order, folds and calibration are seeded.

pub mod binary;
pub mod stump;

use std::collections::BTreeMap;

use placekit_core::{ClassSet, Error, Result, SplitMix64};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::svm::cross_validation::FoldScheme;
use crate::svm::Sigmoid;
pub use binary::BinaryBoost;
pub use stump::Stump;

/// Most classes whose decision-list order is searched (6! = 720 orders).
pub const MAX_ORDER_SEARCH: usize = 6;

/// How binary classifiers combine into K classes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum MultiClass {
    /// Mozos et al.'s decision list; `None`: the order is chosen on validation data.
    DecisionList(Option<Vec<usize>>),
    /// One binary classifier per class, arg max of the margins.
    OneVsRest,
}

/// Picking the number of rounds by cross-validation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RoundsSearch {
    /// Candidate numbers of rounds.
    pub candidates: Vec<usize>,
    /// Folds. By default (Uršič et al. 2013): 4.
    pub folds: usize,
}

/// Training settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self")]
pub struct BoostParams {
    /// Rounds per binary classifier (the most, when searched). By default, 100.
    pub rounds: usize,
    /// Viola & Jones' balanced initial weights. By default, on.
    pub balanced: bool,
    /// How classes combine. By default, the decision list with its order chosen on
    /// validation data.
    pub multiclass: MultiClass,
    /// Choose the rounds by cross-validation among candidates. By default, off.
    pub rounds_search: Option<RoundsSearch>,
    /// Folds of the calibration cross-validation (0: training margins). By default, 3.
    pub calibration_folds: usize,
    /// Seed of the validation split, folds and calibration.
    pub seed: u64,
    /// How samples are dealt into the folds of the calibration, the decision list's
    /// validation split and the rounds search. By default, shuffled (files written before
    /// it existed read so); contiguous blocks for consecutive scans.
    #[serde(default)]
    pub fold_scheme: FoldScheme,
}

placekit_core::postcard_layout!(BoostParams { rounds: usize, balanced: bool, multiclass: MultiClass, rounds_search: Option<RoundsSearch>, calibration_folds: usize, seed: u64 } since { fold_scheme: FoldScheme::Shuffled });

impl Default for BoostParams {
    fn default() -> Self {
        BoostParams {
            rounds: 100,
            balanced: true,
            multiclass: MultiClass::DecisionList(None),
            rounds_search: None,
            calibration_folds: 3,
            seed: 1,
            fold_scheme: FoldScheme::Shuffled,
        }
    }
}

/// The most boosting rounds per binary classifier accepted: a mistyped count would otherwise
/// grow the model by a stump per round for hours.
pub const MAX_ROUNDS: usize = 1_000_000;

impl BoostParams {
    /// Checks the settings for `k` classes.
    pub fn check(&self, k: usize) -> Result<()> {
        self.check_settings()?;
        self.check_order(k)
    }

    /// Checks the settings that do not depend on the number of classes (before training
    /// data is read).
    pub fn check_settings(&self) -> Result<()> {
        if self.rounds == 0 {
            return Err(Error::param("rounds", "at least one round"));
        }
        if self.rounds > MAX_ROUNDS
            || self
                .rounds_search
                .as_ref()
                .is_some_and(|s| s.candidates.iter().any(|&c| c > MAX_ROUNDS))
        {
            return Err(Error::param(
                "rounds",
                format!("at most {MAX_ROUNDS} rounds per binary classifier (Mozos et al. used 100s; each round keeps a stump)"),
            ));
        }
        if let Some(s) = &self.rounds_search {
            if s.candidates.is_empty() || s.candidates.contains(&0) || s.folds < 2 {
                return Err(Error::param(
                    "rounds-grid",
                    "positive candidates and at least 2 folds",
                ));
            }
        }
        if self.calibration_folds == 1 {
            return Err(Error::param(
                "calibration-folds",
                "0 (training margins) or at least 2",
            ));
        }
        Ok(())
    }

    /// Checks a decision-list order against `k` classes.
    fn check_order(&self, k: usize) -> Result<()> {
        if let MultiClass::DecisionList(Some(order)) = &self.multiclass {
            let mut distinct = order.clone();
            distinct.sort_unstable();
            distinct.dedup();
            let valid = (order.len() == k || order.len() + 1 == k)
                && distinct.len() == order.len()
                && order.iter().all(|&c| c < k);
            if !valid {
                return Err(Error::param(
                    "boost-order",
                    format!("the decision list must name the {k} classes once each (or all but the last)"),
                ));
            }
        }
        if let MultiClass::DecisionList(None) = &self.multiclass {
            if k > MAX_ORDER_SEARCH {
                return Err(Error::param(
                    "boost-order",
                    format!("{k} classes: the order is searched for at most {MAX_ORDER_SEARCH}; give it"),
                ));
            }
        }
        Ok(())
    }
}

/// One binary classifier of a multi-class model, with its calibration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stage {
    /// The class it says yes to.
    pub class: usize,
    /// The boosted classifier.
    pub boost: BinaryBoost,
    /// P(yes | margin).
    pub sigmoid: Sigmoid,
}

/// A trained multi-class boosted classifier.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Boosted {
    classes: usize,
    dim: usize,
    /// Decision list: the stages in order, and the class when every stage says no.
    /// One-vs-rest: one stage per class, `fallback` unused.
    stages: Vec<Stage>,
    fallback: usize,
    decision_list: bool,
    /// The rounds used by prediction (at most each stage's trained rounds).
    rounds: usize,
    /// Cross-validated accuracy per candidate number of rounds, when searched.
    pub rounds_grid: Vec<(usize, f64)>,
}

/// All permutations of `0..k` in lexicographic order.
fn permutations(k: usize) -> Vec<Vec<usize>> {
    if k == 0 {
        return vec![Vec::new()];
    }
    let mut out = Vec::new();
    for first in 0..k {
        for mut rest in permutations(k - 1) {
            for r in &mut rest {
                if *r >= first {
                    *r += 1;
                }
            }
            let mut p = vec![first];
            p.extend(rest);
            out.push(p);
        }
    }
    out
}

/// The binary problem "class `c` against the classes in `rest`".
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct Problem {
    class: usize,
    rest: Vec<usize>,
}

impl Boosted {
    /// Trains on `rows` (row-major, `dim` values per sample) with labels in `0..classes.len()`.
    pub fn fit(
        params: &BoostParams,
        classes: &ClassSet,
        rows: &[f32],
        dim: usize,
        labels: &[usize],
    ) -> Result<Boosted> {
        let k = classes.len();
        params.check(k)?;
        if dim == 0 || rows.len() != dim * labels.len() {
            return Err(Error::InvalidData(format!(
                "{} values for {} samples of {dim} features",
                rows.len(),
                labels.len()
            )));
        }
        if let Some(i) = rows.iter().position(|v| !v.is_finite()) {
            return Err(Error::InvalidData(format!(
                "feature {} of sample {} is not finite",
                i % dim,
                i / dim
            )));
        }
        if let Some(&bad) = labels.iter().find(|&&l| l >= k) {
            return Err(Error::InvalidData(format!(
                "label {bad} outside {k} classes"
            )));
        }
        for c in 0..k {
            if !labels.contains(&c) {
                return Err(Error::InvalidData(format!(
                    "class `{}` has no samples",
                    classes.name(c)
                )));
            }
        }
        if k < 2 {
            return Err(Error::InvalidData(
                "boosting needs at least two classes".into(),
            ));
        }
        let all: Vec<usize> = (0..labels.len()).collect();
        let order = match &params.multiclass {
            MultiClass::OneVsRest => None,
            MultiClass::DecisionList(Some(o)) => {
                let mut o = o.clone();
                if o.len() + 1 == k {
                    let last = (0..k).find(|c| !o.contains(c)).unwrap_or(0);
                    o.push(last);
                }
                Some(o)
            }
            MultiClass::DecisionList(None) => Some(choose_order(params, k, rows, dim, labels)?),
        };
        let (rounds, grid) = match &params.rounds_search {
            None => (params.rounds, Vec::new()),
            Some(search) => choose_rounds(params, search, k, order.as_deref(), rows, dim, labels)?,
        };
        let mut model =
            train_structure(params, k, order.as_deref(), rows, dim, labels, &all, rounds)?;
        model.rounds_grid = grid;
        Ok(model)
    }

    /// Number of classes.
    pub fn classes(&self) -> usize {
        self.classes
    }

    /// Feature dimension.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// The stages (binary classifiers) in order.
    pub fn stages(&self) -> &[Stage] {
        &self.stages
    }

    /// The decision list's order (its stages' classes, then the fallback), or `None` for
    /// one-against-the-rest.
    pub fn order(&self) -> Option<Vec<usize>> {
        self.decision_list.then(|| {
            let mut o: Vec<usize> = self.stages.iter().map(|s| s.class).collect();
            o.push(self.fallback);
            o
        })
    }

    /// Rounds used per binary classifier.
    pub fn rounds(&self) -> usize {
        self.rounds
    }

    fn margins(&self, x: &[f32]) -> Vec<f64> {
        self.stages
            .iter()
            .map(|s| s.boost.margin_prefix(x, self.rounds))
            .collect()
    }

    /// The predicted class.
    pub fn predict(&self, x: &[f32]) -> Result<usize> {
        self.check_input(x)?;
        let m = self.margins(x);
        Ok(self.decide(&m))
    }

    fn decide(&self, m: &[f64]) -> usize {
        if self.decision_list {
            self.stages
                .iter()
                .zip(m)
                .find(|(_, &v)| v > 0.0)
                .map_or(self.fallback, |(s, _)| s.class)
        } else {
            let mut best = 0;
            for (i, v) in m.iter().enumerate() {
                if *v > m[best] {
                    best = i;
                }
            }
            self.stages[best].class
        }
    }

    /// Class probabilities (sum 1).
    pub fn probabilities(&self, x: &[f32]) -> Result<Vec<f64>> {
        self.check_input(x)?;
        let p: Vec<f64> = self
            .stages
            .iter()
            .zip(self.margins(x))
            .map(|(s, m)| s.sigmoid.probability(m))
            .collect();
        let mut out = vec![0.0; self.classes];
        if self.decision_list {
            let mut none = 1.0;
            for (s, &pk) in self.stages.iter().zip(&p) {
                out[s.class] = none * pk;
                none *= 1.0 - pk;
            }
            out[self.fallback] = none;
        } else {
            let sum: f64 = p.iter().sum();
            for (s, &pk) in self.stages.iter().zip(&p) {
                out[s.class] = if sum > 0.0 {
                    pk / sum
                } else {
                    1.0 / self.classes as f64
                };
            }
        }
        Ok(out)
    }

    fn check_input(&self, x: &[f32]) -> Result<()> {
        if x.len() != self.dim {
            return Err(Error::InvalidData(format!(
                "{} features; the boosted classifier reads {}",
                x.len(),
                self.dim
            )));
        }
        Ok(())
    }

    /// Checks internal consistency (after loading a file).
    pub fn validate(&self) -> Result<()> {
        let bad = |m: &str| Err(Error::InvalidData(format!("boosted classifier: {m}")));
        if self.classes < 2 || self.dim == 0 {
            return bad("fewer than two classes or no features");
        }
        let expected = if self.decision_list {
            self.classes - 1
        } else {
            self.classes
        };
        if self.stages.len() != expected || self.fallback >= self.classes {
            return bad("stages do not match the classes");
        }
        for s in &self.stages {
            if s.class >= self.classes
                || s.boost.stumps.len() != s.boost.alphas.len()
                || s.boost.dim_needed() > self.dim
                || s.boost.alphas.iter().any(|a| !a.is_finite())
                || s.boost.stumps.iter().any(|t| !t.threshold.is_finite())
                || !s.sigmoid.is_finite()
            {
                return bad("a stage is malformed (or holds a NaN or infinite number)");
            }
        }
        Ok(())
    }
}

/// Trains the binary problems of a structure (decision list order, or one-vs-rest) on
/// `members`, with calibration, for `rounds` rounds.
#[allow(clippy::too_many_arguments)]
fn train_structure(
    params: &BoostParams,
    k: usize,
    order: Option<&[usize]>,
    rows: &[f32],
    dim: usize,
    labels: &[usize],
    members: &[usize],
    rounds: usize,
) -> Result<Boosted> {
    let problems = structure_problems(k, order);
    let stages: Vec<Stage> = problems
        .par_iter()
        .map(|p| train_stage(params, p, rows, dim, labels, members, rounds))
        .collect();
    Ok(Boosted {
        classes: k,
        dim,
        stages,
        fallback: order.map_or(0, |o| o[k - 1]),
        decision_list: order.is_some(),
        rounds,
        rounds_grid: Vec::new(),
    })
}

fn structure_problems(k: usize, order: Option<&[usize]>) -> Vec<Problem> {
    match order {
        Some(o) => (0..k - 1)
            .map(|i| {
                let mut rest = o[i + 1..].to_vec();
                rest.sort_unstable();
                Problem { class: o[i], rest }
            })
            .collect(),
        None => (0..k)
            .map(|c| Problem {
                class: c,
                rest: (0..k).filter(|&r| r != c).collect(),
            })
            .collect(),
    }
}

/// Members of `members` whose label is the problem's class or in its rest.
fn problem_members(p: &Problem, labels: &[usize], members: &[usize]) -> Vec<usize> {
    members
        .iter()
        .copied()
        .filter(|&i| labels[i] == p.class || p.rest.contains(&labels[i]))
        .collect()
}

fn train_stage(
    params: &BoostParams,
    p: &Problem,
    rows: &[f32],
    dim: usize,
    labels: &[usize],
    members: &[usize],
    rounds: usize,
) -> Stage {
    let mine = problem_members(p, labels, members);
    let yes = |i: usize| labels[i] == p.class;
    let boost = BinaryBoost::fit(rows, dim, &mine, &yes, rounds, params.balanced);
    // Calibration margins: cross-validated, or the training margins.
    let (margins, positive): (Vec<f64>, Vec<bool>) =
        if params.calibration_folds >= 2 && mine.len() >= 2 * params.calibration_folds {
            let sub_labels: Vec<usize> = mine.iter().map(|&i| usize::from(yes(i))).collect();
            let seed = SplitMix64::derive(params.seed, p.class as u64 * 131 + p.rest.len() as u64)
                .next_u64();
            let fold = params
                .fold_scheme
                .assign(&sub_labels, params.calibration_folds, seed);
            let mut m = vec![0.0; mine.len()];
            for f in 0..params.calibration_folds {
                let train: Vec<usize> = (0..mine.len())
                    .filter(|&t| fold[t] != f)
                    .map(|t| mine[t])
                    .collect();
                let b = BinaryBoost::fit(rows, dim, &train, &yes, rounds, params.balanced);
                for t in (0..mine.len()).filter(|&t| fold[t] == f) {
                    let i = mine[t];
                    m[t] = b.margin(&rows[i * dim..(i + 1) * dim]);
                }
            }
            (m, mine.iter().map(|&i| yes(i)).collect())
        } else {
            (
                mine.iter()
                    .map(|&i| boost.margin(&rows[i * dim..(i + 1) * dim]))
                    .collect(),
                mine.iter().map(|&i| yes(i)).collect(),
            )
        };
    let sigmoid = Sigmoid::fit(&margins, &positive);
    Stage {
        class: p.class,
        boost,
        sigmoid,
    }
}

/// Folds of the decision-list order's cross-validation.
pub const ORDER_FOLDS: usize = 4;

/// The decision-list order of best cross-validated accuracy: every order scored on every one
/// of [`ORDER_FOLDS`] folds (dealt by the parameters' fold scheme), its binary classifiers
/// trained on the other folds; ties go to the first order in lexicographic order. One
/// validation fold alone (placekit before 2026-12-24) is one block of each class's run with
/// blocked folds, and its choice followed that block.
fn choose_order(
    params: &BoostParams,
    k: usize,
    rows: &[f32],
    dim: usize,
    labels: &[usize],
) -> Result<Vec<usize>> {
    let fold = params.fold_scheme.assign(labels, ORDER_FOLDS, params.seed);
    let orders = permutations(k);
    let mut problems: Vec<Problem> = orders
        .iter()
        .flat_map(|o| structure_problems(k, Some(o)))
        .collect();
    problems.sort();
    problems.dedup();
    let jobs: Vec<(usize, &Problem)> = (0..ORDER_FOLDS)
        .flat_map(|f| problems.iter().map(move |p| (f, p)))
        .collect();
    let trained: BTreeMap<(usize, &Problem), BinaryBoost> = jobs
        .par_iter()
        .map(|&(f, p)| {
            let train: Vec<usize> = (0..labels.len()).filter(|&i| fold[i] != f).collect();
            let mine = problem_members(p, labels, &train);
            let yes = |i: usize| labels[i] == p.class;
            (
                (f, p),
                BinaryBoost::fit(rows, dim, &mine, &yes, params.rounds, params.balanced),
            )
        })
        .collect();
    let mut best: Option<(usize, Vec<usize>)> = None;
    for o in &orders {
        let structure = structure_problems(k, Some(o));
        let mut correct = 0;
        for f in 0..ORDER_FOLDS {
            let stages: Vec<&BinaryBoost> = structure.iter().map(|p| &trained[&(f, p)]).collect();
            correct += (0..labels.len())
                .filter(|&i| fold[i] == f)
                .filter(|&i| {
                    let x = &rows[i * dim..(i + 1) * dim];
                    let pred = stages
                        .iter()
                        .zip(o)
                        .find(|(b, _)| b.margin(x) > 0.0)
                        .map_or(o[k - 1], |(_, &c)| c);
                    pred == labels[i]
                })
                .count();
        }
        if best.as_ref().is_none_or(|(b, _)| correct > *b) {
            best = Some((correct, o.clone()));
        }
    }
    best.map(|(_, o)| o)
        .ok_or_else(|| Error::InvalidData("no decision-list order to choose from".into()))
}

/// The number of rounds of best cross-validated accuracy (ties: the fewest rounds).
fn choose_rounds(
    params: &BoostParams,
    search: &RoundsSearch,
    k: usize,
    order: Option<&[usize]>,
    rows: &[f32],
    dim: usize,
    labels: &[usize],
) -> Result<(usize, Vec<(usize, f64)>)> {
    let max = *search.candidates.iter().max().unwrap_or(&params.rounds);
    let fold = params
        .fold_scheme
        .assign(labels, search.folds, params.seed ^ 0x5EED);
    let no_calibration = BoostParams {
        calibration_folds: 0,
        ..params.clone()
    };
    let per_fold: Vec<Vec<usize>> = (0..search.folds)
        .into_par_iter()
        .map(|f| -> Result<Vec<usize>> {
            let train: Vec<usize> = (0..labels.len()).filter(|&i| fold[i] != f).collect();
            let model = train_structure(&no_calibration, k, order, rows, dim, labels, &train, max)?;
            let mut correct = vec![0usize; search.candidates.len()];
            for i in (0..labels.len()).filter(|&i| fold[i] == f) {
                let x = &rows[i * dim..(i + 1) * dim];
                let prefixes: Vec<Vec<f64>> = model
                    .stages
                    .iter()
                    .map(|s| s.boost.margins_all_prefixes(x))
                    .collect();
                for (c, &t) in search.candidates.iter().enumerate() {
                    let m: Vec<f64> = prefixes
                        .iter()
                        .map(|p| {
                            p.get(t.min(p.len()).saturating_sub(1))
                                .copied()
                                .unwrap_or(0.0)
                        })
                        .collect();
                    if model.decide(&m) == labels[i] {
                        correct[c] += 1;
                    }
                }
            }
            Ok(correct)
        })
        .collect::<Result<_>>()?;
    let grid: Vec<(usize, f64)> = search
        .candidates
        .iter()
        .enumerate()
        .map(|(c, &t)| {
            (
                t,
                per_fold.iter().map(|v| v[c]).sum::<usize>() as f64 / labels.len() as f64,
            )
        })
        .collect();
    let mut best = grid[0];
    for &g in &grid[1..] {
        if g.1 > best.1 || (g.1 == best.1 && g.0 < best.0) {
            best = g;
        }
    }
    Ok((best.0, grid))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three classes in bands of feature 0, feature 1 noise.
    fn bands(n: usize, seed: u64) -> (Vec<f32>, Vec<usize>) {
        let mut g = SplitMix64::new(seed);
        let mut rows = Vec::new();
        let mut labels = Vec::new();
        for i in 0..n {
            let c = i % 3;
            rows.push(c as f32 + 0.8 * g.next_f64() as f32);
            rows.push(g.next_f64() as f32);
            labels.push(c);
        }
        (rows, labels)
    }

    fn classes() -> ClassSet {
        ClassSet::new(vec!["a".into(), "b".into(), "c".into()]).unwrap()
    }

    #[test]
    fn both_structures_separate_separable_classes() {
        let (rows, labels) = bands(150, 1);
        for mc in [
            MultiClass::DecisionList(None),
            MultiClass::OneVsRest,
            MultiClass::DecisionList(Some(vec![2, 0])),
        ] {
            let p = BoostParams {
                multiclass: mc.clone(),
                ..BoostParams::default()
            };
            let b = Boosted::fit(&p, &classes(), &rows, 2, &labels).unwrap();
            b.validate().unwrap();
            // Every number a model file holds is checked (issue 29, class 4).
            let mut nan_sigmoid = b.clone();
            nan_sigmoid.stages[0].sigmoid.a = f64::NAN;
            let mut nan_threshold = b.clone();
            nan_threshold.stages[0].boost.stumps[0].threshold = f32::NAN;
            let mut inf_alpha = b.clone();
            inf_alpha.stages[0].boost.alphas[0] = f64::INFINITY;
            for bad in [nan_sigmoid, nan_threshold, inf_alpha] {
                let e = bad.validate().unwrap_err().to_string();
                assert!(e.contains("NaN or infinite"), "{e}");
            }
            let wrong = (0..labels.len())
                .filter(|&i| b.predict(&rows[2 * i..2 * i + 2]).unwrap() != labels[i])
                .count();
            assert_eq!(wrong, 0, "{mc:?}");
            for i in 0..labels.len() {
                let p = b.probabilities(&rows[2 * i..2 * i + 2]).unwrap();
                assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-9);
                let arg = (0..3).max_by(|&a, &c| p[a].total_cmp(&p[c])).unwrap();
                assert_eq!(
                    arg, labels[i],
                    "probabilities agree with the decision on separable data"
                );
            }
        }
        let p = BoostParams {
            multiclass: MultiClass::DecisionList(Some(vec![2, 0])),
            ..BoostParams::default()
        };
        assert_eq!(
            Boosted::fit(&p, &classes(), &rows, 2, &labels)
                .unwrap()
                .order(),
            Some(vec![2, 0, 1])
        );
    }

    #[test]
    fn rounds_are_searched_and_training_is_deterministic() {
        let (rows, labels) = bands(120, 3);
        let p = BoostParams {
            rounds_search: Some(RoundsSearch {
                candidates: vec![1, 5, 20],
                folds: 4,
            }),
            ..BoostParams::default()
        };
        let a = Boosted::fit(&p, &classes(), &rows, 2, &labels).unwrap();
        let b = Boosted::fit(&p, &classes(), &rows, 2, &labels).unwrap();
        assert_eq!(a, b);
        assert_eq!(a.rounds_grid.len(), 3);
        assert!(a.rounds_grid.iter().any(|g| g.1 > 0.95));
    }

    #[test]
    fn bad_input_is_refused() {
        let (rows, labels) = bands(30, 3);
        let p = BoostParams::default();
        assert!(Boosted::fit(&p, &classes(), &rows[..10], 2, &labels).is_err());
        let mut nan = rows.clone();
        nan[3] = f32::NAN;
        assert!(Boosted::fit(&p, &classes(), &nan, 2, &labels).is_err());
        let two: Vec<usize> = labels.iter().map(|&l| l.min(1)).collect();
        let e = Boosted::fit(&p, &classes(), &rows, 2, &two)
            .unwrap_err()
            .to_string();
        assert!(e.contains("`c` has no samples"), "{e}");
        let bad = BoostParams {
            multiclass: MultiClass::DecisionList(Some(vec![0, 0, 1])),
            ..p
        };
        assert!(Boosted::fit(&bad, &classes(), &rows, 2, &labels).is_err());
        let b = Boosted::fit(&BoostParams::default(), &classes(), &rows, 2, &labels).unwrap();
        assert!(b.predict(&[1.0]).is_err());
        assert_eq!(permutations(3).len(), 6);
    }
}
