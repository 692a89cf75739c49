//! Exploratory room categorization (Uršič et al. 2013, Secs. 4.2 and 6.1): the robot tours a
//! room, then names its category from all the room's scans together.
//!
//! Protocol (Sec. 6.1.1): `trials` random splits of the rooms, 80 % for training and 20 % for
//! testing (here stratified: 80 % of each category's rooms, rounded, at least one room on each
//! side, so that every category is trained and tested; the paper draws from all rooms), the
//! classifier's parameters chosen by cross-validation on the training rooms in each trial (the
//! model's own grid: C by 4-fold CV for the paper's linear SVM, the rounds for boosting). Two
//! ways to decide a room:
//!
//! - [`RoomDecision::Summary`], the paper's own: one vector per room, the mean and standard
//!   deviation of its scans' descriptors ([`Descriptor::RoomSummary`]), classified once;
//! - [`RoomDecision::MajorityVote`], as the paper runs Mozos et al.'s AdaBoost (Sec. 6.1.2):
//!   every scan classified on its own, the room's category is the most frequent answer (ties:
//!   the lowest class index). Training uses every `train_stride`-th scan of each room.
//!
//! Reported per trial: accuracy (correct rooms over test rooms) and mean success rate (the
//! mean of the confusion matrix's diagonal, the paper's Fig. 8 b); over trials, their means
//! and standard deviations and the pooled confusion matrix in percent of each true category.
//! Every scan is described once. Trial `t` draws its split from the seed and `t` alone, so two
//! settings run with the same seed see the same splits and can be compared by a paired t-test
//! ([`placekit_eval::stats::paired_t_test`]).

use placekit_core::{ClassSet, Error, Result, SplitMix64};
use placekit_eval::dataset::ScanSet;
use placekit_eval::metrics::Confusion;
use placekit_eval::stats::mean_sd;
use placekit_laser::Scan;
use placekit_learn::svm::cross_validation::CvScore;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::config::TrainConfig;
use crate::describe::{summarise_room, Description, Descriptor};
use crate::pipeline::{describe_scans, params_for_scans, Model, TrainParams};
use crate::progress::Progress;

pub use crate::spec::RoomDecision;

/// The default categories of the Domestic Rooms experiments (Uršič et al. 2013, Sec. 5).
pub const DR_CATEGORIES: [&str; 4] = ["living_room", "corridor", "bathroom", "bedroom"];

/// The categories the protocol scores on `set`: `names` (each must label some scan), or by
/// default those of [`DR_CATEGORIES`] that label some scan of `set`, in that order.
pub fn scored_classes(set: &ScanSet, names: Option<&[String]>) -> Result<ClassSet> {
    match names {
        Some(n) => set.classes(Some(n)),
        None => {
            let have = set.label_names();
            let dr: Vec<String> = DR_CATEGORIES
                .iter()
                .map(|s| s.to_string())
                .filter(|n| have.contains(n))
                .collect();
            if dr.is_empty() {
                return Err(Error::param(
                    "classes",
                    format!(
                        "no scan is labelled with a Domestic Rooms category ({}): name the \
                         classes; the labels are [{}]",
                        DR_CATEGORIES.join(", "),
                        have.join(", ")
                    ),
                ));
            }
            set.classes(Some(&dr))
        }
    }
}

/// The configuration and parameters a room-level run trains with: the laser defaults
/// ([`TrainConfig::laser_params`]), except that with [`RoomDecision::Summary`] an SVM's
/// cross-validation scores votes where nothing was chosen. A summary model sees one sample per
/// room, a few hundred in all, so each fold's Platt sigmoids are fitted on tens of rooms and a
/// score over their posteriors is noisy: on the simulated R2V rooms it cost Mozos et al.'s
/// features 4.2 points (80.58 against 84.75 %, docs/experiments.md, issue 25) and made no
/// difference to the HoC (82.63 against 82.60 %). Scans decided one by one keep the laser
/// default (posteriors), chosen where votes fall to the largest class at small C.
pub fn room_laser_params(
    config: &TrainConfig,
    decision: RoomDecision,
    classes: &ClassSet,
) -> Result<(TrainConfig, TrainParams)> {
    let mut config = config.clone();
    if decision == RoomDecision::Summary {
        config.cv_score.get_or_insert(CvScore::Votes);
    }
    config.laser_params(classes)
}

