//! An evaluation as one value: what to evaluate ([`EvalRequest`]: a model on a test folder,
//! on sequences or on scans, or a protocol that trains per fold) and what it found (an
//! [`Outcome`]: the text `placekit eval` prints, the sections `placekit report` draws), its
//! files (`--json`, `--plot`, `--map`, `--save-model`) written.
//!
//! The protocols are the papers': leave one group out (Wu et al. 2009, Sec. 5), random splits
//! (the scene benchmarks), sequence pairs (Pronobis et al. 2006, Sec. 5), exploratory and
//! single-shot room categorization (Uršič et al. 2013, Sec. 5; Mozos et al. 2005, Sec. VI).
//! A model run over labelled frames, images or scans, goes one road (its frames described, then the model's
//! integrator); only
//! the reports are the sense's.
//!
//! [`EvalRequest`] is at the same time the CLI's `eval` (and `report`) flags: with the `cli`
//! feature it derives `clap::Args`. Its doc comments are the flags' `--help` text, written for
//! a terminal (`DIR/<class>/*`, `path,label[,segment]`), hence the two rustdoc lints allowed.
#![allow(rustdoc::invalid_html_tags, rustdoc::broken_intra_doc_links)]

mod exports;
mod frame_runs;
mod fusion_runs;
mod image_protocols;
mod run_calibration;
mod scan_protocols;

use std::path::{Path, PathBuf};

use placekit_core::fsio::check_output;
use placekit_core::{Error, Result};
use placekit_eval::plot::check_path as check_plot;
use placekit_eval::report::Outcome;

use crate::config::{ClassChoice, TrainSettings};
use crate::progress::Progress;
use crate::scan_input::ScanInput;
use crate::spec::{ResetChoice, RoomDecision, WindowLength};
use crate::{model_file, summary};

pub use exports::{numbered, SequenceReport};
pub use frame_runs::draw_scan_map;
pub use run_calibration::RunCalibration;

/// A protocol that trains and tests per fold.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum Protocol {
    /// VPC protocol: DIR/<group>/<class>/*; train on all groups but one, test on it.
    LeaveOneGroupOut,
    /// DIR/train and DIR/test (or a seeded split of DIR): train, then test.
    TrainTest,
    /// The scene benchmarks' protocol: --splits random splits of all images (DIR/train and
    /// DIR/test pooled) with --train-per-class training images per class, the rest tested;
    /// mean and standard deviation over the splits.
    RandomSplits,
    /// Pronobis et al.: with two or more --sequence, train on each and test on every other
    /// (all ordered pairs); per-room averaged rates, per frame and with temporal integration.
    SequencePairs,
    /// Uršič et al.: with --laser-log DR folders, --trials random 80/20 splits of the rooms;
    /// each room decided from all its scans (--room-decision); accuracy and mean success
    /// rate, mean ± sd over trials.
    Exploratory,
    /// One decision per scan: train on --laser-log (with --split, the part --part names),
    /// test on --test-laser-log (or, with --split, the other part); with and without
    /// temporal integration along the test scans.
    SingleShot,
}

/// The defaults the flags show (`--help`) and start from.
#[cfg(feature = "cli")]
fn d() -> EvalRequest {
    EvalRequest::default()
}

