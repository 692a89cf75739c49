//! The test maps of ipa_room_segmentation (Bormann et al., ICRA 2016), as
//! `../shared/data/laser/labelled-maps-ipa/test-maps` holds them: grey PNGs at 0.05 m per
//! pixel, each in a plain, a furnished (`_furnitures`) and a furnished-with-trash-bins
//! variant, and a ground truth (`_gt_segmentation`) with the rooms separated by lines drawn
//! into the doorways. Read as the paper's evaluation reads them: a pixel of 250 or more is
//! free, anything else occupied; a ground-truth room is an 8-connected patch of pixels over
//! 250, and patches of 100 pixels or fewer are not rooms.

use std::path::Path;

use placekit_core::{Error, Result};

use crate::grid::{Occupancy, OccupancyGrid};
use crate::morphology::components;
use crate::ros_map::read_grey;

/// Metres per pixel of the ipa maps.
pub const RESOLUTION: f64 = 0.05;

/// The smallest ground-truth room or segment scored, in pixels (the evaluation drops patches
/// of this many or fewer).
pub const MIN_PIXELS: usize = 100;

/// The 20 test maps of the paper's evaluation (`evaluation_numeric_properties.cpp`), by their
/// plain names.
pub const TEST_MAPS: [&str; 20] = [
    "lab_ipa",
    "lab_c_scan",
    "Freiburg52_scan",
    "Freiburg79_scan",
    "lab_b_scan",
    "lab_intel",
    "Freiburg101_scan",
    "lab_d_scan",
    "lab_f_scan",
    "lab_a_scan",
    "NLB",
    "office_a",
    "office_b",
    "office_c",
    "office_d",
    "office_e",
    "office_f",
    "office_g",
    "office_h",
    "office_i",
];

/// Reads an ipa map PNG: 250 and over free, the rest occupied, 0.05 m per pixel, the origin
/// at (0, 0).
pub fn load_map(path: &Path) -> Result<OccupancyGrid> {
    load_map_at(path, RESOLUTION)
}

/// Reads a grey map image as [`load_map`] does, at `resolution` metres per pixel.
pub fn load_map_at(path: &Path, resolution: f64) -> Result<OccupancyGrid> {
    let (w, h, grey) = read_grey(path)?;
    let cells = grey
        .iter()
        .map(|&v| {
            if v >= 250 {
                Occupancy::Free
            } else {
                Occupancy::Occupied
            }
        })
        .collect();
    OccupancyGrid::new(w, h, resolution, [0.0; 3], cells)
}

/// The ground-truth rooms of a `_gt_segmentation` PNG: a label per pixel (0 off any room,
/// rooms 1, 2, ... of more than [`MIN_PIXELS`] pixels each), the map's width and the number
/// of rooms.
pub fn load_ground_truth(path: &Path) -> Result<(Vec<u32>, usize, usize)> {
    let (w, _, grey) = read_grey(path)?;
    let white: Vec<bool> = grey.iter().map(|&v| v > 250).collect();
    let (labels, sizes) = components(&white, w);
    let (relabelled, rooms) = drop_small(&labels, &sizes, MIN_PIXELS);
    if rooms == 0 {
        return Err(Error::dataset(
            path,
            None,
            "no room of more than 100 white pixels: not a ground-truth segmentation",
        ));
    }
    Ok((relabelled, w, rooms))
}

/// `labels` with the components of `min` cells or fewer set to 0 and the rest numbered
/// 1, 2, ... in their order; and how many are left.
pub fn drop_small(labels: &[u32], sizes: &[usize], min: usize) -> (Vec<u32>, usize) {
    let mut map = vec![0u32; sizes.len()];
    let mut next = 0;
    for (l, &s) in sizes.iter().enumerate().skip(1) {
        if s > min {
            next += 1;
            map[l] = next;
        }
    }
    (
        labels.iter().map(|&l| map[l as usize]).collect(),
        next as usize,
    )
}
