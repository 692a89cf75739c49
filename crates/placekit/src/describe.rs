//! The frame descriptors a model can use, behind one type, grouped by sensor.
//!
//! Camera: spatial CENTRIST (the VPC system), global CENTRIST and GIST (the two signatures of
//! Temporal Bag-of-Words), spatial-pyramid CENTRIST (Wu & Rehg, PAMI 2011) and composed
//! receptive-field histograms (Pronobis et al. 2006), the last two for the SVM.
//!
//! Laser: the single-scan geometric features of Mozos et al. (2005), for the boosted
//! classifier or an SVM. A laser descriptor remembers the beam geometry of the scans its model
//! was trained on and refuses scans of another geometry (another sensor, another beam count)
//! with a named error: features of a 240-degree scan mean something else than those of a
//! 180-degree one.
//!
//! A frame is an image or a scan ([`Frame`]); after the descriptor, every stage of the
//! pipeline is the same for both.

use std::borrow::Cow;
use std::path::Path;

use placekit_core::{Error, GrayImage, Result, RgbImage};
use placekit_laser::features::MozosParams;
use placekit_laser::hoc::HocParams;
use placekit_laser::shop::PartLibrary;
use placekit_laser::{Scan, ScanGeometry};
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
    Combination(
        #[serde(deserialize_with = "placekit_core::nesting::deserialize_nested")] Vec<Descriptor>,
    ),
    /// Laser: the geometric features of one scan (Mozos et al. 2005, Sec. IV).
    Mozos {
        /// Feature settings.
        features: MozosParams,
        /// The beam geometry of the training scans (set by training; `None` accepts any).
        sensor: Option<ScanGeometry>,
    },
    /// A whole room: the mean and the standard deviation, dimension by dimension, of a dense
    /// descriptor over the room's frames (Uršič et al. 2013, Sec. 4.2: "a single feature
    /// vector is created as a composition of an average and standard deviation of all the
    /// descriptors in the set"). Its frames are sets of frames.
    RoomSummary(
        #[serde(deserialize_with = "placekit_core::nesting::deserialize_nested")] Box<Descriptor>,
    ),
    /// Laser: the Histogram of Compositions of one scan over a learned part library (Uršič et
    /// al. 2013, Sec. 4.1).
    Hoc {
        /// Layer and regions.
        params: HocParams,
        /// The learned hierarchy (part of the model).
        library: Box<PartLibrary>,
        /// The beam geometry of the training scans (set by training; `None` accepts any).
        sensor: Option<ScanGeometry>,
    },
}

/// Which sensor a descriptor reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sense {
    /// Images.
    Camera,
    /// 2-D laser scans.
    Laser,
}

