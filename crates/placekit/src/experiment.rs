//! Evaluation runs: a model on a test folder, a model over a labelled sequence (with and
//! without its temporal filter), the VPC leave-one-group-out protocol (Wu et al. 2009,
//! Sec. V), the scene benchmarks' random splits, and the sequence-pair protocol of Pronobis
//! et al. (2006, Sec. IV: train on one sequence, test on another recorded under other
//! illumination or by another platform), which train one model per fold.
//!
//! Images and laser scans take one road ([`run`]): labelled frames
//! ([`crate::frames::LabelledFrames`]) described to ln P(Z_t | c), then one timeline
//! through [`integrate_sequence`]; a scan set's groups (rooms, logs) are its segments and its
//! per-scan decisions the single-shot evaluation. Results do not depend on the thread count.

use std::collections::HashMap;
use std::path::PathBuf;

use placekit_core::logspace::arg_max;
use placekit_core::{Error, Result};
use placekit_eval::dataset::{ImageSet, ScanSet, Sequence};
use placekit_eval::metrics::{Confusion, Report};
use placekit_eval::protocol::{aggregate_groups, GroupedReport};
use placekit_eval::report::Section;
use placekit_laser::Scan;
use serde::Serialize;

use crate::config::TrainConfig;
use crate::frames::{file_log_likelihoods, LabelledFrames};
use crate::pipeline::{describe_files, describe_files_as, Description, Model, TrainParams};
use crate::progress::Progress;
use crate::stream::FrameOutput;

/// Indices of `set`'s classes in the model's class order (an error names a class the model
/// does not know).
fn class_map(model: &Model, set: &ImageSet) -> Result<Vec<usize>> {
    set.classes
        .names()
        .iter()
        .map(|n| {
            model.classes().index_of(n).ok_or_else(|| {
                Error::param(
                    "data",
                    format!(
                        "test class `{n}` is not a class of the model [{}]",
                        model.classes().names().join(", ")
                    ),
                )
            })
        })
        .collect()
}

/// Classifies every image of `set` on its own (no temporal filter) and counts the results.
pub fn evaluate_images(
    model: &Model,
    set: &ImageSet,
    progress: &dyn Progress,
) -> Result<Confusion> {
    let map = class_map(model, set)?;
    let lls = file_log_likelihoods(
        model,
        set.items.iter().map(|i| i.path.clone()).collect(),
        progress,
    )?;
    let mut confusion = Confusion::new(model.classes().clone());
    for (item, ll) in set.items.iter().zip(&lls) {
        confusion.add(map[item.class], arg_max(&model.log_posterior(ll)));
    }
    Ok(confusion)
}

/// The outcome of running a model over a labelled sequence.
#[derive(Clone, Debug)]
pub struct SequenceRun {
    /// Per-frame answers.
    pub outputs: Vec<FrameOutput>,
    /// Per frame, the model class of its label if the frame is scored.
    pub truth: Vec<Option<usize>>,
    /// Counts of the filtered decisions on scored frames.
    pub filtered: Confusion,
    /// Counts of the per-frame (unfiltered) decisions on scored frames.
    pub unfiltered: Confusion,
}

/// Runs `model` over labelled `frames` (a sequence's images or a scan set), restarting the
/// integrator at each new segment (a scan set's groups: rooms, logs) and, for a window with
/// oracle reset, wherever the frame label changes. A frame is scored when its label is a model
/// class and, if `scored` is given, among those names. Its `unfiltered` counts are the
/// single-shot evaluation (one decision per frame).
pub fn run<'a>(
    model: &Model,
    frames: impl Into<LabelledFrames<'a>>,
    scored: Option<&[String]>,
    progress: &dyn Progress,
) -> Result<SequenceRun> {
    let frames = frames.into();
    check_scored(model, scored)?;
    let lls = frames.log_likelihoods(model, progress)?;
    integrate_sequence(model, &frames.timeline(), &lls, scored)
}

