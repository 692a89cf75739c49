//! `placekit learn-parts`: a compositional hierarchy of parts (sHoP) learned from scans.

use anyhow::Result;
use placekit::Progress;

use crate::args::LearnPartsCmd;
use crate::progress::Bars;
use crate::usage::usage;

/// `learn-parts`.
pub(crate) fn learn_parts(c: LearnPartsCmd, bars: &Bars) -> Result<()> {
    use placekit::laser::shop::{LibraryParams, PartLibrary};
    if !(2..=6).contains(&c.layers) {
        return Err(usage("--layers: 2 to 6"));
    }
    let set = c.laser.read(bars)?;
    let stride = match c.max_scans {
        Some(m) if m > 0 => set.len().div_ceil(m).max(c.laser.scan_stride.max(1)),
        _ => c.laser.scan_stride.max(1),
    };
    let scans: Vec<&placekit::laser::Scan> = set.scans.iter().step_by(stride).collect();
    let mut params = LibraryParams::up_to(c.layers, c.layer3_parts);
    params.layers[0].parts = c.layer2_parts;
    params.image.resolution = c.resolution;
    params.image.extent = c
        .extent
        .unwrap_or(placekit::laser::shop::image::ImageParams::for_range(c.long_range).extent);
    bars.stage("learning the part library", 1);
    let lib = PartLibrary::learn(&scans, &params)?;
    bars.finish();
    placekit::part_library_file::write(&c.out, &lib)?;
    outln!(
        "learned a part library from {} scans: parts per layer {:?} (layers 1 to {}); wrote {}",
        scans.len(),
        lib.sizes(),
        lib.top(),
        c.out.display()
    );
    if let Some(p) = &c.picture {
        placekit::eval::parts_figure::library_figure(p, &lib)?;
        outln!("drew the library to {}", p.display());
    }
    Ok(())
}
