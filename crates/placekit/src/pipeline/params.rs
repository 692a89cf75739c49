//! Training settings: what each stage of a model is trained with ([`TrainParams`]: descriptor,
//! codebook, classifier, temporal integration) and the papers' presets.

use placekit_core::{Error, Result};
use placekit_laser::Scan;
use placekit_learn::adaboost::BoostParams;
use placekit_learn::kmeans::KMeansParams;
use placekit_learn::naive_bayes::NaiveBayesParams;
use placekit_learn::pca::Components;
use placekit_learn::som::SomParams;
use placekit_learn::svm::cross_validation::{CRule, CvScore, FoldScheme};
use placekit_learn::svm::{Kernel, PartKernel, SmoParams, SvmParams};
use placekit_temporal::{BayesFilterParams, WindowParams};
use placekit_vision::centrist::CentristParams;
use placekit_vision::decode::ImageLoader;
use placekit_vision::gist::GistParams;
use placekit_vision::pyramid::PyramidParams;
use serde::{Deserialize, Serialize};

use crate::describe::Descriptor;
use crate::features::FeatureSpec;

/// The C values a HoC linear SVM chooses among by cross-validation (Uršič et al. do not say
/// theirs; with group-aware folds the choice falls low, so the grid reaches 10^-3).
pub const HOC_C_GRID: [f64; 7] = [0.001, 0.01, 0.1, 1.0, 10.0, 100.0, 1000.0];

/// The power map of HoC counts before a laser SVM (the square root; docs/experiments.md).
pub const HOC_POWER: f32 = 0.5;

/// Which codebook turns a description into words.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum CodebookSpec {
    /// One k-means++ codebook per sub-window (needs spatial CENTRIST).
    PerWindowKMeans(KMeansParams),
    /// Optional PCA, then a self-organizing map: one word per frame (needs a global descriptor).
    Som {
        /// Map settings.
        som: SomParams,
        /// PCA before the map (`None`: the descriptor as it is).
        pca: Option<Components>,
    },
    /// No codebook: the description is one feature vector (for the SVM).
    Features(FeatureSpec),
}

impl CodebookSpec {
    /// The random seed of the codebook's training.
    pub fn seed(&self) -> u64 {
        match self {
            CodebookSpec::PerWindowKMeans(k) => k.seed,
            CodebookSpec::Som { som, .. } => som.seed,
            CodebookSpec::Features(_) => 0,
        }
    }
}

/// Which classifier, with its training settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum ClassifierSpec {
    /// Naive Bayes over codewords (needs a codebook).
    NaiveBayes(NaiveBayesParams),
    /// A one-vs-one SVM on feature vectors (needs `CodebookSpec::Features`).
    Svm(Box<SvmSpec>),
    /// Boosted decision stumps on feature vectors (Mozos et al. 2005; needs
    /// `CodebookSpec::Features`).
    Boost(BoostParams),
}

impl Default for ClassifierSpec {
    fn default() -> Self {
        ClassifierSpec::NaiveBayes(NaiveBayesParams::default())
    }
}

/// SVM training: the machine's settings and, optionally, a cross-validated grid for C and γ.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SvmSpec {
    /// Kernel, C, tolerance, weights, probability outputs (on: the temporal integrators
    /// need them).
    pub svm: SvmParams,
    /// Choose C and γ by k-fold cross-validation over this grid first.
    pub search: Option<GridSpec>,
    /// With a combination descriptor: one (kernel, weight) per part, for a sum of kernels
    /// (each part's γ normalised by its mean distance; the grid then searches one shared
    /// factor). Empty: the parts are concatenated and `svm`'s kernel reads them all.
    pub part_kernels: Vec<(PartKernel, f64)>,
}