/// Checks that `lls` holds one evidence row per frame of `sequence` and that `scored` names
/// model classes.
fn check_evidence(
    model: &Model,
    sequence: &Sequence,
    lls: &[Vec<f64>],
    scored: Option<&[String]>,
) -> Result<()> {
    check_scored(model, scored)?;
    if lls.len() != sequence.len() {
        return Err(Error::InvalidData(format!(
            "{} evidence rows for {} frames",
            lls.len(),
            sequence.len()
        )));
    }
    Ok(())
}

fn check_scored(model: &Model, scored: Option<&[String]>) -> Result<()> {
    if let Some(names) = scored {
        if let Some(n) = names.iter().find(|n| model.classes().index_of(n).is_none()) {
            return Err(Error::param(
                "classes",
                format!("`{n}` is not a class of the model"),
            ));
        }
    }
    Ok(())
}

/// Per frame, the model class of its label if the frame is scored (its label is a model class
/// and, if `scored` is given, among those names).
pub fn truth(model: &Model, sequence: &Sequence, scored: Option<&[String]>) -> Vec<Option<usize>> {
    sequence
        .frames
        .iter()
        .map(|f| {
            f.label
                .as_deref()
                .filter(|l| scored.is_none_or(|s| s.iter().any(|n| n == l)))
                .and_then(|l| model.classes().index_of(l))
        })
        .collect()
}

/// A sequence file read, its scored frames checked against the model, and its evidence:
/// ln P(Z_t | c) per frame (what [`crate::window_sweep::window_sweep`] integrates).
pub fn read_sequence_evidence(
    model: &Model,
    path: &std::path::Path,
    scored: Option<&[String]>,
    progress: &dyn Progress,
) -> Result<(Sequence, Vec<Vec<f64>>)> {
    let seq = Sequence::read(path)?;
    check_scored_frames(model, &seq, scored, path)?;
    let lls = LabelledFrames::Images(&seq).log_likelihoods(model, progress)?;
    Ok((seq, lls))
}

/// The number of frames of `sequence` (read from `origin`) an evaluation would score, or an
/// error when there is none: an accuracy over no frame is not 0 %, it is a wrong file or a
/// model of other classes. Checked before the evidence is computed.
pub fn check_scored_frames(
    model: &Model,
    sequence: &Sequence,
    scored: Option<&[String]>,
    origin: &std::path::Path,
) -> Result<usize> {
    check_scored(model, scored)?;
    let n = truth(model, sequence, scored).iter().flatten().count();
    if n == 0 {
        let mut labels: Vec<&str> = sequence
            .frames
            .iter()
            .filter_map(|f| f.label.as_deref())
            .collect();
        labels.sort_unstable();
        labels.dedup();
        let seen = if labels.is_empty() {
            "no frame has a label".to_string()
        } else {
            format!("its labels are {}", labels.join(", "))
        };
        return Err(Error::dataset(
            origin,
            None,
            format!(
                "no frame to score: {seen}; the model's classes are {}",
                model.classes().names().join(", ")
            ),
        ));
    }
    Ok(n)
}

/// Walks the frames of `sequence` through the model's stream, in order: the integrator restarts
/// at each segment (and at a label change for an oracle reset); `visit` receives each frame's
/// output, or the error `evidence` gave for it (a frame without evidence, e.g. an unreadable
/// image, is skipped by the integrator). The one loop of [`integrate_sequence`] and of
/// `placekit classify` over labelled frames, images or scans alike.
pub fn walk_frames<'a, E, X: From<Error>>(
    model: &Model,
    sequence: &Sequence,
    evidence: impl Fn(usize) -> std::result::Result<&'a [f64], E>,
    mut visit: impl FnMut(usize, std::result::Result<FrameOutput, E>) -> std::result::Result<(), X>,
) -> std::result::Result<(), X> {
    let oracle = model.temporal().wants_oracle_reset();
    let mut stream = model.stream()?;
    for i in 0..sequence.len() {
        if sequence.restarts_at(i, oracle) {
            stream.reset();
        }
        let out = match evidence(i) {
            Ok(ll) => Ok(stream.push_log_likelihood(ll)?),
            Err(e) => Err(e),
        };
        visit(i, out)?;
    }
    Ok(())
}