/// What to evaluate, and how.
#[derive(Debug, Clone)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct EvalRequest {
    /// The model to evaluate (not with --protocol, which trains its own). Give it twice or
    /// more to fuse models (a camera model on --sequence, a laser model on --laser-log: the
    /// i-th sequence and the i-th log are one multi-modal tour) into one belief.
    #[cfg_attr(feature = "cli", arg(long, conflicts_with = "protocol"))]
    pub model: Vec<PathBuf>,
    /// Fusion: a model's class name -> the fused name, e.g. entrance_hall=corridor (frame
    /// labels are renamed the same way); the fused classes are those every model has.
    #[cfg_attr(feature = "cli", arg(long, value_delimiter = ','))]
    pub class_map: Vec<String>,
    /// Fusion: read the models, weights, class map and switch rate from this file (written
    /// by --save-fusion).
    #[cfg_attr(feature = "cli", arg(long, conflicts_with_all = ["model", "class_map"]))]
    pub fusion: Option<PathBuf>,
    /// Fusion: learn log-linear weights on the tours evaluated (training tours) and write
    /// the fusion file (models, weights, class map, switch rate).
    #[cfg_attr(feature = "cli", arg(long))]
    pub save_fusion: Option<PathBuf>,
    /// Fusion: learn the transitions (each class's mean dwell, where the robot goes when it
    /// leaves) from the tours' labels, smoothed towards the switch rate's sticky model; the
    /// filter, the smoother and the weights then use them, and --save-fusion keeps them.
    #[cfg_attr(feature = "cli", arg(long))]
    pub learn_transitions: bool,
    /// Fusion: the sticky model with this many place changes a second instead of the file's
    /// (and instead of its learned transitions) [default: 0.1005, p_stay 0.99 per 0.1 s].
    #[cfg_attr(feature = "cli", arg(long))]
    pub switch_rate: Option<f64>,
    /// Fusion: the senses (camera, laser) whose frames count by how informative they are (1 -
    /// the entropy of the frame's own posterior / ln K: a blurred view or a close-up moves the
    /// belief less); --save-fusion keeps the choice.
    #[cfg_attr(feature = "cli", arg(long, value_delimiter = ',', value_parser = ["camera", "laser"]))]
    pub entropy_weighting: Vec<String>,
    /// Test images (DIR/test/<class>/* or DIR/<class>/*), or the protocol's data.
    #[cfg_attr(feature = "cli", arg(long))]
    pub data: Option<PathBuf>,
    /// A labelled sequence (CSV path,label[,segment[,time]]; VPC label.txt; COLD places.lst):
    /// per-frame accuracy with and without the filter. Repeat it for several sequences (one
    /// per home): category accuracies are then averaged per sequence, sequences averaged,
    /// as in the VPC paper's Tables II and III.
    #[cfg_attr(feature = "cli", arg(long, conflicts_with = "data"))]
    pub sequence: Vec<PathBuf>,
    /// Train and test per fold with this protocol.
    #[cfg_attr(feature = "cli", arg(long, value_enum))]
    pub protocol: Option<Protocol>,
    /// With train-test on a folder that is not pre-split: the held-out fraction per class.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().holdout))]
    pub holdout: f64,
    /// With random-splits: how many splits (seeds --seed, --seed + 1, ...).
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().splits))]
    pub splits: usize,
    /// With random-splits: training images per class (15-scene: 100).
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().train_per_class))]
    pub train_per_class: usize,
    #[cfg_attr(feature = "cli", command(flatten))]
    #[allow(missing_docs)]
    pub classes: ClassChoice,
    #[cfg_attr(feature = "cli", command(flatten))]
    #[allow(missing_docs)]
    pub train: TrainSettings,
    /// Also write the results as JSON.
    #[cfg_attr(feature = "cli", arg(long))]
    pub json: Option<PathBuf>,
    /// With --protocol train-test: also save the model trained on the training part (the one
    /// the printed accuracy is of).
    #[cfg_attr(feature = "cli", arg(long))]
    pub save_model: Option<PathBuf>,
    /// With --sequence: draw the timeline (.png or .svg); with several sequences, one file
    /// per sequence named FILE-1.png, FILE-2.png, ...
    #[cfg_attr(feature = "cli", arg(long))]
    pub plot: Option<PathBuf>,
    /// Print the confusion matrix too.
    #[cfg_attr(feature = "cli", arg(long))]
    pub confusion: bool,
    /// With --sequence: evaluate windows of these lengths (e.g. 1,5,10,20,50,100,inf) on one
    /// pass of evidence, for each --sweep-reset, plus the Bayesian filter for comparison;
    /// the table (and --plot) shows accuracy against L (TBoW Fig. 2 and 4).
    #[cfg_attr(feature = "cli", arg(long, value_delimiter = ','))]
    pub sweep_window: Vec<WindowLength>,
    /// With --sequence or --laser-log (and single-shot): also decide every frame knowing the
    /// whole run, offline: the forward-backward marginals and Viterbi's path over the Bayes
    /// filter's transitions (the model's p_stay, else 0.99), each segment on its own.
    #[cfg_attr(feature = "cli", arg(long))]
    pub smooth: bool,
    /// Reset modes of the sweep.
    #[cfg_attr(
        feature = "cli",
        arg(long, value_delimiter = ',', default_values_t = d().sweep_reset)
    )]
    pub sweep_reset: Vec<ResetChoice>,
    #[cfg_attr(feature = "cli", command(flatten))]
    #[allow(missing_docs)]
    pub laser: ScanInput,
    /// Single-shot: the test scans (logs, DR files or folders).
    #[cfg_attr(feature = "cli", arg(long))]
    pub test_laser_log: Vec<PathBuf>,
    /// Single-shot: labels of the test CARMEN logs, in order.
    #[cfg_attr(feature = "cli", arg(long))]
    pub test_labels: Vec<PathBuf>,
    /// With laser scans that have poses: draw the map of the predicted category at every
    /// test scan pose over the scans' end points (.png or .svg).
    #[cfg_attr(feature = "cli", arg(long))]
    pub map: Option<PathBuf>,
    /// Exploratory: number of random splits.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().trials))]
    pub trials: usize,
    /// Exploratory: fraction of each category's rooms for training.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().train_fraction))]
    pub train_fraction: f64,
    /// Exploratory: summary (the mean and sd of a room's scan descriptors, classified once;
    /// Uršič et al.) or vote (every scan classified, majority vote; their Mozos baseline).
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().room_decision))]
    pub room_decision: RoomDecision,
}

