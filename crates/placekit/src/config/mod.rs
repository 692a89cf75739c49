//! A training run's settings as one flat document: the CLI's training flags, a TOML file
//! (`placekit train --config run.toml`) and, later, the Python package's keyword arguments.
//!
//! [`TrainConfig`] has one field per training flag, with the flag's name as its key
//! (`--som-epochs` is `som-epochs`, `--C` is `C`) and the flag's default as its default.
//! [`TrainConfig::to_params`] turns it into the library's [`TrainParams`], filling in the
//! defaults that depend on other choices (a codebook for the descriptor, the feature
//! transforms a kernel needs) and checking the result before any data is read. Unknown keys
//! are errors, so a typo in a configuration file never silently keeps a default.

mod class_choice;
mod descriptor_config;
#[cfg(feature = "cli")]
mod flag_parsers;
mod temporal_config;
mod train_settings;
mod unknown_keys;

use std::path::Path;

use placekit_core::{Error, Result};
use placekit_learn::adaboost::{BoostParams, RoundsSearch};
use placekit_learn::kmeans::KMeansParams;
use placekit_learn::naive_bayes::{NaiveBayesParams, Prior};
use placekit_learn::pca::Components;
use placekit_learn::som::{SomInit, SomParams, SomTraining};
use placekit_learn::svm::cross_validation::{CRule, CvScore, FoldScheme};
use placekit_learn::svm::{Kernel, PartKernel, SmoParams, Solver, SvmParams};
use placekit_vision::decode::ImageLoader;
use serde::{Deserialize, Serialize};

pub use class_choice::ClassChoice;
pub use descriptor_config::DescriptorConfig;
#[cfg(feature = "cli")]
pub use flag_parsers::{descriptor_name, named};
pub use temporal_config::TemporalConfig;
pub use train_settings::TrainSettings;
pub use unknown_keys::UnknownKeys;

use crate::spec::{
    as_string, BoostStructure, ClassifierChoice, CodebookChoice, CountOrNone, DescriptorChoice,
    GammaChoice, KernelChoice, PcaChoice, SolverChoice,
};
use crate::{
    ClassifierSpec, CodebookSpec, Descriptor, EvidenceCalibration, FeatureSpec, GridSpec, Model,
    Sense, SvmSpec, TemporalModel, TrainParams,
};

pub use crate::pipeline::{HOC_C_GRID, HOC_POWER};

/// Cross-validation folds where none are chosen (and no preset chooses them).
pub const DEFAULT_FOLDS: usize = 5;

/// The defaults the flags show (`--help`) and start from.
#[cfg(feature = "cli")]
fn d() -> TrainConfig {
    TrainConfig::default()
}

