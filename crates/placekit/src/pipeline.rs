//! The trained pipeline and its training: descriptor -> codebook -> naive Bayes -> temporal
//! integration, in the two configurations of the papers and any mix of their parts.
//!
//! - **VPC** (Wu, Christensen & Rehg, IROS 2009, Sec. IV), the default: spatial CENTRIST of
//!   the Sobel image (4x4 sub-windows, 256 bins), one k-means++ codebook per sub-window
//!   (K = 50), naive Bayes over the 16 codewords (Laplace, uniform prior), Bayesian filter
//!   (p_e = 0.99).
//! - **Temporal Bag-of-Words** (Guillaume et al., VISAPP 2011, Sec. 3): one global signature
//!   per frame (GIST, reduced by PCA to 80 dimensions, or global CENTRIST), quantized by a
//!   toroidal self-organizing map into one word, naive Bayes (Laplace) per place, and the sum
//!   of log-likelihoods over the last L frames with reset.
//!
//! - **Discriminative** (Pronobis et al., IROS 2006; Wu & Rehg, PAMI 2011): a descriptor
//!   (CRFH, spatial-pyramid CENTRIST, or any other) as one feature vector, optionally PCA per
//!   block, classified by a one-vs-one SVM whose coupled probabilities feed the same temporal
//!   integrators (their logarithms stand in for the log-likelihoods, with a uniform prior).
//!
//! - **Laser** (Mozos, Stachniss & Burgard, ICRA 2005): the geometric features of one scan,
//!   no codebook, boosted decision stumps (a decision list or one against the rest) with
//!   calibrated probabilities, which feed the same temporal integrators; or the same features
//!   for an SVM.
//!
//! Every stage is an enum, so each system extends the model file instead of replacing it. Training is deterministic for a given seed whatever the thread count:
//! descriptors are pure functions of the images, codebooks are seeded from the seed (and the
//! sub-window index), sums run in a fixed order.

use placekit_core::{ClassSet, Error, GrayImage, Result, SplitMix64};
use placekit_eval::dataset::ImageSet;
use placekit_laser::Scan;
use placekit_learn::adaboost::{BoostParams, Boosted};
use placekit_learn::kmeans::{KMeans, KMeansParams};
use placekit_learn::naive_bayes::{CodewordNaiveBayes, NaiveBayesParams};
use placekit_learn::pca::{Components, Pca};
use placekit_learn::som::{Som, SomParams};
use placekit_learn::svm::cross_validation::{
    best, grid_search_prepared, CvScore, FoldScheme, Folds, GridPoint,
};
use placekit_learn::svm::kernel::MAX_SUM_PARTS;
use placekit_learn::svm::{
    Kernel, PartKernel, SmoParams, SumPart, Svm, SvmParams, VectorRef, Vectors,
};
use placekit_temporal::{BayesFilterParams, WindowParams};
use placekit_vision::centrist::CentristParams;
use placekit_vision::decode::ImageLoader;
use placekit_vision::gist::GistParams;
use placekit_vision::pyramid::PyramidParams;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

pub use crate::describe::{Describer, Description, Descriptor};
pub use crate::features::{FeatureMap, FeatureSpec};
use crate::progress::Progress;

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
}

placekit_core::postcard_layout!(GridSpec { cs: Vec<f64>, gammas: Vec<f64>, relative_gamma: bool, folds: usize } since { fold_scheme: FoldScheme::Shuffled, cv_score: CvScore::Votes });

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
        }
    }
}

/// The mean of `distance` over up to 2 000 seeded pairs of distinct training vectors
/// (`None` when it has no value or is 0).
fn mean_distance(
    x: &Vectors,
    seed: u64,
    distance: impl Fn(VectorRef, VectorRef) -> Option<f64>,
) -> Option<f64> {
    let n = x.len();
    if n < 2 {
        return None;
    }
    let mut g = SplitMix64::new(seed);
    let pairs = 2000.min(n * (n - 1) / 2);
    let mut sum = 0.0;
    for _ in 0..pairs {
        let a = g.below(n);
        let b = (a + 1 + g.below(n - 1)) % n;
        sum += distance(x.row(a), x.row(b))?;
    }
    Some(sum / pairs as f64).filter(|d| *d > 0.0)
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
        }
    }
}

/// The training path a [`TrainParams`] takes: which codebook feeds which classifier.
enum Route<'a> {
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
    fn route(&self) -> Result<Route<'_>> {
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
    /// scans, scoring the probabilities' arg max; the Bayesian filter.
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

