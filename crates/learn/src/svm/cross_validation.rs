//! Stratified k-fold cross-validation of an SVM and the grid search of C and γ on it (the
//! "γ by cross-validation" of Pronobis et al. 2006; libsvm's `grid.py` does the same with
//! powers of two). Folds deal each class's shuffled members in turn, so every fold keeps
//! the class proportions; the γ values run in turn, each (C, fold) of one γ in parallel on the
//! kernel values of that γ, computed once; the result does not depend on the thread count. Ties go to the first grid point (smallest C, then smallest γ,
//! when the grids are increasing).
//!
//! Which point is chosen ([`CRule`]): the best mean accuracy, or the one-standard-error rule
//! (Breiman et al. 1984, *Classification and Regression Trees*, Sec. 3.4.3; Hastie,
//! Tibshirani and Friedman, *The Elements of Statistical Learning*, Sec. 7.10): the smallest C,
//! at the best point's γ, whose accuracy is within one standard error of the folds' accuracies
//! of the best. Where the accuracy is flat over C (the higher HoC layers on consecutive scans),
//! the best point is a coin toss among near-equals and the rule takes the most regularised.

use placekit_core::{ClassSet, Error, Result, SplitMix64};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::gram::{DistanceMatrix, KernelMatrix, Source};
use super::{check_labels, distances, on_mapped_vectors, Svm, SvmParams, Vectors};

/// How samples are dealt into cross-validation folds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FoldScheme {
    /// Each class's members shuffled and dealt round-robin ([`stratified_folds`]): for
    /// independent samples (photographs, rooms).
    #[default]
    Shuffled,
    /// Each class's members, in the samples' order, cut into `folds` contiguous blocks
    /// ([`block_folds`]): consecutive frames or scans, near-copies of one another, stay in
    /// one fold, so that a validation sample's neighbours in time are not in training (a
    /// shuffled fold would validate on near-copies of training samples and choose the
    /// settings that fit them best).
    Blocks,
}

impl FoldScheme {
    /// The fold index of every sample.
    pub fn assign(self, labels: &[usize], folds: usize, seed: u64) -> Vec<usize> {
        match self {
            FoldScheme::Shuffled => stratified_folds(labels, folds, seed),
            FoldScheme::Blocks => block_folds(labels, folds),
        }
    }
}

placekit_core::keyword_enum!(FoldScheme { Shuffled => "shuffled", Blocks => "blocks" });

/// What a validation fold scores.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CvScore {
    /// The one-vs-one vote winner (libsvm's `-v` without `-b`): machines trained without
    /// probability outputs.
    #[default]
    Votes,
    /// The arg max of the Platt-coupled class probabilities, the decision a model with
    /// probability outputs makes (each fold's machines fit their own sigmoids). At small C
    /// the two differ most: the votes fall to the largest class while the probabilities
    /// still rank the classes.
    Posteriors,
}

placekit_core::keyword_enum!(CvScore { Votes => "votes", Posteriors => "posteriors" });

/// Fold index of every sample: each class's members in order, cut into `folds` contiguous
/// blocks of (nearly) equal size; a class with fewer members than folds fills the first.
pub fn block_folds(labels: &[usize], folds: usize) -> Vec<usize> {
    let k = labels.iter().max().map_or(0, |&m| m + 1);
    let mut out = vec![0; labels.len()];
    for c in 0..k {
        let members: Vec<usize> = (0..labels.len()).filter(|&i| labels[i] == c).collect();
        let n = members.len();
        for (t, i) in members.into_iter().enumerate() {
            out[i] = t * folds / n.max(1);
        }
    }
    out
}

/// Fold index of every sample: class members shuffled with `seed`, dealt round-robin.
pub fn stratified_folds(labels: &[usize], folds: usize, seed: u64) -> Vec<usize> {
    let k = labels.iter().max().map_or(0, |&m| m + 1);
    let mut out = vec![0; labels.len()];
    let mut next = 0;
    for c in 0..k {
        let mut members: Vec<usize> = (0..labels.len()).filter(|&i| labels[i] == c).collect();
        SplitMix64::derive(seed, c as u64).shuffle(&mut members);
        for i in members {
            out[i] = next % folds;
            next += 1;
        }
    }
    out
}

