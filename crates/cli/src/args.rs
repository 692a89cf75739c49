//! Command-line arguments. Defaults are the papers' (Wu, Christensen & Rehg 2009).

use std::path::PathBuf;

use clap::builder::{PossibleValuesParser, TypedValueParser};
use clap::{Args, Parser, Subcommand, ValueEnum};
use placekit::eval::dataset::{PoseSplit, Side};
use placekit::exploratory::RoomDecision;
use placekit::laser::hoc::{Alignment, PartTypes};
use placekit::learn::naive_bayes::Prior;
use placekit::learn::som::{SomInit, SomTraining};
use placekit::learn::svm::cross_validation::{CvScore, FoldScheme};
use placekit::spec::{
    ClassifierChoice, CodebookChoice, CountOrNone, DescriptorChoice, GammaChoice, Integration,
    KernelChoice, PcaChoice, ResetChoice, SolverChoice, WindowLength,
};

/// placekit: visual place categorization for mobile robots (CENTRIST, per-window k-means++
/// codebooks, naive Bayes, Bayesian filtering).
#[derive(Parser, Debug)]
#[command(name = "placekit", version, about, long_about = None)]
pub struct Cli {
    /// Worker threads (default: one per core). Results do not depend on it.
    #[arg(long, global = true)]
    pub threads: Option<usize>,
    /// No progress bars.
    #[arg(long, short, global = true)]
    pub quiet: bool,
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Train a model on labelled images (DIR/<class>/*.jpg, or DIR/train/<class>/...).
    Train(Box<TrainCmd>),
    /// Evaluate: a model on a test folder or a sequence, or a protocol that trains per fold.
    Eval(Box<EvalCmd>),
    /// Evaluate as `eval` does (the same flags) and write the results as one self-contained
    /// HTML page: tables, confusion heatmaps, timelines, the accuracy-vs-L sweep, the model
    /// and the command.
    Report(Box<ReportCmd>),
    /// Classify frames (files, folders, a sequence file, or a list on stdin) one line each.
    Classify(ClassifyCmd),
    /// Print an image's descriptor (spatial CENTRIST), for debugging and other tools.
    Describe(DescribeCmd),
    /// Summarise a model file.
    DescribeModel(DescribeModelCmd),
    /// Build a virtual tour: a room timeline filled with labelled photographs, as CSV.
    MakeTour(MakeTourCmd),
    /// Run the whole pipeline on a synthetic world the project draws itself.
    Demo(DemoCmd),
    /// Simulate laser scans in floor plans or labelled maps, written as DR rows.
    Simulate(SimulateCmd),
    /// Compare protocol reports (--json of eval --protocol exploratory) by paired t-tests.
    Compare(CompareCmd),
    /// Learn a compositional hierarchy of parts (sHoP) from laser scans, for --descriptor hoc.
    LearnParts(LearnPartsCmd),
    /// Write images or laser scans as a ROS 2 bag (MCAP): sensor_msgs Image, CompressedImage
    /// or LaserScan messages on one topic, for `classify --bag` and ROS 2 tools.
    MakeBag(MakeBagCmd),
}

/// Which descriptor and its settings.
#[derive(Args, Debug, Clone)]
pub struct DescriptorArgs {
    /// Frame descriptor: spatial-centrist (VPC), global-centrist or gist (Temporal
    /// Bag-of-Words), pyramid-centrist or crfh (for --classifier svm:...); for laser scans,
    /// mozos (Mozos et al.'s geometric features).
    /// [default: spatial-centrist for images, mozos for laser scans]
    #[arg(long, value_parser = descriptor_name())]
    pub descriptor: Option<DescriptorChoice>,
    /// Mozos features: the max-range cut in metres.
    #[arg(long, default_value_t = 3.0)]
    pub mozos_cut: f32,
    /// Mozos features: only the beam features (set A), not the polygon's (set B).
    #[arg(long)]
    pub mozos_beams_only: bool,
    /// Mozos features: also the number of beams on lines extracted from the scan and the
    /// number of lines (split-and-merge; Mozos et al.'s line feature).
    #[arg(long)]
    pub mozos_lines: bool,
    /// Mozos features: also this many similarity-invariant Fourier descriptors of the
    /// polygon (Mozos et al.: 200; at most 510).
    #[arg(long, default_value_t = 0)]
    pub mozos_fourier: usize,
    /// HoC: the part library (written by `placekit learn-parts`); not needed for layers 0, 1.
    #[arg(long)]
    pub parts: Option<PathBuf>,
    /// HoC: the layer whose parts are counted (0: scan points; 1: edges; 2, 3, ...).
    #[arg(long, default_value_t = 3)]
    pub hoc_layer: usize,
    /// HoC: the 36-region variant with circles at 6 and 10 m (for 30-80 m lasers).
    #[arg(long)]
    pub hoc_long_range: bool,
    /// HoC: whose principal axes turn the parts into the reference orientation, `points`
    /// (the scan's returns, one steady frame for every layer) or `parts` (the layer's own
    /// part positions, as the paper words it).
    #[arg(long, default_value_t = Alignment::Points)]
    pub hoc_align: Alignment,
    /// HoC, layers 2 and up: orientation bins per part type, the part's direction relative
    /// to the reference axis (1: the paper's histogram of types alone).
    #[arg(long, default_value_t = 1)]
    pub hoc_orientations: usize,
    /// HoC: `separate`, a bin per part type of the layer (the paper), or `pooled`, one bin
    /// for all its types: the density of the layer's parts (placekit's ablation).
    #[arg(long, default_value_t = PartTypes::Separate)]
    pub hoc_types: PartTypes,
    /// Sub-windows per side of the CENTRIST grid (VPC: 4, i.e. 16 sub-windows).
    #[arg(long, default_value_t = 4)]
    pub grid: usize,
    /// Census of the intensity image instead of the Sobel gradient image.
    #[arg(long)]
    pub no_sobel: bool,
    /// Drop census bins 0 and 255 (CENTRIST journal paper).
    #[arg(long)]
    pub drop_extremes: bool,
    /// GIST orientations per scale (LEAR default 8,8,4; the TBoW paper 6,6,6,6).
    #[arg(long, value_delimiter = ',', default_value = "8,8,4")]
    pub gist_orientations: Vec<usize>,
    /// GIST blocks per side.
    #[arg(long, default_value_t = 4)]
    pub gist_blocks: usize,
    /// GIST input size (square, bilinear), or `none` to keep the image size.
    #[arg(long, default_value = "128")]
    pub gist_size: CountOrNone,
    /// Grey GIST instead of one per colour channel.
    #[arg(long)]
    pub gist_grey: bool,
    /// Spatial-pyramid CENTRIST levels (3: 1 + 5 + 25 = 31 blocks).
    #[arg(long, default_value_t = 3)]
    pub pyramid_levels: usize,
    /// Spatial-pyramid CENTRIST of the Sobel image (default: the intensity image).
    #[arg(long)]
    pub pyramid_sobel: bool,
    /// Spatial-pyramid CENTRIST: keep census bins 0 and 255 (default: dropped).
    #[arg(long)]
    pub pyramid_keep_extremes: bool,
    /// CRFH dimensions, CHANNEL(SCALE,BINS) joined by `+` (default: the paper's 6-D histogram).
    #[arg(
        long,
        default_value = "Lxx(8,28)+Lxy(8,28)+Lyy(8,28)+Lxx(2,28)+Lxy(2,28)+Lyy(2,28)"
    )]
    pub crfh: String,
    /// CRFH: pixels skipped at each border.
    #[arg(long, default_value_t = 15)]
    pub crfh_border: usize,
    /// CRFH: drop cells whose normalised value is below this.
    #[arg(long)]
    pub crfh_min_value: Option<f64>,
    /// With --descriptor combination: the parts, e.g. pyramid-centrist,crfh,gist (each with
    /// the settings above).
    #[arg(long, value_delimiter = ',', value_parser = descriptor_name())]
    pub combine: Vec<DescriptorChoice>,
}

/// A library choice read by its `FromStr`, with its `names` listed in the help.
fn named<T>(names: impl IntoIterator<Item = &'static str>) -> impl TypedValueParser<Value = T>
where
    T: std::str::FromStr + Clone + Send + Sync + 'static,
    T::Err: std::error::Error + Send + Sync + 'static,
{
    PossibleValuesParser::new(names).try_map(|s| s.parse::<T>())
}

/// `--descriptor` and `--combine`: the names of [`DescriptorChoice`].
fn descriptor_name() -> impl TypedValueParser<Value = DescriptorChoice> {
    named(DescriptorChoice::ALL.map(DescriptorChoice::name))
}

/// How frames are integrated over time (also overrides a loaded model's setting in `eval`
/// and `classify`).
#[derive(Args, Debug, Clone)]
pub struct TemporalArgs {
    /// bayes (VPC filter), window:L or window:inf (TBoW sum over the last L frames), none.
    /// [default: bayes]
    #[arg(long)]
    pub integrate: Option<Integration>,
    /// Bayesian filter: probability of staying in the same class between frames [default: 0.99].
    #[arg(long)]
    pub p_stay: Option<f64>,
    /// Window reset: none, oracle (at true place changes; evaluation only) or auto (CUSUM).
    /// [default: none]
    #[arg(long)]
    pub reset: Option<ResetChoice>,
    /// Automatic reset: evidence per frame (nats) absorbed as noise.
    #[arg(long, default_value_t = 0.5)]
    pub cusum_drift: f64,
    /// Automatic reset: accumulated evidence (nats) that calls a change.
    #[arg(long, default_value_t = 10.0)]
    pub cusum_threshold: f64,
    /// No temporal integration (same as --integrate none).
    #[arg(long)]
    pub no_filter: bool,
}

/// Descriptor, codebook, classifier and temporal settings.
#[derive(Args, Debug, Clone)]
pub struct ModelArgs {
    /// Training settings from a TOML file whose keys are these flags' names (e.g.
    /// `descriptor = "gist"`, `codebook = "som:15x15"`, `C = 10`, `integrate = "window:50"`);
    /// flags given on the command line override its values.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// The flags given on the command line, by name (filled in from the parsed arguments).
    #[arg(skip)]
    pub given: Vec<String>,
    #[command(flatten)]
    pub descriptor: DescriptorArgs,
    /// Codebook: kmeans (one per sub-window, VPC), som:SxS (toroidal map, TBoW) or none (the
    /// SVM reads the descriptor itself). [default: none with an SVM, kmeans for spatial
    /// CENTRIST, som:10x10 otherwise]
    #[arg(long)]
    pub codebook: Option<CodebookChoice>,
    /// Classifier: nb (naive Bayes over codewords), svm:KERNEL with KERNEL one of chi2,
    /// rbf, linear, intersection (one-vs-one SVM with probability outputs), or boost (boosted
    /// decision stumps, a decision list; boost:ovr for one against the rest).
    /// [default: nb for images, boost for laser scans]
    #[arg(long)]
    pub classifier: Option<ClassifierChoice>,
    /// Boosting: rounds per binary classifier (the most, with --rounds-grid).
    #[arg(long, default_value_t = 100)]
    pub rounds: usize,
    /// Boosting: choose the rounds among these by cross-validation (--folds folds).
    #[arg(long, value_delimiter = ',')]
    pub rounds_grid: Vec<usize>,
    /// Boosting: the decision list's order of classes (e.g. corridor,bathroom,living_room);
    /// without it the order is chosen on validation data.
    #[arg(long, value_delimiter = ',')]
    pub boost_order: Vec<String>,
    /// Boosting: folds of the cross-validation its probabilities are calibrated on (0: the
    /// training margins).
    #[arg(long, default_value_t = 3)]
    pub calibration_folds: usize,
    /// SVM: the box constraint C (Pronobis et al.: 100).
    #[arg(long = "C", alias = "c", default_value_t = 100.0)]
    pub svm_c: f64,
    /// SVM: γ of the χ² / RBF kernel, or `cv`: 5-fold cross-validation over 2^-4..2^4 / d̄
    /// (d̄ the mean kernel distance of the training vectors).
    #[arg(long, default_value = "cv")]
    pub gamma: GammaChoice,
    /// SVM: cross-validate over these γ values instead (absolute).
    #[arg(long, value_delimiter = ',')]
    pub gamma_grid: Vec<f64>,
    /// SVM: cross-validate over these C values too.
    #[arg(long, value_delimiter = ',')]
    pub c_grid: Vec<f64>,
    /// SVM: folds of the cross-validation. [default: 5; 4 for a laser HoC with no --c-grid]
    #[arg(long)]
    pub folds: Option<usize>,
    /// Cross-validation (SVM grid, boosting rounds, order and calibration): how samples are
    /// dealt into folds, `shuffled` or `blocks` (contiguous runs of each class: consecutive
    /// frames and scans are near-copies). [default: blocks for laser scans, shuffled for
    /// images]
    #[arg(long)]
    pub folds_by: Option<FoldScheme>,
    /// SVM cross-validation: what a validation sample scores, `votes` (the one-vs-one
    /// winner) or `posteriors` (the arg max of the Platt probabilities, the model's own
    /// decision). [default: posteriors for laser scans, votes for images]
    #[arg(long)]
    pub cv_score: Option<CvScore>,
    /// SVM: per-class weights on C, in class order (libsvm's -wi).
    #[arg(long, value_delimiter = ',')]
    pub class_weights: Vec<f64>,
    /// SVM: solver, smo (any kernel), cd (dual coordinate descent, linear kernel only) or
    /// auto (cd for the kernel maps, smo otherwise).
    #[arg(long, default_value = "auto")]
    pub svm_solver: SolverChoice,
    /// SVM: order n of the kernel maps `svm:chi2-map` and `svm:intersection-map` (each value
    /// becomes 2n + 1; Vedaldi & Zisserman 2012), 0..=10.
    #[arg(long, default_value_t = 1)]
    pub map_order: u32,
    /// SVM: stopping tolerance of SMO (libsvm's -e).
    #[arg(long, default_value_t = 1e-3)]
    pub svm_eps: f64,
    /// SVM: memory budget in MB (libsvm's -m): the kernel-row cache of each binary machine,
    /// the training set's precomputed distance matrices (n² floats per kernel part, shared by
    /// all machines, folds and γ values) and, separately, the kernel values of the γ being
    /// trained (n² doubles). Parts that do not fit (the cheapest to evaluate first) are
    /// evaluated on the fly, which is slow for sparse CRFH: raise it for large training sets.
    #[arg(long, default_value_t = 100.0)]
    pub svm_cache_mb: f64,
    /// SVM: turn off shrinking (libsvm's -h 0).
    #[arg(long)]
    pub no_shrinking: bool,
    /// SVM features: first raise every value to this power, sign kept (0.5: the Hellinger,
    /// square-root, map of a histogram; placekit's addition, not the papers'). With
    /// --descriptor combination: one value per part (1 = unchanged), or one value for every
    /// part read by an RBF or linear kernel. [default: none]
    #[arg(long, value_delimiter = ',')]
    pub power: Vec<f32>,
    /// SVM features: principal components per block (the CENTRIST journal paper: 40), or none.
    /// [default: 40 for pyramid-centrist with an RBF or linear kernel, none otherwise]
    #[arg(long)]
    pub block_pca: Option<CountOrNone>,
    /// SVM features: each block to zero mean and unit norm after the PCA.
    /// [default: on for pyramid-centrist with an RBF or linear kernel]
    #[arg(long)]
    pub standardise: Option<bool>,
    /// SVM features: each block to zero mean and unit norm before the PCA.
    /// [default: on for pyramid-centrist with an RBF or linear kernel]
    #[arg(long)]
    pub standardise_input: Option<bool>,
    /// SVM features: finally map every dimension to [-1, 1] over the training set (svm-scale);
    /// `--scale` alone means true.
    /// [default: on for pyramid-centrist with an RBF or linear kernel]
    #[arg(long, num_args = 0..=1, default_missing_value = "true")]
    pub scale: Option<bool>,
    /// With --descriptor combination: one kernel per part (rbf, chi2, linear, intersection),
    /// summed; without it the parts are concatenated and --classifier's kernel reads them.
    #[arg(long, value_delimiter = ',')]
    pub combine_kernels: Vec<KernelChoice>,
    /// With --descriptor combination: per-part weights (of the kernels in a sum, else of the
    /// concatenated values).
    #[arg(long, value_delimiter = ',')]
    pub combine_weights: Vec<f64>,
    /// Codewords per sub-window (VPC: 50).
    #[arg(long, default_value_t = 50)]
    pub k: usize,
    /// Cap on Lloyd iterations of k-means.
    #[arg(long, default_value_t = 100)]
    pub max_iter: usize,
    /// Random seed (k-means++ seeding, SOM, splits).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// PCA before the SOM: a number of components, a variance fraction (0..1) or `none`.
    /// [default: 80 for GIST, none for global CENTRIST]
    #[arg(long)]
    pub pca: Option<PcaChoice>,
    /// SOM training epochs.
    #[arg(long, default_value_t = 20)]
    pub som_epochs: usize,
    /// SOM training rule.
    #[arg(long, default_value = "online", value_parser = named::<SomTraining>(["online", "batch"]))]
    pub som_training: SomTraining,
    /// SOM initialisation.
    #[arg(long, default_value = "samples", value_parser = named::<SomInit>(["samples", "pca"]))]
    pub som_init: SomInit,
    /// Naive Bayes additive smoothing (1 = Laplace).
    #[arg(long, default_value_t = 1.0)]
    pub alpha: f64,
    /// Class prior of naive Bayes.
    #[arg(long, default_value = "uniform", value_parser = named::<Prior>(["uniform", "empirical"]))]
    pub prior: Prior,
    #[command(flatten)]
    pub temporal: TemporalArgs,
    /// Resize images to this width (bilinear, aspect kept) before describing them.
    #[arg(long)]
    pub width: Option<usize>,
    /// Also train on each training image mirrored left to right (augmentation; doubles the
    /// training set).
    #[arg(long)]
    pub mirror_training: bool,
    /// Refuse images with more pixels than this.
    #[arg(long, default_value_t = 100_000_000)]
    pub max_pixels: u64,
}

/// Laser scans: logs, DR files or DR folders, and label files.
#[derive(Args, Debug, Clone, Default)]
pub struct LaserArgs {
    /// Laser data: a CARMEN log (.log, .log.gz), a DR row file, or a DR folder
    /// (DIR/<room_type>/<room>.txt). Repeat it for several.
    #[arg(long)]
    pub laser_log: Vec<PathBuf>,
    /// Per-scan labels by time stamp (CSV logger_timestamp,label) for the CARMEN logs, in
    /// the order of --laser-log.
    #[arg(long)]
    pub labels: Vec<PathBuf>,
    /// Readings at or beyond this range (metres) are no-returns [default: the log's
    /// robot_front_laser_max, else 81.9].
    #[arg(long)]
    pub max_range: Option<f32>,
    /// Skip bad lines of logs and label files, and training images that cannot be read (and
    /// say how many), instead of failing.
    #[arg(long)]
    pub lenient: bool,
    /// Use only the scans whose pose lies on one side of a line: AXIS:VALUE with AXIS x or y
    /// and VALUE a coordinate in metres or `median`; with --part.
    #[arg(long)]
    pub split: Option<PoseSplit>,
    /// With --split: below (coordinate < VALUE) or above.
    #[arg(long, default_value = "below")]
    pub part: Side,
    /// Train on every n-th labelled scan (consecutive scans at 10 Hz are nearly the same).
    #[arg(long, default_value_t = 1)]
    pub scan_stride: usize,
}

/// Which classes to use.
#[derive(Args, Debug, Clone)]
pub struct ClassArgs {
    /// Use only these classes, in this order (comma-separated).
    #[arg(long, value_delimiter = ',')]
    pub classes: Option<Vec<String>>,
}

#[derive(Args, Debug)]
pub struct TrainCmd {
    /// Labelled images: DIR/<class>/*, or DIR/train/<class>/* (then DIR/train is used).
    #[arg(long, required_unless_present = "laser_log")]
    pub data: Option<PathBuf>,
    #[command(flatten)]
    pub laser: LaserArgs,
    /// Where to write the model.
    #[arg(long)]
    pub out: PathBuf,
    #[command(flatten)]
    pub classes: ClassArgs,
    /// Hold out this fraction of each class (seeded) instead of training on everything.
    #[arg(long)]
    pub holdout: Option<f64>,
    #[command(flatten)]
    pub model: ModelArgs,
}

#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum ProtocolArg {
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

#[derive(Args, Debug)]
pub struct EvalCmd {
    /// The model to evaluate (not with --protocol, which trains its own).
    #[arg(long, conflicts_with = "protocol")]
    pub model: Option<PathBuf>,
    /// Test images (DIR/test/<class>/* or DIR/<class>/*), or the protocol's data.
    #[arg(long)]
    pub data: Option<PathBuf>,
    /// A labelled sequence (CSV path,label[,segment]; VPC label.txt; COLD places.lst):
    /// per-frame accuracy with and without the filter. Repeat it for several sequences (one
    /// per home): category accuracies are then averaged per sequence, sequences averaged,
    /// as in the VPC paper's Tables II and III.
    #[arg(long, conflicts_with = "data")]
    pub sequence: Vec<PathBuf>,
    /// Train and test per fold with this protocol.
    #[arg(long, value_enum)]
    pub protocol: Option<ProtocolArg>,
    /// With train-test on a folder that is not pre-split: the held-out fraction per class.
    #[arg(long, default_value_t = 0.3)]
    pub holdout: f64,
    /// With random-splits: how many splits (seeds --seed, --seed + 1, ...).
    #[arg(long, default_value_t = 5)]
    pub splits: usize,
    /// With random-splits: training images per class (15-scene: 100).
    #[arg(long, default_value_t = 100)]
    pub train_per_class: usize,
    #[command(flatten)]
    pub classes: ClassArgs,
    #[command(flatten)]
    pub train: ModelArgs,
    /// Also write the results as JSON.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// With --protocol train-test: also save the model trained on the training part (the one
    /// the printed accuracy is of).
    #[arg(long)]
    pub save_model: Option<PathBuf>,
    /// With --sequence: draw the timeline (.png or .svg); with several sequences, one file
    /// per sequence named FILE-1.png, FILE-2.png, ...
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Print the confusion matrix too.
    #[arg(long)]
    pub confusion: bool,
    /// With --sequence: evaluate windows of these lengths (e.g. 1,5,10,20,50,100,inf) on one
    /// pass of evidence, for each --sweep-reset, plus the Bayesian filter for comparison;
    /// the table (and --plot) shows accuracy against L (TBoW Fig. 2 and 4).
    #[arg(long, value_delimiter = ',')]
    pub sweep_window: Vec<WindowLength>,
    /// Reset modes of the sweep.
    #[arg(long, value_delimiter = ',', default_value = "none,oracle,auto")]
    pub sweep_reset: Vec<ResetChoice>,
    #[command(flatten)]
    pub laser: LaserArgs,
    /// Single-shot: the test scans (logs, DR files or folders).
    #[arg(long)]
    pub test_laser_log: Vec<PathBuf>,
    /// Single-shot: labels of the test CARMEN logs, in order.
    #[arg(long)]
    pub test_labels: Vec<PathBuf>,
    /// With laser scans that have poses: draw the map of the predicted category at every
    /// test scan pose over the scans' end points (.png or .svg).
    #[arg(long)]
    pub map: Option<PathBuf>,
    /// Exploratory: number of random splits.
    #[arg(long, default_value_t = 1000)]
    pub trials: usize,
    /// Exploratory: fraction of each category's rooms for training.
    #[arg(long, default_value_t = 0.8)]
    pub train_fraction: f64,
    /// Exploratory: summary (the mean and sd of a room's scan descriptors, classified once;
    /// Uršič et al.) or vote (every scan classified, majority vote; their Mozos baseline).
    #[arg(long, default_value = "summary")]
    pub room_decision: RoomDecision,
    /// Where the results go besides stdout (set by `placekit report`).
    #[arg(skip)]
    pub record: crate::recorder::Recorder,
}

#[derive(Args, Debug)]
pub struct ReportCmd {
    /// The HTML page to write (self-contained: figures inline, nothing fetched to view it).
    #[arg(long)]
    pub out: PathBuf,
    /// The page's title.
    #[arg(long)]
    pub title: Option<String>,
    #[command(flatten)]
    pub eval: EvalCmd,
}

#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum FrameFormat {
    /// frame,path,label,predicted,posterior,filtered,filtered_posterior,status
    Csv,
    /// One JSON object per line, with full posteriors and the class names they follow.
    Jsonl,
}

#[derive(Args, Debug)]
pub struct ClassifyCmd {
    /// The model.
    #[arg(long)]
    pub model: PathBuf,
    /// Image files or folders (a folder's images in name order).
    pub inputs: Vec<PathBuf>,
    /// A labelled sequence file (CSV, VPC label.txt with images, COLD places.lst).
    #[arg(long)]
    pub sequence: Option<PathBuf>,
    /// A file listing one image path per line; `-` reads stdin, frame by frame as it arrives.
    /// A list and a --sequence are sequences (the model's filter runs along them); image
    /// files and folders are classified one by one unless --integrate says otherwise.
    #[arg(long)]
    pub list: Option<PathBuf>,
    /// Stop at the first frame that cannot be read or classified (exit 1). By default such a
    /// frame gets a line with status `error` and the stream goes on.
    #[arg(long)]
    pub strict: bool,
    /// Output format.
    #[arg(long, value_enum, default_value_t = FrameFormat::Csv)]
    pub format: FrameFormat,
    #[command(flatten)]
    pub temporal: TemporalArgs,
    /// Draw the timeline of the classified frames (.png or .svg).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    #[command(flatten)]
    pub laser: LaserArgs,
    /// With laser scans that have poses: draw the predicted category at every pose (.png or
    /// .svg).
    #[arg(long)]
    pub map: Option<PathBuf>,
    /// A ROS 2 bag (MCAP file) to classify, message by message: the messages of --topic
    /// (sensor_msgs/msg/Image mono8, rgb8 or bgr8; CompressedImage JPEG or PNG; LaserScan),
    /// a sequence the model's filter runs along. Each line's path is BAG#t=SEC.NANOSEC, the
    /// message header's stamp.
    #[arg(long, requires = "topic")]
    pub bag: Option<PathBuf>,
    /// With --bag: the topic to classify (e.g. /camera/image_raw).
    #[arg(long, requires = "bag")]
    pub topic: Option<String>,
    /// With --bag: also write the beliefs as a bag, one placekit_msgs/msg/PlaceBelief per
    /// classified message on --out-topic (its definition is in the bag's schema and in
    /// docs/ros2.md), stamped as the message it answers.
    #[arg(long, requires = "bag")]
    pub out: Option<PathBuf>,
    /// With --out: the beliefs' topic.
    #[arg(long, default_value = "/placekit/belief", requires = "out")]
    pub out_topic: String,
}

#[derive(Args, Debug)]
pub struct DescribeCmd {
    /// Image files.
    #[arg(required_unless_present = "laser_log")]
    pub images: Vec<PathBuf>,
    #[command(flatten)]
    pub laser: LaserArgs,
    /// With --laser-log and --descriptor hoc: draw the parts found in scan --scan, coloured
    /// by type (.png or .svg), instead of printing features.
    #[arg(long)]
    pub picture: Option<PathBuf>,
    /// With --picture: which scan (0-based).
    #[arg(long, default_value_t = 0)]
    pub scan: usize,
    /// Use a model's descriptor settings and also print the codewords.
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Descriptor settings (without --model).
    #[command(flatten)]
    pub descriptor: DescriptorArgs,
    /// Output format.
    #[arg(long, value_enum, default_value_t = VectorFormat::Json)]
    pub format: VectorFormat,
}

#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum VectorFormat {
    /// One JSON object per image.
    Json,
    /// One CSV row per image: path, then the values.
    Csv,
}

#[derive(Args, Debug)]
pub struct DescribeModelCmd {
    /// The model file.
    pub model: PathBuf,
    /// Draw the SOM's U-matrix (mean distance of each unit to its neighbours) as a PNG.
    #[arg(long)]
    pub umatrix: Option<PathBuf>,
    /// Print only the training configuration the model was trained with, as TOML: with the
    /// same data, `train --config` of it trains the same model again.
    #[arg(long)]
    pub config: bool,
    /// Write the model again, in today's format (6: a safetensors file), to this path: models
    /// of older formats load as they are, this makes the file other tools can read.
    #[arg(long, value_name = "OUT")]
    pub upgrade: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct MakeTourCmd {
    /// The room timeline: VPC label.txt, COLD places.lst or CSV.
    #[arg(long)]
    pub labels: PathBuf,
    /// Labelled images to fill it with (DIR/<class>/*).
    #[arg(long)]
    pub images: PathBuf,
    /// Where to write the tour (CSV path,label,segment).
    #[arg(long)]
    pub out: PathBuf,
    /// Seed of the image draws.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Hold each drawn image for this many frames.
    #[arg(long, default_value_t = 1)]
    pub dwell: usize,
    /// Timeline label to image class, e.g. `KT=kitchen,1PO=Office` (else matched by name).
    #[arg(long, value_delimiter = ',')]
    pub map: Vec<String>,
    /// Image classes for unscored frames (default: classes no label maps to).
    #[arg(long, value_delimiter = ',')]
    pub filler: Vec<String>,
}

#[derive(Args, Debug)]
pub struct DemoCmd {
    /// Also write the synthetic images, the tour, the model and the timeline here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Seed of the synthetic world and apartments [default: 2009 for the images, 2013 for
    /// the apartments].
    #[arg(long)]
    pub seed: Option<u64>,
}

#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum SimTour {
    /// Every room of the chosen categories toured on its own, doors closed: one DR file per
    /// room, OUT/<category>/<plan>-<room>.txt (the DR dataset's layout).
    Rooms,
    /// A walk through open doors across rooms: one DR file per world, OUT/<world>.txt.
    CrossRoom,
    /// Scans at random poses over the whole world, doors open: OUT/<world>.txt.
    RandomPoses,
}

#[derive(Args, Debug)]
pub struct SimulateCmd {
    /// R2V floor plans: plan files, or folders searched for them (sorted).
    #[arg(long)]
    pub plans: Vec<PathBuf>,
    /// Labelled occupancy maps (ipa_room_segmentation PNGs: 77 room, 115 corridor, 179
    /// doorway).
    #[arg(long)]
    pub map: Vec<PathBuf>,
    /// Metres per pixel of --map.
    #[arg(long, default_value_t = 0.05)]
    pub map_resolution: f64,
    /// Instead of plans or maps: N procedurally generated apartments (a corridor, a living
    /// room, two bedrooms, a bathroom; needs no data), numbered from --skip.
    #[arg(long)]
    pub generated: Option<usize>,
    /// Room tours: leave the doors open (the robot stays in its room but sees through them).
    #[arg(long)]
    pub doors_open: bool,
    /// The sensor's beam geometry and range taken from the first scan of this log or DR file
    /// (so that simulated scans match a real recording); noise and dropout stay --sensor's.
    #[arg(long)]
    pub geometry_from: Option<PathBuf>,
    /// Skip the first N plans found (to keep training and test apartments apart).
    #[arg(long, default_value_t = 0)]
    pub skip: usize,
    /// Use at most N plans.
    #[arg(long)]
    pub limit: Option<usize>,
    /// Where to write the DR files.
    #[arg(long)]
    pub out: PathBuf,
    /// What the robot does.
    #[arg(long, value_enum, default_value_t = SimTour::Rooms)]
    pub tour: SimTour,
    /// Sensor: hokuyo (URG-04LX, 240 degrees, 5.6 m), sick (180 degrees, 1 degree, 80 m),
    /// sick-0.5, 360.
    #[arg(long, default_value = "hokuyo")]
    pub sensor: String,
    /// Range noise (metres, one sigma) [default: the sensor's, 0.01].
    #[arg(long)]
    pub noise: Option<f32>,
    /// Probability of a random no-return per beam [default: the sensor's, 0.002].
    #[arg(long)]
    pub dropout: Option<f64>,
    /// Room categories toured (rooms tour) [default: living_room,corridor,bathroom,bedroom].
    #[arg(long, value_delimiter = ',')]
    pub categories: Vec<String>,
    /// Scans per room (rooms tour; default: 30 per square metre, 100..600), per world
    /// (random poses; default 2000).
    #[arg(long)]
    pub scans: Option<usize>,
    /// Rooms visited by a cross-room tour.
    #[arg(long, default_value_t = 20)]
    pub visits: usize,
    /// Random furniture pieces per room (plans).
    #[arg(long, default_value_t = 0)]
    pub furniture: usize,
    /// Do not draw the plans' furniture icons (bathtub, toilet, basin, counter).
    #[arg(long)]
    pub no_icons: bool,
    /// Door width in metres, which sets a plan's scale.
    #[arg(long, default_value_t = 0.85)]
    pub door_width: f64,
    /// Robot radius in metres.
    #[arg(long, default_value_t = 0.2)]
    pub radius: f64,
    /// Write gzipped files (.txt.gz).
    #[arg(long)]
    pub gzip: bool,
    /// Seed of everything random.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

#[derive(Args, Debug)]
pub struct CompareCmd {
    /// Reports written by `eval --protocol exploratory --json` (the same trials and seed).
    #[arg(required = true, num_args = 2..)]
    pub reports: Vec<PathBuf>,
    /// Significance level.
    #[arg(long, default_value_t = 0.01)]
    pub alpha: f64,
}

#[derive(Args, Debug)]
pub struct LearnPartsCmd {
    #[command(flatten)]
    pub laser: LaserArgs,
    /// Where to write the library (JSON).
    #[arg(long)]
    pub out: PathBuf,
    /// The highest layer to learn (2 to 6; the paper's HoC uses up to 3).
    #[arg(long, default_value_t = 3)]
    pub layers: usize,
    /// Parts kept on layer 2 (the paper learned 12).
    #[arg(long, default_value_t = 12)]
    pub layer2_parts: usize,
    /// Parts kept on layer 3 (the paper: 80, 200 or 500) and above.
    #[arg(long, default_value_t = 200)]
    pub layer3_parts: usize,
    /// Image extent in metres each side of the robot [default: 5.6, 30 with --long-range].
    #[arg(long)]
    pub extent: Option<f32>,
    /// Images for 30-80 m lasers (the long-range HoC's 10 m circle).
    #[arg(long)]
    pub long_range: bool,
    /// Image resolution in metres per pixel.
    #[arg(long, default_value_t = 0.05)]
    pub resolution: f32,
    /// Learn from at most this many scans (evenly spaced over the data).
    #[arg(long)]
    pub max_scans: Option<usize>,
    /// Also draw the library's parts, layer by layer (.png or .svg).
    #[arg(long)]
    pub picture: Option<PathBuf>,
}

#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum BagEncoding {
    /// sensor_msgs/msg/CompressedImage holding each file's own bytes (JPEG or PNG files).
    Compressed,
    /// sensor_msgs/msg/Image, 8-bit RGB.
    Rgb8,
    /// sensor_msgs/msg/Image, 8-bit BGR (OpenCV's order).
    Bgr8,
    /// sensor_msgs/msg/Image, 8-bit grey.
    Mono8,
}

#[derive(Args, Debug)]
pub struct MakeBagCmd {
    /// Image files or folders (a folder's images in name order).
    pub inputs: Vec<PathBuf>,
    /// A sequence file (CSV, VPC label.txt with images, COLD places.lst): its frames in order.
    #[arg(long)]
    pub sequence: Option<PathBuf>,
    #[command(flatten)]
    pub laser: LaserArgs,
    /// The topic [default: /camera/image_raw for images, /camera/image_raw/compressed for
    /// compressed images, /scan for laser scans].
    #[arg(long)]
    pub topic: Option<String>,
    /// How images are stored.
    #[arg(long, value_enum, default_value_t = BagEncoding::Compressed)]
    pub encoding: BagEncoding,
    /// Images: frames per second (their header stamps, from --start).
    #[arg(long, default_value_t = 10.0)]
    pub rate: f64,
    /// Images: the first frame's stamp in seconds since 1970 (scans keep their own).
    #[arg(long, default_value_t = 1_700_000_000.0)]
    pub start: f64,
    /// The header's frame_id.
    #[arg(long, default_value = "sensor")]
    pub frame_id: String,
    /// Bytes of messages per chunk (the unit a reader of a truncated bag recovers).
    #[arg(long, default_value_t = placekit::ros2::bag_writer::DEFAULT_CHUNK_SIZE)]
    pub chunk_size: u64,
    /// The bag to write (.mcap).
    #[arg(long)]
    pub out: PathBuf,
}
