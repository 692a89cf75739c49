//! The occupancy grid: cells free, occupied or unknown, in metres by a resolution and an
//! origin (the ROS `nav_msgs/OccupancyGrid` convention: the origin is the pose of the
//! lower-left cell, row 0 of an image is the top of the map).

use placekit_core::{Error, Result};

/// The most cells a map may have: every algorithm here keeps about 20 bytes per cell while it
/// runs (labels, distances, masks, the union-find), so this bounds a map's memory to ~1 GB
/// before anything is allocated.
pub const MAX_CELLS: usize = 50_000_000;

/// The longest side a map may have, in cells.
pub const MAX_SIDE: usize = 30_000;

/// What a cell holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Occupancy {
    /// Known free space.
    Free,
    /// An obstacle.
    Occupied,
    /// Never observed.
    Unknown,
}

/// A 2-D occupancy grid.
#[derive(Clone, Debug, PartialEq)]
pub struct OccupancyGrid {
    width: usize,
    height: usize,
    /// Metres per cell.
    pub resolution: f64,
    /// The pose (x, y in metres, yaw in radians) of the lower-left cell's corner.
    pub origin: [f64; 3],
    /// Row-major, row 0 at the top (as an image is stored).
    cells: Vec<Occupancy>,
}

/// Refuses a map whose size is zero or over the budget, before its cells are allocated.
pub fn check_size(name: &str, width: usize, height: usize) -> Result<()> {
    if width == 0 || height == 0 {
        return Err(Error::InvalidData(format!(
            "{name}: a map of {width} x {height} cells has no cells"
        )));
    }
    if width > MAX_SIDE || height > MAX_SIDE || width.saturating_mul(height) > MAX_CELLS {
        return Err(Error::InvalidData(format!(
            "{name}: a map of {width} x {height} cells is over the budget of {MAX_CELLS} cells \
             ({MAX_SIDE} a side; about 20 bytes each while it is segmented): crop it or use \
             coarser cells"
        )));
    }
    Ok(())
}

impl OccupancyGrid {
    /// A grid of `cells` (row-major, row 0 at the top).
    pub fn new(
        width: usize,
        height: usize,
        resolution: f64,
        origin: [f64; 3],
        cells: Vec<Occupancy>,
    ) -> Result<OccupancyGrid> {
        check_size("map", width, height)?;
        if cells.len() != width * height {
            return Err(Error::InvalidData(format!(
                "a map of {width} x {height} cells given {} cells",
                cells.len()
            )));
        }
        placekit_core::raster::check_resolution(resolution)?;
        if origin.iter().any(|v| !v.is_finite()) {
            return Err(Error::param(
                "origin",
                format!("{origin:?}: finite x, y (m) and yaw (rad)"),
            ));
        }
        Ok(OccupancyGrid {
            width,
            height,
            resolution,
            origin,
            cells,
        })
    }

    /// Width in cells.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in cells.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The cells, row-major, row 0 at the top.
    pub fn cells(&self) -> &[Occupancy] {
        &self.cells
    }

    /// The cell at column `x`, row `y` (row 0 at the top).
    pub fn get(&self, x: usize, y: usize) -> Occupancy {
        self.cells[y * self.width + x]
    }

    /// Sets the cell at column `x`, row `y`.
    pub fn set(&mut self, x: usize, y: usize, value: Occupancy) {
        self.cells[y * self.width + x] = value;
    }

    /// One flag per cell: is it known free space?
    pub fn free_mask(&self) -> Vec<bool> {
        self.cells.iter().map(|&c| c == Occupancy::Free).collect()
    }

    /// The area of one cell in square metres.
    pub fn cell_area(&self) -> f64 {
        self.resolution * self.resolution
    }

    /// The world position (metres) of the centre of cell (`x`, `y`).
    pub fn cell_centre(&self, x: usize, y: usize) -> (f64, f64) {
        let (u, v) = (
            (x as f64 + 0.5) * self.resolution,
            ((self.height - 1 - y) as f64 + 0.5) * self.resolution,
        );
        let (s, c) = self.origin[2].sin_cos();
        (
            self.origin[0] + c * u - s * v,
            self.origin[1] + s * u + c * v,
        )
    }

    /// The cell holding the world position (`wx`, `wy`), if it is inside the map.
    pub fn cell_at(&self, wx: f64, wy: f64) -> Option<(usize, usize)> {
        let (dx, dy) = (wx - self.origin[0], wy - self.origin[1]);
        let (s, c) = self.origin[2].sin_cos();
        let (u, v) = (c * dx + s * dy, -s * dx + c * dy);
        let (i, j) = (u / self.resolution, v / self.resolution);
        if !(i >= 0.0 && j >= 0.0 && i < self.width as f64 && j < self.height as f64) {
            return None;
        }
        Some((i as usize, self.height - 1 - j as usize))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_and_cells_round_trip_through_a_rotated_origin() {
        let g = OccupancyGrid::new(7, 5, 0.1, [1.0, -2.0, 0.3], vec![Occupancy::Free; 35]).unwrap();
        for y in 0..5 {
            for x in 0..7 {
                let (wx, wy) = g.cell_centre(x, y);
                assert_eq!(g.cell_at(wx, wy), Some((x, y)));
            }
        }
        // Row 0 is the top: the lower-left cell is the origin's.
        let (wx, wy) = g.cell_centre(0, 4);
        let r = 0.05 * 2f64.sqrt();
        assert!(((wx - 1.0).powi(2) + (wy + 2.0).powi(2)).sqrt() - r < 1e-12);
        assert_eq!(g.cell_at(-50.0, 0.0), None);
    }

    #[test]
    fn empty_and_oversized_maps_are_named_errors() {
        let e = check_size("m.pgm", 0, 4).unwrap_err().to_string();
        assert!(e.contains("m.pgm") && e.contains("no cells"), "{e}");
        let e = check_size("m.pgm", 20_000, 20_000).unwrap_err().to_string();
        assert!(e.contains("over the budget"), "{e}");
        assert!(OccupancyGrid::new(2, 2, f64::NAN, [0.0; 3], vec![Occupancy::Free; 4]).is_err());
        assert!(OccupancyGrid::new(2, 2, 0.05, [0.0; 3], vec![Occupancy::Free; 3]).is_err());
    }
}
