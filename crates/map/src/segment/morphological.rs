//! Morphological segmentation (Bormann et al. 2016, section III-A; ipa's
//! `morphological_segmentation.cpp`): the free space is eroded one 3x3 step at a time, up to
//! 73 times; after each step, every 8-connected patch whose area lies strictly between the
//! limits is a room seed and leaves the map, so that later steps split only what is left.

use crate::morphology::{components, contour_areas, erode};

/// The most erosions (ipa's loop bound: 73 cells, 3.65 m at 0.05 m per cell).
pub const EROSIONS: usize = 73;

/// Room seeds over the cells of `free` (`width` wide): a label per cell (0 = none), seeds
/// numbered in the order they break off.
pub fn seeds(free: &[bool], width: usize, cell_area: f64, (min, max): (f64, f64)) -> Vec<u32> {
    let mut left = free.to_vec();
    let mut labels = vec![0u32; free.len()];
    let mut next = 0u32;
    for _ in 0..EROSIONS {
        left = erode(&left, width);
        if !left.iter().any(|&f| f) {
            break;
        }
        let (patches, sizes) = components(&left, width);
        let room: Vec<bool> = contour_areas(&patches, &sizes, width)
            .iter()
            .map(|&cells| {
                let a = cells * cell_area;
                min < a && a < max
            })
            .collect();
        let mut id = vec![0u32; sizes.len()];
        for (l, &r) in room.iter().enumerate().skip(1) {
            if r {
                next += 1;
                id[l] = next;
            }
        }
        for (i, &p) in patches.iter().enumerate() {
            if p != 0 && room[p as usize] {
                labels[i] = id[p as usize];
                left[i] = false;
            }
        }
    }
    labels
}
