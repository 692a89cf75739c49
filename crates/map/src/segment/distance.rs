//! Distance-transform segmentation (Bormann et al. 2016, section III-B; ipa's
//! `distance_segmentation.cpp`): the free space, eroded once, is distance-transformed and
//! rounded to whole cells (0-255); for every threshold from 255 down to 1, the patches of
//! cells farther than it from any wall are counted when their area is within the limits
//! (inclusive); the threshold with the most such patches (the lowest of equals) gives the
//! seeds.
//!
//! ipa thresholds and labels the map 255 times; here the cells join a union-find in order of
//! decreasing distance, so that one pass counts the patches at every threshold (the same
//! patches: a patch at threshold t is a component of the cells over t).

use crate::morphology::{components, distance_transform, erode};

/// Room seeds over the cells of `free` (`width` wide): a label per cell (0 = none).
pub fn seeds(free: &[bool], width: usize, cell_area: f64, (min, max): (f64, f64)) -> Vec<u32> {
    let height = free.len() / width;
    let eroded = erode(free, width);
    // OpenCV's convertScaleAbs: rounded to nearest (ties to even), saturated to 255.
    let level: Vec<u8> = distance_transform(&eroded, width)
        .iter()
        .map(|&d| d.round_ties_even().min(255.0) as u8)
        .collect();
    let in_range = |size: usize| {
        let a = size as f64 * cell_area;
        min <= a && a <= max
    };
    // Cells by level, highest first.
    let mut by_level: Vec<Vec<usize>> = vec![Vec::new(); 256];
    for (i, &l) in level.iter().enumerate() {
        if l >= 2 {
            by_level[l as usize].push(i);
        }
    }
    let mut parent: Vec<u32> = vec![u32::MAX; free.len()];
    let mut size: Vec<u32> = vec![0; free.len()];
    let mut counted = 0usize;
    let (mut best, mut best_threshold) = (0usize, 1u8);
    for threshold in (1..=255u8).rev() {
        // The cells over `threshold` are those of level threshold + 1 and up.
        for &i in by_level
            .get(threshold as usize + 1)
            .map(|v| v.as_slice())
            .unwrap_or(&[])
        {
            parent[i] = i as u32;
            size[i] = 1;
            if in_range(1) {
                counted += 1;
            }
            let (x, y) = (i % width, i / width);
            for ny in y.saturating_sub(1)..(y + 2).min(height) {
                for nx in x.saturating_sub(1)..(x + 2).min(width) {
                    let j = ny * width + nx;
                    if parent[j] == u32::MAX {
                        continue;
                    }
                    let (a, b) = (find(&mut parent, i), find(&mut parent, j));
                    if a == b {
                        continue;
                    }
                    let (sa, sb) = (size[a] as usize, size[b] as usize);
                    counted -= in_range(sa) as usize + in_range(sb) as usize;
                    counted += in_range(sa + sb) as usize;
                    let (big, small) = if sa >= sb { (a, b) } else { (b, a) };
                    parent[small] = big as u32;
                    size[big] = (sa + sb) as u32;
                }
            }
        }
        if counted >= best {
            best = counted;
            best_threshold = threshold;
        }
    }
    let over: Vec<bool> = level.iter().map(|&l| l > best_threshold).collect();
    let (patches, sizes) = components(&over, width);
    let mut id = vec![0u32; sizes.len()];
    let mut next = 0;
    for (l, &s) in sizes.iter().enumerate().skip(1) {
        if in_range(s) {
            next += 1;
            id[l] = next;
        }
    }
    patches.iter().map(|&p| id[p as usize]).collect()
}

/// The root of `i`'s set, halving the path on the way.
fn find(parent: &mut [u32], mut i: usize) -> usize {
    while parent[i] as usize != i {
        let up = parent[parent[i] as usize];
        parent[i] = up;
        i = up as usize;
    }
    i
}
