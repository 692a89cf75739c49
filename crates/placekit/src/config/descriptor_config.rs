//! The descriptor's settings: the part of a [`super::TrainConfig`] that says how a frame
//! (an image or a laser scan) becomes a vector, and what `placekit describe` reads alone.
//!
//! Each field is declared once: its doc comment is the flag's help, its `arg` attribute the
//! flag (with the `cli` feature), its serde name the configuration file's key, and the
//! flag's default is read from [`DescriptorConfig::default`].

use std::path::PathBuf;

use placekit_core::{Error, Result};
use placekit_laser::features::MozosParams;
use placekit_laser::hoc::{Alignment, HocParams, PartTypes, RegionBorders};
use placekit_laser::shop::image::ImageParams;
use placekit_laser::shop::PartLibrary;
use placekit_vision::centrist::CentristParams;
use placekit_vision::crfh::CrfhParams;
use placekit_vision::gist::GistParams;
use placekit_vision::pyramid::PyramidParams;
use placekit_vision::sift::SiftParams;
use serde::{Deserialize, Serialize};

#[cfg(feature = "cli")]
use super::flag_parsers::descriptor_name;
use crate::spec::{CountOrNone, DescriptorChoice};
use crate::Descriptor;

/// The defaults the flags show (`--help`) and start from.
#[cfg(feature = "cli")]
fn d() -> DescriptorConfig {
    DescriptorConfig::default()
}

