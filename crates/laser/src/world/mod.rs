//! 2-D worlds a simulated robot moves and scans in: an occupancy raster whose free cells
//! belong to labelled regions (rooms), built from a vector floor plan ([`floorplan`], R2V) or a
//! hand-labelled occupancy map ([`labelled_map`], the ipa_room_segmentation maps).
//!
//! Coordinates are metres with the y axis up; cell `(i, j)` covers
//! `[i r, (i + 1) r) x [j r, (j + 1) r)` for resolution `r`. A cell is free, a wall, a door
//! (a wall when doors are closed, free when open) or furniture. Rays are cast through the
//! raster by the exact grid traversal of Amanatides & Woo (1987): a beam stops at the first
//! face of the first blocking cell it enters, so walls aligned with the grid give exact
//! distances. The clearance of every cell (its distance to the nearest blocking cell, by the
//! exact Euclidean distance transform of Felzenszwalb & Huttenlocher 2012) tells where a robot
//! of a given radius may stand.

pub mod floorplan;
pub mod generated;
pub mod labelled_map;

use placekit_core::distance_transform::squared_distance_transform as distance_transform;
use placekit_core::{Error, Result, SplitMix64};
use serde::{Deserialize, Serialize};

use crate::scan::{Pose, Scan, ScanGeometry};
use crate::sensor::SensorModel;

/// What a cell holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[repr(u8)]
pub enum Cell {
    /// Free floor.
    Free = 0,
    /// A wall (or, in an occupancy map, anything occupied or outside the building).
    Wall = 1,
    /// A door: blocks rays and motion when the world's doors are closed.
    Door = 2,
    /// Furniture: blocks rays and motion.
    Furniture = 3,
}

/// A labelled region of free cells (a room, a corridor, a doorway).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Region {
    /// Its category (the first label found in it).
    pub category: String,
    /// Every label found in it, in file order (more than one when a plan's room boundary is
    /// open or two labels share one space, e.g. an open kitchen and living room).
    pub labels: Vec<String>,
    /// A name unique in the world (`bedroom#2`).
    pub name: String,
    /// Number of cells.
    pub cells: usize,
}

/// A 2-D world.
#[derive(Clone, Debug)]
pub struct World {
    /// Where it came from (a file name).
    pub name: String,
    resolution: f64,
    width: usize,
    height: usize,
    cells: Vec<Cell>,
    /// Region index + 1 per cell, 0 for none.
    region: Vec<u32>,
    regions: Vec<Region>,
    doors_open: bool,
    /// Distance (metres) of each cell's centre to the nearest blocking cell.
    clearance: Vec<f32>,
    /// Labels whose region was dropped, with the reason (an open boundary).
    pub dropped: Vec<(String, String)>,
}

/// Largest raster side accepted (cells), so that a plan in wrong units cannot ask for
/// gigabytes: 20 000 cells is 1 km at 5 cm.
pub const MAX_SIDE: usize = 20_000;

/// Largest raster accepted (cells): a world keeps about 20 bytes per cell while it is built
/// (the decoded map, its cells, regions, components and clearance), so 50 million cells
/// (7 000 x 7 000, a building 350 m square at 5 cm) stay near 1 GB. A valid 20 000 x 20 000
/// map PNG used to abort under a 4 GB memory limit (issue 29).
pub const MAX_CELLS: usize = 50_000_000;

/// Checks a raster's size before anything of that size is allocated: each side 1 to
/// [`MAX_SIDE`], at most [`MAX_CELLS`] cells in all.
pub fn check_size(name: &str, width: usize, height: usize) -> Result<()> {
    if width == 0 || height == 0 || width > MAX_SIDE || height > MAX_SIDE {
        return Err(Error::InvalidData(format!(
            "{name}: a world of {width} x {height} cells; each side must be 1 to {MAX_SIDE}"
        )));
    }
    if width.saturating_mul(height) > MAX_CELLS {
        return Err(Error::InvalidData(format!(
            "{name}: a world of {width} x {height} = {} cells, over the budget of {MAX_CELLS} \
             (about 20 bytes each while it is built); crop the map or use coarser cells",
            width * height
        )));
    }
    Ok(())
}