/// A grid of C and γ values searched by k-fold cross-validation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self")]
pub struct GridSpec {
    /// C values (the paper's C = 100 alone, by default).
    pub cs: Vec<f64>,
    /// γ values (ignored by the linear and intersection kernels).
    pub gammas: Vec<f64>,
    /// γ values are multiples of 1 / d̄, d̄ the mean kernel distance (χ² or squared
    /// Euclidean) between training vectors, measured on up to 2 000 seeded pairs.
    pub relative_gamma: bool,
    /// Folds. By default, 5.
    pub folds: usize,
    /// How samples are dealt into the folds. By default, shuffled (files written before it
    /// existed read so); contiguous blocks for consecutive laser scans.
    #[serde(default)]
    pub fold_scheme: FoldScheme,
    /// What a validation scan or frame scores: the vote (by default; files written before
    /// the choice read so) or the arg max of the probabilities, the model's own decision.
    #[serde(default)]
    pub cv_score: CvScore,
    /// Which grid point is chosen: the best (by default; files written before the choice
    /// read so) or the smallest C within one standard error of it.
    #[serde(default)]
    pub c_rule: CRule,
}

placekit_core::postcard_layout!(GridSpec { cs: Vec<f64>, gammas: Vec<f64>, relative_gamma: bool, folds: usize } since { fold_scheme: FoldScheme::Shuffled, cv_score: CvScore::Votes, c_rule: CRule::Best });

impl GridSpec {
    /// C fixed, γ = 2^-4 .. 2^4 / d̄ (nine values around the mean distance).
    pub fn relative_gamma(c: f64) -> GridSpec {
        GridSpec {
            cs: vec![c],
            gammas: (-4..=4).map(|e| 2f64.powi(e)).collect(),
            relative_gamma: true,
            folds: 5,
            fold_scheme: FoldScheme::Shuffled,
            cv_score: CvScore::Votes,
            c_rule: CRule::Best,
        }
    }
}
impl Default for CodebookSpec {
    fn default() -> Self {
        CodebookSpec::PerWindowKMeans(KMeansParams::default())
    }
}

/// Everything training needs, with the VPC paper's defaults.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainParams {
    /// How images are read (pixel limit, optional resize). By default, full size, 100 Mpixel limit.
    pub image: ImageLoader,
    /// The descriptor. By default, spatial CENTRIST (Sobel, 4x4 grid, 256 bins).
    pub descriptor: Descriptor,
    /// The codebook. By default, k-means++ per sub-window, K = 50.
    pub codebook: CodebookSpec,
    /// The classifier. By default, naive Bayes with α = 1 and a uniform prior.
    pub classifier: ClassifierSpec,
    /// Temporal integration saved with the model. By default, the Bayesian filter, p_e = 0.99.
    pub temporal: TemporalModel,
    /// Also train on every training image mirrored left to right (placekit's augmentation,
    /// not the papers'; doubles the training set). By default, off.
    pub mirror_training: bool,
    /// Fit the evidence's temperature by cross-validation on the training frames (issue 27,
    /// item 2). By default, off (T = 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub calibration: Option<EvidenceCalibration>,
}

/// How the evidence's temperature is fitted: the training frames dealt into `folds` folds by
/// `fold_scheme` (blocks for runs of near-copies, shuffled for independent photographs); a
/// model trained without each fold gives that fold's log-likelihoods; the temperature
/// minimises their NLL (Guo et al. 2017, temperature scaling).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvidenceCalibration {
    /// Folds (at least 2).
    pub folds: usize,
    /// How frames are dealt into folds.
    pub fold_scheme: FoldScheme,
    /// Seed of a shuffled deal.
    pub seed: u64,
}

impl Default for TrainParams {
    fn default() -> Self {
        TrainParams {
            image: ImageLoader::default(),
            descriptor: Descriptor::SpatialCentrist(CentristParams::default()),
            codebook: CodebookSpec::default(),
            classifier: ClassifierSpec::default(),
            temporal: TemporalModel::default(),
            mirror_training: false,
            calibration: None,
        }
    }
}

/// The training path a [`TrainParams`] takes: which codebook feeds which classifier.
pub(super) enum Route<'a> {
    /// Feature vectors into boosted stumps.
    Boost(&'a FeatureSpec, &'a BoostParams),
    /// Feature vectors into an SVM.
    Svm(&'a FeatureSpec, &'a SvmSpec),
    /// Per-sub-window k-means codewords into naive Bayes.
    PerWindowKMeans(&'a KMeansParams, &'a NaiveBayesParams),
    /// A SOM's codewords (after an optional PCA) into naive Bayes.
    Som(&'a SomParams, Option<Components>, &'a NaiveBayesParams),
}