/// The trained codebooks.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Quantizer {
    /// One k-means codebook per sub-window position (VPC Sec. IV-A).
    PerWindowKMeans(Vec<KMeans>),
    /// PCA (optional) then a SOM; the word is the best-matching unit (TBoW Sec. 3.2).
    Som {
        /// The projection, if any.
        pca: Option<Pca>,
        /// The map.
        som: Som,
    },
    /// No codewords: the feature vector an SVM reads.
    Features(FeatureMap),
}

/// The per-frame classifier.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Classifier {
    /// Naive Bayes over codewords (VPC Eq. 3; TBoW Eq. 2 with one word per frame).
    NaiveBayes(CodewordNaiveBayes),
    /// A one-vs-one SVM with probability outputs (Pronobis et al. 2006).
    Svm(Svm),
    /// Boosted decision stumps with calibrated probabilities (Mozos et al. 2005).
    Boost(Boosted),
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

/// What the model was trained on, for `describe-model` and reports.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// The placekit version that trained it.
    pub placekit_version: String,
    /// Codebook settings used.
    pub codebook: CodebookSpec,
    /// Classifier settings used (for an SVM, with the C and γ chosen).
    pub classifier: ClassifierSpec,
    /// Training images per class, in class order.
    pub images_per_class: Vec<usize>,
    /// The cross-validated accuracy at each grid point, when C and γ were searched.
    pub grid: Vec<GridPoint>,
    /// The training configuration as a TOML document (the `TrainConfig` of `config`), when
    /// the trainer recorded one (`placekit train` does; models of format 4 and older have
    /// none). `placekit describe-model --config` prints it, so the run can be repeated.
    pub config: Option<String>,
}

/// A trained place model: descriptor, codebooks, classifier, class names, temporal settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Model {
    pub(crate) classes: ClassSet,
    pub(crate) image: ImageLoader,
    pub(crate) descriptor: Descriptor,
    pub(crate) quantizer: Quantizer,
    pub(crate) classifier: Classifier,
    pub(crate) temporal: TemporalModel,
    pub(crate) provenance: Provenance,
}

/// Describes every file of `paths` in parallel (one describer per worker).
pub(crate) fn describe_files(
    descriptor: &Descriptor,
    loader: &ImageLoader,
    paths: &[&std::path::Path],
    progress: &dyn Progress,
) -> Result<Vec<Description>> {
    describe_files_as(descriptor, loader, paths, false, progress)
}

/// [`describe_files`] of the images or of their mirrors.
pub(crate) fn describe_files_as(
    descriptor: &Descriptor,
    loader: &ImageLoader,
    paths: &[&std::path::Path],
    mirror: bool,
    progress: &dyn Progress,
) -> Result<Vec<Description>> {
    describe_files_each(descriptor, loader, paths, mirror, progress)?
        .into_iter()
        .collect()
}

/// [`describe_files_as`] that goes on past unreadable files: one result per file.
pub(crate) fn describe_files_each(
    descriptor: &Descriptor,
    loader: &ImageLoader,
    paths: &[&std::path::Path],
    mirror: bool,
    progress: &dyn Progress,
) -> Result<Vec<Result<Description>>> {
    descriptor.check()?;
    Describer::new(descriptor)?;
    Ok(paths
        .par_iter()
        .map_init(
            || Describer::new(descriptor),
            |d, path| {
                let d = d.as_mut().map_err(|e| Error::InvalidData(e.to_string()))?;
                let out = d.describe_file_as(loader, path, mirror);
                progress.advance(1);
                out
            },
        )
        .collect())
}

