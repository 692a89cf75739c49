//! Datasets: labelled images, labelled laser scans, labelled frame sequences, tours built from
//! them, synthetic data.

pub mod folder;
pub mod multimodal;
pub mod sequence;
pub mod synthetic;
pub mod tour;

pub use folder::{ImageSet, LabelledImage, SplitImageSet};
// Labelled scan sets and their pose splits are read with the laser (`placekit_laser`); the
// names stay here for the protocols that take them.
pub use placekit_laser::pose_split::{self, PoseSplit, Side};
pub use placekit_laser::scan_set::{self as scans, ScanSet};
pub use sequence::{Frame, Sequence};