/// Every training setting, keyed as the CLI's flags: one flat document (a TOML file, a model's
/// recorded configuration, Python's keyword arguments), one type whose descriptor and
/// temporal settings are their own structs (flattened: their keys sit beside the others).
/// Each field is declared once: its doc comment is the flag's help, its `arg` attribute the
/// flag (the `cli` feature derives `clap::Args`), and the flag's default is read from
/// [`TrainConfig::default`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
#[serde(default, rename_all = "kebab-case")]
pub struct TrainConfig {
    /// The descriptor's settings (flattened: their keys sit beside the others).
    #[serde(flatten)]
    #[cfg_attr(feature = "cli", command(flatten))]
    pub describe: DescriptorConfig,
    /// Codebook: kmeans (one per sub-window, VPC), som:SxS (toroidal map, TBoW) or none (the
    /// SVM reads the descriptor itself). [default: none with an SVM, kmeans for spatial
    /// CENTRIST, som:10x10 otherwise]
    #[cfg_attr(feature = "cli", arg(long))]
    pub codebook: Option<CodebookChoice>,
    /// Classifier: nb (naive Bayes over codewords), svm:KERNEL with KERNEL one of chi2,
    /// rbf, linear, intersection (one-vs-one SVM with probability outputs), or boost (boosted
    /// decision stumps, a decision list; boost:ovr for one against the rest).
    /// [default: nb for images, boost for laser scans]
    #[cfg_attr(feature = "cli", arg(long))]
    pub classifier: Option<ClassifierChoice>,
    /// Boosting: rounds per binary classifier (the most, with --rounds-grid).
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().rounds))]
    pub rounds: usize,
    /// Boosting: choose the rounds among these by cross-validation (--folds folds).
    #[cfg_attr(feature = "cli", arg(long, value_delimiter = ','))]
    pub rounds_grid: Vec<usize>,
    /// Boosting: the decision list's order of classes (e.g. corridor,bathroom,living_room);
    /// without it the order is chosen on validation data.
    #[cfg_attr(feature = "cli", arg(long, value_delimiter = ','))]
    pub boost_order: Vec<String>,
    /// Boosting: folds of the cross-validation its probabilities are calibrated on (0: the
    /// training margins).
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().calibration_folds))]
    pub calibration_folds: usize,
    /// SVM: the box constraint C (Pronobis et al.: 100).
    #[serde(rename = "C")]
    #[cfg_attr(feature = "cli", arg(long = "C", alias = "c", default_value_t = d().svm_c))]
    pub svm_c: f64,
    /// SVM: γ of the χ² / RBF kernel, or `cv`: 5-fold cross-validation over 2^-4..2^4 / d̄
    /// (d̄ the mean kernel distance of the training vectors).
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().gamma))]
    pub gamma: GammaChoice,
    /// SVM: cross-validate over these γ values instead (absolute).
    #[cfg_attr(feature = "cli", arg(long, value_delimiter = ','))]
    pub gamma_grid: Vec<f64>,
    /// SVM: cross-validate over these C values too.
    #[cfg_attr(feature = "cli", arg(long, value_delimiter = ','))]
    pub c_grid: Vec<f64>,
    /// SVM: folds of the cross-validation. [default: 5; 4 for a laser HoC with no --c-grid]
    #[cfg_attr(feature = "cli", arg(long))]
    pub folds: Option<usize>,
    /// Cross-validation (SVM grid, boosting rounds, order and calibration): how samples are
    /// dealt into folds, `shuffled` or `blocks` (contiguous runs of each class: consecutive
    /// frames and scans are near-copies). [default: blocks for laser scans and for training
    /// on a sequence (sequence pairs), shuffled for image folders]
    #[cfg_attr(feature = "cli", arg(long))]
    pub folds_by: Option<FoldScheme>,
    /// SVM cross-validation: what a validation sample scores, `votes` (the one-vs-one
    /// winner) or `posteriors` (the arg max of the Platt probabilities, the model's own
    /// decision). [default: posteriors for laser scans, votes for images and for room
    /// summaries]
    #[cfg_attr(feature = "cli", arg(long))]
    pub cv_score: Option<CvScore>,
    /// SVM cross-validation: which grid point is chosen, `best` (the best accuracy) or
    /// `one-se` (the smallest C within one standard error of the folds' accuracies of the
    /// best: the most regularised of the near-equals). [default: one-se for laser scans,
    /// best for images]
    #[cfg_attr(feature = "cli", arg(long))]
    pub c_rule: Option<CRule>,
    /// SVM: per-class weights on C, in class order (libsvm's -wi).
    #[cfg_attr(feature = "cli", arg(long, value_delimiter = ','))]
    pub class_weights: Vec<f64>,
    /// SVM: solver, smo (any kernel), cd (dual coordinate descent, linear kernel only) or
    /// auto (cd for the kernel maps, smo otherwise).
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().svm_solver))]
    pub svm_solver: SolverChoice,
    /// SVM: order n of the kernel maps `svm:chi2-map` and `svm:intersection-map` (each value
    /// becomes 2n + 1; Vedaldi & Zisserman 2012), 0..=10.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().map_order))]
    pub map_order: u32,
    /// SVM: stopping tolerance of SMO (libsvm's -e).
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().svm_eps))]
    pub svm_eps: f64,
    /// SVM: memory budget in MB (libsvm's -m): the kernel-row cache of each binary machine,
    /// the training set's precomputed distance matrices (n² floats per kernel part, shared by
    /// all machines, folds and γ values) and, separately, the kernel values of the γ being
    /// trained (n² doubles). Parts that do not fit (the cheapest to evaluate first) are
    /// evaluated on the fly, which is slow for sparse CRFH: raise it for large training sets.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().svm_cache_mb))]
    pub svm_cache_mb: f64,
    /// SVM: turn off shrinking (libsvm's -h 0).
    #[cfg_attr(feature = "cli", arg(long))]
    pub no_shrinking: bool,
    /// SVM features: first raise every value to this power, sign kept (0.5: the Hellinger,
    /// square-root, map of a histogram; placekit's addition, not the papers'). With
    /// --descriptor combination: one value per part (1 = unchanged), or one value for every
    /// part read by an RBF or linear kernel. [default: none]
    #[cfg_attr(feature = "cli", arg(long, value_delimiter = ','))]
    pub power: Vec<f32>,
    /// SVM features: principal components per block (the CENTRIST journal paper: 40), or none.
    /// [default: 40 for pyramid-centrist with an RBF or linear kernel, none otherwise]
    #[cfg_attr(feature = "cli", arg(long))]
    pub block_pca: Option<CountOrNone>,
    /// SVM features: each block to zero mean and unit norm after the PCA.
    /// [default: on for pyramid-centrist with an RBF or linear kernel]
    #[cfg_attr(feature = "cli", arg(long))]
    pub standardise: Option<bool>,
    /// SVM features: each block to zero mean and unit norm before the PCA.
    /// [default: on for pyramid-centrist with an RBF or linear kernel]
    #[cfg_attr(feature = "cli", arg(long))]
    pub standardise_input: Option<bool>,
    /// SVM features: finally map every dimension to [-1, 1] over the training set (svm-scale);
    /// `--scale` alone means true.
    /// [default: on for pyramid-centrist with an RBF or linear kernel]
    #[cfg_attr(feature = "cli", arg(long, num_args = 0..=1, default_missing_value = "true"))]
    pub scale: Option<bool>,
    /// With --descriptor combination: one kernel per part (rbf, chi2, linear, intersection),
    /// summed; without it the parts are concatenated and --classifier's kernel reads them.
    #[cfg_attr(feature = "cli", arg(long, value_delimiter = ','))]
    pub combine_kernels: Vec<KernelChoice>,
    /// With --descriptor combination: per-part weights (of the kernels in a sum, else of the
    /// concatenated values).
    #[cfg_attr(feature = "cli", arg(long, value_delimiter = ','))]
    pub combine_weights: Vec<f64>,
    /// Codewords per sub-window (VPC: 50).
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().k))]
    pub k: usize,
    /// Cap on Lloyd iterations of k-means.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().max_iter))]
    pub max_iter: usize,
    /// Random seed (k-means++ seeding, SOM, splits).
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().seed))]
    pub seed: u64,
    /// PCA before the SOM: a number of components, a variance fraction (0..1) or `none`.
    /// [default: 80 for GIST, none for global CENTRIST]
    #[cfg_attr(feature = "cli", arg(long))]
    pub pca: Option<PcaChoice>,
    /// SOM training epochs.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().som_epochs))]
    pub som_epochs: usize,
    /// SOM training rule.
    #[serde(with = "as_string")]
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().som_training, value_parser = named::<SomTraining>(["online", "batch"])))]
    pub som_training: SomTraining,
    /// SOM initialisation.
    #[serde(with = "as_string")]
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().som_init, value_parser = named::<SomInit>(["samples", "pca"])))]
    pub som_init: SomInit,
    /// Naive Bayes additive smoothing (1 = Laplace).
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().alpha))]
    pub alpha: f64,
    /// Class prior of naive Bayes.
    #[serde(with = "as_string")]
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().prior, value_parser = named::<Prior>(["uniform", "empirical"])))]
    pub prior: Prior,
    /// The temporal integrator's settings (flattened).
    #[serde(flatten)]
    #[cfg_attr(feature = "cli", command(flatten))]
    pub temporal: TemporalConfig,
    /// Resize images to this width (bilinear, aspect kept) before describing them.
    #[cfg_attr(feature = "cli", arg(long))]
    pub width: Option<usize>,
    /// Also train on each training image mirrored left to right (augmentation; doubles the
    /// training set).
    #[cfg_attr(feature = "cli", arg(long))]
    pub mirror_training: bool,
    /// Calibrate the evidence: a temperature T (every log-likelihood divided by it), fitted
    /// to the held-out folds of a cross-validation on the training frames (--folds,
    /// --folds-by), stored in the model and read by every integrator. Costs --folds more
    /// trainings. (Left out of recorded configurations when off.)
    #[cfg_attr(feature = "cli", arg(long))]
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub calibrate: bool,
    /// Refuse images with more pixels than this.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().max_pixels))]
    pub max_pixels: u64,
    /// The document's keys that no setting claimed (always empty after
    /// [`TrainConfig::from_toml`], [`TrainConfig::from_toml_table`] or [`TrainConfig::read`]).
    #[serde(flatten)]
    #[cfg_attr(feature = "cli", arg(skip))]
    #[doc(hidden)]
    pub unknown: UnknownKeys,
}