/// Describes every scan in parallel (one describer per worker).
pub(crate) fn describe_scans(
    descriptor: &Descriptor,
    scans: &[&Scan],
    progress: &dyn Progress,
) -> Result<Vec<Description>> {
    descriptor.check()?;
    scans
        .par_iter()
        .enumerate()
        .map_init(
            || Describer::new(descriptor),
            |d, (i, scan)| {
                let d = d.as_mut().map_err(|e| Error::InvalidData(e.to_string()))?;
                let out = d
                    .describe_scan(scan)
                    .map_err(|e| Error::InvalidData(format!("scan {i}: {e}")));
                progress.advance(1);
                out
            },
        )
        .collect()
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

impl Model {
    /// Trains on an image set read from disk (images are read and described in parallel).
    pub fn train_set(
        params: &TrainParams,
        set: &ImageSet,
        progress: &dyn Progress,
    ) -> Result<Model> {
        Model::train_set_inner(params, set, false, progress).map(|(m, _)| m)
    }

    /// [`Model::train_set`] that skips the images it cannot read (a damaged JPEG, a missing
    /// file) instead of failing, and returns their errors beside the model. A class left
    /// without images is still an error.
    pub fn train_set_skipping_unreadable(
        params: &TrainParams,
        set: &ImageSet,
        progress: &dyn Progress,
    ) -> Result<(Model, Vec<Error>)> {
        Model::train_set_inner(params, set, true, progress)
    }

    fn train_set_inner(
        params: &TrainParams,
        set: &ImageSet,
        skip_unreadable: bool,
        progress: &dyn Progress,
    ) -> Result<(Model, Vec<Error>)> {
        params.check()?;
        progress.stage("describing training images", set.items.len());
        let all: Vec<&std::path::Path> = set.items.iter().map(|i| i.path.as_path()).collect();
        let mut skipped = Vec::new();
        let mut paths = Vec::with_capacity(all.len());
        let mut descriptions = Vec::with_capacity(all.len());
        let mut labels = Vec::with_capacity(all.len());
        let described =
            describe_files_each(&params.descriptor, &params.image, &all, false, progress)?;
        for ((d, item), path) in described.into_iter().zip(&set.items).zip(&all) {
            match d {
                Ok(d) => {
                    descriptions.push(d);
                    labels.push(item.class);
                    paths.push(*path);
                }
                Err(e) if skip_unreadable => skipped.push(e),
                Err(e) => return Err(e),
            }
        }
        if params.mirror_training {
            progress.stage("describing mirrored training images", paths.len());
            descriptions.extend(describe_files_as(
                &params.descriptor,
                &params.image,
                &paths,
                true,
                progress,
            )?);
            labels.extend_from_within(..);
        }
        let model = Model::train_descriptions(
            params,
            set.classes.clone(),
            &descriptions,
            &labels,
            progress,
        )?;
        Ok((model, skipped))
    }

    /// Trains on in-memory grey images with their class indices.
    pub fn train_images(
        params: &TrainParams,
        classes: ClassSet,
        images: &[(GrayImage, usize)],
        progress: &dyn Progress,
    ) -> Result<Model> {
        params.check()?;
        progress.stage("describing training images", images.len());
        let descriptions: Vec<Description> = images
            .par_iter()
            .map_init(
                || Describer::new(&params.descriptor),
                |d, (img, _)| {
                    let d = d.as_mut().map_err(|e| Error::InvalidData(e.to_string()))?;
                    let out = d.describe_gray(img);
                    progress.advance(1);
                    out
                },
            )
            .collect::<Result<_>>()?;
        let labels: Vec<usize> = images.iter().map(|(_, c)| *c).collect();
        Model::train_descriptions(params, classes, &descriptions, &labels, progress)
    }

    /// Trains on laser scans with their class indices. Every scan must have the first one's
    /// beam geometry, which the model then requires of the scans it classifies.
    pub fn train_scans(
        params: &TrainParams,
        classes: ClassSet,
        scans: &[&Scan],
        labels: &[usize],
        progress: &dyn Progress,
    ) -> Result<Model> {
        let params = params_for_scans(params, scans)?;
        params.check()?;
        progress.stage("describing training scans", scans.len());
        let descriptions = describe_scans(&params.descriptor, scans, progress)?;
        Model::train_descriptions(&params, classes, &descriptions, labels, progress)
    }

    /// Trains from descriptions already computed with `params.descriptor`.
    pub fn train_descriptions(
        params: &TrainParams,
        classes: ClassSet,
        descriptions: &[Description],
        labels: &[usize],
        progress: &dyn Progress,
    ) -> Result<Model> {
        if descriptions.len() != labels.len() {
            return Err(Error::InvalidData(
                "one label per description is needed".into(),
            ));
        }
        if let Some(&bad) = labels.iter().find(|&&l| l >= classes.len()) {
            return Err(Error::InvalidData(format!(
                "label {bad} outside {} classes",
                classes.len()
            )));
        }
        if classes.len() < 2 {
            return Err(Error::InvalidData(format!(
                "training needs two classes or more, got {}: a model of one class would answer it for every frame with posterior 1",
                match classes.names().first() {
                    Some(c) => format!("only `{c}`"),
                    None => "none".into(),
                }
            )));
        }
        let mut images_per_class = vec![0usize; classes.len()];
        for &l in labels {
            images_per_class[l] += 1;
        }
        if let Some(c) = images_per_class.iter().position(|&n| n == 0) {
            return Err(Error::InvalidData(format!(
                "class `{}` has no training images",
                classes.name(c)
            )));
        }
        let route = params.route()?;
        params.check()?;
        let data = (classes, descriptions, labels, images_per_class);
        let (nb_params, quantizer) = match route {
            Route::Boost(spec, boost) => return train_boost(params, spec, boost, data, progress),
            Route::Svm(spec, svm) => return train_svm(params, spec, svm, data, progress),
            Route::PerWindowKMeans(kp, nb) => (
                nb,
                train_per_window(params.descriptor.blocks(), kp, descriptions, progress)?,
            ),
            Route::Som(som, pca, nb) => (nb, train_som(som, pca, descriptions, progress)?),
        };
        let (classes, descriptions, labels, images_per_class) = data;
        let words: Vec<u32> = descriptions
            .iter()
            .map(|d| quantize(&quantizer, d))
            .collect::<Result<Vec<Vec<u32>>>>()?
            .concat();
        let nb =
            CodewordNaiveBayes::fit(nb_params, &classes, &codewords(&quantizer), &words, labels)?;
        Ok(Model::assemble(
            params,
            (classes, quantizer, Classifier::NaiveBayes(nb)),
            params.classifier.clone(),
            images_per_class,
            Vec::new(),
        ))
    }

    /// A trained model of `params`' settings with its trained parts, recording the classifier
    /// settings used (`used`: with the chosen C and γ for an SVM) and the grid searched.
    fn assemble(
        params: &TrainParams,
        (classes, quantizer, classifier): (ClassSet, Quantizer, Classifier),
        used: ClassifierSpec,
        images_per_class: Vec<usize>,
        grid: Vec<GridPoint>,
    ) -> Model {
        Model {
            classes,
            image: params.image.clone(),
            descriptor: params.descriptor.clone(),
            quantizer,
            classifier,
            temporal: params.temporal.clone(),
            provenance: Provenance {
                placekit_version: env!("CARGO_PKG_VERSION").to_string(),
                codebook: params.codebook.clone(),
                classifier: used,
                images_per_class,
                grid,
                config: None,
            },
        }
    }

    /// The class names, in the order of all per-class outputs.
    pub fn classes(&self) -> &ClassSet {
        &self.classes
    }

    /// How this model reads images.
    pub fn image_loader(&self) -> &ImageLoader {
        &self.image
    }

    /// Replaces the image loader (e.g. a different pixel limit on a robot).
    pub fn set_image_loader(&mut self, loader: ImageLoader) {
        self.image = loader;
    }

    /// The descriptor settings.
    pub fn descriptor(&self) -> &Descriptor {
        &self.descriptor
    }

    /// The codebooks.
    pub fn quantizer(&self) -> &Quantizer {
        &self.quantizer
    }

    /// The frame classifier.
    pub fn classifier(&self) -> &Classifier {
        &self.classifier
    }

    /// The temporal integration saved with the model.
    pub fn temporal(&self) -> &TemporalModel {
        &self.temporal
    }

    /// Replaces the temporal integration (another p_e, a window, none).
    pub fn set_temporal(&mut self, temporal: TemporalModel) -> Result<()> {
        temporal.check()?;
        self.temporal = temporal;
        Ok(())
    }

    /// Training provenance.
    pub fn provenance(&self) -> &Provenance {
        &self.provenance
    }

    /// A fresh describer for this model.
    pub fn describer(&self) -> Result<Describer> {
        Describer::new(&self.descriptor)
    }

    /// Codeword indices of a description (16 for spatial CENTRIST, 1 for a SOM; an error for
    /// an SVM model, which has no codewords).
    pub fn encode(&self, description: &Description) -> Result<Vec<u32>> {
        quantize(&self.quantizer, description)
    }

    /// ln P(Z | c) for every class, from codeword indices (naive Bayes models).
    pub fn log_likelihood(&self, words: &[u32], out: &mut [f64]) -> Result<()> {
        match &self.classifier {
            Classifier::NaiveBayes(nb) => nb.log_likelihood(words, out),
            Classifier::Svm(_) | Classifier::Boost(_) => Err(Error::InvalidData(
                "this model has no codewords: use description_log_likelihood".into(),
            )),
        }
    }

    /// ln P(c), the classifier's class prior (uniform for an SVM, whose coupled
    /// probabilities already carry the training set's class frequencies).
    pub fn log_prior(&self) -> std::borrow::Cow<'_, [f64]> {
        match &self.classifier {
            Classifier::NaiveBayes(nb) => nb.log_prior().into(),
            Classifier::Svm(s) => vec![-(s.classes() as f64).ln(); s.classes()].into(),
            Classifier::Boost(b) => vec![-(b.classes() as f64).ln(); b.classes()].into(),
        }
    }

    /// The normalised log-posterior ln P(c | Z) from the log-likelihoods (prior included).
    pub fn log_posterior(&self, log_likelihood: &[f64]) -> Vec<f64> {
        let mut post: Vec<f64> = log_likelihood
            .iter()
            .zip(self.log_prior().iter())
            .map(|(l, p)| l + p)
            .collect();
        placekit_core::logspace::normalise_log(&mut post);
        post
    }

    /// ln P(Z | c) for every class, of a description. For an SVM: the logarithms of its
    /// coupled class probabilities (floored at 1e-12), which the temporal integrators then
    /// treat as likelihoods under a uniform prior.
    pub fn description_log_likelihood(&self, description: &Description) -> Result<Vec<f64>> {
        let mut ll = vec![0.0; self.classes.len()];
        self.description_log_likelihood_into(description, &mut ll)?;
        Ok(ll)
    }

    /// [`Model::description_log_likelihood`] of many descriptions, in parallel. An SVM takes
    /// them in batches (its dense support vectors are then read once per tile of frames, not
    /// once per frame); the values are the per-frame ones.
    pub fn descriptions_log_likelihoods(
        &self,
        descriptions: &[Description],
    ) -> Result<Vec<Vec<f64>>> {
        match (&self.quantizer, &self.classifier) {
            (Quantizer::Features(fm), Classifier::Svm(svm)) => {
                let chunks: Vec<Vec<Vec<f64>>> = descriptions
                    .par_chunks(SVM_BATCH)
                    .map(|chunk| -> Result<Vec<Vec<f64>>> {
                        let x = fm.vectors(chunk)?;
                        let rows: Vec<_> = (0..x.len()).map(|i| x.row(i)).collect();
                        Ok(svm
                            .probabilities_batch(&rows)?
                            .into_iter()
                            .map(|p| p.into_iter().map(|p| p.max(1e-12).ln()).collect())
                            .collect())
                    })
                    .collect::<Result<_>>()?;
                Ok(chunks.into_iter().flatten().collect())
            }
            _ => descriptions
                .par_iter()
                .map(|d| self.description_log_likelihood(d))
                .collect(),
        }
    }

    /// [`Model::description_log_likelihood`] into a buffer of one value per class.
    pub fn description_log_likelihood_into(
        &self,
        description: &Description,
        out: &mut [f64],
    ) -> Result<()> {
        match (&self.quantizer, &self.classifier) {
            (Quantizer::Features(fm), Classifier::Svm(svm)) => {
                let p = fm.with_vector(description, |v| svm.probabilities(v))??;
                out.iter_mut()
                    .zip(p)
                    .for_each(|(o, p)| *o = p.max(1e-12).ln());
                Ok(())
            }
            (Quantizer::Features(fm), Classifier::Boost(b)) => {
                let p = fm.with_vector(description, |v| b.probabilities(v.values()))??;
                out.iter_mut()
                    .zip(p)
                    .for_each(|(o, p)| *o = p.max(1e-12).ln());
                Ok(())
            }
            _ => {
                let words = self.encode(description)?;
                self.log_likelihood(&words, out)
            }
        }
    }

    /// The SVM's one-vs-one vote winner for a description (libsvm's prediction without
    /// probabilities), or `None` for a naive Bayes model.
    pub fn svm_vote(&self, description: &Description) -> Result<Option<usize>> {
        match (&self.quantizer, &self.classifier) {
            (Quantizer::Features(fm), Classifier::Svm(svm)) => {
                Ok(Some(fm.with_vector(description, |v| svm.predict(v))?))
            }
            _ => Ok(None),
        }
    }

    /// The frame classifier's own decision for a description: the SVM's one-vs-one vote, the
    /// boosted classifier's decision list or arg max of margins; `None` for naive Bayes (whose
    /// decision is the arg max of the posterior).
    pub fn classifier_decision(&self, description: &Description) -> Result<Option<usize>> {
        match (&self.quantizer, &self.classifier) {
            (Quantizer::Features(fm), Classifier::Boost(b)) => Ok(Some(
                fm.with_vector(description, |v| b.predict(v.values()))??,
            )),
            _ => self.svm_vote(description),
        }
    }

    /// The frame classifier's decision for a description: [`Model::classifier_decision`]
    /// where the classifier has its own, else the arg max of the posterior.
    pub fn decide(&self, description: &Description) -> Result<usize> {
        match self.classifier_decision(description)? {
            Some(c) => Ok(c),
            None => {
                let ll = self.description_log_likelihood(description)?;
                Ok(placekit_core::logspace::arg_max(&self.log_posterior(&ll)))
            }
        }
    }

    /// Checks internal consistency (used after loading a file).
    pub fn validate(&self) -> Result<()> {
        self.descriptor.check()?;
        self.temporal.check()?;
        match (&self.descriptor, &self.quantizer) {
            (
                d @ (Descriptor::SpatialCentrist(_) | Descriptor::SpatialSift(_)),
                Quantizer::PerWindowKMeans(cb),
            ) => {
                let (windows, bins) = d.blocks();
                cb.iter().try_for_each(KMeans::validate)?;
                if cb.len() != windows || cb.iter().any(|k| k.dim() != bins || k.k() == 0) {
                    return Err(Error::InvalidData(
                        "the codebooks do not match the descriptor".into(),
                    ));
                }
            }
            (
                d @ (Descriptor::GlobalCentrist(_) | Descriptor::Gist(_)),
                Quantizer::Som { pca, som },
            ) => {
                let len = d.len();
                som.validate()?;
                if let Some(p) = pca {
                    p.validate()?;
                }
                let into_som = match pca {
                    Some(p) if p.dim() != len => {
                        return Err(Error::InvalidData(
                            "the PCA does not match the descriptor".into(),
                        ))
                    }
                    Some(p) => p.k(),
                    None => len,
                };
                if som.dim() != into_som {
                    return Err(Error::InvalidData(
                        "the SOM does not match the descriptor".into(),
                    ));
                }
            }
            (d, Quantizer::Features(fm)) => {
                fm.validate(d)?;
                if fm.input_len() != d.len() || fm.is_sparse() != d.is_sparse() {
                    return Err(Error::InvalidData(
                        "the feature map does not match the descriptor".into(),
                    ));
                }
            }
            _ => {
                return Err(Error::InvalidData(
                    "the codebook does not fit the descriptor".into(),
                ))
            }
        }
        match (&self.classifier, &self.quantizer) {
            (Classifier::NaiveBayes(nb), q) if !matches!(q, Quantizer::Features(_)) => {
                nb.validate()?;
                if nb.codewords() != codewords(q).as_slice() || nb.classes() != self.classes.len() {
                    return Err(Error::InvalidData(
                        "the classifier does not match the codebooks or classes".into(),
                    ));
                }
            }
            (Classifier::Boost(b), Quantizer::Features(fm)) => {
                b.validate()?;
                if b.classes() != self.classes.len() || b.dim() != fm.dim() || fm.is_sparse() {
                    return Err(Error::InvalidData(
                        "the boosted classifier does not match the features or classes".into(),
                    ));
                }
            }
            (Classifier::Svm(svm), Quantizer::Features(fm)) => {
                svm.validate()?;
                if svm.classes() != self.classes.len()
                    || svm.dim() != fm.dim()
                    || !svm.has_probabilities()
                {
                    return Err(Error::InvalidData(
                        "the SVM does not match the features or classes".into(),
                    ));
                }
            }
            _ => {
                return Err(Error::InvalidData(
                    "the classifier does not fit the codebook".into(),
                ))
            }
        }
        Ok(())
    }
}