impl World {
    /// An empty (all free, unlabelled) world of `width x height` cells of `resolution` metres.
    pub fn new(name: &str, width: usize, height: usize, resolution: f64) -> Result<World> {
        check_size(name, width, height)?;
        placekit_core::raster::check_resolution(resolution)?;
        Ok(World {
            name: name.to_string(),
            resolution,
            width,
            height,
            cells: vec![Cell::Free; width * height],
            region: vec![0; width * height],
            regions: Vec::new(),
            doors_open: false,
            clearance: Vec::new(),
            dropped: Vec::new(),
        })
    }

    /// A world of `width x height` cells (row-major from the bottom row, as the world's own
    /// cells), blocked where `blocked` says (walls), whose free cells belong to `region`
    /// (index + 1 into `regions`, 0 for none; each region's cell count is counted here): a
    /// labelled map's patches, or the rooms of a segmented occupancy map.
    pub fn from_regions(
        name: &str,
        width: usize,
        height: usize,
        resolution: f64,
        blocked: &[bool],
        region: Vec<u32>,
        mut regions: Vec<Region>,
    ) -> Result<World> {
        let mut world = World::new(name, width, height, resolution)?;
        if blocked.len() != width * height || region.len() != width * height {
            return Err(Error::InvalidData(format!(
                "{name}: {} blocked flags and {} region labels for {width} x {height} cells",
                blocked.len(),
                region.len()
            )));
        }
        if let Some(&bad) = region.iter().find(|&&r| r as usize > regions.len()) {
            return Err(Error::InvalidData(format!(
                "{name}: region {bad} of {}",
                regions.len()
            )));
        }
        for (c, &b) in world.cells_mut().iter_mut().zip(blocked) {
            *c = if b { Cell::Wall } else { Cell::Free };
        }
        regions.iter_mut().for_each(|r| r.cells = 0);
        for &r in &region {
            if r > 0 {
                regions[r as usize - 1].cells += 1;
            }
        }
        world.set_regions(region, regions);
        world.update_clearance();
        Ok(world)
    }

    /// Metres per cell.
    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    /// Width in cells.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in cells.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The regions; region `k` is what [`World::region_at`] calls `k`.
    pub fn regions(&self) -> &[Region] {
        &self.regions
    }

    /// Whether doors are open.
    pub fn doors_open(&self) -> bool {
        self.doors_open
    }

    /// Opens or closes every door (and updates the clearance).
    pub fn set_doors_open(&mut self, open: bool) {
        if open != self.doors_open || self.clearance.is_empty() {
            self.doors_open = open;
            self.update_clearance();
        }
    }

    /// The cell at `(i, j)`.
    pub fn cell(&self, i: usize, j: usize) -> Cell {
        self.cells[j * self.width + i]
    }

    /// Sets the cell at `(i, j)`.
    pub fn set_cell(&mut self, i: usize, j: usize, c: Cell) {
        self.cells[j * self.width + i] = c;
        self.clearance.clear();
    }

    /// The region index of cell `(i, j)`.
    pub fn region_of_cell(&self, i: usize, j: usize) -> Option<usize> {
        match self.region[j * self.width + i] {
            0 => None,
            k => Some(k as usize - 1),
        }
    }

    /// The cell containing point `(x, y)`, if inside the world.
    pub fn cell_at(&self, x: f64, y: f64) -> Option<(usize, usize)> {
        let (fi, fj) = (x / self.resolution, y / self.resolution);
        if fi < 0.0 || fj < 0.0 || !fi.is_finite() || !fj.is_finite() {
            return None;
        }
        let (i, j) = (fi as usize, fj as usize);
        (i < self.width && j < self.height).then_some((i, j))
    }

    /// The centre of cell `(i, j)` in metres.
    pub fn cell_centre(&self, i: usize, j: usize) -> (f64, f64) {
        (
            (i as f64 + 0.5) * self.resolution,
            (j as f64 + 0.5) * self.resolution,
        )
    }

