//! The frame descriptors a model can use, behind one type: spatial CENTRIST (the VPC system),
//! global CENTRIST and GIST (the two signatures of Temporal Bag-of-Words), spatial-pyramid
//! CENTRIST (Wu & Rehg, PAMI 2011) and composed receptive-field histograms (Pronobis et al.
//! 2006), the last two for the SVM.

use std::borrow::Cow;
use std::path::Path;

use placekit_core::{Error, GrayImage, Result, RgbImage};
use placekit_vision::centrist::{CentristExtractor, CentristParams, SpatialCentrist};
use placekit_vision::crfh::{CrfhExtractor, CrfhParams};
use placekit_vision::decode::{Decoded, ImageLoader};
use placekit_vision::gist::{GistExtractor, GistParams};
use placekit_vision::pyramid::{PyramidExtractor, PyramidParams};
use placekit_vision::sift::{SiftParams, SIFT_LEN};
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
    /// Spatial-pyramid CENTRIST: 31 block histograms (CENTRIST journal paper, Sec. 4.3).
    PyramidCentrist(PyramidParams),
    /// A composed receptive-field histogram, sparse (Pronobis et al. 2006, Sec. III-A).
    Crfh(CrfhParams),
    /// One SIFT descriptor per sub-window, in place of CENTRIST (VPC, Table IV).
    SpatialSift(SiftParams),
    /// Several descriptors of the same frame, for an SVM: concatenated (with weights) or
    /// each with its own kernel in a sum of kernels (at most four, none a combination).
    Combination(Vec<Descriptor>),
}

impl Descriptor {
    /// Checks the settings.
    pub fn check(&self) -> Result<()> {
        match self {
            Descriptor::SpatialCentrist(p) | Descriptor::GlobalCentrist(p) => p.check(),
            Descriptor::Gist(p) => p.check(),
            Descriptor::PyramidCentrist(p) => p.check(),
            Descriptor::SpatialSift(p) => p.check(),
            Descriptor::Combination(parts) => {
                if parts.is_empty()
                    || parts.len() > placekit_learn::svm::kernel::MAX_SUM_PARTS
                    || parts
                        .iter()
                        .any(|p| matches!(p, Descriptor::Combination(_)))
                {
                    return Err(Error::param(
                        "combine",
                        "a combination has 1 to 4 descriptors, none itself a combination",
                    ));
                }
                parts.iter().try_for_each(Descriptor::check)
            }
            Descriptor::Crfh(p) => {
                if p.cells() > u32::MAX as u64 {
                    return Err(Error::param(
                        "crfh",
                        format!("{} cells; at most 2^32 are supported", p.cells()),
                    ));
                }
                Ok(())
            }
        }
    }

    /// The length of the descriptor's vector (cells of a CRFH).
    pub fn len(&self) -> usize {
        match self {
            Descriptor::SpatialCentrist(p) => p.windows() * p.bins(),
            Descriptor::GlobalCentrist(p) => p.bins(),
            Descriptor::Gist(p) => p.len(),
            Descriptor::PyramidCentrist(p) => p.len(),
            Descriptor::Crfh(p) => p.cells() as usize,
            Descriptor::SpatialSift(p) => p.windows() * SIFT_LEN,
            Descriptor::Combination(parts) => parts.iter().map(Descriptor::len).sum(),
        }
    }

    /// True when the descriptor (or a part of it) is a sparse histogram.
    pub fn is_sparse(&self) -> bool {
        match self {
            Descriptor::Crfh(_) => true,
            Descriptor::Combination(parts) => parts.iter().any(Descriptor::is_sparse),
            _ => false,
        }
    }

    /// Always false: every descriptor has values.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The descriptor as equal blocks, (blocks, values per block): the sub-windows of spatial
    /// CENTRIST, the pyramid's blocks, one block for the global descriptors.
    pub fn blocks(&self) -> (usize, usize) {
        match self {
            Descriptor::SpatialCentrist(p) => (p.windows(), p.bins()),
            Descriptor::PyramidCentrist(p) => (p.blocks(), p.bins()),
            Descriptor::SpatialSift(p) => (p.windows(), SIFT_LEN),
            d => (1, d.len()),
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
            Descriptor::PyramidCentrist(p) => format!(
                "spatial-pyramid CENTRIST: {} levels, {} blocks of {} bins, census of the {} image",
                p.levels,
                p.blocks(),
                p.bins(),
                if p.sobel {
                    "Sobel gradient"
                } else {
                    "intensity"
                }
            ),
            Descriptor::SpatialSift(p) => format!(
                "SIFT per sub-window: {g}x{g} sub-windows, 128 values each",
                g = p.grid
            ),
            Descriptor::Combination(parts) => format!(
                "combination of [{}]",
                parts
                    .iter()
                    .map(Descriptor::summary)
                    .collect::<Vec<_>>()
                    .join("] + [")
            ),
            Descriptor::Crfh(p) => format!(
                "CRFH {} ({} cells, sparse), border {}",
                p.spec(),
                p.cells(),
                p.skip_border
            ),
        }
    }
}