/// One frame of either sense.
#[derive(Clone, Copy, Debug)]
pub enum Frame<'a> {
    /// An image file.
    ImageFile(&'a Path),
    /// A grey image in memory.
    Image(&'a GrayImage),
    /// An image decoded in memory, grey or colour (a message of a ROS 2 bag, say): colour
    /// descriptors see its colours.
    Decoded(&'a Decoded),
    /// A laser scan.
    Scan(&'a Scan),
}

impl Descriptor {
    /// Which sensor it reads.
    pub fn sense(&self) -> Sense {
        match self {
            Descriptor::Mozos { .. } | Descriptor::Hoc { .. } => Sense::Laser,
            Descriptor::RoomSummary(inner) => inner.sense(),
            Descriptor::Combination(parts) => parts.first().map_or(Sense::Camera, |p| p.sense()),
            _ => Sense::Camera,
        }
    }

    /// The beam geometry a laser descriptor expects (`None`: any, or a camera descriptor).
    pub fn sensor(&self) -> Option<&ScanGeometry> {
        match self {
            Descriptor::Mozos { sensor, .. } | Descriptor::Hoc { sensor, .. } => sensor.as_ref(),
            Descriptor::RoomSummary(inner) => inner.sensor(),
            Descriptor::Combination(parts) => parts.iter().find_map(|p| p.sensor()),
            _ => None,
        }
    }

    /// The same descriptor expecting scans of `geometry` (a camera descriptor is unchanged).
    pub fn with_sensor(&self, geometry: ScanGeometry) -> Descriptor {
        match self {
            Descriptor::Mozos { features, .. } => Descriptor::Mozos {
                features: features.clone(),
                sensor: Some(geometry),
            },
            Descriptor::RoomSummary(inner) => {
                Descriptor::RoomSummary(Box::new(inner.with_sensor(geometry)))
            }
            Descriptor::Combination(parts) => {
                Descriptor::Combination(parts.iter().map(|p| p.with_sensor(geometry)).collect())
            }
            Descriptor::Hoc {
                params, library, ..
            } => Descriptor::Hoc {
                params: params.clone(),
                library: library.clone(),
                sensor: Some(geometry),
            },
            d => d.clone(),
        }
    }

    /// Checks the settings.
    pub fn check(&self) -> Result<()> {
        match self {
            Descriptor::Mozos { features, .. } => features.check(),
            Descriptor::Hoc {
                params, library, ..
            } => {
                library.validate()?;
                params.check(library)
            }
            Descriptor::RoomSummary(inner) => {
                if inner.is_sparse()
                    || matches!(
                        **inner,
                        Descriptor::Combination(_) | Descriptor::RoomSummary(_)
                    )
                {
                    return Err(Error::param(
                        "descriptor",
                        "a room summary is of one dense descriptor (not sparse, a combination or another summary)",
                    ));
                }
                inner.check()
            }
            Descriptor::SpatialCentrist(p) | Descriptor::GlobalCentrist(p) => p.check(),
            Descriptor::Gist(p) => p.check(),
            Descriptor::PyramidCentrist(p) => p.check(),
            Descriptor::SpatialSift(p) => p.check(),
            Descriptor::Combination(parts) => {
                let summary = |p: &Descriptor| matches!(p, Descriptor::RoomSummary(_));
                if parts.is_empty()
                    || parts.len() > placekit_learn::svm::kernel::MAX_SUM_PARTS
                    || parts.iter().any(|p| {
                        matches!(p, Descriptor::Combination(_))
                            || p.sense() != parts[0].sense()
                            || summary(p) != summary(&parts[0])
                    })
                {
                    return Err(Error::param(
                        "combine",
                        "a combination has 1 to 4 descriptors of one sensor (camera or laser), none itself a combination, all or none of them room summaries",
                    ));
                }
                parts.iter().try_for_each(Descriptor::check)
            }
            Descriptor::Crfh(p) => p.check(),
        }
    }

    /// The names of a laser descriptor's values, in order (Mozos et al.'s feature names,
    /// `hoc0`, `hoc1`, ... for a HoC): the columns of `placekit describe --laser-log`. None
    /// for the camera's descriptors and for combinations.
    pub fn value_names(&self) -> Option<Vec<String>> {
        match self {
            Descriptor::Mozos { features, .. } => {
                Some(features.names().iter().map(|n| n.to_string()).collect())
            }
            Descriptor::Hoc {
                params, library, ..
            } => Some(
                (0..params.len(library))
                    .map(|k| format!("hoc{k}"))
                    .collect(),
            ),
            _ => None,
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
            Descriptor::Mozos { features, .. } => features.len(),
            Descriptor::RoomSummary(inner) => 2 * inner.len(),
            Descriptor::Hoc {
                params, library, ..
            } => params.len(library),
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
            Descriptor::RoomSummary(inner) => (2, inner.len()),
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
            Descriptor::Mozos { features, sensor } => format!(
                "laser: Mozos et al. geometric features ({} values: beams{}; cut {} m), scans of {}",
                features.len(),
                if features.polygon { " and polygon" } else { " only" },
                features.cut,
                sensor
                    .map(|g| g.summary())
                    .unwrap_or_else(|| "any geometry".into())
            ),
            Descriptor::RoomSummary(inner) => format!(
                "room summary: mean and standard deviation over a room's frames of [{}]",
                inner.summary()
            ),
            Descriptor::Hoc {
                params,
                library,
                sensor,
            } => format!(
                "laser: Histogram of Compositions, layer {} ({} part types x {} regions = {} values), part library of layers 1-{} with {:?} parts (learned from {} scans), scans of {}",
                params.layer,
                params.bins(library),
                params.regions(),
                params.len(library),
                library.top(),
                library.sizes(),
                library.trained_on,
                sensor
                    .map(|g| g.summary())
                    .unwrap_or_else(|| "any geometry".into())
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
    /// Laser geometric features.
    Mozos {
        /// The settings.
        features: MozosParams,
        /// The expected beam geometry.
        sensor: Option<ScanGeometry>,
    },
    /// A room summary over the frames the inner describer describes.
    RoomSummary(Box<Describer>),
    /// The Histogram of Compositions.
    Hoc {
        /// Layer and regions.
        params: HocParams,
        /// The part library.
        library: Box<PartLibrary>,
        /// The expected beam geometry.
        sensor: Option<ScanGeometry>,
    },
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
            Descriptor::Mozos { features, sensor } => {
                features.check()?;
                Describer::Mozos {
                    features: features.clone(),
                    sensor: *sensor,
                }
            }
            Descriptor::RoomSummary(inner) => {
                descriptor.check()?;
                Describer::RoomSummary(Box::new(Describer::new(inner)?))
            }
            Descriptor::Hoc {
                params,
                library,
                sensor,
            } => {
                descriptor.check()?;
                Describer::Hoc {
                    params: params.clone(),
                    library: library.clone(),
                    sensor: *sensor,
                }
            }
        })
    }

    /// Describes a room: the mean and standard deviation of its frames' descriptions (a room
    /// summary describer only).
    pub fn describe_room(
        &mut self,
        loader: &ImageLoader,
        frames: &[Frame<'_>],
    ) -> Result<Description> {
        let Describer::RoomSummary(inner) = self else {
            return Err(Error::InvalidData(
                "this model describes single frames, not rooms".into(),
            ));
        };
        let each: Vec<Description> = frames
            .iter()
            .map(|f| inner.describe_frame(loader, *f))
            .collect::<Result<_>>()?;
        summarise_room(&each)
    }

    /// Describes a frame of either sense (an image file read with `loader`).
    pub fn describe_frame(
        &mut self,
        loader: &ImageLoader,
        frame: Frame<'_>,
    ) -> Result<Description> {
        match frame {
            Frame::ImageFile(p) => self.describe_file(loader, p),
            Frame::Image(img) => self.describe_gray(img),
            Frame::Decoded(d) => self.describe_image(d),
            Frame::Scan(s) => self.describe_scan(s),
        }
    }

    /// Describes a laser scan (an error for a camera descriptor, or for a scan whose beams
    /// differ from the training scans').
    pub fn describe_scan(&mut self, scan: &Scan) -> Result<Description> {
        let check = |sensor: &Option<ScanGeometry>| match sensor {
            Some(g) if !g.matches(scan.geometry()) => Err(Error::InvalidData(format!(
                "scan at t = {} has {}; the model was trained on {}",
                scan.timestamp,
                scan.geometry().summary(),
                g.summary()
            ))),
            _ => Ok(()),
        };
        match self {
            Describer::Mozos { features, sensor } => {
                check(sensor)?;
                Ok(Description::Global(features.describe(scan)?))
            }
            Describer::Hoc {
                params,
                library,
                sensor,
            } => {
                check(sensor)?;
                Ok(Description::Global(placekit_laser::hoc::describe(
                    library, params, scan,
                )?))
            }
            Describer::RoomSummary(_) => Err(Error::InvalidData(
                "this model classifies whole rooms: give it a room's scans together".into(),
            )),
            // A laser combination (Mozos features and a HoC, say): every part of the scan.
            Describer::Parts(parts) => Ok(Description::Parts(
                parts
                    .iter_mut()
                    .map(|d| d.describe_scan(scan))
                    .collect::<Result<_>>()?,
            )),
            _ => Err(Error::InvalidData(
                "this model describes images, not laser scans".into(),
            )),
        }
    }

    /// Describes a grey frame (colour GIST and CRFH see it as R = G = B).
    pub fn describe_gray(&mut self, img: &GrayImage) -> Result<Description> {
        match self {
            Describer::Mozos { .. } | Describer::Hoc { .. } => Err(Error::InvalidData(
                "this model describes laser scans, not images".into(),
            )),
            Describer::RoomSummary(_) => Err(Error::InvalidData(
                "this model classifies whole rooms, not single images".into(),
            )),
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
        self.refuse_images(path)?;
        self.describe_decoded(Cow::Owned(loader.load(path)?), path, mirror)
    }

    /// Describes a decoded file: owned by a single descriptor (a grey reader takes its
    /// pixels without a copy), shared by a combination's parts (each reads it grey or colour
    /// as it needs).
    /// Describes an image decoded in memory ([`ImageLoader::decode_bytes`],
    /// [`ImageLoader::from_pixels`]), as [`Describer::describe_file`] describes a file.
    pub fn describe_image(&mut self, decoded: &Decoded) -> Result<Description> {
        self.refuse_images(decoded.path())?;
        self.describe_decoded(Cow::Borrowed(decoded), decoded.path(), false)
    }

    /// The error of a laser describer given an image.
    fn refuse_images(&self, path: &Path) -> Result<()> {
        if let Describer::Mozos { .. } | Describer::Hoc { .. } | Describer::RoomSummary(_) = self {
            return Err(Error::InvalidData(format!(
                "{}: this model describes laser scans, not images",
                path.display()
            )));
        }
        Ok(())
    }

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

/// Part `k` of each description of a combination of `parts` parts, or `None` when one is not
/// such a combination (descriptions computed with other settings).
pub(crate) fn part_of_each(
    descriptions: &[Description],
    parts: usize,
    k: usize,
) -> Option<Vec<Description>> {
    descriptions
        .iter()
        .map(|d| match d {
            Description::Parts(p) if p.len() == parts => Some(p[k].clone()),
            _ => None,
        })
        .collect()
}

/// The room summary of frame descriptions: per dimension, the mean, then the sample
/// standard deviation (0 for a single frame). The frames of a combination are summarised part
/// by part (its parts stay apart, each summary read with its part's feature settings).
pub fn summarise_room(frames: &[Description]) -> Result<Description> {
    if let Some(Description::Parts(first)) = frames.first() {
        let parts = (0..first.len())
            .map(|k| {
                let part = part_of_each(frames, first.len(), k).ok_or_else(|| {
                    Error::InvalidData("the room's frame descriptions differ in their parts".into())
                })?;
                summarise_room(&part)
            })
            .collect::<Result<_>>()?;
        return Ok(Description::Parts(parts));
    }
    let rows: Vec<&[f32]> = frames
        .iter()
        .map(|d| {
            d.dense().ok_or_else(|| {
                Error::InvalidData("a room summary needs dense frame descriptions".into())
            })
        })
        .collect::<Result<_>>()?;
    let first = rows
        .first()
        .ok_or_else(|| Error::InvalidData("a room needs at least one frame".into()))?;
    let dim = first.len();
    if rows.iter().any(|r| r.len() != dim) {
        return Err(Error::InvalidData(
            "the room's frame descriptions differ in length".into(),
        ));
    }
    let n = rows.len() as f64;
    let mut out = vec![0f32; 2 * dim];
    for j in 0..dim {
        let mean = rows.iter().map(|r| r[j] as f64).sum::<f64>() / n;
        let ss: f64 = rows.iter().map(|r| (r[j] as f64 - mean).powi(2)).sum();
        let sd = if rows.len() > 1 {
            (ss / (n - 1.0)).sqrt()
        } else {
            0.0
        };
        out[j] = mean as f32;
        out[dim + j] = sd as f32;
    }
    Ok(Description::Global(out))
}

fn describe_crfh(c: &CrfhExtractor, img: &RgbImage) -> Result<Description> {
    let h = c.describe(img)?;
    Ok(Description::Sparse(
        h.cells.iter().map(|&(i, v)| (i as u32, v as f32)).collect(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use placekit_laser::sensor::SensorModel;
    use placekit_laser::world::floorplan::{build, FloorplanParams};

    /// Mozos et al.'s features with the default settings.
    fn mozos() -> Descriptor {
        Descriptor::Mozos {
            features: MozosParams::default(),
            sensor: None,
        }
    }

    /// Ten Hokuyo scans in a generated apartment's first room.
    fn scans() -> Vec<Scan> {
        let p = FloorplanParams {
            scale: Some(1.0),
            ..FloorplanParams::default()
        };
        let mut w = build(&placekit_laser::world::generated::apartment(1), "a", &p).unwrap();
        let t = placekit_laser::tour::TourParams {
            scans: Some(10),
            ..Default::default()
        };
        placekit_laser::tour::room_tour(&mut w, 0, &SensorModel::hokuyo_urg04lx(), &t)
            .unwrap()
            .into_iter()
            .map(|s| s.scan)
            .collect()
    }

    #[test]
    fn frames_and_rooms_describe_as_their_parts_do() {
        let scans = scans();
        let mozos = mozos();
        let loader = ImageLoader::default();
        let mut d = Describer::new(&mozos).unwrap();
        let each: Vec<Description> = scans.iter().map(|s| d.describe_scan(s).unwrap()).collect();
        assert_eq!(
            d.describe_frame(&loader, Frame::Scan(&scans[3])).unwrap(),
            each[3]
        );
        let frames: Vec<Frame> = scans.iter().map(Frame::Scan).collect();
        let mut room = Describer::new(&Descriptor::RoomSummary(Box::new(mozos))).unwrap();
        let summary = room.describe_room(&loader, &frames).unwrap();
        assert_eq!(summary, summarise_room(&each).unwrap());
        assert_eq!(
            summary.dense().unwrap().len(),
            2 * MozosParams::default().len()
        );
        assert!(
            room.describe_scan(&scans[0]).is_err(),
            "a room model needs whole rooms"
        );
        assert!(d.describe_room(&loader, &frames).is_err());
    }

    #[test]
    fn hard_borders_leave_the_serialised_params_as_they_were() {
        let hard = placekit_laser::hoc::HocParams::default();
        let text = serde_json::to_string(&hard).unwrap();
        assert!(!text.contains("borders"), "{text}");
        assert_eq!(
            serde_json::from_str::<placekit_laser::hoc::HocParams>(&text).unwrap(),
            hard
        );
        let soft = placekit_laser::hoc::HocParams {
            borders: placekit_laser::hoc::RegionBorders::Soft,
            ..placekit_laser::hoc::HocParams::default()
        };
        let text = serde_json::to_string(&soft).unwrap();
        assert!(text.contains("\"borders\":\"soft\""), "{text}");
        assert_eq!(
            serde_json::from_str::<placekit_laser::hoc::HocParams>(&text).unwrap(),
            soft
        );
    }

    #[test]
    fn value_names_name_every_value_of_a_laser_description() {
        let scans = scans();
        let mozos = mozos();
        let names = mozos.value_names().unwrap();
        let v = Describer::new(&mozos)
            .unwrap()
            .describe_scan(&scans[0])
            .unwrap();
        assert_eq!(names.len(), v.dense().unwrap().len());
        assert_eq!(names.len(), mozos.len());
        assert!(Descriptor::Combination(vec![mozos.clone(), mozos])
            .value_names()
            .is_none());
    }

    #[test]
    fn a_combination_of_frames_is_summarised_part_by_part() {
        let part = |v: &[f32]| Description::Global(v.to_vec());
        let frames = [
            Description::Parts(vec![part(&[1.0, 2.0]), part(&[10.0])]),
            Description::Parts(vec![part(&[3.0, 2.0]), part(&[20.0])]),
        ];
        let s = summarise_room(&frames).unwrap();
        let sd = std::f32::consts::SQRT_2;
        assert_eq!(
            s,
            Description::Parts(vec![
                part(&[2.0, 2.0, sd, 0.0]),
                part(&[15.0, 50f32.sqrt()])
            ])
        );
        // The room descriptor of a combination: each part's summary; mixed parts are refused.
        let mozos = mozos();
        let summary = |d: &Descriptor| Descriptor::RoomSummary(Box::new(d.clone()));
        let both = Descriptor::Combination(vec![summary(&mozos), summary(&mozos)]);
        assert!(both.check().is_ok());
        assert_eq!(both.len(), 4 * MozosParams::default().len());
        assert!(
            Descriptor::Combination(vec![summary(&mozos), mozos.clone()])
                .check()
                .is_err()
        );
        let ragged = [frames[0].clone(), part(&[1.0])];
        assert!(summarise_room(&ragged).is_err());
    }
}