/// The temporal part of [`run`], on evidence already computed (by
/// [`LabelledFrames::log_likelihoods`]): cheap, so one evidence pass can serve many integrators.
pub fn integrate_sequence(
    model: &Model,
    sequence: &Sequence,
    lls: &[Vec<f64>],
    scored: Option<&[String]>,
) -> Result<SequenceRun> {
    check_evidence(model, sequence, lls, scored)?;
    let truth = truth(model, sequence, scored);
    let mut outputs = Vec::with_capacity(sequence.len());
    let mut filtered = Confusion::new(model.classes().clone());
    let mut unfiltered = Confusion::new(model.classes().clone());
    walk_frames(
        model,
        sequence,
        |i| Ok::<_, Error>(lls[i].as_slice()),
        |i, out| -> Result<()> {
            let out = out?;
            if let Some(t) = truth[i] {
                filtered.add(t, out.filtered);
                unfiltered.add(t, out.predicted);
            }
            outputs.push(out);
            Ok(())
        },
    )?;
    Ok(SequenceRun {
        outputs,
        truth,
        filtered,
        unfiltered,
    })
}

/// A run smoothed offline: every frame decided knowing the whole run (issue 27, item 4).
#[derive(Clone, Debug)]
pub struct SmoothedRun {
    /// The transition model both use.
    pub params: placekit_temporal::BayesFilterParams,
    /// Per frame, the arg max of its forward-backward marginal.
    pub marginal: Vec<usize>,
    /// Per frame, its class on Viterbi's path.
    pub path: Vec<usize>,
    /// Counts of the marginals' decisions on scored frames.
    pub smoothed: Confusion,
    /// Counts of the path's classes on scored frames.
    pub viterbi: Confusion,
}

/// The transition model smoothing uses with `model`: its Bayes filter's, else the VPC
/// default (p_stay = 0.99).
pub fn smoothing_params(model: &Model) -> placekit_temporal::BayesFilterParams {
    match model.temporal() {
        crate::TemporalModel::BayesFilter(p) => p.clone(),
        _ => placekit_temporal::BayesFilterParams::default(),
    }
}

/// Smooths the evidence `lls` of `sequence`'s frames with `params` (forward-backward and
/// Viterbi, each segment on its own from a uniform prior), scored against `run`'s truth (the
/// run [`integrate_sequence`] made of the same evidence).
pub fn smooth_sequence(
    model: &Model,
    sequence: &Sequence,
    lls: &[Vec<f64>],
    run: &SequenceRun,
    params: &placekit_temporal::BayesFilterParams,
) -> Result<SmoothedRun> {
    if lls.len() != sequence.len() || run.truth.len() != sequence.len() {
        return Err(Error::InvalidData(format!(
            "{} evidence rows and {} scored frames for {} frames",
            lls.len(),
            run.truth.len(),
            sequence.len()
        )));
    }
    let (mut marginal, mut path) = (Vec::with_capacity(lls.len()), Vec::with_capacity(lls.len()));
    for range in sequence.segments() {
        let part = &lls[range];
        marginal.extend(
            placekit_temporal::forward_backward(params, part)?
                .iter()
                .map(|row| arg_max(row)),
        );
        path.extend(placekit_temporal::viterbi(params, part)?);
    }
    let mut smoothed = Confusion::new(model.classes().clone());
    let mut viterbi = Confusion::new(model.classes().clone());
    for ((t, &m), &v) in run.truth.iter().zip(&marginal).zip(&path) {
        if let Some(t) = *t {
            smoothed.add(t, m);
            viterbi.add(t, v);
        }
    }
    Ok(SmoothedRun {
        params: params.clone(),
        marginal,
        path,
        smoothed,
        viterbi,
    })
}

