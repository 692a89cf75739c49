//! # placekit-core
//!
//! Shared vocabulary of the placekit workspace: the concrete image type every descriptor reads
//! ([`GrayImage`]), the ordered set of class names ([`ClassSet`]), the one error type of the
//! library crates ([`Error`]) and a small deterministic random number generator ([`SplitMix64`])
//! whose streams are derived from a seed and an index, never from a thread.
//!
//! Nothing here knows about a particular paper; the crates further down the pipeline
//! (`vision` -> `learn` -> `temporal` -> `eval` -> `placekit`) build on these types.
#![deny(missing_docs)]

pub mod bounded_read;
mod classes;
pub mod distance_transform;
mod error;
pub mod fsio;
mod image;
mod keyword;
pub mod logspace;
pub mod nesting;
pub mod postcard_layout;
pub mod raster;
mod rng;
pub mod tensor_field;

pub use classes::{name_pairs, ClassSet};
pub use error::{check_count, cut_message, Error, ParseError, Result, MAX_MESSAGE_CHARS};
pub use image::{GrayImage, RgbImage};
pub use rng::SplitMix64;
