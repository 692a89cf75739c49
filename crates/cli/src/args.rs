//! Command-line arguments. Defaults are the papers' (Wu, Christensen & Rehg 2009).

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};
pub use placekit::config::TrainSettings;
use placekit::config::{DescriptorConfig, TemporalConfig};
use placekit::eval::dataset::multimodal::CameraParams;
pub use placekit::evaluation::EvalRequest;
pub use placekit::part_learning::PartLearningRequest;
pub use placekit::scan_input::ScanInput;
pub use placekit::simulation::SimulationRequest;
pub use placekit::training::TrainRequest;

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
    Train(Box<TrainRequest>),
    /// Evaluate: a model on a test folder or a sequence, or a protocol that trains per fold.
    Eval(Box<EvalRequest>),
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
    Simulate(Box<SimulationRequest>),
    /// Compare protocol reports (--json of eval --protocol exploratory) by paired t-tests.
    Compare(CompareCmd),
    /// Learn a compositional hierarchy of parts (sHoP) from laser scans, for --descriptor hoc.
    LearnParts(Box<PartLearningRequest>),
    /// Write images or laser scans as a ROS 2 bag (MCAP): sensor_msgs Image, CompressedImage
    /// or LaserScan messages on one topic, for `classify --bag` and ROS 2 tools.
    MakeBag(MakeBagCmd),
    /// Cut an occupancy map into rooms (Voronoi, morphological or distance-transform
    /// segmentation, Bormann et al. 2016): the room-id image, a picture, each room's area and centre; or
    /// score a segmentation against ground truth, or run the ipa benchmark over its 20 maps.
    SegmentMap(SegmentMapCmd),
    /// Label a map's rooms from a run: its scans classified, each room's category from the
    /// scans whose poses fall in it, with a confidence; the labelled map as a picture, room-id
    /// image and GeoJSON; scored by floor area against labelled scans.
    Map(Box<MapCmd>),
}

/// How a map is cut into rooms (`segment-map`, `map`).
#[derive(Args, Debug, Clone)]
pub struct SegmentFlags {
    /// The method: voronoi (the default for a map: the best on the ipa benchmark),
    /// morphological or distance; with --benchmark, also `all` (its default).
    #[arg(long)]
    pub method: Option<String>,
    /// The smallest seed patch, m² (default: the method's, 0.8 morphological, 0.35 distance,
    /// 0.1 Voronoi).
    #[arg(long)]
    pub min_area: Option<f64>,
    /// The largest seed patch, m² (default: the method's, 47 morphological, 163 distance,
    /// 10^6 Voronoi).
    #[arg(long)]
    pub max_area: Option<f64>,
    /// Leave enclosed obstacles (furniture) and unreached free patches without a room, as
    /// ipa_room_segmentation does (by default furniture joins the room around it and every
    /// free patch is a room).
    #[arg(long)]
    pub no_fill: bool,
    /// Merge a room into the one whose contact is over this share of its border (the floor a
    /// ring of chairs cut out of a room); `off` keeps every seed's room, as ipa does (default:
    /// the method's, 0.2 Voronoi, 0.3 the others).
    #[arg(long)]
    pub merge_islands: Option<String>,
}

impl SegmentFlags {
    /// The method named (Voronoi when none).
    pub fn method(&self) -> anyhow::Result<placekit::map::Method> {
        Ok(placekit::map::Method::parse(
            self.method.as_deref().unwrap_or("voronoi"),
        )?)
    }
}