fn train_per_window(
    (windows, bins): (usize, usize),
    kp: &KMeansParams,
    descriptions: &[Description],
    progress: &dyn Progress,
) -> Result<Quantizer> {
    let spatial: Vec<&placekit_vision::centrist::SpatialCentrist> = descriptions
        .iter()
        .map(|d| match d {
            Description::Spatial(s) if s.windows() == windows && s.bins() == bins => Ok(s),
            _ => Err(Error::InvalidData(
                "descriptions were computed with other settings".into(),
            )),
        })
        .collect::<Result<_>>()?;
    if spatial.len() < kp.k {
        return Err(Error::param(
            "k",
            format!(
                "{} codewords per sub-window but only {} training images; use --k {} or fewer",
                kp.k,
                spatial.len(),
                spatial.len()
            ),
        ));
    }
    progress.stage("clustering sub-window codebooks", windows);
    let codebooks: Vec<KMeans> = (0..windows)
        .into_par_iter()
        .map(|w| {
            let data: Vec<f32> = spatial
                .iter()
                .flat_map(|d| d.window(w).iter().copied())
                .collect();
            let p = KMeansParams {
                seed: SplitMix64::derive(kp.seed, w as u64).next_u64(),
                ..kp.clone()
            };
            let km = KMeans::fit(&p, &data, bins);
            progress.advance(1);
            km
        })
        .collect::<Result<_>>()?;
    Ok(Quantizer::PerWindowKMeans(codebooks))
}