/// Trains a whole-room model (Uršič et al.'s room summary, Sec. 6.1.1): one sample per room of
/// `set` (a group whose scans carry one class of `classes`), the mean and standard deviation
/// of its scans' descriptions; the model then decides a room from the summary of its scans
/// ([`Describer::describe_room`](crate::describe::Describer::describe_room)). `placekit map`
/// labels a map's rooms with it.
pub fn train_room_model(
    config: &TrainConfig,
    set: &ScanSet,
    classes: &ClassSet,
    progress: &dyn Progress,
) -> Result<Model> {
    let (_, params) = room_laser_params(config, RoomDecision::Summary, classes)?;
    let rooms = rooms(set, classes);
    if rooms.is_empty() {
        return Err(Error::InvalidData(
            "no room to train on: a room is a recording whose labelled scans all carry one of the classes"
                .into(),
        ));
    }
    let all_scans: Vec<&Scan> = rooms
        .iter()
        .flat_map(|r| r.0.iter().map(|&i| &set.scans[i]))
        .collect();
    let params = params_for_scans(&params, &all_scans)?;
    progress.stage("describing scans", all_scans.len());
    let descriptions = describe_scans(&params.descriptor, &all_scans, progress)?;
    let mut at = 0;
    let mut summaries = Vec::with_capacity(rooms.len());
    for r in &rooms {
        summaries.push(summarise_room(&descriptions[at..at + r.0.len()])?);
        at += r.0.len();
    }
    let labels: Vec<usize> = rooms.iter().map(|r| r.1).collect();
    let p = TrainParams {
        descriptor: Descriptor::RoomSummary(Box::new(params.descriptor.clone())),
        ..params
    };
    Model::train_descriptions(&p, classes.clone(), &summaries, &labels, progress)
}

/// The descriptor of a room summarised from scans described by `scan`: its summary, or for a
/// combination (Mozos + HoC) the summary of each part, so that each keeps its own feature
/// settings (the root on the HoC part).
fn room_descriptor(scan: &Descriptor) -> Descriptor {
    match scan {
        Descriptor::Combination(parts) => Descriptor::Combination(
            parts
                .iter()
                .map(|p| Descriptor::RoomSummary(Box::new(p.clone())))
                .collect(),
        ),
        d => Descriptor::RoomSummary(Box::new(d.clone())),
    }
}

/// The most trials accepted: each trains a model (issue 29: an unbounded count ran for ever).
pub const MAX_TRIALS: usize = 100_000;

/// Checks a number of trials (before any data is read, by the CLI's preflight).
pub fn check_trials(trials: usize) -> Result<()> {
    placekit_core::check_count(
        "trials",
        trials,
        MAX_TRIALS,
        "at least one trial",
        "the paper: 1000",
    )
}

/// Settings of the exploratory protocol.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExploratoryParams {
    /// Random splits. By default, 1000 (the paper's).
    pub trials: usize,
    /// Fraction of each category's rooms used for training. By default, 0.8.
    pub train_fraction: f64,
    /// How rooms are decided. By default, [`RoomDecision::Summary`].
    pub decision: RoomDecision,
    /// With a majority vote: train on every n-th scan of a room. By default, 1.
    pub train_stride: usize,
    /// Seed of the splits.
    pub seed: u64,
}

impl Default for ExploratoryParams {
    fn default() -> Self {
        ExploratoryParams {
            trials: 1000,
            train_fraction: 0.8,
            decision: RoomDecision::Summary,
            train_stride: 1,
            seed: 0,
        }
    }
}

/// One trial's result.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrialOutcome {
    /// Correct test rooms over test rooms.
    pub accuracy: f64,
    /// Mean of the per-category accuracies (the confusion diagonal).
    pub mean_success_rate: f64,
}

/// The protocol's report.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExploratoryReport {
    /// Category order.
    pub classes: Vec<String>,
    /// Rooms per category.
    pub rooms_per_class: Vec<usize>,
    /// How rooms were decided.
    pub decision: RoomDecision,
    /// Each trial, in trial order.
    pub trials: Vec<TrialOutcome>,
    /// Accuracy: mean and standard deviation over trials.
    pub accuracy: (f64, f64),
    /// Mean success rate: mean and standard deviation over trials.
    pub mean_success_rate: (f64, f64),
    /// Test rooms of all trials pooled: row = true category, column = predicted, counts.
    pub confusion: Vec<Vec<u64>>,
    /// The seed of the splits.
    pub seed: u64,
}

impl ExploratoryReport {
    /// The pooled confusion matrix in percent of each true category.
    pub fn confusion_percent(&self) -> Vec<Vec<f64>> {
        self.confusion
            .iter()
            .map(|row| {
                let t: u64 = row.iter().sum();
                row.iter()
                    .map(|&c| {
                        if t > 0 {
                            100.0 * c as f64 / t as f64
                        } else {
                            0.0
                        }
                    })
                    .collect()
            })
            .collect()
    }