    /// The region at a point.
    pub fn region_at(&self, x: f64, y: f64) -> Option<usize> {
        let (i, j) = self.cell_at(x, y)?;
        self.region_of_cell(i, j)
    }

    /// The category of the region at a point.
    pub fn category_at(&self, x: f64, y: f64) -> Option<&str> {
        self.region_at(x, y)
            .map(|k| self.regions[k].category.as_str())
    }

    fn blocks(&self, c: Cell) -> bool {
        match c {
            Cell::Free => false,
            Cell::Door => !self.doors_open,
            Cell::Wall | Cell::Furniture => true,
        }
    }

    /// Whether cell `(i, j)` blocks rays and motion now.
    pub fn is_blocked(&self, i: usize, j: usize) -> bool {
        self.blocks(self.cell(i, j))
    }

    /// The distance (metres) from the centre of cell `(i, j)` to the nearest blocking cell.
    pub fn clearance(&self, i: usize, j: usize) -> f32 {
        match self.clearance.get(j * self.width + i) {
            Some(&c) => c,
            None => f32::INFINITY,
        }
    }

    /// Whether a round robot of `radius` metres can stand at `(x, y)`.
    pub fn fits(&self, x: f64, y: f64, radius: f64) -> bool {
        self.cell_at(x, y)
            .is_some_and(|(i, j)| !self.is_blocked(i, j) && self.clearance(i, j) as f64 >= radius)
    }

    /// Recomputes the clearance raster (after the cells or the doors changed).
    pub fn update_clearance(&mut self) {
        let blocked: Vec<bool> = self.cells.iter().map(|&c| self.blocks(c)).collect();
        self.clearance = distance_transform(&blocked, self.width, self.height)
            .into_iter()
            .map(|d2| (d2.sqrt() * self.resolution) as f32)
            .collect();
    }

    /// Replaces the region labelling: `region[cell]` is a region index + 1 or 0.
    pub(crate) fn set_regions(&mut self, region: Vec<u32>, regions: Vec<Region>) {
        debug_assert_eq!(region.len(), self.cells.len());
        self.region = region;
        self.regions = regions;
    }

    pub(crate) fn cells_mut(&mut self) -> &mut [Cell] {
        self.clearance.clear();
        &mut self.cells
    }

    pub(crate) fn region_raster(&self) -> &[u32] {
        &self.region
    }

    /// The distance from `(x, y)` along direction `angle` (radians, world frame) to the first
    /// blocking cell face, or `None` when nothing blocks within `max_range` metres.
    pub fn cast(&self, x: f64, y: f64, angle: f64, max_range: f64) -> Option<f64> {
        let r = self.resolution;
        let (dx, dy) = (angle.cos(), angle.sin());
        let (mut i, mut j) = match self.cell_at(x, y) {
            Some(c) => (c.0 as i64, c.1 as i64),
            None => return None,
        };
        if self.is_blocked(i as usize, j as usize) {
            return Some(0.0);
        }
        let step_i: i64 = if dx > 0.0 { 1 } else { -1 };
        let step_j: i64 = if dy > 0.0 { 1 } else { -1 };
        // Distance along the ray to the next vertical / horizontal cell boundary, and between
        // successive ones.
        let next = |p: f64, cell: i64, d: f64, step: i64| -> f64 {
            if d == 0.0 {
                return f64::INFINITY;
            }
            let boundary = if step > 0 {
                (cell + 1) as f64 * r
            } else {
                cell as f64 * r
            };
            (boundary - p) / d
        };
        let mut t_max_x = next(x, i, dx, step_i);
        let mut t_max_y = next(y, j, dy, step_j);
        let t_dx = if dx == 0.0 {
            f64::INFINITY
        } else {
            r / dx.abs()
        };
        let t_dy = if dy == 0.0 {
            f64::INFINITY
        } else {
            r / dy.abs()
        };
        loop {
            let t = if t_max_x < t_max_y {
                i += step_i;
                let t = t_max_x;
                t_max_x += t_dx;
                t
            } else {
                j += step_j;
                let t = t_max_y;
                t_max_y += t_dy;
                t
            };
            if t > max_range {
                return None;
            }
            if i < 0 || j < 0 || i as usize >= self.width || j as usize >= self.height {
                return None;
            }
            if self.is_blocked(i as usize, j as usize) {
                return Some(t.max(0.0));
            }
        }
    }