/// `placekit map`: a map's rooms labelled from a run's scans.
#[derive(Args, Debug)]
pub struct MapCmd {
    /// The model that classifies the scans (a laser model).
    #[arg(long)]
    pub model: PathBuf,
    /// The scans: corrected logs with poses (with --labels, each room's true category is the
    /// majority of its scans' labels, and the labelling is scored by floor area). With
    /// --split / --part only that part's scans label the rooms; the map is built from all of
    /// them.
    #[command(flatten)]
    pub laser: ScanInput,
    /// The map (a ROS map_server YAML or a grey image); by default built from the logs.
    #[arg(long)]
    pub map: Option<PathBuf>,
    /// Metres per pixel of a map image, or of the map built from the logs (default 0.05).
    #[arg(long)]
    pub resolution: Option<f64>,
    /// Write the map built from the logs as a ROS map (this YAML and a PGM beside it).
    #[arg(long, conflicts_with = "map")]
    pub save_map: Option<PathBuf>,
    #[command(flatten)]
    pub segment: SegmentFlags,
    /// How a room's scans decide its category: mean (of their posteriors), vote (the
    /// majority of their decisions) or product (of their posteriors).
    #[arg(long, default_value = "mean")]
    pub room_decision: String,
    /// The classes a room may take (default: the model's, less doorway).
    #[arg(long, value_delimiter = ',')]
    pub room_classes: Vec<String>,
    /// Label the rooms from scans simulated inside each of them (with the model's beam layout,
    /// where a 0.2 m robot fits; unknown cells are walls) instead of the run's: a map alone
    /// (--map) is enough. With --laser-log the run still gives the map (without --map), the
    /// path and, with --labels, the truth.
    #[arg(long)]
    pub simulate: bool,
    /// With --simulate: scans per m² of a room (20 to 600 per room).
    #[arg(long, default_value_t = 30.0, requires = "simulate")]
    pub simulate_density: f64,
    /// With --simulate: the seed of the poses and the sensor noise.
    #[arg(long, default_value_t = 0, requires = "simulate")]
    pub seed: u64,
    /// A camera model whose frames (--sequence, a camera track with time stamps along the same
    /// run: make-tour --laser-tour) join the rooms' evidence, each placed at the pose of the
    /// run's latest scan before it.
    #[arg(long, requires = "sequence")]
    pub camera_model: Option<PathBuf>,
    /// With --camera-model: the camera track.
    #[arg(long, requires = "camera_model")]
    pub sequence: Option<PathBuf>,
    /// With --camera-model: a camera class name -> a room class name (e.g.
    /// entrance_hall=corridor); camera classes with no room class drop out.
    #[arg(long, value_delimiter = ',', requires = "camera_model")]
    pub class_map: Vec<String>,
    /// With --camera-model: a camera frame's weight against a scan's.
    #[arg(long, default_value_t = 1.0, requires = "camera_model")]
    pub camera_weight: f64,
    /// Divide the model's training class frequencies out of each scan's posterior (every
    /// category equally likely a priori; by default the model's frequencies stay).
    #[arg(long)]
    pub equal_priors: bool,
    /// Write the room ids as a 16-bit PNG here (a YAML with its resolution, origin and each
    /// room's category beside).
    #[arg(long)]
    pub room_ids: Option<PathBuf>,
    /// Draw the labelled map as a PNG: rooms coloured by category, doorways red, the path.
    #[arg(long)]
    pub picture: Option<PathBuf>,
    /// Write the rooms as GeoJSON polygons in metres (category, confidence, area).
    #[arg(long)]
    pub geojson: Option<PathBuf>,
    /// Print the rooms, doorways and score as JSON.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct SegmentMapCmd {
    /// The map: a ROS map_server YAML, or a grey image (250 and over free, the ipa maps'
    /// convention) at --resolution.
    #[arg(
        required_unless_present_any = ["benchmark", "laser_log"],
        conflicts_with_all = ["benchmark", "laser_log"]
    )]
    pub map: Option<PathBuf>,
    /// Build the map from a laser log with corrected poses instead (a SLAM-corrected CARMEN
    /// log, .log or .log.gz): log-odds updates along every beam that returned.
    #[arg(long, conflicts_with = "benchmark")]
    pub laser_log: Option<PathBuf>,
    /// With --laser-log: write the map built as a ROS map (this YAML and a PGM beside it).
    #[arg(long, requires = "laser_log")]
    pub save_map: Option<PathBuf>,
    /// Metres per pixel of a map image, or of the map built from --laser-log (default 0.05;
    /// a YAML gives its own).
    #[arg(long)]
    pub resolution: Option<f64>,
    #[command(flatten)]
    pub segment: SegmentFlags,
    /// A ground-truth segmentation (rooms white, separated by black lines, as ipa's
    /// `_gt_segmentation.png`): print the recall and precision of the rooms found.
    #[arg(long)]
    pub ground_truth: Option<PathBuf>,
    /// Write the room ids as a 16-bit PNG here (a YAML with its resolution and origin beside).
    #[arg(long)]
    pub labels: Option<PathBuf>,
    /// Draw the rooms in colour over the map, as a PNG.
    #[arg(long)]
    pub picture: Option<PathBuf>,
    /// Print the rooms (and the scores) as JSON.
    #[arg(long)]
    pub json: bool,
    /// Run the benchmark of Bormann et al. over this folder of ipa test maps
    /// (`<name>.png`, `<name>_furnitures.png`, ..., `<name>_gt_segmentation.png`).
    #[arg(long)]
    pub benchmark: Option<PathBuf>,
    /// With --benchmark: plain, furnished, trashbins, or all.
    #[arg(long, default_value = "all")]
    pub variant: String,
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
    pub eval: EvalRequest,
}

pub use placekit::frame_lines::FrameFormat;

