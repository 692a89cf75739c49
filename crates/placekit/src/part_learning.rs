//! Learning a part library as one request (Uršič et al. 2013, Sec. 3.2: the compositional
//! hierarchy of rotation-invariant parts, sHoP, for `--descriptor hoc`): which scans, how many
//! layers and parts, the scan images' geometry, and where the library goes
//! ([`PartLearningRequest`], at the same time the CLI's `learn-parts` flags with the `cli`
//! feature, its defaults the laser crate's own).

use std::path::PathBuf;

use placekit_core::{Error, Result};
use placekit_laser::shop::image::ImageParams;
use placekit_laser::shop::{LayerParams, LibraryParams, PartLibrary};

use crate::progress::Progress;
use crate::scan_input::ScanInput;

/// The defaults the flags show (`--help`) and start from.
#[cfg(feature = "cli")]
fn d() -> PartLearningRequest {
    PartLearningRequest::default()
}

/// The highest layer a library may have.
pub const MAX_LAYERS: usize = 6;

/// What to learn a part library from, and how.
#[derive(Debug, Clone)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct PartLearningRequest {
    #[cfg_attr(feature = "cli", command(flatten))]
    #[allow(missing_docs)]
    pub laser: ScanInput,
    /// Where to write the library (JSON).
    #[cfg_attr(feature = "cli", arg(long))]
    pub out: PathBuf,
    /// The highest layer to learn (2 to 6; the paper's HoC uses up to 3).
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().layers))]
    pub layers: usize,
    /// Parts kept on layer 2 (the paper learned 12).
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().layer2_parts))]
    pub layer2_parts: usize,
    /// Parts kept on layer 3 (the paper: 80, 200 or 500) and above.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().layer3_parts))]
    pub layer3_parts: usize,
    /// Image extent in metres each side of the robot [default: 5.6, 30 with --long-range].
    #[cfg_attr(feature = "cli", arg(long))]
    pub extent: Option<f32>,
    /// Images for 30-80 m lasers (the long-range HoC's 10 m circle).
    #[cfg_attr(feature = "cli", arg(long))]
    pub long_range: bool,
    /// Image resolution in metres per pixel.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().resolution))]
    pub resolution: f32,
    /// Learn from at most this many scans (evenly spaced over the data).
    #[cfg_attr(feature = "cli", arg(long))]
    pub max_scans: Option<usize>,
    /// Also draw the library's parts, layer by layer (.png or .svg).
    #[cfg_attr(feature = "cli", arg(long))]
    pub picture: Option<PathBuf>,
}

impl Default for PartLearningRequest {
    /// The laser crate's defaults: layers 2 and 3, its parts per layer, its image resolution.
    fn default() -> Self {
        let library = LibraryParams::default();
        PartLearningRequest {
            laser: ScanInput::default(),
            out: PathBuf::new(),
            layers: library.layers.len() + 1,
            layer2_parts: LayerParams::for_layer(2).parts,
            layer3_parts: LayerParams::for_layer(3).parts,
            extent: None,
            long_range: false,
            resolution: ImageParams::default().resolution,
            max_scans: None,
            picture: None,
        }
    }
}

/// Learns the library `r` asks for and writes it (and its picture); returns it with what
/// `placekit learn-parts` prints.
pub fn learn_parts(
    r: &PartLearningRequest,
    progress: &dyn Progress,
) -> Result<(PartLibrary, String)> {
    if !(2..=MAX_LAYERS).contains(&r.layers) {
        return Err(Error::usage(format!("--layers: 2 to {MAX_LAYERS}")));
    }
    let set = r.laser.read(progress)?;
    let stride = match r.max_scans {
        Some(m) if m > 0 => set.len().div_ceil(m).max(r.laser.stride()),
        _ => r.laser.stride(),
    };
    let scans: Vec<&placekit_laser::Scan> = set.scans.iter().step_by(stride).collect();
    let mut params = LibraryParams::up_to(r.layers, r.layer3_parts);
    params.layers[0].parts = r.layer2_parts;
    params.image.resolution = r.resolution;
    params.image.extent = r
        .extent
        .unwrap_or(ImageParams::for_range(r.long_range).extent);
    progress.stage("learning the part library", 1);
    let library = PartLibrary::learn(&scans, &params)?;
    progress.finish();
    crate::part_library_file::write(&r.out, &library)?;
    let mut text = format!(
        "learned a part library from {} scans: parts per layer {:?} (layers 1 to {}); wrote {}\n",
        scans.len(),
        library.sizes(),
        library.top(),
        r.out.display()
    );
    if let Some(p) = &r.picture {
        placekit_eval::parts_figure::library_figure(p, &library)?;
        text.push_str(&format!("drew the library to {}\n", p.display()));
    }
    Ok((library, text))
}

/// The flags' defaults are the laser crate's.
#[cfg(all(test, feature = "cli"))]
mod tests {
    use super::*;
    use clap::{Args, Command, FromArgMatches};

    #[test]
    fn learn_parts_flags_default_to_the_libraries_defaults() {
        let m = PartLearningRequest::augment_args(Command::new("m"))
            .get_matches_from(["m", "--out", "x.json"]);
        let flags = PartLearningRequest::from_arg_matches(&m).unwrap();
        let d = PartLearningRequest::default();
        assert_eq!(
            (
                flags.layers,
                flags.layer2_parts,
                flags.layer3_parts,
                flags.resolution
            ),
            (d.layers, d.layer2_parts, d.layer3_parts, d.resolution)
        );
        assert_eq!((d.layers, d.layer2_parts, d.layer3_parts), (3, 12, 200));
    }
}