impl TrainParams {
    /// Checks every setting, and that the descriptor, codebook and classifier fit together,
    /// before any data is read: training calls it first, and the CLI before it lists a folder.
    /// Sizes that imply a memory use no machine has (`som:3000x3000`) are refused here.
    pub fn check(&self) -> Result<()> {
        self.image.check()?;
        self.descriptor.check()?;
        self.temporal.check()?;
        if let Some(c) = &self.calibration {
            placekit_core::check_count(
                "folds",
                c.folds,
                100,
                "at least two folds to calibrate on",
                "4 or 5",
            )?;
            if c.folds < 2 {
                return Err(Error::param(
                    "folds",
                    "calibrating the evidence needs two folds or more",
                ));
            }
        }
        match self.route()? {
            Route::Boost(_, boost) => boost.check_settings(),
            Route::Svm(_, svm) => svm.svm.smo.check(),
            Route::PerWindowKMeans(kp, _) if kp.k == 0 => Err(Error::param(
                "k",
                "the number of clusters must be at least 1",
            )),
            Route::PerWindowKMeans(..) => Ok(()),
            Route::Som(som, _, _) => som.check(),
        }
    }

    /// The pairing of descriptor, codebook and classifier, or the parameter error that says
    /// which one does not fit.
    pub(super) fn route(&self) -> Result<Route<'_>> {
        let nb = match (&self.codebook, &self.classifier) {
            (CodebookSpec::Features(spec), ClassifierSpec::Boost(boost)) => {
                return Ok(Route::Boost(spec, boost))
            }
            (CodebookSpec::Features(spec), ClassifierSpec::Svm(svm)) => {
                return Ok(Route::Svm(spec, svm))
            }
            (_, ClassifierSpec::Boost(_)) => {
                return Err(Error::param(
                    "classifier",
                    "boosting reads feature vectors: use no codebook",
                ))
            }
            (_, ClassifierSpec::Svm(_)) => {
                return Err(Error::param(
                    "classifier",
                    "an SVM reads feature vectors: use --codebook none (no codebook)",
                ))
            }
            (_, ClassifierSpec::NaiveBayes(nb)) => nb,
        };
        if self.descriptor.sense() == crate::describe::Sense::Laser {
            return Err(Error::param(
                "classifier",
                "laser features are for a boosted classifier (--classifier boost) or an SVM",
            ));
        }
        match (&self.descriptor, &self.codebook) {
            (_, CodebookSpec::Features(_)) => Err(Error::param(
                "codebook",
                "naive Bayes needs codewords: use a codebook (kmeans or som:SxS) or --classifier svm",
            )),
            (
                Descriptor::PyramidCentrist(_) | Descriptor::Crfh(_) | Descriptor::Combination(_),
                _,
            ) => Err(Error::param(
                "descriptor",
                "spatial-pyramid CENTRIST, CRFH and combinations are SVM descriptors: add --classifier svm:KERNEL",
            )),
            (
                Descriptor::SpatialCentrist(_) | Descriptor::SpatialSift(_),
                CodebookSpec::PerWindowKMeans(kp),
            ) => Ok(Route::PerWindowKMeans(kp, nb)),
            (Descriptor::GlobalCentrist(_) | Descriptor::Gist(_), CodebookSpec::Som { som, pca }) => {
                Ok(Route::Som(som, *pca, nb))
            }
            (Descriptor::SpatialCentrist(_) | Descriptor::SpatialSift(_), CodebookSpec::Som { .. }) => {
                Err(Error::param(
                    "codebook",
                    "a SOM quantizes one global signature per frame: use --descriptor gist or global-centrist",
                ))
            }
            (Descriptor::Mozos { .. } | Descriptor::Hoc { .. } | Descriptor::RoomSummary(_), _) => {
                Err(Error::param(
                    "codebook",
                    "laser features and room summaries are read without a codebook",
                ))
            }
            (_, CodebookSpec::PerWindowKMeans(_)) => Err(Error::param(
                "codebook",
                "per-window k-means needs spatial CENTRIST: use --descriptor spatial-centrist or --codebook som:SxS",
            )),
        }
    }

    /// The Temporal Bag-of-Words configuration: colour GIST with 4 scales of 6 orientations,
    /// PCA to 80, a `side x side` toroidal SOM, and a window of `window` frames (`None` = ∞).
    pub fn temporal_bag_of_words(side: usize, window: Option<usize>) -> Self {
        TrainParams {
            descriptor: Descriptor::Gist(GistParams {
                orientations: vec![6, 6, 6, 6],
                ..GistParams::default()
            }),
            codebook: CodebookSpec::Som {
                som: SomParams {
                    side,
                    ..SomParams::default()
                },
                pca: Some(Components::Count(80)),
            },
            temporal: TemporalModel::Window(WindowParams {
                length: window,
                ..WindowParams::default()
            }),
            ..TrainParams::default()
        }
    }

    /// The discriminative configuration: `descriptor` as one feature vector (with `features`),
    /// a one-vs-one SVM with `kernel` and C, γ chosen by 5-fold cross-validation over
    /// `search` when given, probability outputs for the Bayesian filter.
    pub fn svm(
        descriptor: Descriptor,
        features: FeatureSpec,
        kernel: Kernel,
        c: f64,
        search: Option<GridSpec>,
    ) -> Self {
        TrainParams {
            descriptor,
            codebook: CodebookSpec::Features(features),
            classifier: ClassifierSpec::Svm(Box::new(SvmSpec {
                svm: SvmParams {
                    smo: SmoParams {
                        kernel,
                        c,
                        ..SmoParams::default()
                    },
                    ..SvmParams::default()
                },
                search,
                part_kernels: Vec::new(),
            })),
            ..TrainParams::default()
        }
    }

    /// Spatial-pyramid CENTRIST (31 blocks, 40 principal components each, standardised, then
    /// every dimension scaled to [-1, 1]) with an RBF SVM, C = 100 and γ by 5-fold
    /// cross-validation over 2^-4..2^4 / d̄: the best single-descriptor configuration of
    /// `docs/experiments.md` (80.66 % on the 15-scene fixed split).
    pub fn pyramid_centrist_svm() -> Self {
        TrainParams::svm(
            Descriptor::PyramidCentrist(PyramidParams::default()),
            FeatureSpec {
                block_pca: Some(40),
                standardise: true,
                standardise_input: true,
                scale: true,
                ..FeatureSpec::default()
            },
            Kernel::Rbf { gamma: 1.0 },
            100.0,
            Some(GridSpec::relative_gamma(100.0)),
        )
    }

    /// The laser baseline of Mozos et al. (2005): the geometric features of each scan,
    /// boosted decision stumps (100 rounds, decision list ordered on validation data), the
    /// Bayesian filter over time. Validation and calibration folds are contiguous blocks of
    /// scans (consecutive scans are near-copies).
    pub fn mozos_adaboost() -> Self {
        TrainParams {
            descriptor: Descriptor::Mozos {
                features: placekit_laser::features::MozosParams::default(),
                sensor: None,
            },
            codebook: CodebookSpec::Features(FeatureSpec::default()),
            classifier: ClassifierSpec::Boost(BoostParams {
                fold_scheme: FoldScheme::Blocks,
                ..BoostParams::default()
            }),
            ..TrainParams::default()
        }
    }

    /// Uršič et al.'s system: the Histogram of Compositions of `layer` over `library` (the
    /// 36-region variant with `long_range`), the square root of every count, every dimension
    /// scaled to [-1, 1], a linear SVM
    /// with C chosen over 10^-3 .. 10^3 by 4-fold cross-validation on contiguous blocks of
    /// scans, scoring the probabilities' arg max, the smallest C within one standard error
    /// of the best; the Bayesian filter.
    pub fn hoc_linear_svm(
        library: placekit_laser::shop::PartLibrary,
        layer: usize,
        long_range: bool,
    ) -> Self {
        TrainParams::svm(
            Descriptor::Hoc {
                params: placekit_laser::hoc::HocParams {
                    layer,
                    long_range,
                    ..Default::default()
                },
                library: Box::new(library),
                sensor: None,
            },
            FeatureSpec {
                power: Some(HOC_POWER),
                scale: true,
                ..FeatureSpec::default()
            },
            Kernel::Linear,
            100.0,
            Some(GridSpec {
                cs: HOC_C_GRID.to_vec(),
                gammas: vec![1.0],
                relative_gamma: false,
                folds: 4,
                fold_scheme: FoldScheme::Blocks,
                cv_score: CvScore::Posteriors,
                c_rule: CRule::OneSe,
            }),
        )
    }

    /// For an SVM trained by SMO on `images` training images: (MB the precomputed kernel
    /// matrices need, the budget `--svm-cache-mb` allows). Above the budget the parts without
    /// a matrix are evaluated on the fly, correct but slower; callers may warn.
    pub fn svm_matrix_budget(&self, images: usize) -> Option<(f64, f64)> {
        let ClassifierSpec::Svm(spec) = &self.classifier else {
            return None;
        };
        if !matches!(spec.svm.solver, placekit_learn::svm::Solver::Smo) {
            return None;
        }
        let n = images * if self.mirror_training { 2 } else { 1 };
        let parts = spec.part_kernels.len().max(1);
        let mb = (parts * n * n * 4) as f64 / (1024.0 * 1024.0);
        Some((mb, spec.svm.smo.cache_mb))
    }

    /// The k-means settings, if the codebook is per-window k-means.
    pub fn kmeans_mut(&mut self) -> Option<&mut KMeansParams> {
        match &mut self.codebook {
            CodebookSpec::PerWindowKMeans(k) => Some(k),
            CodebookSpec::Som { .. } | CodebookSpec::Features(_) => None,
        }
    }
}
/// `params` with the laser descriptor set to the training scans' geometry (every scan must
/// share it).
pub(crate) fn params_for_scans(params: &TrainParams, scans: &[&Scan]) -> Result<TrainParams> {
    if params.descriptor.sense() != crate::describe::Sense::Laser {
        return Err(Error::param(
            "descriptor",
            "scans need a laser descriptor (e.g. --descriptor mozos)",
        ));
    }
    let first = scans
        .first()
        .ok_or_else(|| Error::InvalidData("no training scans".into()))?;
    let g = *first.geometry();
    if let Some((i, s)) = scans
        .iter()
        .enumerate()
        .find(|(_, s)| !s.geometry().matches(&g))
    {
        return Err(Error::InvalidData(format!(
            "training scan {i} has {}; scan 0 has {}: train on one sensor's scans",
            s.geometry().summary(),
            g.summary()
        )));
    }
    Ok(TrainParams {
        descriptor: params.descriptor.with_sensor(g),
        ..params.clone()
    })
}

/// How frames are integrated over time.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum TemporalModel {
    /// Each frame on its own.
    None,
    /// The VPC Bayesian filter (Sec. IV-B).
    BayesFilter(BayesFilterParams),
    /// The TBoW window of summed log-likelihoods with reset (Eq. 4).
    Window(WindowParams),
}

impl Default for TemporalModel {
    fn default() -> Self {
        TemporalModel::BayesFilter(BayesFilterParams::default())
    }
}

impl TemporalModel {
    /// Checks the settings.
    pub fn check(&self) -> Result<()> {
        match self {
            TemporalModel::None => Ok(()),
            TemporalModel::BayesFilter(f) => f.check(),
            TemporalModel::Window(w) => w.check(),
        }
    }

    /// True when the evaluator must reset the integrator at true place changes.
    pub fn wants_oracle_reset(&self) -> bool {
        matches!(
            self,
            TemporalModel::Window(WindowParams {
                reset: placekit_temporal::ResetMode::Oracle,
                ..
            })
        )
    }
}