#[derive(Args, Debug)]
pub struct ClassifyCmd {
    /// The model. Twice or more (or --fusion) fuses the models over a bag: one --topic per
    /// model, in order.
    #[arg(long, required_unless_present = "fusion")]
    pub model: Vec<PathBuf>,
    /// With --bag: the models, weights, class map and switch rate of a fusion (a file of
    /// `eval --save-fusion`), one --topic per model in its order.
    #[arg(long, conflicts_with_all = ["model", "class_map"], requires = "bag")]
    pub fusion: Option<PathBuf>,
    /// Fusing --model's: a model's class name -> the fused name (e.g. entrance_hall=corridor).
    #[arg(long, value_delimiter = ',')]
    pub class_map: Vec<String>,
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
    pub temporal: TemporalConfig,
    /// Draw the timeline of the classified frames (.png or .svg).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    #[command(flatten)]
    pub laser: ScanInput,
    /// With laser scans that have poses: draw the predicted category at every pose (.png or
    /// .svg).
    #[arg(long)]
    pub map: Option<PathBuf>,
    /// With laser scans that have poses: the rooms of their map (the room-id image's YAML of
    /// `map --room-ids` or `segment-map --labels`): each line says the room the robot is in,
    /// the room's category from the scans seen in it so far, and `entered room B from room
    /// A` when the scan crossed into another room.
    #[arg(long)]
    pub rooms: Option<PathBuf>,
    /// A ROS 2 bag (MCAP file) to classify, message by message: the messages of --topic
    /// (sensor_msgs/msg/Image mono8, rgb8 or bgr8; CompressedImage JPEG or PNG; LaserScan),
    /// a sequence the model's filter runs along. Each line's path is BAG#t=SEC.NANOSEC, the
    /// message header's stamp.
    #[arg(long, requires = "topic")]
    pub bag: Option<PathBuf>,
    /// With --bag: the topic to classify (e.g. /camera/image_raw); fusing, one per model.
    #[arg(long, requires = "bag")]
    pub topic: Vec<String>,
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
    pub laser: ScanInput,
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
    pub descriptor: DescriptorConfig,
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
    #[arg(
        long,
        required_unless_present = "laser_tour",
        conflicts_with = "laser_tour"
    )]
    pub labels: Option<PathBuf>,
    /// A multi-modal tour: the camera's track along this laser tour (a DR file of
    /// `simulate --tour cross-room`, or a labelled log), one photograph of the pose's room
    /// every 1/--camera-hz seconds, time-stamped (CSV path,label,segment,time). `make-bag
    /// --laser-log TOUR --sequence OUT` then writes both as one bag.
    #[arg(long)]
    pub laser_tour: Option<PathBuf>,
    /// With --laser-tour: camera frames per second.
    #[arg(long, default_value_t = CameraParams::default().rate_hz)]
    pub camera_hz: f64,
    /// With --laser-tour: the share of held views replaced, for their dwell, by an
    /// uninformative frame (a blur of the view or a close-up filling the frame), written as
    /// PNG files into OUT's folder, under <OUT stem>-uninformative/.
    #[arg(long, default_value_t = CameraParams::default().uninformative)]
    pub uninformative: f64,
    /// Labelled images to fill it with (DIR/<class>/*).
    #[arg(long)]
    pub images: PathBuf,
    /// Where to write the tour (CSV path,label,segment, and time with --laser-tour).
    #[arg(long)]
    pub out: PathBuf,
    /// Seed of the image draws.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Hold each drawn image for this many frames [default: 1; 5 with --laser-tour, a
    /// second at 5 Hz].
    #[arg(long)]
    pub dwell: Option<usize>,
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

#[derive(Args, Debug)]
pub struct CompareCmd {
    /// Reports written by `eval --protocol exploratory --json` (the same trials and seed).
    #[arg(required = true, num_args = 2..)]
    pub reports: Vec<PathBuf>,
    /// Significance level.
    #[arg(long, default_value_t = 0.01)]
    pub alpha: f64,
}

pub use placekit::ros2::sensor_bag::ImageEncoding as BagEncoding;

#[derive(Args, Debug)]
pub struct MakeBagCmd {
    /// Image files or folders (a folder's images in name order).
    pub inputs: Vec<PathBuf>,
    /// A sequence file (CSV, VPC label.txt with images, COLD places.lst): its frames in order.
    /// With --laser-log too (a multi-modal tour of `make-tour --laser-tour`): both topics in
    /// one bag, each image at its sequence's time stamp.
    #[arg(long)]
    pub sequence: Option<PathBuf>,
    #[command(flatten)]
    pub laser: ScanInput,
    /// With --sequence and --laser-log: the laser's topic (the images' is --topic).
    #[arg(long, default_value = placekit::ros2::sensor_bag::SCAN_TOPIC)]
    pub scan_topic: String,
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