    /// A text report: the summary lines and the confusion matrix in percent.
    pub fn table(&self) -> String {
        use std::fmt::Write as _;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "{} trials; accuracy {:.2} ± {:.2} %, mean success rate {:.2} ± {:.2} %",
            self.trials.len(),
            100.0 * self.accuracy.0,
            100.0 * self.accuracy.1,
            100.0 * self.mean_success_rate.0,
            100.0 * self.mean_success_rate.1
        );
        let w = self
            .classes
            .iter()
            .map(|c| c.len())
            .max()
            .unwrap_or(5)
            .max(12);
        let _ = write!(s, "{:<w$}", "truth \\ pred");
        for c in &self.classes {
            let _ = write!(s, " {:>12}", c);
        }
        let _ = writeln!(s, " {:>7}", "rooms");
        for ((c, row), n) in self
            .classes
            .iter()
            .zip(self.confusion_percent())
            .zip(&self.rooms_per_class)
        {
            let _ = write!(s, "{c:<w$}");
            for v in row {
                let _ = write!(s, " {v:>12.2}");
            }
            let _ = writeln!(s, " {n:>7}");
        }
        s
    }
}

/// The rooms of `set` with their category: groups whose labelled scans all carry one class of
/// `classes` (groups of another or of mixed labels are left out).
pub fn rooms(set: &ScanSet, classes: &ClassSet) -> Vec<(Vec<usize>, usize)> {
    set.group_members()
        .into_iter()
        .filter_map(|members| {
            let mut label = None;
            for &i in &members {
                let c = set.labels[i].as_deref().and_then(|l| classes.index_of(l))?;
                if label.is_some_and(|l| l != c) {
                    return None;
                }
                label = Some(c);
            }
            label.map(|c| (members, c))
        })
        .collect()
}

/// A stratified split of rooms: per category, a seeded shuffle, `fraction` of them (rounded,
/// at least one and at most all but one) for training.
fn split_rooms(labels: &[usize], k: usize, fraction: f64, seed: u64) -> (Vec<usize>, Vec<usize>) {
    let (mut train, mut test) = (Vec::new(), Vec::new());
    for c in 0..k {
        let mut members: Vec<usize> = (0..labels.len()).filter(|&r| labels[r] == c).collect();
        SplitMix64::derive(seed, c as u64).shuffle(&mut members);
        let n = ((members.len() as f64 * fraction).round() as usize).clamp(1, members.len() - 1);
        train.extend_from_slice(&members[..n]);
        test.extend_from_slice(&members[n..]);
    }
    train.sort_unstable();
    test.sort_unstable();
    (train, test)
}