/// Trains on the scans of `set` labelled with one of `classes`, every `stride`-th of them
/// (consecutive scans of a 10 Hz recording are nearly the same; 1 keeps all).
pub fn train_scan_set(
    params: &TrainParams,
    set: &ScanSet,
    classes: &placekit_core::ClassSet,
    stride: usize,
    progress: &dyn Progress,
) -> Result<Model> {
    let (idx, labels) = set.labelled(classes);
    let keep: Vec<usize> = (0..idx.len()).step_by(stride.max(1)).collect();
    let scans: Vec<&Scan> = keep.iter().map(|&k| &set.scans[idx[k]]).collect();
    let labels: Vec<usize> = keep.iter().map(|&k| labels[k]).collect();
    if scans.is_empty() {
        return Err(Error::InvalidData(format!(
            "no scan is labelled with a class of [{}]",
            classes.names().join(", ")
        )));
    }
    Model::train_scans(params, classes.clone(), &scans, &labels, progress)
}

/// What a model is trained on, as `placekit train` (and Python's `train` / `train_scans`)
/// reads it: labelled image files, or the labelled scans of a scan set.
#[derive(Clone, Copy)]
pub enum TrainingFrames<'a> {
    /// The images of an image set; `skip_unreadable`: a file that cannot be read or decoded
    /// is left out (and returned) instead of failing the training.
    Images {
        /// The labelled images.
        set: &'a ImageSet,
        /// Skip (and return) unreadable images.
        skip_unreadable: bool,
    },
    /// Every `stride`-th scan of `set` labelled with one of `classes`.
    Scans {
        /// The scans.
        set: &'a ScanSet,
        /// The classes, in the model's order.
        classes: &'a placekit_core::ClassSet,
        /// 1 keeps every labelled scan.
        stride: usize,
    },
}

/// Trains as `placekit train` does, one entry point for both senses: `config`'s parameters
/// (for scans with the laser defaults, [`TrainConfig::laser_params`]), and the configuration
/// recorded in the model, so that the CLI, the Python package and a configuration file give
/// the same model file. Returns the images left out as unreadable beside the model.
pub fn train_configured(
    config: &TrainConfig,
    frames: TrainingFrames,
    progress: &dyn Progress,
) -> Result<(Model, Vec<Error>)> {
    let (config, (mut model, skipped)) = match frames {
        TrainingFrames::Images {
            set,
            skip_unreadable,
        } => {
            let params = config.to_params()?;
            let trained = if skip_unreadable {
                Model::train_set_skipping_unreadable(&params, set, progress)?
            } else {
                (Model::train_set(&params, set, progress)?, Vec::new())
            };
            (config.clone(), trained)
        }
        TrainingFrames::Scans {
            set,
            classes,
            stride,
        } => {
            let (config, params) = config.laser_params(classes)?;
            let model = train_scan_set(&params, set, classes, stride, progress)?;
            (config, (model, Vec::new()))
        }
    };
    model.record_config(&config)?;
    Ok((model, skipped))
}

/// The VPC protocol: for each group, train on all other groups and test on it (single
/// frames, no filter); category accuracies averaged per group, groups averaged.
pub fn leave_one_group_out(
    params: &TrainParams,
    groups: &[(String, ImageSet)],
    progress: &dyn Progress,
) -> Result<GroupedReport> {
    let first = groups
        .first()
        .ok_or_else(|| Error::InvalidData("no groups".into()))?;
    let classes = first.1.classes.clone();
    if groups.iter().any(|(_, g)| g.classes != classes) {
        return Err(Error::InvalidData(
            "all groups must share one class set".into(),
        ));
    }
    // Describe every image once; each fold reuses the descriptions.
    let all: Vec<(usize, PathBuf, usize)> = groups
        .iter()
        .enumerate()
        .flat_map(|(g, (_, set))| set.items.iter().map(move |i| (g, i.path.clone(), i.class)))
        .collect();
    progress.stage("describing images", all.len());
    let paths: Vec<&std::path::Path> = all.iter().map(|(_, p, _)| p.as_path()).collect();
    let descriptors: Vec<Description> =
        describe_files(&params.descriptor, &params.image, &paths, progress)?;
    let labels: Vec<usize> = all.iter().map(|a| a.2).collect();
    let folds: Vec<Fold> = groups
        .iter()
        .enumerate()
        .map(|(g, (name, _))| {
            let (train, test) = (0..all.len()).partition(|&i| all[i].0 != g);
            Fold {
                name: format!("fold holding out `{name}`"),
                train,
                test,
            }
        })
        .collect();
    let mirrored = mirrored_descriptions(params, &paths, progress)?;
    let confusions = run_folds(
        params,
        &classes,
        (&descriptors, mirrored.as_deref()),
        &labels,
        &folds,
        progress,
    )?;
    let results: Vec<(String, Confusion)> = groups
        .iter()
        .map(|(n, _)| n.clone())
        .zip(confusions)
        .collect();
    aggregate_groups(&results)
}