impl Default for TrainConfig {
    fn default() -> Self {
        TrainConfig {
            describe: DescriptorConfig::default(),
            codebook: None,
            classifier: None,
            rounds: 100,
            rounds_grid: Vec::new(),
            boost_order: Vec::new(),
            calibration_folds: 3,
            svm_c: 100.0,
            gamma: GammaChoice::CrossValidated,
            gamma_grid: Vec::new(),
            c_grid: Vec::new(),
            folds: None,
            folds_by: None,
            cv_score: None,
            c_rule: None,
            class_weights: Vec::new(),
            svm_solver: SolverChoice::Auto,
            map_order: 1,
            svm_eps: 1e-3,
            svm_cache_mb: 100.0,
            no_shrinking: false,
            power: Vec::new(),
            block_pca: None,
            standardise: None,
            standardise_input: None,
            scale: None,
            combine_kernels: Vec::new(),
            combine_weights: Vec::new(),
            k: 50,
            max_iter: 100,
            seed: 0,
            pca: None,
            som_epochs: 20,
            som_training: SomTraining::Online,
            som_init: SomInit::Samples,
            alpha: 1.0,
            prior: Prior::Uniform,
            temporal: TemporalConfig::default(),
            width: None,
            mirror_training: false,
            calibrate: false,
            max_pixels: 100_000_000,
            unknown: UnknownKeys::default(),
        }
    }
}

fn invalid(name: &'static str, message: impl Into<String>) -> Error {
    Error::param(name, message)
}

/// The largest configuration file read (issue 29: a 100 MB TOML array took 2.5 GB).
pub const MAX_CONFIG_BYTES: u64 = 1 << 20;

/// The text of a configuration file (the flag `flag` names it), at most
/// [`MAX_CONFIG_BYTES`] read: `--config /dev/zero` must not read gigabytes.
pub fn read_config_text(path: &Path, flag: &'static str) -> Result<String> {
    let bound = placekit_core::bounded_read::Bound {
        what: "configuration file",
        bytes: MAX_CONFIG_BYTES,
    };
    placekit_core::bounded_read::read_text(path, bound).map_err(|e| match e {
        // A file that cannot be opened stays an I/O error; one that is not a configuration
        // is the flag's invalid value.
        e @ Error::Io { .. } => e,
        e => invalid(flag, e.to_string()),
    })
}

impl TrainConfig {
    /// Reads a TOML configuration file (keys as the flags, e.g. `codebook = "som:15x15"`,
    /// `C = 10`); an unknown key or a bad value is an invalid-parameter error naming the file,
    /// the line and the key.
    pub fn read(path: &Path) -> Result<TrainConfig> {
        let text = read_config_text(path, "config")?;
        TrainConfig::from_toml(&text)
            .map_err(|message| invalid("config", format!("{}: {message}", path.display())))
    }

    /// Parses a TOML document; the error is the parser's message (with the line and key).
    pub fn from_toml(text: &str) -> std::result::Result<TrainConfig, String> {
        let config: TrainConfig =
            toml::from_str(text).map_err(|e| e.to_string().trim_end().to_string())?;
        config.unknown.refuse(Some(text), TrainConfig::keys)?;
        Ok(config)
    }