impl Default for EvalRequest {
    /// The papers' protocols' settings: 30 % held out, 5 random splits of 100 training images
    /// per class, 1000 exploratory trials of 80 % of the rooms decided by their summary, and
    /// the sweep's three reset modes.
    fn default() -> Self {
        EvalRequest {
            model: Vec::new(),
            class_map: Vec::new(),
            fusion: None,
            save_fusion: None,
            learn_transitions: false,
            switch_rate: None,
            entropy_weighting: Vec::new(),
            data: None,
            sequence: Vec::new(),
            protocol: None,
            holdout: 0.3,
            splits: 5,
            train_per_class: 100,
            classes: ClassChoice::default(),
            train: TrainSettings::default(),
            json: None,
            save_model: None,
            plot: None,
            confusion: false,
            sweep_window: Vec::new(),
            smooth: false,
            sweep_reset: vec![ResetChoice::None, ResetChoice::Oracle, ResetChoice::Auto],
            laser: ScanInput::default(),
            test_laser_log: Vec::new(),
            test_labels: Vec::new(),
            map: None,
            trials: 1000,
            train_fraction: 0.8,
            room_decision: RoomDecision::Summary,
        }
    }
}

impl EvalRequest {
    /// The files the evaluation reads (none of its outputs may be one of them).
    pub fn inputs(&self) -> Vec<&Path> {
        let mut inputs: Vec<&Path> = self.sequence.iter().map(|p| p.as_path()).collect();
        inputs.extend(self.model.iter().map(|p| p.as_path()));
        inputs.extend(self.fusion.as_deref());
        inputs.extend(self.laser.laser_log.iter().map(|p| p.as_path()));
        inputs.extend(self.test_laser_log.iter().map(|p| p.as_path()));
        inputs
    }

    /// Whether the models run through one fused belief (several models, a fusion file, or a
    /// fusion's own options), rather than one model's stream.
    pub fn is_fusion_run(&self) -> bool {
        self.model.len() > 1
            || self.fusion.is_some()
            || self.save_fusion.is_some()
            || self.learn_transitions
            || !self.entropy_weighting.is_empty()
    }