fn train_som(
    som: &SomParams,
    pca: Option<Components>,
    descriptions: &[Description],
    progress: &dyn Progress,
) -> Result<Quantizer> {
    let rows: Vec<&[f32]> = descriptions
        .iter()
        .map(|d| match d {
            Description::Global(v) => Ok(v.as_slice()),
            Description::Spatial(_) | Description::Sparse(_) | Description::Parts(_) => {
                Err(Error::InvalidData("a SOM needs global descriptions".into()))
            }
        })
        .collect::<Result<_>>()?;
    let dim = rows.first().map(|r| r.len()).unwrap_or(0);
    let data: Vec<f32> = rows.concat();
    progress.stage("fitting PCA and the self-organizing map", 2);
    let pca = pca.map(|c| Pca::fit(c, &data, dim)).transpose()?;
    progress.advance(1);
    let (data, dim) = match &pca {
        Some(p) => {
            let projected: Vec<Vec<f32>> = rows
                .par_iter()
                .map(|r| p.transform(r))
                .collect::<Result<_>>()?;
            (projected.concat(), p.k())
        }
        None => (data, dim),
    };
    let som = Som::fit(som, &data, dim)?;
    progress.advance(1);
    Ok(Quantizer::Som { pca, som })
}

fn codewords(q: &Quantizer) -> Vec<usize> {
    match q {
        Quantizer::PerWindowKMeans(cb) => cb.iter().map(KMeans::k).collect(),
        Quantizer::Som { som, .. } => vec![som.units()],
        Quantizer::Features(_) => Vec::new(),
    }
}