    /// Reads settings given as TOML values (Python's keyword arguments, converted one by one):
    /// the same deserializer as a file's, so NaN and infinities reach the checks a flag meets
    /// (a JSON document cannot hold them); an unknown key or a bad value is an error naming it.
    pub fn from_toml_table(table: toml::Table) -> std::result::Result<TrainConfig, String> {
        let config: TrainConfig = toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| e.to_string().trim_end().to_string())?;
        config.unknown.refuse(None, TrainConfig::keys)?;
        Ok(config)
    }

    /// Every key of the document (sorted; `C` for `--C`).
    pub fn keys() -> Vec<String> {
        // Keys left out when they hold their default (so that recorded configurations keep
        // their bytes) are set to another value here, so that they are listed too.
        let mut every = TrainConfig::default();
        every.describe.hoc_borders = placekit_laser::hoc::RegionBorders::Soft;
        every.calibrate = true;
        match serde_json::to_value(every) {
            Ok(serde_json::Value::Object(map)) => map.keys().cloned().collect(),
            _ => Vec::new(),
        }
    }

    /// The configuration as a TOML document (every key, unset optional ones left out), which
    /// [`TrainConfig::from_toml`] reads back to the same configuration.
    pub fn to_toml(&self) -> Result<String> {
        toml::to_string(self).map_err(|e| Error::InvalidData(format!("cannot write TOML: {e}")))
    }

    /// This configuration (a file's) with the settings named in `given` (their TOML keys, e.g.
    /// `p-stay`) taken from `flags`: flags typed on a command line override a configuration
    /// file. The two are merged as TOML values, which keep NaN and infinities, so a value from
    /// the file meets the same validation as the same value given as a flag (a JSON merge
    /// turned `p-stay = nan` into "not set", i.e. the default 0.99; issue 29, class 6).
    pub fn overridden_by(&self, flags: &TrainConfig, given: &[String]) -> Result<TrainConfig> {
        let table = |c: &TrainConfig| -> Result<toml::Table> {
            toml::Table::try_from(c)
                .map_err(|e| Error::InvalidData(format!("cannot write TOML: {e}")))
        };
        let (mut merged, typed) = (table(self)?, table(flags)?);
        for key in given {
            match typed.get(key) {
                Some(v) => merged.insert(key.clone(), v.clone()),
                // A flag given without a value that TOML can hold (an unset option).
                None => merged.remove(key),
            };
        }
        let merged: TrainConfig = merged.try_into().map_err(|e: toml::de::Error| {
            invalid("config", e.to_string().trim_end().to_string())
        })?;
        merged
            .unknown
            .refuse(None, TrainConfig::keys)
            .map_err(|message| invalid("config", message))?;
        Ok(merged)
    }

    /// The same configuration for training on a sequence (consecutive frames of one run, as
    /// the sequence-pairs protocol does): cross-validation in contiguous blocks of each
    /// class's frames unless folds were chosen, since neighbouring frames are near-copies
    /// (the ground rule for every model selection on runs; issue 25, item 3).
    pub fn with_sequence_defaults(&self) -> TrainConfig {
        let mut c = self.clone();
        c.folds_by.get_or_insert(FoldScheme::Blocks);
        c
    }

    /// The same configuration with the laser defaults where nothing was chosen: Mozos
    /// features and boosting; for HoC, the square root of its counts and Uršič et al.'s
    /// linear SVM with C chosen among
    /// 10^-3 .. 10^3 by 4-fold cross-validation; folds of contiguous blocks (consecutive
    /// scans are near-copies, so shuffled folds would validate on copies of training scans)
    /// scoring the probabilities' arg max (the decision the model makes), the smallest C
    /// within one standard error of the best (blocks of one log give curves flat over C:
    /// on the 079 log +2.4 points at HoC layer 2, +1 to +5 for Mozos + HoC, none lost).
    pub fn with_laser_defaults(&self) -> TrainConfig {
        let mut c = self.clone();
        let d = *c.describe.descriptor.get_or_insert(DescriptorChoice::Mozos);
        c.folds_by.get_or_insert(FoldScheme::Blocks);
        c.cv_score.get_or_insert(CvScore::Posteriors);
        c.c_rule.get_or_insert(CRule::OneSe);
        let hoc_in_combination = d == DescriptorChoice::Combination
            && c.describe.combine.contains(&DescriptorChoice::Hoc);
        if c.classifier.is_none() {
            if d == DescriptorChoice::Hoc || hoc_in_combination {
                c.classifier = Some(ClassifierChoice::Svm(KernelChoice::Linear));
                if c.c_grid.is_empty() {
                    c.c_grid = HOC_C_GRID.to_vec();
                    c.folds.get_or_insert(4);
                }
            } else {
                c.classifier = Some(ClassifierChoice::Boost(BoostStructure::DecisionList));
            }
        }
        if d == DescriptorChoice::Hoc
            && matches!(c.classifier, Some(ClassifierChoice::Svm(_)))
            && c.power.is_empty()
        {
            // The square root of the counts before the [-1, 1] scaling (placekit's: on the
            // 079 log +4 to +11 points at layers 0-3, and a CV choice of C that transfers).
            c.power = vec![HOC_POWER];
        }
        if hoc_in_combination
            && matches!(c.classifier, Some(ClassifierChoice::Svm(_)))
            && c.power.is_empty()
        {
            // The same root on the HoC part of a combination (Mozos + HoC), the rest as it is.
            c.power = c
                .describe
                .combine
                .iter()
                .map(|&p| {
                    if p == DescriptorChoice::Hoc {
                        HOC_POWER
                    } else {
                        1.0
                    }
                })
                .collect();
        }
        c
    }

    /// The library's parameters, checked ([`TrainParams::check`]) before any data is read. A
    /// HoC descriptor reads its part library file here.
    pub fn to_params(&self) -> Result<TrainParams> {
        let descriptor = self.descriptor()?;
        let spatial = matches!(
            descriptor,
            Descriptor::SpatialCentrist(_) | Descriptor::SpatialSift(_)
        );
        let classifier = self.classifier()?;
        let svm = matches!(
            classifier,
            ClassifierSpec::Svm(_) | ClassifierSpec::Boost(_)
        );
        let kmeans = self.codebook == Some(CodebookChoice::KMeans)
            || (self.codebook.is_none() && spatial && !svm);
        let codebook = match self.codebook {
            Some(CodebookChoice::None) => self.features(&descriptor, &classifier)?,
            None if svm => self.features(&descriptor, &classifier)?,
            _ if kmeans => CodebookSpec::PerWindowKMeans(KMeansParams {
                k: self.k,
                max_iter: self.max_iter,
                seed: self.seed,
            }),
            choice => {
                let side = match choice {
                    Some(CodebookChoice::Som { side }) => side,
                    _ => CodebookChoice::DEFAULT_SOM_SIDE,
                };
                let pca = match self.pca {
                    Some(PcaChoice(choice)) => choice,
                    None if matches!(descriptor, Descriptor::Gist(_)) => {
                        Some(Components::Count(80))
                    }
                    None => None,
                };
                CodebookSpec::Som {
                    som: SomParams {
                        side,
                        epochs: self.som_epochs,
                        training: self.som_training,
                        init: self.som_init,
                        seed: self.seed,
                        ..SomParams::default()
                    },
                    pca,
                }
            }
        };
        let feature_flags = [
            (!self.power.is_empty(), "power"),
            (self.block_pca.is_some(), "block-pca"),
            (self.standardise.is_some(), "standardise"),
            (self.standardise_input.is_some(), "standardise-input"),
            (self.scale.is_some(), "scale"),
        ];
        if let Some(&(_, flag)) = feature_flags.iter().find(|(set, _)| *set) {
            if !matches!(codebook, CodebookSpec::Features(_)) {
                return Err(invalid(
                    flag,
                    "it shapes an SVM's feature vectors: it needs --classifier svm:KERNEL (or --codebook none)",
                ));
            }
            if matches!(classifier, ClassifierSpec::Boost(_)) {
                return Err(invalid(
                    flag,
                    "it shapes an SVM's feature vectors; boosted stumps read the features as they are",
                ));
            }
        }
        let params = TrainParams {
            image: ImageLoader {
                max_pixels: self.max_pixels,
                width: self.width,
            },
            descriptor,
            codebook,
            classifier,
            temporal: self.temporal()?.unwrap_or_default(),
            mirror_training: self.mirror_training,
            calibration: self.calibrate.then(|| EvidenceCalibration {
                folds: self.folds.unwrap_or(DEFAULT_FOLDS),
                fold_scheme: self.folds_by.unwrap_or_default(),
                seed: self.seed,
            }),
        };
        params.check()?;
        Ok(params)
    }

    /// The descriptor of `descriptor` and its settings.
    pub fn descriptor(&self) -> Result<Descriptor> {
        self.describe.descriptor()
    }

    /// `boost[:ovr]` and the boosting settings (a decision list's class order is set when
    /// the classes are known: [`TrainConfig::order_classes`]).
    fn boost(&self, structure: BoostStructure) -> Result<ClassifierSpec> {
        if !self.boost_order.is_empty() && structure == BoostStructure::OneVsRest {
            return Err(invalid(
                "boost-order",
                "--boost-order orders a decision list, not boost:ovr",
            ));
        }
        Ok(ClassifierSpec::Boost(BoostParams {
            rounds: self.rounds,
            multiclass: structure.multiclass(),
            rounds_search: (!self.rounds_grid.is_empty()).then(|| RoundsSearch {
                candidates: self.rounds_grid.clone(),
                folds: self.folds.unwrap_or(DEFAULT_FOLDS),
            }),
            calibration_folds: self.calibration_folds,
            seed: self.seed,
            fold_scheme: self.folds_by.unwrap_or_default(),
            ..BoostParams::default()
        }))
    }

    /// The configuration of a laser model (with the laser defaults where nothing was chosen)
    /// and its parameters for `classes` (the decision list's class order resolved): what
    /// `train --laser-log` and the laser protocols train with.
    pub fn laser_params(
        &self,
        classes: &placekit_core::ClassSet,
    ) -> Result<(TrainConfig, TrainParams)> {
        let config = self.with_laser_defaults();
        let mut params = config.to_params()?;
        config.order_classes(&mut params, classes)?;
        Ok((config, params))
    }

    /// Puts `boost-order`'s class names into `params`' decision list as class indices.
    pub fn order_classes(
        &self,
        params: &mut TrainParams,
        classes: &placekit_core::ClassSet,
    ) -> Result<()> {
        use placekit_learn::adaboost::MultiClass;
        if self.boost_order.is_empty() {
            return Ok(());
        }
        let order = self
            .boost_order
            .iter()
            .map(|n| {
                classes.index_of(n).ok_or_else(|| {
                    invalid(
                        "boost-order",
                        format!("`{n}` is not a class of [{}]", classes.names().join(", ")),
                    )
                })
            })
            .collect::<Result<Vec<usize>>>()?;
        if let ClassifierSpec::Boost(b) = &mut params.classifier {
            b.multiclass = MultiClass::DecisionList(Some(order));
        }
        Ok(())
    }

    fn classifier(&self) -> Result<ClassifierSpec> {
        let choice = self.classifier.unwrap_or(ClassifierChoice::NaiveBayes);
        if let ClassifierChoice::Boost(structure) = choice {
            return self.boost(structure);
        }
        if !self.boost_order.is_empty() || !self.rounds_grid.is_empty() {
            return Err(invalid(
                "classifier",
                "--boost-order and --rounds-grid set up boosting: add --classifier boost",
            ));
        }
        let ClassifierChoice::Svm(kernel_choice) = choice else {
            return Ok(ClassifierSpec::NaiveBayes(NaiveBayesParams {
                alpha: self.alpha,
                prior: self.prior,
            }));
        };
        let cross_validated = self.gamma == GammaChoice::CrossValidated;
        let gamma = match self.gamma {
            GammaChoice::CrossValidated => 1.0,
            GammaChoice::Value(g) => g,
        };
        let kernel = kernel_choice.kernel(gamma, self.map_order);
        kernel
            .check()
            .map_err(|e| invalid("map-order", e.to_string()))?;
        let part_kernels = self
            .combine_kernels
            .iter()
            .enumerate()
            .map(|(i, &choice)| {
                if choice.is_map() {
                    return Err(invalid(
                        "combine-kernels",
                        format!("`{choice}`: expected rbf, chi2, linear or intersection"),
                    ));
                }
                Ok((
                    part_kernel(choice.kernel(1.0, self.map_order)),
                    self.combine_weights.get(i).copied().unwrap_or(1.0),
                ))
            })
            .collect::<Result<Vec<_>>>()?;
        let has_gamma = kernel.gamma().is_some() || !part_kernels.is_empty();
        let cd = Solver::LinearDualCd {
            eps: 0.1,
            max_epochs: 1000,
        };
        let solver = match self.svm_solver {
            SolverChoice::Auto if kernel.feature_map().is_some() => cd,
            SolverChoice::Auto | SolverChoice::Smo => Solver::Smo,
            SolverChoice::Cd => cd,
        };
        let search = if !self.gamma_grid.is_empty() || !self.c_grid.is_empty() {
            Some(GridSpec {
                cs: if self.c_grid.is_empty() {
                    vec![self.svm_c]
                } else {
                    self.c_grid.clone()
                },
                gammas: if self.gamma_grid.is_empty() || !has_gamma {
                    vec![gamma]
                } else {
                    self.gamma_grid.clone()
                },
                relative_gamma: self.gamma_grid.is_empty()
                    && cross_validated
                    && has_gamma
                    && part_kernels.is_empty(),
                folds: self.folds.unwrap_or(DEFAULT_FOLDS),
                fold_scheme: self.folds_by.unwrap_or_default(),
                cv_score: self.cv_score.unwrap_or_default(),
                c_rule: self.c_rule.unwrap_or_default(),
            })
        } else if cross_validated && has_gamma {
            // A kernel sum already normalises each part's γ; the grid searches the shared factor.
            Some(GridSpec {
                folds: self.folds.unwrap_or(DEFAULT_FOLDS),
                fold_scheme: self.folds_by.unwrap_or_default(),
                cv_score: self.cv_score.unwrap_or_default(),
                c_rule: self.c_rule.unwrap_or_default(),
                relative_gamma: part_kernels.is_empty(),
                ..GridSpec::relative_gamma(self.svm_c)
            })
        } else {
            None
        };
        Ok(ClassifierSpec::Svm(Box::new(SvmSpec {
            svm: SvmParams {
                smo: SmoParams {
                    kernel,
                    c: self.svm_c,
                    eps: self.svm_eps,
                    cache_mb: self.svm_cache_mb,
                    shrinking: !self.no_shrinking,
                    ..SmoParams::default()
                },
                solver,
                class_weights: self.class_weights.clone(),
                probability: true,
                seed: self.seed,
            },
            search,
            part_kernels,
        })))
    }

    /// The temporal integrator the settings choose (`None`: none chosen, the model's own or
    /// the default).
    pub fn temporal(&self) -> Result<Option<TemporalModel>> {
        self.temporal.temporal()
    }

    /// `codebook = "none"`: the SVM's (or boosting's) feature settings.
    fn features(
        &self,
        descriptor: &Descriptor,
        classifier: &ClassifierSpec,
    ) -> Result<CodebookSpec> {
        if let (Descriptor::Combination(parts), ClassifierSpec::Svm(svm)) = (descriptor, classifier)
        {
            let kernels: Vec<PartKernel> = if svm.part_kernels.is_empty() {
                vec![part_kernel(svm.svm.smo.kernel); parts.len()]
            } else {
                svm.part_kernels.iter().map(|k| k.0).collect()
            };
            if kernels.len() != parts.len() {
                return Err(invalid(
                    "combine-kernels",
                    format!("{} kernels for {} parts", kernels.len(), parts.len()),
                ));
            }
            let powers: Vec<Option<f32>> = match self.power.as_slice() {
                [] => vec![None; parts.len()],
                &[p] => kernels
                    .iter()
                    .map(|k| (!k.is_histogram()).then_some(p))
                    .collect(),
                ps if ps.len() == parts.len() => ps.iter().map(|&p| Some(p)).collect(),
                ps => {
                    return Err(invalid(
                        "power",
                        format!(
                            "{} values for {} parts (give one, or one per part)",
                            ps.len(),
                            parts.len()
                        ),
                    ))
                }
            };
            return Ok(CodebookSpec::Features(FeatureSpec {
                parts: parts
                    .iter()
                    .zip(&kernels)
                    .zip(powers)
                    .map(|((d, &k), p)| FeatureSpec {
                        power: p.and_then(power_map),
                        ..part_features(d, k)
                    })
                    .collect(),
                part_weights: if svm.part_kernels.is_empty() {
                    self.combine_weights.iter().map(|&w| w as f32).collect()
                } else {
                    Vec::new()
                },
                ..FeatureSpec::default()
            }));
        }
        let pyramid = matches!(descriptor, Descriptor::PyramidCentrist(_));
        // Histogram kernels (χ², intersection) need the raw non-negative values.
        let histogram_kernel = matches!(
            classifier,
            ClassifierSpec::Svm(svm) if part_kernel(svm.svm.smo.kernel).is_histogram()
                || svm.svm.smo.kernel.feature_map().is_some()
        );
        // The journal paper's PCA and standardisation for RBF and linear kernels; histogram
        // kernels read the histograms themselves.
        let projected = pyramid && !histogram_kernel;
        // Laser features come in metres, square metres, counts and ratios: an SVM needs them
        // on one scale (svm-scale, as Uršič et al. ran libsvm).
        let laser_svm =
            descriptor.sense() == Sense::Laser && matches!(classifier, ClassifierSpec::Svm(_));
        let block_pca = match self.block_pca {
            None if projected => Some(40),
            None => None,
            Some(CountOrNone(k)) => k,
        };
        let power = match self.power.as_slice() {
            [] => None,
            &[p] => power_map(p),
            _ => {
                return Err(invalid(
                    "power",
                    "one value (several only with a combination)",
                ))
            }
        };
        Ok(CodebookSpec::Features(FeatureSpec {
            power,
            block_pca,
            standardise: self.standardise.unwrap_or(projected),
            standardise_input: self.standardise_input.unwrap_or(projected),
            scale: self.scale.unwrap_or(projected || laser_svm),
            ..FeatureSpec::default()
        }))
    }
}

