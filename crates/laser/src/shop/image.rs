//! A scan drawn as a binary image around the robot (Uršič et al. 2013, Sec. 4.1: "A range
//! measurement ... is transformed into an image, on which nearby points are artificially
//! connected. Connecting the points is necessary because pure range data provides a discrete
//! set, on which edge detection is not efficient"; Fig. 1).
//!
//! The robot sits at the image centre, x forward to the right, y left upwards (row 0 at the
//! top). Consecutive returns closer than `gap` metres are joined by a one-pixel line
//! (Bresenham); a gap wider than that (a doorway, the edge of the sensor's view) stays open.
//! Defaults: 0.05 m per pixel (a Hokuyo's 1 % range accuracy at 5 m), gap 0.3 m, extent 5.6 m
//! each side (the Hokuyo's range); for the long-range HoC regions of 30-80 m lasers, 30 m
//! ([`LONG_RANGE_EXTENT`]: the outer ring beyond 10 m then holds parts as it holds layer 0's
//! points; 10.5 m before issue 25, which left that ring nearly empty above layer 0).

use placekit_core::{Error, Result};
use serde::{Deserialize, Serialize};

use crate::scan::Scan;

/// How a scan becomes an image.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ImageParams {
    /// Metres per pixel. By default, 0.05.
    pub resolution: f32,
    /// Half the image side in metres: points farther away in x or y are left out. By
    /// default, 5.6.
    pub extent: f32,
    /// Neighbouring returns closer than this (metres) are joined. By default, 0.3.
    pub gap: f32,
}

impl Default for ImageParams {
    fn default() -> Self {
        ImageParams {
            resolution: 0.05,
            extent: 5.6,
            gap: 0.3,
        }
    }
}

/// The extent of images for the long-range HoC (metres each side of the robot). Measured on
/// the Freiburg 079 log (docs/experiments.md): layer 1 at 83.35 % with 30 m, 79.13 % with
/// 10.5 m; the part inference's cost follows the returns, not the image, so it costs ~20 %.
pub const LONG_RANGE_EXTENT: f32 = 30.0;

impl ImageParams {
    /// The default image settings, with the long-range extent when `long_range`.
    pub fn for_range(long_range: bool) -> ImageParams {
        ImageParams {
            extent: if long_range {
                LONG_RANGE_EXTENT
            } else {
                ImageParams::default().extent
            },
            ..ImageParams::default()
        }
    }
}

/// Largest image side accepted (pixels).
pub const MAX_IMAGE_SIDE: usize = 4096;

impl ImageParams {
    /// Checks the settings.
    pub fn check(&self) -> Result<()> {
        let ok = |v: f32| v.is_finite() && v > 0.0;
        if !(ok(self.resolution) && ok(self.extent) && ok(self.gap)) {
            return Err(Error::param(
                "scan-image",
                "resolution, extent and gap must be positive numbers of metres",
            ));
        }
        if self.side() > MAX_IMAGE_SIDE {
            return Err(Error::param(
                "scan-image",
                format!(
                    "an extent of {} m at {} m per pixel is {} pixels a side; at most {MAX_IMAGE_SIDE}",
                    self.extent,
                    self.resolution,
                    self.side()
                ),
            ));
        }
        Ok(())
    }

    /// The image side in pixels (odd, so that the robot is on a pixel centre); saturates at
    /// `usize::MAX` for settings [`ImageParams::check`] refuses (a damaged model file).
    pub fn side(&self) -> usize {
        ((self.extent / self.resolution).ceil() as usize)
            .saturating_mul(2)
            .saturating_add(1)
    }
}

/// A binary scan image.
#[derive(Clone, Debug, PartialEq)]
pub struct ScanImage {
    side: usize,
    resolution: f32,
    on: Vec<u8>,
    /// The pixels that are on, in raster order of drawing (may repeat).
    drawn: Vec<u32>,
    /// The joined runs of returns, in beam order, in the robot's frame (metres).
    chains: Vec<Vec<(f32, f32)>>,
}

impl ScanImage {
    /// Draws `scan`.
    pub fn draw(scan: &Scan, params: &ImageParams) -> Result<ScanImage> {
        params.check()?;
        let side = params.side();
        let mut img = ScanImage {
            side,
            resolution: params.resolution,
            on: vec![0; side * side],
            drawn: Vec::new(),
            chains: Vec::new(),
        };
        let c = (side / 2) as f32;
        let to_px = |x: f32, y: f32| -> (i64, i64) {
            (
                (c + x / params.resolution).round() as i64,
                (c - y / params.resolution).round() as i64,
            )
        };
        let n = scan.len();
        let full = scan.geometry().is_full_circle();
        let point = |i: usize| -> Option<(f32, f32)> {
            let r = scan.ranges()[i];
            r.is_finite().then(|| {
                let a = scan.angle(i);
                (r * a.cos(), r * a.sin())
            })
        };
        let pairs = (0..n.saturating_sub(1))
            .map(|i| (i, i + 1))
            .chain((full && n > 2).then_some((n - 1, 0)));
        for i in 0..n {
            if let Some((x, y)) = point(i) {
                let (px, py) = to_px(x, y);
                img.set(px, py);
            }
        }
        let mut chain: Vec<(f32, f32)> = Vec::new();
        let mut closes = false;
        for (a, b) in pairs {
            let joined = match (point(a), point(b)) {
                (Some(p), Some(q)) => {
                    let d = ((p.0 - q.0).powi(2) + (p.1 - q.1).powi(2)).sqrt();
                    if d < params.gap {
                        img.line(to_px(p.0, p.1), to_px(q.0, q.1));
                        if chain.is_empty() {
                            chain.push(p);
                        }
                        if b != 0 {
                            chain.push(q);
                        } else {
                            closes = true;
                        }
                        true
                    } else {
                        false
                    }
                }
                _ => false,
            };
            if !joined {
                if chain.is_empty() {
                    if let Some(p) = point(a) {
                        chain.push(p);
                    }
                }
                img.chains.push(std::mem::take(&mut chain));
            }
        }
        if !chain.is_empty() {
            img.chains.push(chain);
        } else if !full && n > 0 {
            if let Some(p) = point(n - 1) {
                img.chains.push(vec![p]);
            }
        }
        img.chains.retain(|c| !c.is_empty());
        // A full circle whose last return joins the first: the last run continues into the
        // first (one closed run if every return is joined).
        if closes && img.chains.len() > 1 {
            let last = img.chains.pop().unwrap_or_default();
            let first = &mut img.chains[0];
            let mut merged = last;
            merged.extend_from_slice(first);
            *first = merged;
        } else if closes && img.chains.len() == 1 {
            // One closed loop: start it at its farthest return, not at beam 0, so that where
            // parts are sampled along it does not depend on the robot's heading; repeat the
            // start at the end to close it.
            let loop_ = &mut img.chains[0];
            let far = loop_
                .iter()
                .enumerate()
                .fold((0, f32::NEG_INFINITY), |best, (i, p)| {
                    let r = p.0 * p.0 + p.1 * p.1;
                    if r > best.1 {
                        (i, r)
                    } else {
                        best
                    }
                })
                .0;
            loop_.rotate_left(far);
            if let Some(&p) = loop_.first() {
                loop_.push(p);
            }
        }
        Ok(img)
    }