fn quantize(q: &Quantizer, d: &Description) -> Result<Vec<u32>> {
    match (q, d) {
        (Quantizer::PerWindowKMeans(cb), Description::Spatial(s)) => {
            if s.windows() != cb.len() || cb.first().is_some_and(|k| k.dim() != s.bins()) {
                return Err(Error::InvalidData(format!(
                    "descriptor of {} windows x {} bins does not fit the model's codebooks",
                    s.windows(),
                    s.bins()
                )));
            }
            Ok(cb
                .iter()
                .enumerate()
                .map(|(w, km)| km.nearest(s.window(w)).0 as u32)
                .collect())
        }
        (Quantizer::Som { pca, som }, Description::Global(v)) => {
            // Borrow the signature when there is no PCA: no copy per frame.
            let x: std::borrow::Cow<[f32]> = match pca {
                Some(p) => p.transform(v)?.into(),
                None => v.as_slice().into(),
            };
            if x.len() != som.dim() {
                return Err(Error::InvalidData(format!(
                    "signature of {} values; the SOM expects {}",
                    x.len(),
                    som.dim()
                )));
            }
            Ok(vec![som.bmu(&x).0 as u32])
        }
        (Quantizer::Features(_), _) => {
            Err(Error::InvalidData("an SVM model has no codewords".into()))
        }
        _ => Err(Error::InvalidData(
            "the description does not fit the model's codebook".into(),
        )),
    }
}