/// Which point of the grid is chosen.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CRule {
    /// The best cross-validated accuracy (the first on ties).
    #[default]
    Best,
    /// The smallest C, at the best point's γ, within one standard error of the best.
    OneSe,
}

placekit_core::keyword_enum!(CRule { Best => "best", OneSe => "one-se" });

/// One point of the grid.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self")]
pub struct GridPoint {
    /// C.
    pub c: f64,
    /// γ (unused by kernels without one).
    pub gamma: f64,
    /// Cross-validated accuracy, 0..1.
    pub accuracy: f64,
    /// The standard error of the mean of the folds' accuracies (their sample standard
    /// deviation over √folds); 0 in files written before it was kept.
    #[serde(default)]
    pub se: f64,
}

placekit_core::postcard_layout!(GridPoint { c: f64, gamma: f64, accuracy: f64 } since { se: 0.0 });

/// The cross-validated accuracy of `params` with `folds` folds.
pub fn cross_validate(
    params: &SvmParams,
    classes: &ClassSet,
    x: &Vectors,
    labels: &[usize],
    folds: usize,
    seed: u64,
) -> Result<f64> {
    let g = grid_search(
        params,
        &[params.smo.c],
        &[params.smo.kernel.gamma().unwrap_or(1.0)],
        classes,
        x,
        labels,
        Folds::shuffled(folds),
        seed,
    )?;
    Ok(g[0].accuracy)
}

/// How many folds, and how samples are dealt into them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Folds {
    /// The number of folds (at least 2).
    pub count: usize,
    /// How samples are dealt.
    pub scheme: FoldScheme,
    /// What a validation sample scores.
    pub score: CvScore,
}

impl Folds {
    /// `count` shuffled, stratified folds scoring votes.
    pub fn shuffled(count: usize) -> Folds {
        Folds {
            count,
            scheme: FoldScheme::Shuffled,
            score: CvScore::Votes,
        }
    }
}

/// Cross-validated accuracy at every (C, γ) of the grids, in grid order (C outer).
#[allow(clippy::too_many_arguments)]
pub fn grid_search(
    params: &SvmParams,
    cs: &[f64],
    gammas: &[f64],
    classes: &ClassSet,
    x: &Vectors,
    labels: &[usize],
    folds: Folds,
    seed: u64,
) -> Result<Vec<GridPoint>> {
    let dm = distances(params, x);
    grid_search_prepared(
        params,
        cs,
        gammas,
        classes,
        x,
        labels,
        folds,
        seed,
        dm.as_ref(),
    )
}