    /// The scan `sensor` takes at `pose` (noise and no-returns drawn from `rng`).
    pub fn scan(
        &self,
        pose: Pose,
        sensor: &SensorModel,
        timestamp: f64,
        rng: &mut SplitMix64,
    ) -> Result<Scan> {
        let g: ScanGeometry = sensor.geometry;
        // Rays are traced a little past the range so that noise can push a return beyond it.
        let reach = g.max_range as f64 + 4.0 * sensor.noise_sd as f64;
        let ranges: Vec<f32> = (0..g.beams)
            .map(|b| {
                let a = pose.theta + (g.start_angle + b as f32 * g.angle_step) as f64;
                let truth = self.cast(pose.x, pose.y, a, reach).map(|d| d as f32);
                sensor.observe(truth, rng)
            })
            .collect();
        Scan::new(ranges, g, timestamp, Some(pose))
    }

    /// Free cells of region `k` where a robot of `radius` fits, in raster order.
    pub fn standing_cells(&self, k: usize, radius: f64) -> Vec<(usize, usize)> {
        let want = k as u32 + 1;
        self.standing(radius)
            .filter(|&(_, _, r)| r == want)
            .map(|(i, j, _)| (i, j))
            .collect()
    }

    /// [`World::standing_cells`] of every region, in one pass over the raster.
    pub fn standing_cells_by_region(&self, radius: f64) -> Vec<Vec<(usize, usize)>> {
        let mut out = vec![Vec::new(); self.regions.len()];
        for (i, j, r) in self.standing(radius) {
            if r > 0 {
                out[r as usize - 1].push((i, j));
            }
        }
        out
    }

    /// The cells where a robot of `radius` fits, with their region raster value, in raster
    /// order.
    fn standing(&self, radius: f64) -> impl Iterator<Item = (usize, usize, u32)> + '_ {
        (0..self.height)
            .flat_map(move |j| (0..self.width).map(move |i| (i, j)))
            .filter_map(move |(i, j)| {
                let at = j * self.width + i;
                (!self.blocks(self.cells[at]) && self.clearance(i, j) as f64 >= radius)
                    .then(|| (i, j, self.region[at]))
            })
    }

    /// The raster as a grey image (row 0 at the top): walls black, furniture dark grey,
    /// doors mid grey, free cells white.
    pub fn to_gray(&self) -> Vec<u8> {
        let mut px = vec![0u8; self.width * self.height];
        for j in 0..self.height {
            for i in 0..self.width {
                px[(self.height - 1 - j) * self.width + i] = match self.cell(i, j) {
                    Cell::Free => 255,
                    Cell::Wall => 0,
                    Cell::Door => 160,
                    Cell::Furniture => 90,
                };
            }
        }
        px
    }
}

