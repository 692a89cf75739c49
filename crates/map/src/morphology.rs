//! The image operations room segmentation is built of, on a free-space mask (row-major,
//! `true` = free): 3x3 erosion, the exact Euclidean distance transform (Felzenszwalb and
//! Huttenlocher, "Distance Transforms of Sampled Functions", 2012), connected components, and
//! the wavefront growth of ipa_room_segmentation (`wavefront_region_growing.cpp`) that hands
//! every unlabelled free cell the label of its nearest labelled neighbour.

use placekit_core::distance_transform::squared_distance_transform;

/// One 3x3 erosion of `mask` (`width` wide): a cell stays free only if its 8 neighbours are
/// free. Cells outside the map count as free (OpenCV's `erode` with its default border), so
/// the map's edge does not eat into it.
pub fn erode(mask: &[bool], width: usize) -> Vec<bool> {
    let height = mask.len() / width;
    // Separable: the minimum over each row's 3 neighbours, then over each column's.
    let mut rows = vec![false; mask.len()];
    for y in 0..height {
        let r = &mask[y * width..(y + 1) * width];
        let out = &mut rows[y * width..(y + 1) * width];
        for x in 0..width {
            let left = x == 0 || r[x - 1];
            let right = x + 1 == width || r[x + 1];
            out[x] = r[x] && left && right;
        }
    }
    let mut out = vec![false; mask.len()];
    for y in 0..height {
        for x in 0..width {
            let i = y * width + x;
            let up = y == 0 || rows[i - width];
            let down = y + 1 == height || rows[i + width];
            out[i] = rows[i] && up && down;
        }
    }
    out
}

/// The Euclidean distance, in cells, from every free cell of `mask` to the nearest occupied
/// one (0 on occupied cells; [`placekit_core::distance_transform`], exact). Outside the map is
/// not an obstacle; a map with no occupied cell gets `f32::INFINITY` everywhere.
pub fn distance_transform(mask: &[bool], width: usize) -> Vec<f32> {
    let height = mask.len() / width;
    let blocked: Vec<bool> = mask.iter().map(|&m| !m).collect();
    squared_distance_transform(&blocked, width, height)
        .into_iter()
        .map(|d2| d2.sqrt() as f32)
        .collect()
}

/// Labels the 8-connected components of `mask`'s `true` cells 1, 2, ... in row-major order of
/// their first cell (0 elsewhere); returns the labels and each component's size (index 0
/// unused).
pub fn components(mask: &[bool], width: usize) -> (Vec<u32>, Vec<usize>) {
    let height = mask.len() / width;
    let mut labels = vec![0u32; mask.len()];
    let mut sizes = vec![0usize];
    let mut stack = Vec::new();
    for start in 0..mask.len() {
        if !mask[start] || labels[start] != 0 {
            continue;
        }
        let label = sizes.len() as u32;
        let mut size = 0;
        labels[start] = label;
        stack.push(start);
        while let Some(i) = stack.pop() {
            size += 1;
            let (x, y) = (i % width, i / width);
            for ny in y.saturating_sub(1)..(y + 2).min(height) {
                for nx in x.saturating_sub(1)..(x + 2).min(width) {
                    let j = ny * width + nx;
                    if mask[j] && labels[j] == 0 {
                        labels[j] = label;
                        stack.push(j);
                    }
                }
            }
        }
        sizes.push(size);
    }
    (labels, sizes)
}

/// The area, in cells, OpenCV's `contourArea` gives each component of `labels` (the
/// polygon through its border cells' centres, its holes' polygons taken off), as ipa's
/// methods measure a patch: by Pick's theorem a component of N cells of which B are on a
/// border (a cell with a 4-neighbour outside the component) has N - B/2 - 1 (a one-cell-wide
/// line has about half its cells: its exact polygon has none, the only shapes where the two
/// part). Index 0 unused.
pub fn contour_areas(labels: &[u32], sizes: &[usize], width: usize) -> Vec<f64> {
    let height = labels.len() / width;
    let mut border = vec![0usize; sizes.len()];
    for (i, &l) in labels.iter().enumerate() {
        if l == 0 {
            continue;
        }
        let (x, y) = (i % width, i / width);
        let out = x == 0
            || x + 1 == width
            || y == 0
            || y + 1 == height
            || labels[i - 1] != l
            || labels[i + 1] != l
            || labels[i - width] != l
            || labels[i + width] != l;
        border[l as usize] += out as usize;
    }
    sizes
        .iter()
        .zip(&border)
        .map(|(&n, &b)| (n as f64 - b as f64 / 2.0 - 1.0).max(0.0))
        .collect()
}

/// Grows `labels` (0 = none) into the free cells of `free` that have none, one ring of 8
/// neighbours at a time: a cell takes the label of its first labelled neighbour in row-major
/// order of the 3x3 window, as labelled before the ring (ipa's `wavefrontRegionGrowing`, in
/// one pass over each ring instead of one over the map per ring). Occupied cells stay 0, and
/// free cells no label reaches stay 0.
pub fn wavefront(labels: &mut [u32], free: &[bool], width: usize) {
    let height = labels.len() / width;
    let open = |labels: &[u32], j: usize| free[j] && labels[j] == 0;
    let mut queued = vec![false; labels.len()];
    let mut ring = Vec::new();
    for i in 0..labels.len() {
        if labels[i] != 0 {
            continue;
        }
        if free[i] && neighbours(i, width, height).any(|j| labels[j] != 0) {
            queued[i] = true;
            ring.push(i);
        }
    }
    let mut next = Vec::new();
    let mut assigned: Vec<(usize, u32)> = Vec::new();
    // Each ring reads only the labels set before it, so the order within a ring is free.
    while !ring.is_empty() {
        assigned.clear();
        for &i in &ring {
            if let Some(l) = neighbours(i, width, height)
                .map(|j| labels[j])
                .find(|&l| l != 0)
            {
                assigned.push((i, l));
            }
        }
        for &(i, l) in &assigned {
            labels[i] = l;
        }
        next.clear();
        for &(i, _) in &assigned {
            for j in neighbours(i, width, height) {
                if open(labels, j) && !queued[j] {
                    queued[j] = true;
                    next.push(j);
                }
            }
        }
        std::mem::swap(&mut ring, &mut next);
    }
}