/// [`grid_search`] with the training set's distance matrix already computed (by
/// [`super::distances`]; shared with the final [`Svm::fit_prepared`]). The γ values run one
/// after the other, each with its kernel values computed once (when they fit in the cache
/// budget) for all its folds and C values, which run in parallel.
#[allow(clippy::too_many_arguments)]
pub fn grid_search_prepared(
    params: &SvmParams,
    cs: &[f64],
    gammas: &[f64],
    classes: &ClassSet,
    x: &Vectors,
    labels: &[usize],
    folds: Folds,
    seed: u64,
    distances: Option<&DistanceMatrix>,
) -> Result<Vec<GridPoint>> {
    let (scheme, score) = (folds.scheme, folds.score);
    let folds = folds.count;
    if folds < 2 || folds > labels.len() {
        return Err(Error::param(
            "folds",
            format!("{folds} folds for {} samples", labels.len()),
        ));
    }
    if cs.is_empty() || gammas.is_empty() {
        return Err(Error::param("grid", "the C and γ grids must not be empty"));
    }
    check_labels(x, labels)?;
    if let Some((linear, mapped)) = on_mapped_vectors(params, x)? {
        // The folds of a map's linear machine, on the mapped vectors.
        return grid_search_prepared(
            &linear,
            cs,
            gammas,
            classes,
            &mapped,
            labels,
            Folds {
                count: folds,
                scheme,
                score,
            },
            seed,
            None,
        );
    }
    let fold_of = scheme.assign(labels, folds, seed);
    let mut fold_size = vec![0usize; folds];
    for &f in &fold_of {
        fold_size[f] += 1;
    }
    let mut correct = vec![0usize; cs.len() * gammas.len() * folds];
    for (gi, &gamma) in gammas.iter().enumerate() {
        let kernel = params.smo.kernel.with_gamma(gamma);
        let km = distances.and_then(|d| KernelMatrix::new(d, kernel, x, params.smo.cache_mb));
        let source = Source::best(km.as_ref(), distances, x);
        let jobs: Vec<(usize, usize)> = (0..cs.len())
            .flat_map(|ci| (0..folds).map(move |f| (ci, f)))
            .collect();
        let right: Vec<usize> = jobs
            .par_iter()
            .map(|&(ci, f)| -> Result<usize> {
                let mut p = params.clone();
                p.smo.c = cs[ci];
                p.smo.kernel = kernel;
                p.probability = score == CvScore::Posteriors;
                let train: Vec<usize> = (0..labels.len()).filter(|&i| fold_of[i] != f).collect();
                let (svm, sv) = Svm::fit_rows(&p, classes, x, &source, &train, labels)?;
                let mut right = 0;
                for i in (0..labels.len()).filter(|&i| fold_of[i] == f) {
                    let kv: Vec<f64> = sv.iter().map(|&s| source.k(p.smo.kernel, s, i)).collect();
                    let dv = svm.decision_values_from(&kv, x.row(i));
                    let decision = match score {
                        CvScore::Votes => svm.winner(&dv),
                        CvScore::Posteriors => {
                            placekit_core::logspace::arg_max(&svm.probabilities_from(&dv)?)
                        }
                    };
                    right += usize::from(decision == labels[i]);
                }
                Ok(right)
            })
            .collect::<Result<_>>()?;
        for (&(ci, f), r) in jobs.iter().zip(right) {
            correct[(ci * gammas.len() + gi) * folds + f] = r;
        }
    }
    Ok((0..cs.len())
        .flat_map(|ci| (0..gammas.len()).map(move |gi| (ci, gi)))
        .map(|(ci, gi)| {
            let base = (ci * gammas.len() + gi) * folds;
            let right: usize = correct[base..base + folds].iter().sum();
            let per_fold: Vec<f64> = (0..folds)
                .map(|f| correct[base + f] as f64 / fold_size[f].max(1) as f64)
                .collect();
            GridPoint {
                c: cs[ci],
                gamma: gammas[gi],
                accuracy: right as f64 / labels.len() as f64,
                se: standard_error(&per_fold),
            }
        })
        .collect())
}

/// The standard error of the mean of `values` (sample standard deviation / √n).
fn standard_error(values: &[f64]) -> f64 {
    let n = values.len() as f64;
    if values.len() < 2 {
        return 0.0;
    }
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (var / n).sqrt()
}

/// The point `rule` chooses from a grid.
pub fn choose(grid: &[GridPoint], rule: CRule) -> Option<GridPoint> {
    let b = best(grid)?;
    match rule {
        CRule::Best => Some(b),
        CRule::OneSe => grid
            .iter()
            .copied()
            .filter(|p| p.gamma == b.gamma && p.accuracy >= b.accuracy - b.se)
            .fold(None, |m: Option<GridPoint>, p| match m {
                Some(m) if m.c <= p.c => Some(m),
                _ => Some(p),
            }),
    }
}