/// Which descriptor and its settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
#[serde(default, rename_all = "kebab-case")]
pub struct DescriptorConfig {
    /// Frame descriptor: spatial-centrist (VPC), global-centrist or gist (Temporal
    /// Bag-of-Words), pyramid-centrist or crfh (for --classifier svm:...); for laser scans,
    /// mozos (Mozos et al.'s geometric features).
    /// [default: spatial-centrist for images, mozos for laser scans]
    #[cfg_attr(feature = "cli", arg(long, value_parser = descriptor_name()))]
    pub descriptor: Option<DescriptorChoice>,
    /// Mozos features: the max-range cut in metres.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().mozos_cut))]
    pub mozos_cut: f32,
    /// Mozos features: only the beam features (set A), not the polygon's (set B).
    #[cfg_attr(feature = "cli", arg(long))]
    pub mozos_beams_only: bool,
    /// Mozos features: also the number of beams on lines extracted from the scan and the
    /// number of lines (split-and-merge; Mozos et al.'s line feature).
    #[cfg_attr(feature = "cli", arg(long))]
    pub mozos_lines: bool,
    /// Mozos features: also this many similarity-invariant Fourier descriptors of the
    /// polygon (Mozos et al.: 200; at most 510).
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().mozos_fourier))]
    pub mozos_fourier: usize,
    /// HoC: the part library (written by `placekit learn-parts`); not needed for layers 0, 1.
    #[cfg_attr(feature = "cli", arg(long))]
    pub parts: Option<PathBuf>,
    /// HoC: the layer whose parts are counted (0: scan points; 1: edges; 2, 3, ...).
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().hoc_layer))]
    pub hoc_layer: usize,
    /// HoC: the 36-region variant with circles at 6 and 10 m (for 30-80 m lasers).
    #[cfg_attr(feature = "cli", arg(long))]
    pub hoc_long_range: bool,
    /// HoC: whose principal axes turn the parts into the reference orientation, `points`
    /// (the scan's returns, one steady frame for every layer) or `parts` (the layer's own
    /// part positions, as the paper words it).
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().hoc_align))]
    pub hoc_align: Alignment,
    /// HoC, layers 2 and up: orientation bins per part type, the part's direction relative
    /// to the reference axis (1: the paper's histogram of types alone).
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().hoc_orientations))]
    pub hoc_orientations: usize,
    /// HoC: `separate`, a bin per part type of the layer (the paper), or `pooled`, one bin
    /// for all its types: the density of the layer's parts (placekit's ablation).
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().hoc_types))]
    pub hoc_types: PartTypes,
    /// HoC: `hard`, a part counts in the region it falls in (the paper), or `soft`, a part
    /// near a border is shared with the region across it (placekit's ablation).
    // Left out of a recorded configuration when hard: models keep their bytes.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().hoc_borders))]
    #[serde(skip_serializing_if = "RegionBorders::is_hard")]
    pub hoc_borders: RegionBorders,
    /// Sub-windows per side of the CENTRIST grid (VPC: 4, i.e. 16 sub-windows).
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().grid))]
    pub grid: usize,
    /// Census of the intensity image instead of the Sobel gradient image.
    #[cfg_attr(feature = "cli", arg(long))]
    pub no_sobel: bool,
    /// Drop census bins 0 and 255 (CENTRIST journal paper).
    #[cfg_attr(feature = "cli", arg(long))]
    pub drop_extremes: bool,
    /// GIST orientations per scale (LEAR default 8,8,4; the TBoW paper 6,6,6,6).
    // The default as typed (`default_values_t` would show it as "8 8 4"); a test checks it
    // parses to the configuration's default.
    #[cfg_attr(
        feature = "cli",
        arg(long, value_delimiter = ',', default_value = "8,8,4")
    )]
    pub gist_orientations: Vec<usize>,
    /// GIST blocks per side.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().gist_blocks))]
    pub gist_blocks: usize,
    /// GIST input size (square, bilinear), or `none` to keep the image size.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().gist_size))]
    pub gist_size: CountOrNone,
    /// Grey GIST instead of one per colour channel.
    #[cfg_attr(feature = "cli", arg(long))]
    pub gist_grey: bool,
    /// Spatial-pyramid CENTRIST levels (3: 1 + 5 + 25 = 31 blocks).
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().pyramid_levels))]
    pub pyramid_levels: usize,
    /// Spatial-pyramid CENTRIST of the Sobel image (default: the intensity image).
    #[cfg_attr(feature = "cli", arg(long))]
    pub pyramid_sobel: bool,
    /// Spatial-pyramid CENTRIST: keep census bins 0 and 255 (default: dropped).
    #[cfg_attr(feature = "cli", arg(long))]
    pub pyramid_keep_extremes: bool,
    /// CRFH dimensions, CHANNEL(SCALE,BINS) joined by `+` (default: the paper's 6-D histogram).
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().crfh))]
    pub crfh: String,
    /// CRFH: pixels skipped at each border.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().crfh_border))]
    pub crfh_border: usize,
    /// CRFH: drop cells whose normalised value is below this.
    #[cfg_attr(feature = "cli", arg(long))]
    pub crfh_min_value: Option<f64>,
    /// With --descriptor combination: the parts, e.g. pyramid-centrist,crfh,gist (each with
    /// the settings above).
    #[cfg_attr(
        feature = "cli",
        arg(long, value_delimiter = ',', value_parser = descriptor_name())
    )]
    pub combine: Vec<DescriptorChoice>,
}

impl Default for DescriptorConfig {
    fn default() -> Self {
        DescriptorConfig {
            descriptor: None,
            mozos_cut: 3.0,
            mozos_beams_only: false,
            mozos_lines: false,
            mozos_fourier: 0,
            parts: None,
            hoc_layer: 3,
            hoc_long_range: false,
            hoc_align: Alignment::Points,
            hoc_orientations: 1,
            hoc_types: PartTypes::Separate,
            hoc_borders: RegionBorders::Hard,
            grid: 4,
            no_sobel: false,
            drop_extremes: false,
            gist_orientations: vec![8, 8, 4],
            gist_blocks: 4,
            gist_size: CountOrNone(Some(128)),
            gist_grey: false,
            pyramid_levels: 3,
            pyramid_sobel: false,
            pyramid_keep_extremes: false,
            crfh: "Lxx(8,28)+Lxy(8,28)+Lyy(8,28)+Lxx(2,28)+Lxy(2,28)+Lyy(2,28)".into(),
            crfh_border: 15,
            crfh_min_value: None,
            combine: Vec::new(),
        }
    }
}