/// One train/test partition of described images.
struct Fold {
    name: String,
    train: Vec<usize>,
    test: Vec<usize>,
}

/// The mirrored images' descriptions, when the parameters ask for mirrored training images.
fn mirrored_descriptions(
    params: &TrainParams,
    paths: &[&std::path::Path],
    progress: &dyn Progress,
) -> Result<Option<Vec<Description>>> {
    if !params.mirror_training {
        return Ok(None);
    }
    progress.stage("describing mirrored images", paths.len());
    describe_files_as(&params.descriptor, &params.image, paths, true, progress).map(Some)
}

/// Trains on each fold's training descriptions (and their mirrors, if given) and classifies
/// its test descriptions.
fn run_folds(
    params: &TrainParams,
    classes: &placekit_core::ClassSet,
    (descriptors, mirrored): (&[Description], Option<&[Description]>),
    labels: &[usize],
    folds: &[Fold],
    progress: &dyn Progress,
) -> Result<Vec<Confusion>> {
    folds
        .iter()
        .map(|f| {
            let mut train_d: Vec<Description> =
                f.train.iter().map(|&i| descriptors[i].clone()).collect();
            let mut train_l: Vec<usize> = f.train.iter().map(|&i| labels[i]).collect();
            if let Some(m) = mirrored {
                train_d.extend(f.train.iter().map(|&i| m[i].clone()));
                train_l.extend_from_within(..);
            }
            let model =
                Model::train_descriptions(params, classes.clone(), &train_d, &train_l, progress)
                    .map_err(|e| e.about(&f.name))?;
            let test: Vec<Description> = f.test.iter().map(|&i| descriptors[i].clone()).collect();
            let decisions: Vec<usize> = model
                .descriptions_log_likelihoods(&test)?
                .iter()
                .map(|ll| arg_max(&model.log_posterior(ll)))
                .collect();
            let mut confusion = Confusion::new(classes.clone());
            for (&i, &d) in f.test.iter().zip(&decisions) {
                confusion.add(labels[i], d);
            }
            Ok(confusion)
        })
        .collect()
}

/// The outcome of [`random_splits_report`]: every split's report, and the mean and sample
/// standard deviation of the accuracies over the splits (in percent, as the scene papers
/// report them).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RandomSplitsReport {
    /// Each split's test report, in split order.
    pub splits: Vec<Report>,
    /// Each split's seed (the protocol's seed plus the split's index).
    pub seeds: Vec<u64>,
    /// Training images per class in every split.
    pub train_per_class: usize,
    /// Mean class accuracy over the splits, percent.
    pub mean_class_accuracy: MeanSd,
    /// Overall accuracy over the splits, percent.
    pub overall_accuracy: MeanSd,
    /// The test images of all splits together.
    pub pooled: Report,
}

/// A mean and sample standard deviation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MeanSd {
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (0 for one value).
    pub sd: f64,
}