/// Runs the exploratory protocol with the training settings `params` (its descriptor
/// describes single scans; with [`RoomDecision::Summary`] the model reads room summaries of
/// it).
pub fn exploratory(
    params: &TrainParams,
    set: &ScanSet,
    classes: &ClassSet,
    ep: &ExploratoryParams,
    progress: &dyn Progress,
) -> Result<ExploratoryReport> {
    check_trials(ep.trials)?;
    if !(ep.train_fraction > 0.0 && ep.train_fraction < 1.0) {
        return Err(Error::param(
            "train-fraction",
            "a fraction strictly between 0 and 1",
        ));
    }
    let rooms = rooms(set, classes);
    let k = classes.len();
    let room_labels: Vec<usize> = rooms.iter().map(|r| r.1).collect();
    let mut per_class = vec![0usize; k];
    for &c in &room_labels {
        per_class[c] += 1;
    }
    if let Some(c) = per_class.iter().position(|&n| n < 2) {
        return Err(Error::InvalidData(format!(
            "category `{}` has {} room(s): the protocol needs at least two per category (one to train, one to test)",
            classes.name(c),
            per_class[c]
        )));
    }
    let all_scans: Vec<&Scan> = rooms
        .iter()
        .flat_map(|r| r.0.iter().map(|&i| &set.scans[i]))
        .collect();
    let params = params_for_scans(params, &all_scans)?;
    progress.stage("describing scans", all_scans.len());
    let descriptions = describe_scans(&params.descriptor, &all_scans, progress)?;
    // Each room's descriptions, in room order.
    let mut at = 0;
    let per_room: Vec<&[Description]> = rooms
        .iter()
        .map(|r| {
            let d = &descriptions[at..at + r.0.len()];
            at += r.0.len();
            d
        })
        .collect();
    let (room_params, summaries) = match ep.decision {
        RoomDecision::Summary => {
            let summaries: Vec<Description> = per_room
                .iter()
                .map(|d| summarise_room(d))
                .collect::<Result<_>>()?;
            let p = TrainParams {
                descriptor: room_descriptor(&params.descriptor),
                ..params.clone()
            };
            (p, summaries)
        }
        RoomDecision::MajorityVote => (params.clone(), Vec::new()),
    };
    progress.stage("trials", ep.trials);
    let outcomes: Vec<(TrialOutcome, Confusion)> = (0..ep.trials)
        .into_par_iter()
        .map(|t| -> Result<(TrialOutcome, Confusion)> {
            let seed = SplitMix64::derive(ep.seed, t as u64).next_u64();
            let (train, test) = split_rooms(&room_labels, k, ep.train_fraction, seed);
            let mut confusion = Confusion::new(classes.clone());
            let fail = |e: Error| Error::InvalidData(format!("trial {t}: {e}"));
            match ep.decision {
                RoomDecision::Summary => {
                    let d: Vec<Description> = train.iter().map(|&r| summaries[r].clone()).collect();
                    let l: Vec<usize> = train.iter().map(|&r| room_labels[r]).collect();
                    let model = Model::train_descriptions(
                        &room_params,
                        classes.clone(),
                        &d,
                        &l,
                        &crate::NoProgress,
                    )
                    .map_err(fail)?;
                    for &r in &test {
                        confusion.add(room_labels[r], model.decide(&summaries[r])?);
                    }
                }
                RoomDecision::MajorityVote => {
                    let stride = ep.train_stride.max(1);
                    let mut d = Vec::new();
                    let mut l = Vec::new();
                    for &r in &train {
                        for desc in per_room[r].iter().step_by(stride) {
                            d.push(desc.clone());
                            l.push(room_labels[r]);
                        }
                    }
                    let model = Model::train_descriptions(
                        &params,
                        classes.clone(),
                        &d,
                        &l,
                        &crate::NoProgress,
                    )
                    .map_err(fail)?;
                    for &r in &test {
                        let mut votes = vec![0usize; k];
                        for desc in per_room[r] {
                            votes[model.decide(desc)?] += 1;
                        }
                        let best = (0..k).fold(0, |b, c| if votes[c] > votes[b] { c } else { b });
                        confusion.add(room_labels[r], best);
                    }
                }
            }
            progress.advance(1);
            Ok((
                TrialOutcome {
                    accuracy: confusion.overall_accuracy(),
                    mean_success_rate: confusion.mean_class_accuracy(),
                },
                confusion,
            ))
        })
        .collect::<Result<_>>()?;
    let pooled = Confusion::sum(outcomes.iter().map(|(_, c)| c))?
        .unwrap_or_else(|| Confusion::new(classes.clone()));
    let acc: Vec<f64> = outcomes.iter().map(|o| o.0.accuracy).collect();
    let msr: Vec<f64> = outcomes.iter().map(|o| o.0.mean_success_rate).collect();
    Ok(ExploratoryReport {
        classes: classes.names().to_vec(),
        rooms_per_class: per_class,
        decision: ep.decision,
        trials: outcomes.iter().map(|o| o.0).collect(),
        accuracy: mean_sd(&acc),
        mean_success_rate: mean_sd(&msr),
        confusion: (0..k)
            .map(|t| (0..k).map(|p| pooled.count(t, p)).collect())
            .collect(),
        seed: ep.seed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn room_splits_are_stratified_and_seeded() {
        let labels = [0, 0, 0, 0, 0, 1, 1, 1, 2, 2];
        let (tr, te) = split_rooms(&labels, 3, 0.8, 7);
        assert_eq!(tr.len() + te.len(), 10);
        let count = |v: &[usize], c| v.iter().filter(|&&r| labels[r] == c).count();
        assert_eq!((count(&tr, 0), count(&te, 0)), (4, 1));
        assert_eq!((count(&tr, 1), count(&te, 1)), (2, 1));
        assert_eq!((count(&tr, 2), count(&te, 2)), (1, 1));
        assert_eq!(split_rooms(&labels, 3, 0.8, 7), (tr, te));
    }

    #[test]
    fn room_summaries_score_votes_unless_told_and_single_scans_posteriors() {
        use crate::config::DescriptorConfig;
        use crate::pipeline::ClassifierSpec;
        use crate::spec::DescriptorChoice;
        let classes = ClassSet::new(vec!["a".into(), "b".into()]).unwrap();
        let hoc = TrainConfig {
            describe: DescriptorConfig {
                descriptor: Some(DescriptorChoice::Hoc),
                hoc_layer: 1,
                ..DescriptorConfig::default()
            },
            ..TrainConfig::default()
        };
        let score = |config: &TrainConfig, decision| {
            let (c, p) = room_laser_params(config, decision, &classes).unwrap();
            let ClassifierSpec::Svm(svm) = &p.classifier else {
                panic!("{:?}", p.classifier)
            };
            let grid = svm.search.as_ref().unwrap().cv_score;
            assert_eq!(
                c.cv_score,
                Some(grid),
                "the recorded configuration says what ran"
            );
            grid
        };
        assert_eq!(score(&hoc, RoomDecision::Summary), CvScore::Votes);
        assert_eq!(score(&hoc, RoomDecision::MajorityVote), CvScore::Posteriors);
        let told = TrainConfig {
            cv_score: Some(CvScore::Posteriors),
            ..hoc
        };
        assert_eq!(score(&told, RoomDecision::Summary), CvScore::Posteriors);
    }
}
