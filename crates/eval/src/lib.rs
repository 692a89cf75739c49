//! # placekit-eval
//!
//! Everything around the classifiers: where labelled data comes from and how results are
//! measured and shown.
//!
//! - [`dataset`]: folder-per-class image sets, labelled frame sequences (CSV, the VPC
//!   `label.txt` frame ranges, COLD `places.lst`), virtual tours, and a synthetic world for
//!   the demo;
//! - [`metrics`]: confusion matrices, per-class and mean accuracies, JSON reports;
//! - [`calibration`]: how far posteriors can be believed (NLL, expected calibration error)
//!   and the temperature that calibrates them;
//! - [`protocol`]: leave-one-group-out aggregation (the VPC protocol, Wu et al. 2009, Sec. V);
//! - [`stats`]: mean and standard deviation over trials, paired t-tests (Uršič et al. 2013);
//! - [`parts_figure`]: pictures of a part library and of the parts found in a scan;
//! - [`plot`]: the timeline figure (ground truth against predictions, VPC Fig. 4);
//! - [`report`]: a run's report as one self-contained HTML page (`placekit report`).
#![deny(missing_docs)]

pub mod calibration;
pub mod dataset;
pub mod metrics;
pub mod parts_figure;
pub mod plot;
pub mod protocol;
pub mod report;
pub mod stats;