/// The part kernel of an SVM kernel (the linear kind for the rest).
fn part_kernel(k: Kernel) -> PartKernel {
    match k {
        Kernel::Rbf { .. } => PartKernel::Rbf,
        Kernel::ChiSquare { .. } => PartKernel::ChiSquare,
        Kernel::Intersection => PartKernel::Intersection,
        _ => PartKernel::Linear,
    }
}

/// The feature settings a part of a combination gets: for RBF / linear kernels PCA 40 per
/// block and standardisation for spatial-pyramid CENTRIST, and [-1, 1] scaling for every
/// dense descriptor; histogram kernels read the raw histograms.
fn part_features(d: &Descriptor, kernel: PartKernel) -> FeatureSpec {
    match d {
        _ if kernel.is_histogram() || d.is_sparse() => FeatureSpec::default(),
        Descriptor::PyramidCentrist(_) => FeatureSpec {
            block_pca: Some(40),
            standardise: true,
            standardise_input: true,
            scale: true,
            ..FeatureSpec::default()
        },
        _ => FeatureSpec {
            scale: true,
            ..FeatureSpec::default()
        },
    }
}

/// The feature map of `power = p`: none for p = 1 (x^1 is x).
fn power_map(p: f32) -> Option<f32> {
    (p != 1.0).then_some(p)
}

