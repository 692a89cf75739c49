//! `placekit make-tour`: a virtual tour, a room timeline filled with labelled photographs; or,
//! with `--laser-tour`, the camera's track of a multi-modal tour.

use std::path::Path;

use anyhow::{Context, Result};
use placekit::eval::dataset::multimodal::{camera_track, CameraParams};
use placekit::eval::dataset::tour::{build_tour, TourParams};
use placekit::eval::dataset::{ImageSet, ScanSet, Sequence};
use placekit::laser::io::carmen::CarmenOptions;

use crate::args::MakeTourCmd;
use crate::usage::usage;

pub(crate) fn make_tour(c: MakeTourCmd) -> Result<()> {
    let map = placekit::core::name_pairs("map", &c.map)?;
    let default_dwell = if c.laser_tour.is_some() {
        CameraParams::default().tour.dwell
    } else {
        1
    };
    let params = TourParams {
        seed: c.seed,
        dwell: c.dwell.unwrap_or(default_dwell),
        map,
        filler: c.filler.clone(),
    };
    // The settings first, then the files (exit 2 before anything is read).
    params.check()?;
    let dir =
        std::fs::canonicalize(&c.images).with_context(|| format!("{}", c.images.display()))?;
    let images = ImageSet::from_class_folders(&dir)?;
    // Image paths relative to the tour file, which then moves with the data.
    let out_dir = match c.out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let out_dir =
        std::fs::canonicalize(out_dir).with_context(|| format!("{}", out_dir.display()))?;
    let tour = match (&c.labels, &c.laser_tour) {
        (Some(labels), None) => build_tour(&Sequence::read(labels)?, &images, &params)?,
        (None, Some(laser)) => {
            let scans = ScanSet::read(laser, None, CarmenOptions::default())?;
            let stem = c.out.file_stem().and_then(|s| s.to_str()).unwrap_or("tour");
            let camera = CameraParams {
                rate_hz: c.camera_hz,
                tour: params,
                uninformative: c.uninformative,
            };
            let views = out_dir.join(format!("{stem}-uninformative"));
            camera_track(&Sequence::from(&scans), &images, &camera, &views)?
        }
        _ => {
            return Err(usage(
                "make-tour takes --labels or --laser-tour (one of them)",
            ))
        }
    }
    .relative_to(&out_dir);
    placekit::core::fsio::write_atomic(&c.out, tour.to_csv()?.as_bytes())?;
    let scored = tour
        .frames
        .iter()
        .filter(|f| {
            f.label
                .as_deref()
                .is_some_and(|l| images.classes.index_of(l).is_some())
        })
        .count();
    outln!(
        "wrote {} ({} frames, {} with an image class label)",
        c.out.display(),
        tour.len(),
        scored
    );
    Ok(())
}
