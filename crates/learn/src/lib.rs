//! # placekit-learn
//!
//! Codebooks and classifiers, on plain `f32` rows:
//!
//! - [`adaboost`]: discrete AdaBoost with decision stumps, multi-class by a decision list or
//!   one against the rest, with calibrated probabilities (Mozos, Stachniss & Burgard 2005);
//! - [`kmeans`]: k-means with k-means++ seeding (Arthur & Vassilvitskii 2007), the VPC
//!   paper's per-sub-window codebooks (Wu et al. 2009, Sec. V-C: K = 50);
//! - [`naive_bayes`]: naive Bayes over codeword indices with additive smoothing (VPC Eq. 3);
//! - [`pca`]: principal component analysis (GIST to 80 dimensions, Guillaume et al. 2011);
//! - [`som`]: toroidal self-organizing maps, the Temporal Bag-of-Words vocabulary;
//! - [`svm`]: C-SVC by SMO (Fan-Chen-Lin working sets, shrinking) with χ² and other kernels on
//!   dense or sparse vectors, probability outputs, per-class weights, cross-validated grid
//!   search and a linear coordinate-descent path (Pronobis et al. 2006).
//!
//! Every model is plain data (serde), every fit takes a `seed` and gives the same model
//! whatever the number of threads.
#![deny(missing_docs)]

pub mod adaboost;
pub mod kmeans;
pub mod naive_bayes;
pub mod pca;
pub mod som;
mod stored;
pub mod svm;