/// The sum of one kernel per part of a combination, each exponential kernel's γ set to
/// 1 / its mean distance on the training vectors.
fn kernel_sum(
    kernels: &[(PartKernel, f64)],
    fm: &FeatureMap,
    x: &Vectors,
    seed: u64,
) -> Result<Kernel> {
    let ranges = fm.part_ranges();
    if ranges.len() != kernels.len() || ranges.len() > MAX_SUM_PARTS {
        return Err(Error::param(
            "combine-kernels",
            format!(
                "{} kernels for a combination of {} descriptors",
                kernels.len(),
                ranges.len()
            ),
        ));
    }
    let mut parts = [None; MAX_SUM_PARTS];
    for (i, (&(kernel, weight), &(start, end))) in kernels.iter().zip(&ranges).enumerate() {
        let mut part = SumPart::new(kernel, weight, 1.0, start as u32, end as u32);
        if let Some(d) = mean_distance(x, seed, |a, b| part.distance(a, b)) {
            part.base_gamma = 1.0 / d;
        }
        parts[i] = Some(part);
    }
    let k = Kernel::Sum { parts, gamma: 1.0 };
    k.check()?;
    Ok(k)
}

/// Frames per batch when an SVM classifies many descriptions (enough to fill a tile of
/// frames in its blocked kernels; small enough to keep both threads busy on short runs).
const SVM_BATCH: usize = 32;

