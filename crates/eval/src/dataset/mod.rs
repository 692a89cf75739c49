//! Datasets: labelled images, labelled frame sequences, tours built from both, synthetic data.

pub mod folder;
pub mod sequence;
pub mod synthetic;
pub mod tour;

pub use folder::{ImageSet, LabelledImage, SplitImageSet};
pub use sequence::{Frame, Sequence};