impl Model {
    /// Records the configuration the model was trained with (saved in its file, printed by
    /// `describe-model --config`).
    pub fn record_config(&mut self, config: &TrainConfig) -> Result<()> {
        self.provenance.config = Some(config.to_toml()?);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::Integration;
    use placekit_laser::hoc::Alignment;

    #[test]
    fn the_default_configuration_is_the_default_training() {
        assert_eq!(
            TrainConfig::default().to_params().unwrap(),
            TrainParams::default()
        );
    }

    #[test]
    fn toml_round_trips_and_unknown_keys_or_bad_values_are_errors() {
        let c = TrainConfig::from_toml(
            "descriptor = \"gist\"\ncodebook = \"som:15\"\nintegrate = \"window:50\"\nC = 10.0\nsom-training = \"batch\"\npca = \"0.9\"\n",
        )
        .unwrap();
        assert_eq!(c.codebook, Some(CodebookChoice::Som { side: 15 }));
        assert_eq!(c.temporal.integrate, Some(Integration::Window(Some(50))));
        assert_eq!((c.svm_c, c.som_training), (10.0, SomTraining::Batch));
        let text = c.to_toml().unwrap();
        assert!(text.contains("codebook = \"som:15x15\""), "{text}");
        assert_eq!(TrainConfig::from_toml(&text).unwrap(), c);
        let e = TrainConfig::from_toml("codebok = \"kmeans\"\n").unwrap_err();
        assert!(e.contains("codebok"), "{e}");
        let e = TrainConfig::from_toml("codebook = \"som:3x4\"\n").unwrap_err();
        assert!(e.contains("a square map"), "{e}");
        assert!(TrainConfig::from_toml("k = \"fifty\"\n").is_err());
    }

    #[test]
    fn a_file_merged_with_flags_keeps_its_values_and_nan_meets_validation() {
        let file = TrainConfig::from_toml("p-stay = 0.9\nk = 8\nseed = 3\n").unwrap();
        let flags = TrainConfig {
            temporal: TemporalConfig {
                p_stay: Some(0.5),
                ..TemporalConfig::default()
            },
            k: 12,
            ..TrainConfig::default()
        };
        let merged = file.overridden_by(&flags, &["k".to_string()]).unwrap();
        assert_eq!(
            (merged.k, merged.temporal.p_stay, merged.seed),
            (12, Some(0.9), 3)
        );
        assert_eq!(file.overridden_by(&flags, &[]).unwrap(), file);
        // A file's NaN reaches the check the flag's NaN meets (it used to become "unset").
        let nan = TrainConfig::from_toml("p-stay = nan\n").unwrap();
        let merged = nan.overridden_by(&TrainConfig::default(), &[]).unwrap();
        assert!(merged.temporal.p_stay.is_some_and(f64::is_nan));
        let e = merged.to_params().unwrap_err().to_string();
        assert!(e.contains("p-stay") && e.contains("NaN"), "{e}");
        // Keyword settings (Python's) go through the same deserializer: the same NaN, the
        // same check; a file's document and its table read the same.
        let mut table = toml::Table::new();
        table.insert("p-stay".into(), toml::Value::Float(f64::NAN));
        let from_table = TrainConfig::from_toml_table(table).unwrap();
        assert_eq!(from_table.to_params().unwrap_err().to_string(), e);
        let text = "k = 8\nC = 10.0\ncodebook = \"som:12x12\"\ngist-orientations = [6, 6]\n";
        let table: toml::Table = toml::from_str(text).unwrap();
        assert_eq!(
            TrainConfig::from_toml_table(table).unwrap(),
            TrainConfig::from_toml(text).unwrap()
        );
        let mut unknown = toml::Table::new();
        unknown.insert("codebok".into(), toml::Value::String("kmeans".into()));
        let e = TrainConfig::from_toml_table(unknown).unwrap_err();
        assert!(e.contains("codebok"), "{e}");
    }

    #[test]
    fn choices_give_the_settings_they_name() {
        let gist_som = TrainConfig {
            describe: DescriptorConfig {
                descriptor: Some(DescriptorChoice::Gist),
                ..DescriptorConfig::default()
            },
            codebook: Some(CodebookChoice::Som { side: 12 }),
            ..TrainConfig::default()
        };
        match gist_som.to_params().unwrap().codebook {
            CodebookSpec::Som { som, pca } => {
                assert_eq!(som.side, 12);
                assert_eq!(pca, Some(Components::Count(80)));
            }
            other => panic!("{other:?}"),
        }
        let svm = rbf_svm_config();
        let p = svm.to_params().unwrap();
        assert!(
            matches!(&p.codebook, CodebookSpec::Features(f) if f.block_pca == Some(40) && f.scale)
        );
        let bad = TrainConfig {
            power: vec![0.5],
            ..TrainConfig::default()
        };
        assert!(bad.to_params().is_err());
    }

    /// SP-CENTRIST and an RBF SVM (γ by cross-validation).
    fn rbf_svm_config() -> TrainConfig {
        TrainConfig {
            describe: DescriptorConfig {
                descriptor: Some(DescriptorChoice::PyramidCentrist),
                ..DescriptorConfig::default()
            },
            classifier: Some(ClassifierChoice::Svm(KernelChoice::Rbf)),
            ..TrainConfig::default()
        }
    }

    #[test]
    fn training_on_a_sequence_validates_on_blocks_of_frames() {
        let svm = rbf_svm_config();
        let grid = |c: &TrainConfig| match c.to_params().unwrap().classifier {
            ClassifierSpec::Svm(s) => s.search.unwrap().fold_scheme,
            other => panic!("{other:?}"),
        };
        // An image folder keeps shuffled folds; a sequence's frames are dealt in blocks.
        assert_eq!(grid(&svm), FoldScheme::Shuffled);
        assert_eq!(grid(&svm.with_sequence_defaults()), FoldScheme::Blocks);
        // The user's choice stands.
        let told = TrainConfig {
            folds_by: Some(FoldScheme::Shuffled),
            ..svm
        };
        assert_eq!(grid(&told.with_sequence_defaults()), FoldScheme::Shuffled);
    }

    #[test]
    fn laser_defaults_use_group_aware_folds_and_the_hoc_presets() {
        // Mozos features: boosting whose folds are blocks of consecutive scans, as the preset.
        let classes = placekit_core::ClassSet::new(vec!["a".into(), "b".into()]).unwrap();
        let (c, p) = TrainConfig::default().laser_params(&classes).unwrap();
        assert_eq!(c.folds_by, Some(FoldScheme::Blocks));
        match (&p.classifier, &TrainParams::mozos_adaboost().classifier) {
            (ClassifierSpec::Boost(b), ClassifierSpec::Boost(preset)) => {
                assert_eq!(b.fold_scheme, FoldScheme::Blocks);
                assert_eq!(b.fold_scheme, preset.fold_scheme);
            }
            other => panic!("{other:?}"),
        }
        // HoC layer 1 (no library file): the square root, [-1, 1], a linear SVM with C from
        // 10^-3 by blocked folds scoring posteriors; images keep shuffled folds and votes.
        let hoc = TrainConfig {
            describe: DescriptorConfig {
                descriptor: Some(DescriptorChoice::Hoc),
                hoc_layer: 1,
                hoc_long_range: true,
                ..DescriptorConfig::default()
            },
            ..TrainConfig::default()
        };
        let (_, p) = hoc.laser_params(&classes).unwrap();
        assert!(
            matches!(&p.codebook, CodebookSpec::Features(f) if f.power == Some(HOC_POWER) && f.scale)
        );
        let ClassifierSpec::Svm(svm) = &p.classifier else {
            panic!("{:?}", p.classifier)
        };
        let grid = svm.search.as_ref().unwrap();
        assert_eq!(grid.cs, HOC_C_GRID);
        assert_eq!(
            (grid.fold_scheme, grid.cv_score, grid.folds),
            (FoldScheme::Blocks, CvScore::Posteriors, 4)
        );
        // The library's preset (`TrainParams::hoc_linear_svm`) searches the same grid the
        // same way: the two spellings of Uršič et al.'s system cannot drift apart.
        let library =
            placekit_laser::shop::PartLibrary::layer1_only(Default::default(), Default::default());
        match &TrainParams::hoc_linear_svm(library, 1, true).classifier {
            ClassifierSpec::Svm(preset) => assert_eq!(preset.search.as_ref(), Some(grid)),
            other => panic!("{other:?}"),
        }
        // The preset's 4 folds never override the user's.
        let eight = TrainConfig {
            folds: Some(8),
            ..hoc.clone()
        };
        let (c, p) = eight.laser_params(&classes).unwrap();
        assert_eq!(c.folds, Some(8));
        let ClassifierSpec::Svm(svm) = &p.classifier else {
            panic!("{:?}", p.classifier)
        };
        assert_eq!(svm.search.as_ref().unwrap().folds, 8);
        // The grid's rule: one-SE for scans, unless told; images keep the best point.
        assert_eq!(grid.c_rule, CRule::OneSe);
        let told = TrainConfig {
            c_rule: Some(CRule::Best),
            ..hoc.clone()
        };
        let (_, p) = told.laser_params(&classes).unwrap();
        let ClassifierSpec::Svm(svm) = &p.classifier else {
            panic!("{:?}", p.classifier)
        };
        assert_eq!(svm.search.as_ref().unwrap().c_rule, CRule::Best);
        let one_se =
            TrainConfig::from_toml(&format!("{}c-rule = \"one-se\"\n", hoc.to_toml().unwrap()))
                .unwrap();
        let (_, p) = one_se.laser_params(&classes).unwrap();
        let ClassifierSpec::Svm(svm) = &p.classifier else {
            panic!("{:?}", p.classifier)
        };
        assert_eq!(svm.search.as_ref().unwrap().c_rule, CRule::OneSe);
        assert!(TrainConfig::from_toml("c-rule = \"widest\"\n").is_err());
        let image = rbf_svm_config();
        let ClassifierSpec::Svm(svm) = image.to_params().unwrap().classifier else {
            panic!()
        };
        let grid = svm.search.unwrap();
        assert_eq!(
            (grid.fold_scheme, grid.cv_score, grid.c_rule),
            (FoldScheme::Shuffled, CvScore::Votes, CRule::Best)
        );
        // Mozos + HoC: a linear SVM over both, the root on the HoC part only.
        let both = TrainConfig {
            describe: DescriptorConfig {
                descriptor: Some(DescriptorChoice::Combination),
                combine: vec![DescriptorChoice::Mozos, DescriptorChoice::Hoc],
                hoc_layer: 1,
                ..DescriptorConfig::default()
            },
            ..TrainConfig::default()
        };
        let (c, both) = both.laser_params(&classes).unwrap();
        assert_eq!(
            c.classifier,
            Some(ClassifierChoice::Svm(KernelChoice::Linear))
        );
        assert_eq!(c.power, [1.0, HOC_POWER]);
        assert_eq!(both.descriptor.sense(), Sense::Laser);
        // A HoC descriptor's own settings.
        let Descriptor::Hoc {
            params, library, ..
        } = &p.descriptor
        else {
            panic!()
        };
        assert_eq!(params.align, Alignment::Points);
        assert_eq!(
            library.image.extent,
            placekit_laser::shop::image::LONG_RANGE_EXTENT
        );
    }
}
