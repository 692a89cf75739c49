//! An occupancy grid built from laser scans with corrected poses (a SLAM-corrected CARMEN log):
//! the classical log-odds update (Thrun, Burgard and Fox, "Probabilistic Robotics", 2005,
//! section 9.2) along every beam that returned: the cells the beam crossed are more likely
//! free, the cell it ended in more likely occupied; beams with no return say nothing. The
//! map is then read with map_server's thresholds (occupied over p = 0.65, free under 0.196).

use placekit_core::{Error, Result};
use placekit_laser::Scan;

use crate::grid::{check_size, Occupancy, OccupancyGrid};

/// How a map is built from scans.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BuildParams {
    /// Metres per cell.
    pub resolution: f64,
    /// The log-odds a cell gains when a beam ends in it.
    pub hit: f64,
    /// The log-odds a cell loses when a beam crosses it.
    pub miss: f64,
    /// Log-odds are clamped to +- this, so that a cell can change its mind.
    pub clamp: f64,
    /// Free space around the map's content, metres.
    pub margin: f64,
}

impl Default for BuildParams {
    fn default() -> Self {
        BuildParams {
            resolution: 0.05,
            hit: 0.85,
            miss: 0.4,
            clamp: 5.0,
            margin: 1.0,
        }
    }
}

/// The map `scans` draw (every scan must carry its pose; scans without one are an error).
pub fn build(scans: &[Scan], p: &BuildParams) -> Result<OccupancyGrid> {
    placekit_core::raster::check_resolution(p.resolution)?;
    // Every beam's end in the world frame, computed where it is used (the extent first, then
    // the updates) rather than stored: a log has millions of beams.
    for (n, s) in scans.iter().enumerate() {
        if s.pose.is_none() {
            return Err(Error::InvalidData(format!(
                "scan {n} (t = {}) has no pose: a map needs scans with corrected poses",
                s.timestamp
            )));
        }
    }
    let beams = || scans.iter().flat_map(beam_ends);
    let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    let mut any = false;
    for (from, end) in beams() {
        any = true;
        for (x, y) in [from, end] {
            (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
        }
    }
    if !any {
        return Err(Error::InvalidData(
            "no beam with a return among the scans: nothing to draw a map from".into(),
        ));
    }
    let (x0, y0) = (x0 - p.margin, y0 - p.margin);
    let width = ((x1 + p.margin - x0) / p.resolution).ceil() as usize;
    let height = ((y1 + p.margin - y0) / p.resolution).ceil() as usize;
    check_size("the map of the scans", width, height)?;
    let mut odds = vec![0.0f32; width * height];
    let cell = |x: f64, y: f64| -> (i64, i64) {
        (
            ((x - x0) / p.resolution).floor() as i64,
            ((y - y0) / p.resolution).floor() as i64,
        )
    };
    let (hit, miss, clamp) = (p.hit as f32, p.miss as f32, p.clamp as f32);
    for (from, to) in beams() {
        let (a, b) = (cell(from.0, from.1), cell(to.0, to.1));
        // Bresenham from the sensor to the hit: every cell before the last is free.
        placekit_core::raster::line(a, b, |x, y| {
            if (x, y) != b {
                let i = (y as usize) * width + x as usize;
                odds[i] = (odds[i] - miss).max(-clamp);
            }
        });
        let i = (b.1 as usize) * width + b.0 as usize;
        odds[i] = (odds[i] + hit).min(clamp);
    }
    // map_server's thresholds on p = 1 - 1 / (1 + e^l); rows from the top.
    let occupied = (0.65f32 / 0.35).ln();
    let free = (0.196f32 / 0.804).ln();
    let cells = (0..height)
        .rev()
        .flat_map(|row| (0..width).map(move |col| row * width + col))
        .map(|i| {
            let l = odds[i];
            if l > occupied {
                Occupancy::Occupied
            } else if l < free {
                Occupancy::Free
            } else {
                Occupancy::Unknown
            }
        })
        .collect();
    OccupancyGrid::new(width, height, p.resolution, [x0, y0, 0.0], cells)
}

/// The sensor's position and the end of every beam of `s` that returned (none without a
/// pose), in the world frame.
fn beam_ends(s: &Scan) -> impl Iterator<Item = ((f64, f64), (f64, f64))> + '_ {
    let max = s.geometry().max_range as f64;
    s.pose.into_iter().flat_map(move |pose| {
        s.ranges().iter().enumerate().filter_map(move |(i, &r)| {
            let r = r as f64;
            if !(r.is_finite() && r > 0.0 && r < max) {
                return None;
            }
            let a = pose.theta + s.angle(i) as f64;
            Some((
                (pose.x, pose.y),
                (pose.x + r * a.cos(), pose.y + r * a.sin()),
            ))
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use placekit_laser::{Pose, ScanGeometry};

    /// A robot in a 4 x 3 m box, scanning all round from a few poses.
    fn box_scans() -> Vec<Scan> {
        let g = ScanGeometry {
            beams: 360,
            start_angle: -std::f32::consts::PI,
            angle_step: std::f32::consts::PI / 180.0,
            max_range: 30.0,
        };
        [(1.0, 1.0), (2.0, 1.5), (3.0, 2.0)]
            .iter()
            .map(|&(px, py)| {
                let ranges = (0..360)
                    .map(|b| {
                        let a = g.start_angle as f64 + b as f64 * g.angle_step as f64;
                        let (c, s) = (a.cos(), a.sin());
                        let tx = if c > 0.0 {
                            (4.0 - px) / c
                        } else if c < 0.0 {
                            -px / c
                        } else {
                            f64::MAX
                        };
                        let ty = if s > 0.0 {
                            (3.0 - py) / s
                        } else if s < 0.0 {
                            -py / s
                        } else {
                            f64::MAX
                        };
                        tx.min(ty) as f32
                    })
                    .collect();
                Scan::new(ranges, g, 0.0, Some(Pose::new(px, py, 0.0))).unwrap()
            })
            .collect()
    }

    #[test]
    fn a_box_is_free_inside_and_walled_round() {
        let grid = build(&box_scans(), &BuildParams::default()).unwrap();
        // The robot's cells are free, the walls occupied, outside unknown.
        let at = |x: f64, y: f64| {
            let (i, j) = grid.cell_at(x, y).unwrap();
            grid.get(i, j)
        };
        assert_eq!(at(2.0, 1.5), Occupancy::Free);
        assert_eq!(at(0.5, 2.5), Occupancy::Free);
        assert_eq!(at(4.0 + 0.01, 1.5), Occupancy::Occupied);
        assert_eq!(at(2.0, 3.0 + 0.01), Occupancy::Occupied);
        assert_eq!(at(4.6, 1.5), Occupancy::Unknown);
        // About 12 m² free.
        let free = grid
            .cells()
            .iter()
            .filter(|&&c| c == Occupancy::Free)
            .count();
        let area = free as f64 * grid.cell_area();
        assert!((10.0..12.5).contains(&area), "{area} m²");
    }

    #[test]
    fn scans_without_poses_or_returns_are_refused() {
        let mut s = box_scans();
        s[1].pose = None;
        let e = build(&s, &BuildParams::default()).unwrap_err().to_string();
        assert!(e.contains("scan 1") && e.contains("no pose"), "{e}");
        assert!(build(&[], &BuildParams::default()).is_err());
    }
}