impl MeanSd {
    /// Of `values`.
    pub fn of(values: &[f64]) -> MeanSd {
        let (mean, sd) = placekit_eval::stats::mean_sd(values);
        MeanSd { mean, sd }
    }
}

impl RandomSplitsReport {
    /// A row per split (its number, seed and the two accuracies), then the mean ± sd.
    fn rows(&self) -> Vec<[String; 4]> {
        let percent = |x: f64| format!("{:.2}%", 100.0 * x);
        let mut rows: Vec<[String; 4]> = self
            .splits
            .iter()
            .zip(&self.seeds)
            .enumerate()
            .map(|(s, (report, seed))| {
                [
                    (s + 1).to_string(),
                    seed.to_string(),
                    percent(report.mean_class_accuracy),
                    percent(report.overall_accuracy),
                ]
            })
            .collect();
        let (m, o) = (self.mean_class_accuracy, self.overall_accuracy);
        rows.push([
            "mean ± sd".into(),
            String::new(),
            format!("{:.2} ± {:.2}%", m.mean, m.sd),
            format!("{:.2} ± {:.2}%", o.mean, o.sd),
        ]);
        rows
    }

    /// The text table `eval --protocol random-splits` prints, for a set of `images` images
    /// of `classes` classes.
    pub fn table(&self, images: usize, classes: usize) -> String {
        let mut text = format!(
            "{} random splits of {images} images, {} training images per class ({classes} classes):\n",
            self.splits.len(),
            self.train_per_class,
        );
        text.push_str("split   seed   mean class accuracy   overall accuracy\n");
        let rows = self.rows();
        for [split, seed, m, o] in &rows[..rows.len() - 1] {
            text.push_str(&format!("{split:>5} {seed:>6} {m:>21} {o:>18}\n"));
        }
        let (m, o) = (self.mean_class_accuracy, self.overall_accuracy);
        text.push_str(&format!(
            "mean ± sd    {:>14.2} ± {:.2}% {:>11.2} ± {:.2}%\n",
            m.mean, m.sd, o.mean, o.sd
        ));
        text
    }

    /// The same table as a report's section.
    pub fn section(&self) -> Section {
        Section::Table {
            heading: format!(
                "{} random splits, {} training images per class",
                self.splits.len(),
                self.train_per_class
            ),
            header: ["split", "seed", "mean class accuracy", "overall accuracy"]
                .map(String::from)
                .to_vec(),
            rows: self.rows().iter().map(|r| r.to_vec()).collect(),
        }
    }
}

/// The most random splits accepted: each trains a model (issue 29).
pub const MAX_SPLITS: usize = 10_000;

/// Checks a number of random splits (before any data is read, by the CLI's preflight).
pub fn check_splits(splits: usize) -> Result<()> {
    placekit_core::check_count(
        "splits",
        splits,
        MAX_SPLITS,
        "at least one split",
        "the benchmarks: 5 or 10",
    )
}

/// [`random_splits`] with its summary: the scene benchmarks' protocol as `eval --protocol
/// random-splits` reports it.
pub fn random_splits_report(
    params: &TrainParams,
    set: &ImageSet,
    splits: usize,
    train_per_class: usize,
    seed: u64,
    progress: &dyn Progress,
) -> Result<RandomSplitsReport> {
    let confusions = random_splits(params, set, splits, train_per_class, seed, progress)?;
    let percent = |f: fn(&Confusion) -> f64| -> Vec<f64> {
        confusions.iter().map(|c| 100.0 * f(c)).collect()
    };
    let pooled =
        Confusion::sum(&confusions)?.ok_or_else(|| Error::param("splits", "at least one split"))?;
    Ok(RandomSplitsReport {
        splits: confusions.iter().map(Confusion::report).collect(),
        seeds: (0..splits as u64).map(|s| seed + s).collect(),
        train_per_class,
        mean_class_accuracy: MeanSd::of(&percent(Confusion::mean_class_accuracy)),
        overall_accuracy: MeanSd::of(&percent(Confusion::overall_accuracy)),
        pooled: pooled.report(),
    })
}

