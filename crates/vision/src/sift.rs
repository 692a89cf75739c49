//! SIFT descriptors over whole sub-windows: the VPC paper's comparison descriptor (Wu,
//! Christensen & Rehg, IROS 2009, Sec. V-C and Table IV), one SIFT per cell of the same grid
//! as spatial CENTRIST, in place of the census histogram.
//!
//! The descriptor is Lowe's (IJCV 2004, Sec. 6.1), with the window as the keypoint region and
//! no rotation to a dominant orientation (the camera is upright):
//!
//! - gradients by central differences, magnitude `m = sqrt(dx² + dy²)` and orientation
//!   `θ = atan2(dy, dx)` in [0, 2π) (image y pointing down);
//! - a 4 x 4 grid of spatial cells over the window and 8 orientation bins: 128 values;
//! - each pixel's magnitude weighted by a Gaussian centred on the window with σ equal to half
//!   the window's width (height) along x (y), then spread over the 2 x 2 x 2 nearest cells and
//!   bins by trilinear interpolation (orientation circular);
//! - normalised to unit length, every value clipped at 0.2, normalised again.
//!
//! Window edges follow CENTRIST's (at `i * W / grid`), so the two descriptors see the same
//! sub-windows. The "global" vector is the SIFT of the whole image.

use placekit_core::{Error, GrayImage, Result};
use serde::{Deserialize, Serialize};

use crate::centrist::SpatialCentrist;

/// Spatial cells per side of one SIFT descriptor (Lowe: 4).
pub const SIFT_CELLS: usize = 4;
/// Orientation bins (Lowe: 8).
pub const SIFT_ORIENTATIONS: usize = 8;
/// Values per descriptor.
pub const SIFT_LEN: usize = SIFT_CELLS * SIFT_CELLS * SIFT_ORIENTATIONS;
/// Lowe's clipping threshold.
const CLIP: f32 = 0.2;

/// SIFT-per-sub-window settings.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct SiftParams {
    /// Sub-windows per side. By default, 4 (as spatial CENTRIST in the VPC paper).
    pub grid: usize,
}

impl Default for SiftParams {
    fn default() -> Self {
        SiftParams { grid: 4 }
    }
}

impl SiftParams {
    /// Checks the settings.
    pub fn check(&self) -> Result<()> {
        crate::centrist::check_grid(self.grid)
    }

    /// Number of sub-windows.
    pub fn windows(&self) -> usize {
        self.grid * self.grid
    }
}

/// Gradient magnitude and orientation of every pixel (zero on the one-pixel border).
fn gradients(img: &GrayImage) -> (Vec<f32>, Vec<f32>) {
    let (w, h) = (img.width(), img.height());
    let mut mag = vec![0f32; w * h];
    let mut ori = vec![0f32; w * h];
    for y in 1..h.saturating_sub(1) {
        let (up, row, down) = (img.row(y - 1), img.row(y), img.row(y + 1));
        for x in 1..w - 1 {
            let dx = row[x + 1] as f32 - row[x - 1] as f32;
            let dy = down[x] as f32 - up[x] as f32;
            mag[y * w + x] = (dx * dx + dy * dy).sqrt();
            let t = dy.atan2(dx);
            ori[y * w + x] = if t < 0.0 {
                t + std::f32::consts::TAU
            } else {
                t
            };
        }
    }
    (mag, ori)
}

/// The SIFT descriptor of the window [x0, x1) x [y0, y1).
fn window_sift(
    (mag, ori): (&[f32], &[f32]),
    w: usize,
    (x0, x1): (usize, usize),
    (y0, y1): (usize, usize),
) -> Vec<f32> {
    let mut hist = vec![0f32; SIFT_LEN];
    let (ww, wh) = ((x1 - x0) as f32, (y1 - y0) as f32);
    let (cx, cy) = (x0 as f32 + ww / 2.0, y0 as f32 + wh / 2.0);
    let (sx, sy) = (ww / 2.0, wh / 2.0);
    let cells = SIFT_CELLS as f32;
    let per_bin = std::f32::consts::TAU / SIFT_ORIENTATIONS as f32;
    for y in y0..y1 {
        let py = y as f32 + 0.5;
        // Cell coordinate of the pixel centre: cell centres at 0, 1, 2, 3.
        let v = (py - y0 as f32) / wh * cells - 0.5;
        let gy = ((py - cy) / sy).powi(2);
        for x in x0..x1 {
            let m = mag[y * w + x];
            if m == 0.0 {
                continue;
            }
            let px = x as f32 + 0.5;
            let u = (px - x0 as f32) / ww * cells - 0.5;
            let weight = m * (-0.5 * (((px - cx) / sx).powi(2) + gy)).exp();
            let o = ori[y * w + x] / per_bin;
            let (u0, v0, o0) = (u.floor(), v.floor(), o.floor());
            let (du, dv, dq) = (u - u0, v - v0, o - o0);
            for (iy, wy) in [(v0 as i64, 1.0 - dv), (v0 as i64 + 1, dv)] {
                if !(0..SIFT_CELLS as i64).contains(&iy) {
                    continue;
                }
                for (ix, wx) in [(u0 as i64, 1.0 - du), (u0 as i64 + 1, du)] {
                    if !(0..SIFT_CELLS as i64).contains(&ix) {
                        continue;
                    }
                    for (io, wo) in [(o0 as i64, 1.0 - dq), (o0 as i64 + 1, dq)] {
                        let io = io.rem_euclid(SIFT_ORIENTATIONS as i64) as usize;
                        let cell = (iy as usize * SIFT_CELLS + ix as usize) * SIFT_ORIENTATIONS;
                        hist[cell + io] += weight * wy * wx * wo;
                    }
                }
            }
        }
    }
    normalise_clip(&mut hist);
    hist
}