    /// The runs of joined returns (consecutive returns closer than the gap), in beam order, in
    /// the robot's frame (metres); a return joined to neither neighbour is a run of one.
    pub fn chains(&self) -> &[Vec<(f32, f32)>] {
        &self.chains
    }

    fn set(&mut self, x: i64, y: i64) {
        if x >= 0 && y >= 0 && (x as usize) < self.side && (y as usize) < self.side {
            let at = y as usize * self.side + x as usize;
            if self.on[at] == 0 {
                self.on[at] = 1;
                self.drawn.push(at as u32);
            }
        }
    }

    /// Bresenham's line from `a` to `b`, both ends included.
    fn line(&mut self, a: (i64, i64), b: (i64, i64)) {
        placekit_core::raster::line(a, b, |x, y| self.set(x, y));
    }

    /// Side in pixels.
    pub fn side(&self) -> usize {
        self.side
    }

    /// Metres per pixel.
    pub fn resolution(&self) -> f32 {
        self.resolution
    }

    /// Whether pixel `(x, y)` (column, row) is on; false outside.
    pub fn is_on(&self, x: i64, y: i64) -> bool {
        x >= 0
            && y >= 0
            && (x as usize) < self.side
            && (y as usize) < self.side
            && self.on[y as usize * self.side + x as usize] != 0
    }

    /// The on pixels, each once, as raster indices in drawing order.
    pub fn on_pixels(&self) -> &[u32] {
        &self.drawn
    }

    /// The raw pixels (0 or 1), row-major.
    pub fn pixels(&self) -> &[u8] {
        &self.on
    }

    /// The robot-frame position (metres) of pixel `(x, y)`.
    pub fn position(&self, x: usize, y: usize) -> (f32, f32) {
        let c = (self.side / 2) as f32;
        (
            (x as f32 - c) * self.resolution,
            (c - y as f32) * self.resolution,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scan::ScanGeometry;

    #[test]
    fn fuzz_crash_9cf49c86_huge_extent_is_refused_not_overflowed() {
        // From a fuzzed model file (fuzz/artifacts/model_file/crash-9cf49c86...): the side
        // computation overflowed before the check could refuse it.
        // 2^63 pixels each side wrapped to a side of 1 pixel without overflow checks.
        let wraps_to_one = 2f32.powi(63);
        for (extent, resolution) in [
            (1e30, 1e-30),
            (f32::MAX, f32::MIN_POSITIVE),
            (3e9, 1.0),
            (wraps_to_one, 1.0),
        ] {
            let p = ImageParams {
                extent,
                resolution,
                gap: 0.3,
            };
            assert!(p.check().is_err(), "{extent} / {resolution}");
        }
    }

    #[test]
    fn close_points_are_joined_and_gaps_stay_open() {
        // Three beams 1 degree apart at 2 m (3.5 cm apart: joined), then a jump to 4 m.
        let g = ScanGeometry {
            beams: 4,
            start_angle: 0.0,
            angle_step: 1f32.to_radians(),
            max_range: 10.0,
        };
        let s = Scan::new(vec![2.0, 2.0, 2.0, 4.0], g, 0.0, None).unwrap();
        let p = ImageParams {
            resolution: 0.01,
            extent: 5.0,
            gap: 0.3,
        };
        let img = ScanImage::draw(&s, &p).unwrap();
        let c = (img.side() / 2) as i64;
        // Beam 0 at (2, 0): pixel (c + 200, c).
        assert!(img.is_on(c + 200, c));
        // Between beams 0 and 1 the line is drawn: (c + 200, c - 1) or (c + 200, c - 2).
        assert!(img.is_on(c + 200, c - 2) || img.is_on(c + 200, c - 1));
        // Between 2 m and 4 m nothing is drawn (the gap is 2 m).
        assert!(!img.is_on(c + 300, c - 5));
        let (x, y) = img.position((c + 200) as usize, c as usize);
        assert!((x - 2.0).abs() < 1e-5 && y.abs() < 1e-5);
        assert!(ImageParams {
            resolution: 0.0001,
            ..p
        }
        .check()
        .is_err());
    }
}