/// The standard scene-benchmark protocol (Lazebnik et al. 2006; Wu & Rehg 2011): `splits`
/// random stratified splits of `set` with `train_per_class` training images per class and
/// the rest for testing (split `s` uses seed `seed + s`). Every image is described once.
/// One confusion matrix per split.
pub fn random_splits(
    params: &TrainParams,
    set: &ImageSet,
    splits: usize,
    train_per_class: usize,
    seed: u64,
    progress: &dyn Progress,
) -> Result<Vec<Confusion>> {
    check_splits(splits)?;
    progress.stage("describing images", set.items.len());
    let paths: Vec<&std::path::Path> = set.items.iter().map(|i| i.path.as_path()).collect();
    let descriptors = describe_files(&params.descriptor, &params.image, &paths, progress)?;
    let labels: Vec<usize> = set.items.iter().map(|i| i.class).collect();
    let position: HashMap<&std::path::Path, usize> =
        paths.iter().enumerate().map(|(i, &p)| (p, i)).collect();
    let folds: Vec<Fold> = (0..splits as u64)
        .map(|s| -> Result<Fold> {
            let split = set.split(0.0, Some(train_per_class), seed + s)?;
            let at = |items: &[placekit_eval::dataset::LabelledImage]| -> Vec<usize> {
                items.iter().map(|i| position[i.path.as_path()]).collect()
            };
            Ok(Fold {
                name: format!("split {}", s + 1),
                train: at(&split.train.items),
                test: at(&split.test.items),
            })
        })
        .collect::<Result<_>>()?;
    let mirrored = mirrored_descriptions(params, &paths, progress)?;
    run_folds(
        params,
        &set.classes,
        (&descriptors, mirrored.as_deref()),
        &labels,
        &folds,
        progress,
    )
}

/// One ordered pair of the sequence-pair protocol.
#[derive(Clone, Debug)]
pub struct SequencePair {
    /// Index of the training sequence.
    pub train: usize,
    /// Index of the test sequence.
    pub test: usize,
    /// Per-frame decisions on the test sequence's labelled frames of the model's classes.
    pub unfiltered: Confusion,
    /// With the model's temporal integration.
    pub filtered: Confusion,
}

/// One ordered pair of [`SequencePairsReport`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PairReport {
    /// The training sequence's name (its path, as given).
    pub train: String,
    /// The test sequence's name.
    pub test: String,
    /// Per frame.
    pub unfiltered: Report,
    /// With the model's temporal integration.
    pub filtered: Report,
}

/// The sequence-pair protocol's outcome (the keys of `eval --protocol sequence-pairs --json`):
/// every ordered pair, and the means over pairs of their mean class accuracies (0..1).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SequencePairsReport {
    /// Every ordered pair (train, test).
    pub pairs: Vec<PairReport>,
    /// Mean over pairs, per frame.
    pub mean_unfiltered: f64,
    /// Mean over pairs, with temporal integration.
    pub mean_filtered: f64,
}

impl SequencePairsReport {
    /// The printed table: a line per ordered pair, then the means.
    pub fn table(&self) -> String {
        let mut text = String::from(
            "train on one sequence, test on another: per-room averaged rate, per frame (with temporal integration)\n",
        );
        for p in &self.pairs {
            text.push_str(&format!(
                "train {} -> test {}: {:.2}% ({:.2}%), {} frames\n",
                p.train,
                p.test,
                100.0 * p.unfiltered.mean_class_accuracy,
                100.0 * p.filtered.mean_class_accuracy,
                p.unfiltered.frames
            ));
        }
        text.push_str(&format!(
            "mean over {} ordered pairs: {:.2}% ({:.2}%)\n",
            self.pairs.len(),
            100.0 * self.mean_unfiltered,
            100.0 * self.mean_filtered
        ));
        text
    }