    /// Checks, before any work, the output paths against the inputs, the options that would
    /// be silently ignored, and the counts of trials or splits (each trains a model).
    pub fn check(&self) -> Result<()> {
        let inputs = self.inputs();
        let files = |o: Option<&Path>| o.map_or(Ok(()), |p| check_output(p, &inputs));
        let plots = |o: Option<&Path>| o.map_or(Ok(()), |p| check_plot(p, &inputs));
        files(self.json.as_deref())?;
        files(self.save_model.as_deref())?;
        files(self.save_fusion.as_deref())?;
        plots(self.plot.as_deref())?;
        plots(self.map.as_deref())?;
        if self.map.is_some()
            && (!self.laser.is_given() || self.protocol == Some(Protocol::Exploratory))
        {
            return Err(Error::usage(
                "--map draws the test scans' poses: it needs --laser-log (images have no poses; exploratory decides whole rooms)",
            ));
        }
        if let Some(rate) = self.switch_rate {
            // Checked as a fusion file's own rate, and refused where no fusion would use it.
            placekit_temporal::stay_probability(rate, 0.0)?;
            if !self.is_fusion_run() {
                return Err(Error::usage(
                    "--switch-rate sets a fusion's transition model: it needs several --model or --fusion",
                ));
            }
        }
        self.train.settings.temporal.check()?;
        match self.protocol {
            Some(Protocol::Exploratory) => crate::exploratory::check_trials(self.trials)?,
            Some(Protocol::RandomSplits) => crate::experiment::check_splits(self.splits)?,
            _ => {}
        }
        Ok(())
    }
}

/// What the evaluation `r` finds, into `out` (what `eval` prints and `report` draws), its
/// files written. On an error, `out` keeps what was found before it (a figure, a map or a
/// JSON file that cannot be written loses nothing computed).
pub fn evaluate(r: &EvalRequest, out: &mut Outcome, progress: &dyn Progress) -> Result<()> {
    if r.save_model.is_some() && r.protocol != Some(Protocol::TrainTest) {
        return Err(Error::usage(
            "--save-model saves the one model of --protocol train-test (other protocols train one per fold)",
        ));
    }
    let laser = r.laser.is_given();
    match r.protocol {
        Some(Protocol::SequencePairs) => return image_protocols::sequence_pairs(out, r, progress),
        Some(Protocol::Exploratory | Protocol::SingleShot) if !laser => {
            return Err(Error::usage(
                "this protocol reads laser scans: give --laser-log",
            ));
        }
        Some(Protocol::Exploratory) => return scan_protocols::exploratory(out, r, progress),
        Some(Protocol::SingleShot) => return scan_protocols::single_shot(out, r, progress),
        Some(_) if laser => {
            return Err(Error::usage(
                "eval --laser-log needs --model (or --protocol single-shot / exploratory)",
            ))
        }
        Some(protocol) => return image_protocols::run(protocol, out, r, progress),
        None => {}
    }
    if r.is_fusion_run() {
        return fusion_runs::evaluate(out, r, progress);
    }
    let model_path = r.model.first().ok_or_else(|| {
        Error::usage(if laser {
            "eval --laser-log needs --model (or --protocol single-shot / exploratory)"
        } else {
            "eval needs --model (or --protocol to train per fold)"
        })
    })?;
    let bytes = crate::model_file::read_bytes(model_path)?;
    let mut model = model_file::from_bytes(&bytes, model_path)?;
    r.train.settings.temporal.apply_to(&mut model)?;
    out.set_model(summary::model_file(&model, model_path, &bytes));
    if !r.sequence.is_empty() || laser {
        return frame_runs::evaluate(out, &model, r, progress);
    }
    image_protocols::test_folder(out, &model, r, progress)
}

/// The flags' defaults are the structs' `Default` (declared once: `--help`, the CLI and Python
/// start from the same values).
#[cfg(all(test, feature = "cli"))]
mod tests {
    use super::*;
    use clap::{Args, Command, FromArgMatches};

    fn parsed<A: Args + FromArgMatches>() -> clap::error::Result<A> {
        let m = A::augment_args(Command::new("m")).get_matches_from(["m"]);
        A::from_arg_matches(&m)
    }

    #[test]
    fn eval_flags_default_to_the_requests_default() {
        let (flags, default) = (parsed::<EvalRequest>().unwrap(), EvalRequest::default());
        assert_eq!(format!("{flags:?}"), format!("{default:?}"));
    }

    #[test]
    fn laser_flags_default_to_the_inputs_default() {
        let (flags, default) = (parsed::<ScanInput>().unwrap(), ScanInput::default());
        assert_eq!(format!("{flags:?}"), format!("{default:?}"));
        assert_eq!(default.scan_stride, 1);
    }
}