/// The best point of a grid (the first on ties).
pub fn best(grid: &[GridPoint]) -> Option<GridPoint> {
    grid.iter()
        .copied()
        .fold(None, |b: Option<GridPoint>, p| match b {
            Some(b) if b.accuracy >= p.accuracy => Some(b),
            _ => Some(p),
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::svm::{Kernel, SmoParams};

    #[test]
    fn block_folds_keep_each_classs_neighbours_together() {
        // Three visits: 10 of class 0, 7 of class 1, 5 of class 0 again.
        let labels: Vec<usize> = [vec![0; 10], vec![1; 7], vec![0; 5]].concat();
        let f = block_folds(&labels, 3);
        // Class 0's 15 members in order: 5 per fold, each fold one contiguous run of them.
        let zero: Vec<usize> = (0..22).filter(|&i| labels[i] == 0).map(|i| f[i]).collect();
        assert_eq!(zero, [[0; 5], [1; 5], [2; 5]].concat());
        let one: Vec<usize> = (0..22).filter(|&i| labels[i] == 1).map(|i| f[i]).collect();
        assert_eq!(one, [0, 0, 0, 1, 1, 2, 2]);
        // A fold index is non-decreasing along each class, whatever the class sizes.
        for n in 1..40 {
            let l = vec![0usize; n];
            let f = block_folds(&l, 4);
            assert!(f.windows(2).all(|w| w[0] <= w[1]) && f.iter().all(|&x| x < 4));
        }
        assert_eq!(FoldScheme::Blocks.assign(&labels, 3, 9), f);
        for s in [FoldScheme::Shuffled, FoldScheme::Blocks] {
            assert_eq!(s.to_string().parse::<FoldScheme>(), Ok(s));
        }
        assert!("random".parse::<FoldScheme>().is_err());
    }

    #[test]
    fn the_one_se_rule_takes_the_smallest_c_within_one_standard_error() {
        let p = |c: f64, gamma: f64, accuracy: f64, se: f64| GridPoint {
            c,
            gamma,
            accuracy,
            se,
        };
        // A flat curve over C at γ = 1, its best at C = 10 (se 0.02), and a better-looking
        // small C at another γ that the rule must not take.
        let grid = [
            p(0.001, 1.0, 0.70, 0.01),
            p(0.01, 1.0, 0.79, 0.01),
            p(0.1, 1.0, 0.80, 0.03),
            p(10.0, 1.0, 0.81, 0.02),
            p(0.001, 2.0, 0.80, 0.01),
        ];
        assert_eq!(choose(&grid, CRule::Best), Some(grid[3]));
        assert_eq!(choose(&grid, CRule::OneSe), Some(grid[1]));
        // With no spread the rule is the best point.
        let sharp: Vec<GridPoint> = grid.iter().map(|g| GridPoint { se: 0.0, ..*g }).collect();
        assert_eq!(choose(&sharp, CRule::OneSe), Some(sharp[3]));
        assert_eq!(choose(&[], CRule::OneSe), None);
        assert!(
            (standard_error(&[0.5, 0.7, 0.6, 0.6]) - (0.02f64 / 3.0 / 4.0).sqrt()).abs() < 1e-12
        );
        for r in [CRule::Best, CRule::OneSe] {
            assert_eq!(r.to_string().parse::<CRule>(), Ok(r));
        }
    }

    #[test]
    fn folds_are_stratified_and_the_grid_prefers_a_sensible_gamma() {
        let labels: Vec<usize> = (0..60).map(|i| i % 3).collect();
        let f = stratified_folds(&labels, 5, 1);
        for fold in 0..5 {
            for c in 0..3 {
                let n = (0..60).filter(|&i| f[i] == fold && labels[i] == c).count();
                assert_eq!(n, 4);
            }
        }
        let classes = ClassSet::new(vec!["a".into(), "b".into(), "c".into()]).unwrap();
        let mut g = SplitMix64::new(3);
        let x: Vec<f32> = labels
            .iter()
            .flat_map(|&c| {
                let mut v = [0.1f32; 3];
                v[c] = 0.6;
                v.map(|t| t + (g.next_f64() as f32 - 0.5) * 0.3)
            })
            .collect();
        let x = Vectors::dense(3, x).unwrap();
        let p = SvmParams {
            smo: SmoParams {
                kernel: Kernel::Rbf { gamma: 1.0 },
                ..SmoParams::default()
            },
            ..SvmParams::default()
        };
        let grid = grid_search(
            &p,
            &[1.0, 100.0],
            &[1.0, 1e4],
            &classes,
            &x,
            &labels,
            Folds::shuffled(5),
            7,
        )
        .unwrap();
        assert_eq!(grid.len(), 4);
        let b = best(&grid).unwrap();
        assert!(b.gamma == 1.0 && b.c == 1.0 && b.accuracy > 0.8, "{grid:?}");
        // Five folds' accuracies spread a little: a standard error, not a hundredth of one.
        assert!(grid.iter().all(|g| (0.0..0.3).contains(&g.se)), "{grid:?}");
        // A γ so large that every test point is far from all training points cannot generalise.
        assert!(grid[1].accuracy < 0.6 && grid[3].accuracy < 0.6, "{grid:?}");
        assert!(grid_search(
            &p,
            &[1.0],
            &[1.0],
            &classes,
            &x,
            &labels,
            Folds::shuffled(1),
            7
        )
        .is_err());
    }
}
