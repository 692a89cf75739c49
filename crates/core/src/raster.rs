//! Rasterising on integer grids: Bresenham's line (the laser's scan images, the maps' beams
//! and critical lines), and the one check of a grid's cell size.

use crate::{Error, Result};

/// Checks a grid's cell size (metres per cell): finite and above 0. Maps, simulated worlds
/// and the maps built from logs all check it here, and commands before reading any file.
pub fn check_resolution(resolution: f64) -> Result<()> {
    if resolution.is_finite() && resolution > 0.0 {
        Ok(())
    } else {
        Err(Error::param(
            "resolution",
            format!("{resolution}: metres per cell, > 0"),
        ))
    }
}

/// Visits every cell of Bresenham's line from `a` to `b`, both ends included, in order.
pub fn line(a: (i64, i64), b: (i64, i64), mut visit: impl FnMut(i64, i64)) {
    let (mut x, mut y) = a;
    let (dx, dy) = ((b.0 - a.0).abs(), -(b.1 - a.1).abs());
    let (sx, sy) = (
        if a.0 < b.0 { 1 } else { -1 },
        if a.1 < b.1 { 1 } else { -1 },
    );
    let mut err = dx + dy;
    loop {
        visit(x, y);
        if (x, y) == b {
            break;
        }
        let e2 = 2 * err;
        if e2 >= dy {
            err += dy;
            x += sx;
        }
        if e2 <= dx {
            err += dx;
            y += sy;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_is_connected_and_ends_at_both_ends() {
        for b in [(7, 3), (-4, 9), (0, -5), (6, 6), (0, 0)] {
            let mut cells = Vec::new();
            line((0, 0), b, |x, y| cells.push((x, y)));
            assert_eq!(cells[0], (0, 0));
            assert_eq!(*cells.last().unwrap(), b);
            assert_eq!(cells.len() as i64, b.0.abs().max(b.1.abs()) + 1);
            assert!(cells
                .windows(2)
                .all(|w| (w[0].0 - w[1].0).abs() <= 1 && (w[0].1 - w[1].1).abs() <= 1));
        }
    }
}
