//! The frame descriptors a model can use, behind one type: spatial CENTRIST (the VPC system),
//! global CENTRIST and GIST (the two signatures of Temporal Bag-of-Words).

use std::path::Path;

use placekit_core::{Error, GrayImage, Result};
use placekit_vision::centrist::{CentristExtractor, CentristParams, SpatialCentrist};
use placekit_vision::decode::ImageLoader;
use placekit_vision::gist::{GistExtractor, GistParams};
use serde::{Deserialize, Serialize};

/// Which descriptor, with its settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Descriptor {
    /// Spatial CENTRIST: one histogram per sub-window (VPC, Sec. IV-A).
    SpatialCentrist(CentristParams),
    /// Global CENTRIST: one histogram for the whole image (TBoW, Sec. 3.1).
    GlobalCentrist(CentristParams),
    /// GIST as the LEAR code computes it (TBoW, Sec. 3.1).
    Gist(GistParams),
}

impl Descriptor {
    /// Checks the settings.
    pub fn check(&self) -> Result<()> {
        match self {
            Descriptor::SpatialCentrist(p) | Descriptor::GlobalCentrist(p) => p.check(),
            Descriptor::Gist(p) => p.check(),
        }
    }

    /// A short human-readable summary.
    pub fn summary(&self) -> String {
        match self {
            Descriptor::SpatialCentrist(p) => format!(
                "spatial CENTRIST: {g}x{g} sub-windows, {} bins, census of the {} image",
                p.bins(),
                if p.sobel {
                    "Sobel gradient"
                } else {
                    "intensity"
                },
                g = p.grid
            ),
            Descriptor::GlobalCentrist(p) => format!(
                "global CENTRIST: {} bins, census of the {} image",
                p.bins(),
                if p.sobel {
                    "Sobel gradient"
                } else {
                    "intensity"
                }
            ),
            Descriptor::Gist(p) => format!(
                "GIST ({}): orientations {:?}, {b}x{b} blocks, {} values, images resized to {}",
                if p.color { "colour" } else { "grey" },
                p.orientations,
                p.len(),
                p.size
                    .map(|s| format!("{s}x{s}"))
                    .unwrap_or_else(|| "(kept)".into()),
                b = p.blocks
            ),
        }
    }
}

/// One frame's description.
#[derive(Clone, Debug, PartialEq)]
pub enum Description {
    /// Per-sub-window histograms.
    Spatial(SpatialCentrist),
    /// One vector for the whole frame.
    Global(Vec<f32>),
}

/// Computes a [`Descriptor`], keeping scratch (and GIST filter banks) between frames.
#[derive(Debug)]
pub enum Describer {
    /// CENTRIST, spatial or global.
    Centrist {
        /// The extractor.
        extractor: CentristExtractor,
        /// Spatial (per window) or global.
        spatial: bool,
    },
    /// GIST.
    Gist(Box<GistExtractor>),
}

impl Describer {
    /// A describer for `descriptor`.
    pub fn new(descriptor: &Descriptor) -> Result<Self> {
        Ok(match descriptor {
            Descriptor::SpatialCentrist(p) => Describer::Centrist {
                extractor: CentristExtractor::new(p.clone())?,
                spatial: true,
            },
            Descriptor::GlobalCentrist(p) => Describer::Centrist {
                extractor: CentristExtractor::new(p.clone())?,
                spatial: false,
            },
            Descriptor::Gist(p) => Describer::Gist(Box::new(GistExtractor::new(p.clone())?)),
        })
    }

    /// Describes a grey frame (colour GIST sees it as R = G = B).
    pub fn describe_gray(&mut self, img: &GrayImage) -> Result<Description> {
        match self {
            Describer::Centrist { extractor, spatial } => {
                let d = extractor.describe(img)?;
                Ok(if *spatial {
                    Description::Spatial(d)
                } else {
                    Description::Global(d.global().to_vec())
                })
            }
            Describer::Gist(g) => Ok(Description::Global(g.describe_gray(img)?)),
        }
    }

    /// Reads and describes an image file (colour GIST reads the colour channels).
    pub fn describe_file(&mut self, loader: &ImageLoader, path: &Path) -> Result<Description> {
        let named = |e: Error| match e {
            e @ (Error::Io { .. } | Error::Decode { .. } | Error::ImageTooLarge { .. }) => e,
            other => Error::Decode {
                path: path.to_path_buf(),
                message: other.to_string(),
            },
        };
        match self {
            Describer::Gist(g) if g.params().color => {
                let rgb = loader.load_rgb(path)?;
                g.describe_rgb(&rgb).map(Description::Global).map_err(named)
            }
            _ => {
                let img = loader.load_gray(path)?;
                self.describe_gray(&img).map_err(named)
            }
        }
    }
}