/// Hands every enclosed obstacle (an 8-connected patch of occupied cells off the map's edge,
/// such as furniture or a pillar) to the room around it, when every cell bordering it belongs
/// to that one room: the room's floor is what the furniture stands on. Obstacles that touch
/// two rooms, unlabelled free space or the map's edge (walls) stay 0.
pub fn fill_enclosed(labels: &mut [u32], free: &[bool], width: usize) {
    let height = labels.len() / width;
    let occupied: Vec<bool> = free.iter().map(|&f| !f).collect();
    let (patches, sizes) = components(&occupied, width);
    // Per patch: the one room around it (0 none yet, u32::MAX more than one or open).
    let mut around = vec![0u32; sizes.len()];
    for (i, &p) in patches.iter().enumerate() {
        if p == 0 || around[p as usize] == u32::MAX {
            continue;
        }
        let (x, y) = (i % width, i / width);
        if x == 0 || y == 0 || x + 1 == width || y + 1 == height {
            around[p as usize] = u32::MAX;
            continue;
        }
        for j in neighbours(i, width, height) {
            if patches[j] == p {
                continue;
            }
            let l = labels[j];
            let a = &mut around[p as usize];
            if l == 0 || (*a != 0 && *a != l) {
                *a = u32::MAX;
                break;
            }
            *a = l;
        }
    }
    for (i, &p) in patches.iter().enumerate() {
        let a = around[p as usize];
        if p != 0 && a != 0 && a != u32::MAX {
            labels[i] = a;
        }
    }
}

/// The 3x3 window of cell `i` inside the map, row-major (the cell itself included: it is
/// unlabelled whenever this is asked, so it never answers).
pub(crate) fn neighbours(i: usize, width: usize, height: usize) -> impl Iterator<Item = usize> {
    let (x, y) = (i % width, i / width);
    (y.saturating_sub(1)..(y + 2).min(height)).flat_map(move |ny| {
        (x.saturating_sub(1)..(x + 2).min(width)).map(move |nx| ny * width + nx)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mask(rows: &[&str]) -> (Vec<bool>, usize) {
        let w = rows[0].len();
        (
            rows.iter()
                .flat_map(|r| r.bytes().map(|b| b == b'.'))
                .collect(),
            w,
        )
    }

    #[test]
    fn erosion_takes_one_cell_off_every_obstacle_but_not_the_border() {
        let (m, w) = mask(&["......", "...#..", "......", "......"]);
        let e = erode(&m, w);
        let (want, _) = mask(&["..###.", "..###.", "..###.", "......"]);
        assert_eq!(e, want);
    }

    #[test]
    fn distance_transform_is_the_brute_force_euclidean_distance() {
        let mut s = 12345u64;
        for trial in 0..20 {
            let (w, h) = (3 + trial % 7, 2 + trial % 5);
            let m: Vec<bool> = (0..w * h)
                .map(|_| {
                    s = s
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    (s >> 33) % 5 != 0
                })
                .collect();
            let d = distance_transform(&m, w);
            for (i, &got) in d.iter().enumerate() {
                let brute = (0..w * h)
                    .filter(|&j| !m[j])
                    .map(|j| {
                        let dx = (i % w) as f64 - (j % w) as f64;
                        let dy = (i / w) as f64 - (j / w) as f64;
                        (dx * dx + dy * dy).sqrt()
                    })
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    (got as f64 - brute).abs() < 1e-4 || (brute.is_infinite() && got.is_infinite()),
                    "trial {trial} cell {i}: {got} against {brute}"
                );
            }
        }
    }

    #[test]
    fn components_are_eight_connected() {
        let (m, w) = mask(&["..##.", "##.#.", "#####"]);
        let (labels, sizes) = components(&m, w);
        // (1,0) and (2,1) touch at a corner; the right column is apart.
        assert_eq!(sizes, vec![0, 3, 2]);
        assert_eq!(labels[0], 1);
        assert_eq!(labels[7], 1);
        assert_eq!(labels[9], 2);
    }

    #[test]
    fn wavefront_fills_each_free_cell_from_its_nearest_seed_and_stops_at_walls() {
        let (free, w) = mask(&[".......", "...#...", ".......", "###.###", "......."]);
        let mut labels = vec![0u32; free.len()];
        labels[0] = 1;
        labels[6] = 2;
        wavefront(&mut labels, &free, w);
        // The top row splits between the seeds; the middle cell, as far from both, takes the
        // first labelled neighbour in row-major order (its left one).
        assert_eq!(&labels[0..7], &[1, 1, 1, 1, 2, 2, 2]);
        assert!(labels.iter().zip(&free).all(|(&l, &f)| (l != 0) == f));
        assert_eq!(labels[3 * 7 + 3], labels[2 * 7 + 3]);
    }
}
