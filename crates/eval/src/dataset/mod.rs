//! Datasets: labelled images, labelled laser scans, labelled frame sequences, tours built from
//! them, synthetic data.

pub mod folder;
pub mod pose_split;
pub mod scans;
pub mod sequence;
pub mod synthetic;
pub mod tour;

pub use folder::{ImageSet, LabelledImage, SplitImageSet};
pub use pose_split::{PoseSplit, Side};
pub use scans::ScanSet;
pub use sequence::{Frame, Sequence};