    /// The report's section: the same rows as a table.
    pub fn section(&self) -> Section {
        let pct = |a: f64| format!("{:.2}%", 100.0 * a);
        let mut rows: Vec<Vec<String>> = self
            .pairs
            .iter()
            .map(|p| {
                vec![
                    p.train.clone(),
                    p.test.clone(),
                    pct(p.unfiltered.mean_class_accuracy),
                    pct(p.filtered.mean_class_accuracy),
                    p.unfiltered.frames.to_string(),
                ]
            })
            .collect();
        rows.push(vec![
            format!("mean over {} ordered pairs", self.pairs.len()),
            String::new(),
            pct(self.mean_unfiltered),
            pct(self.mean_filtered),
            String::new(),
        ]);
        let header = [
            "train",
            "test",
            "per frame",
            "with temporal integration",
            "frames",
        ];
        Section::Table {
            heading: "train on one sequence, test on another (per-room averaged rate)".into(),
            header: header.map(String::from).to_vec(),
            rows,
        }
    }
}

/// [`sequence_pairs`] of named sequences, with the means over pairs.
pub fn sequence_pairs_report(
    params: &TrainParams,
    sequences: &[(String, Sequence)],
    progress: &dyn Progress,
) -> Result<SequencePairsReport> {
    let seqs: Vec<Sequence> = sequences.iter().map(|(_, s)| s.clone()).collect();
    let pairs = sequence_pairs(params, &seqs, progress)?;
    let mean = |f: fn(&SequencePair) -> f64| pairs.iter().map(f).sum::<f64>() / pairs.len() as f64;
    Ok(SequencePairsReport {
        mean_unfiltered: mean(|p| p.unfiltered.mean_class_accuracy()),
        mean_filtered: mean(|p| p.filtered.mean_class_accuracy()),
        pairs: pairs
            .iter()
            .map(|p| PairReport {
                train: sequences[p.train].0.clone(),
                test: sequences[p.test].0.clone(),
                unfiltered: p.unfiltered.report(),
                filtered: p.filtered.report(),
            })
            .collect(),
    })
}

/// The labelled images of a sequence as a training set (classes in sorted order; frames
/// without an image or a label left out).
pub fn sequence_training_set(sequence: &Sequence) -> Result<ImageSet> {
    let mut names: Vec<String> = sequence
        .frames
        .iter()
        .filter(|f| f.path.is_some())
        .filter_map(|f| f.label.clone())
        .collect();
    names.sort();
    names.dedup();
    let classes = placekit_core::ClassSet::new(names)?;
    let items = sequence
        .frames
        .iter()
        .filter_map(|f| match (&f.path, &f.label) {
            (Some(p), Some(l)) => {
                classes
                    .index_of(l)
                    .map(|c| placekit_eval::dataset::LabelledImage {
                        path: p.clone(),
                        class: c,
                    })
            }
            _ => None,
        })
        .collect();
    Ok(ImageSet { classes, items })
}

/// Pronobis et al.'s protocol over a set of sequences: for every ordered pair (i, j), i != j,
/// train on sequence i's labelled frames and run the model over sequence j, scoring the frames
/// whose label is one of the training classes. The paper's figure is the per-room averaged
/// rate, i.e. each confusion's mean class accuracy.
pub fn sequence_pairs(
    params: &TrainParams,
    sequences: &[Sequence],
    progress: &dyn Progress,
) -> Result<Vec<SequencePair>> {
    if sequences.len() < 2 {
        return Err(Error::param(
            "sequence",
            "the protocol needs two sequences or more",
        ));
    }
    let mut out = Vec::new();
    for (i, train) in sequences.iter().enumerate() {
        let set = sequence_training_set(train)?;
        let model = Model::train_set(params, &set, progress)
            .map_err(|e| e.about(&format!("training on sequence {}", i + 1)))?;
        for (j, test) in sequences.iter().enumerate().filter(|&(j, _)| j != i) {
            let run = run(&model, test, None, progress)?;
            out.push(SequencePair {
                train: i,
                test: j,
                unfiltered: run.unfiltered,
                filtered: run.filtered,
            });
        }
    }
    Ok(out)
}
