//! # placekit
//!
//! "Where am I?" for a mobile robot with a camera: place categorization (what kind of room
//! is this, in a building never seen) and, frame by frame, integration of the evidence over
//! time.
//!
//! This crate is the facade. It re-exports the pipeline's crates —
//! [`core`] (types, errors), [`vision`] (decoding, CENTRIST, GIST, CRFH, SIFT), [`laser`]
//! (scans, logs, simulated worlds, Mozos features), [`learn`] (k-means++, naive Bayes, PCA,
//! SOMs, SVMs, AdaBoost), [`temporal`] (the Bayesian filter, windowed integration), [`eval`]
//! (datasets, metrics, statistics, plots) — and composes them:
//!
//! - [`Model`]: the whole trained pipeline: by default the Visual Place Categorization system
//!   (Wu, Christensen & Rehg, IROS 2009: spatial CENTRIST of the Sobel image, one k-means++
//!   codebook per sub-window, naive Bayes over the 16 codewords, Bayesian filter settings),
//!   or Temporal Bag-of-Words (GIST, SOM, windowed integration), or a discriminative model
//!   (CRFH, spatial-pyramid CENTRIST or a combination, one-vs-one SVM with probabilities);
//!   or, from 2-D laser scans, Mozos et al.'s geometric features with boosted stumps (or an
//!   SVM), per scan or per room;
//! - [`model_file`]: the versioned, checksummed model file;
//! - [`Stream`]: a model run over a sequence of frames, with and without the filter;
//! - [`bag_run`]: a model over one topic of a recorded ROS 2 bag, beliefs written back;
//! - [`frame_lines`]: a run's answers as CSV or JSON lines, one per frame;
//! - [`frames`]: labelled frames of either sense on one timeline, and their evidence;
//! - [`fusion`]: several models (camera and laser) over one class set feeding one belief,
//!   each frame at its own time stamp;
//! - [`room_labels`]: a segmented map's rooms labelled from a run's scans (a category and a
//!   confidence per room; a pose's room and category);
//! - [`scan_input`]: where a run's laser scans come from (logs, DR files, labels, a part);
//! - [`training`]: training as one request (images or scans, the run's settings), the model
//!   written;
//! - [`part_learning`]: a part library (sHoP) learned from scans, for the HoC descriptor;
//! - [`simulation`]: simulated laser recordings of floor plans, maps or generated apartments;
//! - [`evaluation`]: an evaluation as one value: what to evaluate, and what it found (the
//!   text `placekit eval` prints and the sections `placekit report` draws);
//! - [`experiment`]: the evaluation protocols (test folder, leave one group out, sequences,
//!   scan sets);
//! - [`exploratory`]: exploratory room categorization over random splits of rooms (Uršič et
//!   al. 2013).
//!
//! ```
//! use placekit::{Model, TrainParams};
//! use placekit::eval::dataset::synthetic::SyntheticWorld;
//!
//! let world = SyntheticWorld::new(7);
//! let train = world.training_set(30, 0.0).unwrap();
//! let mut params = TrainParams::default();
//! params.kmeans_mut().unwrap().k = 8;
//! let model = Model::train_images(&params, world.classes(), &train, &placekit::NoProgress).unwrap();
//! let mut stream = model.stream().unwrap();
//! let frame = world.image(2, 999).unwrap();
//! let out = stream.push(&frame).unwrap();
//! assert_eq!(model.classes().name(out.filtered), "kitchen");
//! ```
#![deny(missing_docs)]

pub mod bag_run;
pub mod config;
pub mod demo;
mod describe;
pub mod evaluation;
pub mod experiment;
pub mod exploratory;
mod features;
mod format2;
pub mod frame_lines;
pub mod frames;
pub mod fusion;
pub mod model_file;
pub mod part_learning;
pub mod part_library_file;
mod pipeline;
mod progress;
pub mod room_labels;
pub mod scan_input;
pub mod simulation;
pub mod spec;
mod stream;
pub mod summary;
pub mod training;
pub mod window_sweep;

pub use describe::{summarise_room, Frame, Sense};
pub use pipeline::{
    Classifier, ClassifierSpec, CodebookSpec, Describer, Description, Descriptor,
    EvidenceCalibration, FeatureMap, FeatureSpec, GridSpec, Model, Provenance, Quantizer, SvmSpec,
    TemporalModel, TrainParams,
};
pub use progress::{note_all, NoProgress, Progress};
pub use stream::{timeline_tracks, FrameOutput, Stream};

pub use placekit_core as core;
pub use placekit_eval as eval;
pub use placekit_laser as laser;
pub use placekit_learn as learn;
pub use placekit_map as map;
pub use placekit_ros2 as ros2;
pub use placekit_temporal as temporal;
pub use placekit_vision as vision;
