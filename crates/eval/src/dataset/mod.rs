//! Datasets: labelled images, labelled laser scans, labelled frame sequences, tours built from
//! them, synthetic data.

pub mod folder;
pub mod scans;
pub mod sequence;
pub mod synthetic;
pub mod tour;

pub use folder::{ImageSet, LabelledImage, SplitImageSet};
pub use scans::ScanSet;
pub use sequence::{Frame, Sequence};
