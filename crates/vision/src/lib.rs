//! # placekit-vision
//!
//! Reading images and describing them:
//!
//! - [`decode`]: JPEG / PNG / PPM / PGM to 8-bit grey (ITU-R BT.601 weights, OpenCV's rounding),
//!   with a pixel limit checked before the pixels are allocated;
//! - [`resize`]: bilinear resampling to a fixed width;
//! - [`crfh`]: composed receptive-field histograms (Pronobis et al. 2006, libCRFH);
//! - [`gist`]: the GIST descriptor as the LEAR C code computes it (with [`fft2`] and
//!   [`circular_filter`]);
//! - [`sobel`], [`census`]: the two image transforms behind CENTRIST;
//! - [`pyramid`]: spatial-pyramid CENTRIST with shifted blocks (Wu & Rehg, PAMI 2011);
//! - [`sift`]: one SIFT descriptor per sub-window (the VPC paper's comparison, Table IV);
//! - [`centrist`]: census-transform histograms over the whole image and over a grid of
//!   sub-windows (Wu, Christensen & Rehg, IROS 2009, Sec. IV-A).
//!
//! ```
//! use placekit_core::GrayImage;
//! use placekit_vision::centrist::{CentristParams, CentristExtractor};
//!
//! let img = GrayImage::from_fn(64, 48, |x, y| ((x * 7 + y * 3) % 256) as u8).unwrap();
//! let mut extractor = CentristExtractor::new(CentristParams::default()).unwrap();
//! let d = extractor.describe(&img).unwrap();
//! assert_eq!(d.windows(), 16);
//! let sum: f32 = d.window(0).iter().sum();
//! assert!((sum - 1.0).abs() < 1e-5);
//! ```
#![deny(missing_docs)]

pub mod census;
pub mod centrist;
pub mod circular_filter;
pub mod crfh;
pub mod decode;
pub mod fft2;
pub mod gist;
pub mod jpeg_markers;
pub mod pyramid;
pub mod resize;
pub mod sift;
pub mod sobel;
