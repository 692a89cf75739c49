//! Doorways between rooms: where two rooms of a segmentation touch across free space (the
//! critical lines of the Voronoi method, the narrow passages the erosion cut), each contact a
//! doorway with its position and width. Two rooms touching at two places have two doorways.

use std::collections::HashMap;

use crate::grid::OccupancyGrid;
use crate::morphology::neighbours;
use crate::room_map::RoomMap;

/// One doorway.
#[derive(Clone, Debug, PartialEq)]
pub struct Doorway {
    /// The two rooms it joins, the smaller id first.
    pub rooms: (u32, u32),
    /// Its centre, metres in the map's frame.
    pub position: (f64, f64),
    /// Its extent: the longest distance between two of its cells, plus one cell, metres (the
    /// door's width and a cell: its cells lie on both sides of the cut).
    pub width: f64,
    /// The cells on either side of it (row-major indices).
    pub cells: Vec<usize>,
}

/// Every doorway of `rooms`, in row-major order of its first cell.
pub fn doorways(grid: &OccupancyGrid, rooms: &RoomMap) -> Vec<Doorway> {
    let (w, h) = (rooms.width(), rooms.height());
    let labels = rooms.labels();
    // Each cell of a room with a 4-neighbour in another: the pair it is on the border of.
    let mut pair_of: HashMap<usize, (u32, u32)> = HashMap::new();
    for i in 0..labels.len() {
        let a = labels[i];
        if a == 0 {
            continue;
        }
        let (x, y) = (i % w, i / w);
        let four = [
            (x > 0).then(|| i - 1),
            (x + 1 < w).then(|| i + 1),
            (y > 0).then(|| i - w),
            (y + 1 < h).then(|| i + w),
        ];
        if let Some(b) = four
            .into_iter()
            .flatten()
            .map(|j| labels[j])
            .find(|&b| b != 0 && b != a)
        {
            pair_of.insert(i, (a.min(b), a.max(b)));
        }
    }
    // Contacts of one pair, 8-connected, are one doorway.
    let mut order: Vec<usize> = pair_of.keys().copied().collect();
    order.sort_unstable();
    let mut seen = vec![false; labels.len()];
    let mut out = Vec::new();
    for start in order {
        if seen[start] {
            continue;
        }
        let pair = pair_of[&start];
        let mut cells = vec![start];
        seen[start] = true;
        let mut k = 0;
        while k < cells.len() {
            let i = cells[k];
            k += 1;
            for j in neighbours(i, w, h) {
                if !seen[j] && pair_of.get(&j) == Some(&pair) {
                    seen[j] = true;
                    cells.push(j);
                }
            }
        }
        let centres: Vec<(f64, f64)> = cells
            .iter()
            .map(|&i| grid.cell_centre(i % w, i / w))
            .collect();
        let n = centres.len() as f64;
        let position = (
            centres.iter().map(|c| c.0).sum::<f64>() / n,
            centres.iter().map(|c| c.1).sum::<f64>() / n,
        );
        // The extent across the doorway: both sides' cells lie along it.
        let mut span = 0.0f64;
        for a in &centres {
            for b in &centres {
                span = span.max(((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt());
            }
        }
        out.push(Doorway {
            rooms: pair,
            position,
            width: span + grid.resolution,
            cells,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Occupancy;

    #[test]
    fn two_rooms_touching_at_two_places_have_two_doorways() {
        // 10 x 6: rooms 1 (left) and 2 (right) touch in rows 1 and 4 only.
        let rows = [
            "0000000000",
            "0111122220",
            "0111002220",
            "0111002220",
            "0111122220",
            "0000000000",
        ];
        let labels: Vec<u32> = rows
            .iter()
            .flat_map(|r| r.bytes().map(|b| (b - b'0') as u32))
            .collect();
        let rooms = RoomMap::new(10, 6, labels).unwrap();
        let grid = OccupancyGrid::new(10, 6, 0.1, [0.0; 3], vec![Occupancy::Free; 60]).unwrap();
        let d = doorways(&grid, &rooms);
        assert_eq!(d.len(), 2);
        assert!(d.iter().all(|d| d.rooms == (1, 2) && d.cells.len() == 2));
        // The upper one (row 1) is first; centred between x = 4 and 5 (0.45-0.55 m).
        assert!((d[0].position.0 - 0.5).abs() < 1e-9, "{:?}", d[0].position);
        assert!((d[0].width - 0.2).abs() < 1e-9, "{}", d[0].width);
    }
}
