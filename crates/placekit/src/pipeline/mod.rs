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
//!
//! The files follow a model's life: [`params`] (what to train, and the presets), [`training`],
//! [`model`] (what was trained), [`inference`] (what it says of a description), and [`batch`]
//! (describing many frames at once, for both).

mod batch;
mod inference;
mod model;
mod params;
mod training;

pub(crate) use batch::{describe_files, describe_files_as, describe_files_each, describe_scans};
pub use model::{Classifier, Model, Provenance, Quantizer};
pub(crate) use params::params_for_scans;
pub use params::{
    ClassifierSpec, CodebookSpec, EvidenceCalibration, GridSpec, SvmSpec, TemporalModel,
    TrainParams, HOC_C_GRID, HOC_POWER,
};

pub use crate::describe::{Describer, Description, Descriptor};
pub use crate::features::{FeatureMap, FeatureSpec};