/// Labels the connected components (4-neighbours) of cells for which `member(cell)` holds and
/// returns, per cell, the component index + 1 (0 outside), and the number of components.
pub(crate) fn components(
    width: usize,
    height: usize,
    member: impl Fn(usize) -> bool,
    mut same: impl FnMut(usize, usize) -> bool,
) -> (Vec<u32>, usize) {
    let mut label = vec![0u32; width * height];
    let mut next = 0u32;
    let mut stack = Vec::new();
    for start in 0..width * height {
        if label[start] != 0 || !member(start) {
            continue;
        }
        next += 1;
        label[start] = next;
        stack.push(start);
        while let Some(c) = stack.pop() {
            let (i, j) = (c % width, c / width);
            let mut visit = |n: usize, label: &mut Vec<u32>, stack: &mut Vec<usize>| {
                if label[n] == 0 && member(n) && same(c, n) {
                    label[n] = next;
                    stack.push(n);
                }
            };
            if i > 0 {
                visit(c - 1, &mut label, &mut stack);
            }
            if i + 1 < width {
                visit(c + 1, &mut label, &mut stack);
            }
            if j > 0 {
                visit(c - width, &mut label, &mut stack);
            }
            if j + 1 < height {
                visit(c + width, &mut label, &mut stack);
            }
        }
    }
    (label, next as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 5 m x 5 m room (0.1 m cells) with one-cell walls on every side.
    pub(crate) fn box_world() -> World {
        let mut w = World::new("box", 52, 52, 0.1).unwrap();
        for k in 0..52 {
            for (i, j) in [(k, 0), (k, 51), (0, k), (51, k)] {
                w.set_cell(i, j, Cell::Wall);
            }
        }
        w.set_doors_open(false);
        w
    }

    #[test]
    fn rays_stop_at_the_first_wall_face() {
        let w = box_world();
        // Inner faces at x = 0.1 and x = 5.1 (cells 1..=50 are free).
        let (x, y) = (2.0, 2.5);
        assert!((w.cast(x, y, 0.0, 10.0).unwrap() - 3.1).abs() < 1e-9);
        assert!((w.cast(x, y, std::f64::consts::PI, 10.0).unwrap() - 1.9).abs() < 1e-9);
        assert!((w.cast(x, y, std::f64::consts::FRAC_PI_2, 10.0).unwrap() - 2.6).abs() < 1e-9);
        // The diagonal to the corner region: 45 degrees hits x = 5.1 or y = 5.1 first.
        let d = w.cast(x, y, std::f64::consts::FRAC_PI_4, 10.0).unwrap();
        assert!((d - 2.6 * std::f64::consts::SQRT_2).abs() < 1e-9, "{d}");
        assert_eq!(w.cast(x, y, 0.0, 3.0), None, "out of range");
    }

    #[test]
    fn rays_in_an_l_shaped_room_pass_the_inner_corner() {
        // A 6 m x 6 m box (0.1 m cells, walls one cell thick) whose upper-right 3 m x 3 m
        // quadrant (cells 31.. in both axes) is solid: an L-shaped room.
        let mut w = World::new("L", 62, 62, 0.1).unwrap();
        for j in 0..62 {
            for i in 0..62 {
                let border = i == 0 || j == 0 || i == 61 || j == 61;
                if border || (i >= 31 && j >= 31) {
                    w.set_cell(i, j, Cell::Wall);
                }
            }
        }
        w.update_clearance();
        // In the upper arm, looking east: the quadrant's west face at x = 3.1.
        assert!((w.cast(1.0, 4.5, 0.0, 20.0).unwrap() - 2.1).abs() < 1e-9);
        // In the right arm, looking north: its south face at y = 3.1.
        let north = std::f64::consts::FRAC_PI_2;
        assert!((w.cast(4.5, 1.0, north, 20.0).unwrap() - 2.1).abs() < 1e-9);
        // From (1, 2) at 45 degrees the ray passes above the inner corner (3.1, 3.1) at
        // x = 2.1 and meets the west face at (3.1, 4.1).
        let d = w.cast(1.0, 2.0, std::f64::consts::FRAC_PI_4, 20.0).unwrap();
        assert!((d - 2.1 * std::f64::consts::SQRT_2).abs() < 1e-9, "{d}");
        // Looking west from the right arm crosses the whole bottom: the outer wall at x = 0.1.
        assert!((w.cast(4.5, 1.0, std::f64::consts::PI, 20.0).unwrap() - 4.4).abs() < 1e-9);
    }

    #[test]
    fn clearance_is_the_distance_to_the_nearest_wall() {
        let w = box_world();
        // Clearance is measured centre to centre: cell (25, 25) is 25 cells from wall cell
        // (0, 25), cell (1, 25) one cell from it.
        assert!((w.clearance(25, 25) as f64 - 2.5).abs() < 1e-6);
        assert!((w.clearance(1, 25) as f64 - 0.1).abs() < 1e-6);
        assert_eq!(w.clearance(0, 0), 0.0);
        assert!(w.fits(2.5, 2.5, 0.3) && !w.fits(0.15, 2.5, 0.3));
    }
}