/// Unit length, clip at 0.2, unit length again (a flat window stays zero).
fn normalise_clip(v: &mut [f32]) {
    let unit = |v: &mut [f32]| {
        let n = v.iter().map(|&x| (x as f64).powi(2)).sum::<f64>().sqrt();
        if n > 0.0 {
            v.iter_mut().for_each(|x| *x = (*x as f64 / n) as f32);
        }
    };
    unit(v);
    v.iter_mut().for_each(|x| *x = x.min(CLIP));
    unit(v);
}

/// SIFT of every sub-window and of the whole image.
pub fn describe(params: &SiftParams, img: &GrayImage) -> Result<SpatialCentrist> {
    params.check()?;
    let (w, h) = (img.width(), img.height());
    if w < 3 * params.grid || h < 3 * params.grid {
        return Err(Error::InvalidData(format!(
            "a {w}x{h} image is too small for {g}x{g} SIFT windows",
            g = params.grid
        )));
    }
    let (mag, ori) = gradients(img);
    let g = params.grid;
    let mut values = Vec::with_capacity(params.windows() * SIFT_LEN);
    for r in 0..g {
        for c in 0..g {
            values.extend(window_sift(
                (&mag, &ori),
                w,
                (c * w / g, (c + 1) * w / g),
                (r * h / g, (r + 1) * h / g),
            ));
        }
    }
    let global = window_sift((&mag, &ori), w, (0, w), (0, h));
    SpatialCentrist::from_parts(g, SIFT_LEN, values, global)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn norm(v: &[f32]) -> f32 {
        v.iter().map(|x| x * x).sum::<f32>().sqrt()
    }

    #[test]
    fn a_vertical_edge_votes_for_the_horizontal_gradient() {
        // Dark left half, bright right half: gradients point along +x (θ = 0).
        let img = GrayImage::from_fn(64, 64, |x, _| if x < 32 { 20 } else { 220 }).unwrap();
        let d = describe(&SiftParams { grid: 1 }, &img).unwrap();
        let v = d.window(0);
        assert_eq!(v.len(), 128);
        assert!((norm(v) - 1.0).abs() < 1e-5);
        // Clipped at 0.2 then renormalised: a few strong bins end equal, none dominates.
        assert!(v.iter().all(|&x| x >= 0.0));
        let strong: Vec<f32> = v.iter().copied().filter(|&x| x > 0.1).collect();
        let (lo, hi) = strong
            .iter()
            .fold((1f32, 0f32), |(l, h), &x| (l.min(x), h.max(x)));
        assert!(strong.len() >= 4 && hi - lo < 1e-5, "{strong:?}");
        let by_orientation: Vec<f32> = (0..8)
            .map(|o| (0..16).map(|c| v[c * 8 + o]).sum())
            .collect();
        let best = (0..8)
            .max_by(|&a, &b| by_orientation[a].total_cmp(&by_orientation[b]))
            .unwrap();
        assert_eq!(best, 0, "{by_orientation:?}");
        // The edge lies between the middle cell columns 1 and 2; the outer columns see none.
        let column: Vec<f32> = (0..4)
            .map(|cx| (0..4).map(|cy| v[(cy * 4 + cx) * 8]).sum())
            .collect();
        assert!(
            column[1] > 0.1 && column[2] > 0.1 && column[0] < 0.05,
            "{column:?}"
        );
        // Mirroring the image turns the gradient around (θ = π, bin 4).
        let mirror = GrayImage::from_fn(64, 64, |x, _| if x < 32 { 220 } else { 20 }).unwrap();
        let m = describe(&SiftParams { grid: 1 }, &mirror).unwrap();
        let o4: f32 = (0..16).map(|c| m.window(0)[c * 8 + 4]).sum();
        assert!(o4 > 0.3);
    }

    #[test]
    fn grid_windows_flat_images_and_bad_sizes() {
        let img = GrayImage::test_pattern(80, 60, 4).unwrap();
        let d = describe(&SiftParams::default(), &img).unwrap();
        assert_eq!((d.windows(), d.bins()), (16, 128));
        for w in 0..16 {
            assert!((norm(d.window(w)) - 1.0).abs() < 1e-4);
        }
        let flat = GrayImage::from_fn(40, 40, |_, _| 7).unwrap();
        let f = describe(&SiftParams::default(), &flat).unwrap();
        assert!(f.as_slice().iter().all(|&x| x == 0.0));
        let tiny = GrayImage::from_fn(8, 8, |_, _| 7).unwrap();
        assert!(describe(&SiftParams::default(), &tiny).is_err());
    }
}