fn invalid(name: &'static str, message: impl Into<String>) -> Error {
    Error::param(name, message)
}

impl DescriptorConfig {
    /// The descriptor of `descriptor` and its settings.
    pub fn descriptor(&self) -> Result<Descriptor> {
        self.descriptor_of(self.descriptor.unwrap_or(DescriptorChoice::SpatialCentrist))
    }

    /// The descriptor `choice` with these settings (a combination's parts share them).
    pub(super) fn descriptor_of(&self, choice: DescriptorChoice) -> Result<Descriptor> {
        let centrist = CentristParams {
            sobel: !self.no_sobel,
            grid: self.grid,
            drop_extremes: self.drop_extremes,
        };
        Ok(match choice {
            DescriptorChoice::Hoc => self.hoc_descriptor()?,
            DescriptorChoice::Mozos => Descriptor::Mozos {
                features: MozosParams {
                    cut: self.mozos_cut,
                    polygon: !self.mozos_beams_only,
                    lines: self.mozos_lines.then(Default::default),
                    fourier: self.mozos_fourier,
                    ..Default::default()
                },
                sensor: None,
            },
            DescriptorChoice::SpatialCentrist => Descriptor::SpatialCentrist(centrist),
            DescriptorChoice::GlobalCentrist => Descriptor::GlobalCentrist(centrist),
            DescriptorChoice::Gist => Descriptor::Gist(GistParams {
                orientations: self.gist_orientations.clone(),
                blocks: self.gist_blocks,
                color: !self.gist_grey,
                size: self.gist_size.0,
            }),
            DescriptorChoice::PyramidCentrist => Descriptor::PyramidCentrist(PyramidParams {
                levels: self.pyramid_levels,
                sobel: self.pyramid_sobel,
                drop_extremes: !self.pyramid_keep_extremes,
            }),
            DescriptorChoice::SpatialSift => {
                Descriptor::SpatialSift(SiftParams { grid: self.grid })
            }
            DescriptorChoice::Combination => {
                if self.combine.is_empty() || self.combine.contains(&DescriptorChoice::Combination)
                {
                    return Err(invalid(
                        "combine",
                        "--descriptor combination needs --combine with 1 to 4 other descriptors",
                    ));
                }
                Descriptor::Combination(
                    self.combine
                        .iter()
                        .map(|&part| self.descriptor_of(part))
                        .collect::<Result<_>>()?,
                )
            }
            DescriptorChoice::Crfh => {
                let mut p = CrfhParams::parse(&self.crfh)?;
                p.skip_border = self.crfh_border;
                p.min_value = self.crfh_min_value;
                Descriptor::Crfh(p)
            }
        })
    }

    /// `hoc`: the part library read from `parts` (layers 0 and 1 need none).
    fn hoc_descriptor(&self) -> Result<Descriptor> {
        let library = match &self.parts {
            Some(p) => crate::part_library_file::read(p)?,
            None if self.hoc_layer <= 1 => PartLibrary::layer1_only(
                ImageParams::for_range(self.hoc_long_range),
                Default::default(),
            ),
            None => {
                return Err(invalid(
                    "parts",
                    format!(
                        "--hoc-layer {} needs a part library: --parts FILE (placekit learn-parts)",
                        self.hoc_layer
                    ),
                ))
            }
        };
        let params = HocParams {
            layer: self.hoc_layer,
            long_range: self.hoc_long_range,
            align: self.hoc_align,
            orientations: self.hoc_orientations,
            types: self.hoc_types,
            borders: self.hoc_borders,
        };
        params
            .check(&library)
            .map_err(|e| invalid("hoc-layer", e.to_string()))?;
        Ok(Descriptor::Hoc {
            params,
            library: Box::new(library),
            sensor: None,
        })
    }
}