/// What a classifier trains on: the classes, the descriptions, their labels and the count of
/// each class.
type TrainingData<'a> = (ClassSet, &'a [Description], &'a [usize], Vec<usize>);

/// Feature map, optional grid search of C and γ, then the SVM with probability outputs.
fn train_svm(
    params: &TrainParams,
    spec: &FeatureSpec,
    svm: &SvmSpec,
    (classes, descriptions, labels, images_per_class): TrainingData<'_>,
    progress: &dyn Progress,
) -> Result<Model> {
    let steps = 2 + usize::from(svm.search.is_some());
    progress.stage("fitting features and the SVM", steps);
    let (fm, x) = FeatureMap::fit_vectors(spec, &params.descriptor, descriptions)?;
    progress.advance(1);
    let mut chosen = svm.svm.clone();
    chosen.probability = true;
    if !svm.part_kernels.is_empty() {
        chosen.smo.kernel = kernel_sum(&svm.part_kernels, &fm, &x, chosen.seed)?;
    }
    let mut grid = Vec::new();
    // One distance matrix for the grid search and the final fit (γ changes, the kernel's
    // distances do not).
    let distances = placekit_learn::svm::distances(&chosen, &x);
    if let Some(g) = &svm.search {
        let scale = match g.relative_gamma {
            true => mean_distance(&x, chosen.seed, |a, b| chosen.smo.kernel.distance(a, b))
                .map_or(1.0, |d| 1.0 / d),
            false => 1.0,
        };
        let gammas: Vec<f64> = g.gammas.iter().map(|&v| v * scale).collect();
        grid = grid_search_prepared(
            &chosen,
            &g.cs,
            &gammas,
            &classes,
            &x,
            labels,
            Folds {
                count: g.folds,
                scheme: g.fold_scheme,
                score: g.cv_score,
            },
            chosen.seed,
            distances.as_ref(),
        )?;
        if let Some(b) = best(&grid) {
            chosen.smo.c = b.c;
            chosen.smo.kernel = chosen.smo.kernel.with_gamma(b.gamma);
        }
        progress.advance(1);
    }
    let model = Svm::fit_prepared(&chosen, &classes, &x, labels, distances.as_ref())?;
    progress.advance(1);
    let used = ClassifierSpec::Svm(Box::new(SvmSpec {
        svm: chosen,
        search: svm.search.clone(),
        part_kernels: svm.part_kernels.clone(),
    }));
    Ok(Model::assemble(
        params,
        (classes, Quantizer::Features(fm), Classifier::Svm(model)),
        used,
        images_per_class,
        grid,
    ))
}

/// Feature map, then the boosted classifier (Mozos et al. 2005).
fn train_boost(
    params: &TrainParams,
    spec: &FeatureSpec,
    boost: &BoostParams,
    (classes, descriptions, labels, images_per_class): TrainingData<'_>,
    progress: &dyn Progress,
) -> Result<Model> {
    progress.stage("fitting features and boosting", 2);
    let (fm, x) = FeatureMap::fit_vectors(spec, &params.descriptor, descriptions)?;
    if fm.is_sparse() {
        return Err(Error::param(
            "classifier",
            "boosted stumps read dense feature vectors, not a sparse histogram",
        ));
    }
    progress.advance(1);
    let Vectors::Dense { dim, values } = x else {
        return Err(Error::InvalidData("dense features expected".into()));
    };
    let model = Boosted::fit(boost, &classes, &values, dim, labels)?;
    progress.advance(1);
    Ok(Model::assemble(
        params,
        (classes, Quantizer::Features(fm), Classifier::Boost(model)),
        params.classifier.clone(),
        images_per_class,
        Vec::new(),
    ))
}