/// One frame's description.
#[derive(Clone, Debug, PartialEq)]
pub enum Description {
    /// Per-sub-window histograms.
    Spatial(SpatialCentrist),
    /// One vector for the whole frame (the pyramid's blocks concatenated).
    Global(Vec<f32>),
    /// A sparse histogram: (cell, value) pairs in increasing cell order.
    Sparse(Vec<(u32, f32)>),
    /// One description per part of a combination.
    Parts(Vec<Description>),
}

impl Description {
    /// The values of a dense description, all sub-windows concatenated.
    pub fn dense(&self) -> Option<&[f32]> {
        match self {
            Description::Spatial(s) => Some(s.as_slice()),
            Description::Global(v) => Some(v),
            Description::Sparse(_) | Description::Parts(_) => None,
        }
    }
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
    /// Spatial-pyramid CENTRIST.
    Pyramid(PyramidExtractor),
    /// CRFH.
    Crfh(CrfhExtractor),
    /// SIFT per sub-window.
    Sift(SiftParams),
    /// One describer per part of a combination.
    Parts(Vec<Describer>),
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
            Descriptor::PyramidCentrist(p) => Describer::Pyramid(PyramidExtractor::new(p.clone())?),
            Descriptor::Crfh(p) => {
                descriptor.check()?;
                Describer::Crfh(CrfhExtractor::new(p.clone())?)
            }
            Descriptor::SpatialSift(p) => {
                p.check()?;
                Describer::Sift(p.clone())
            }
            Descriptor::Combination(parts) => {
                descriptor.check()?;
                Describer::Parts(parts.iter().map(Describer::new).collect::<Result<_>>()?)
            }
        })
    }

    /// Describes a grey frame (colour GIST and CRFH see it as R = G = B).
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
            Describer::Pyramid(p) => Ok(Description::Global(p.describe(img)?)),
            Describer::Crfh(c) => describe_crfh(c, &RgbImage::from_gray(img)),
            Describer::Sift(p) => Ok(Description::Spatial(placekit_vision::sift::describe(
                p, img,
            )?)),
            Describer::Parts(parts) => Ok(Description::Parts(
                parts
                    .iter_mut()
                    .map(|d| d.describe_gray(img))
                    .collect::<Result<_>>()?,
            )),
        }
    }

    /// Reads and describes an image file (colour GIST and CRFH read the colour channels).
    pub fn describe_file(&mut self, loader: &ImageLoader, path: &Path) -> Result<Description> {
        self.describe_file_as(loader, path, false)
    }

    /// [`Describer::describe_file`] of the image or of its left-right mirror (training-set
    /// augmentation).
    pub fn describe_file_as(
        &mut self,
        loader: &ImageLoader,
        path: &Path,
        mirror: bool,
    ) -> Result<Description> {
        self.describe_decoded(Cow::Owned(loader.load(path)?), path, mirror)
    }

    /// Describes a decoded file: owned by a single descriptor (a grey reader takes its
    /// pixels without a copy), shared by a combination's parts (each reads it grey or colour
    /// as it needs).
    fn describe_decoded(
        &mut self,
        decoded: Cow<'_, Decoded>,
        path: &Path,
        mirror: bool,
    ) -> Result<Description> {
        let flip_rgb = |i: RgbImage| if mirror { i.mirrored() } else { i };
        let flip_gray = |i: GrayImage| if mirror { i.mirrored() } else { i };
        let named = |e: Error| match e {
            e @ (Error::Io { .. } | Error::Decode { .. } | Error::ImageTooLarge { .. }) => e,
            other => Error::Decode {
                path: path.to_path_buf(),
                message: other.to_string(),
            },
        };
        match self {
            Describer::Gist(g) if g.params().color => {
                let rgb = flip_rgb(decoded.rgb()?);
                g.describe_rgb(&rgb).map(Description::Global).map_err(named)
            }
            Describer::Crfh(c) => {
                let rgb = flip_rgb(decoded.rgb()?);
                describe_crfh(c, &rgb).map_err(named)
            }
            Describer::Parts(parts) => Ok(Description::Parts(
                parts
                    .iter_mut()
                    .map(|d| d.describe_decoded(Cow::Borrowed(&*decoded), path, mirror))
                    .collect::<Result<_>>()?,
            )),
            _ => {
                let img = flip_gray(decoded.into_owned().into_gray()?);
                self.describe_gray(&img).map_err(named)
            }
        }
    }
}

fn describe_crfh(c: &CrfhExtractor, img: &RgbImage) -> Result<Description> {
    let h = c.describe(img)?;
    Ok(Description::Sparse(
        h.cells.iter().map(|&(i, v)| (i as u32, v as f32)).collect(),
    ))
}
