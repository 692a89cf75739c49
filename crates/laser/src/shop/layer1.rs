//! Layer 1 of the hierarchy: 18 oriented Gabor filters, 10 degrees apart, with non-maximum
//! suppression over position and orientation (Uršič et al. 2013, Sec. 3.2.1: "On the lowest
//! layer there are 18 Gabor filters ... two consecutive ones differ by 10 degrees"; the
//! lHoP of Fidler et al. uses 6).
//!
//! Filter `o` (orientation `theta = 10 o` degrees) is the even, zero-mean Gabor function
//! `exp(-(u^2 + (g v)^2) / (2 s^2)) cos(2 pi u / l)` with `u` across and `v` along the
//! direction `theta`, `s` = 1.5 px, `l` = 6 px, aspect `g` = 0.5, on a 9 x 9 support; each is
//! scaled so that a one-pixel line along its own direction through its centre gives 1. The
//! responses are computed only at the image's on pixels (lines are one pixel wide, so their
//! maxima lie on them). A pixel keeps its best orientation (the suppression over
//! orientation); pixels whose response is at least `threshold` (default 0.5) become parts
//! greedily in raster order, each at least `suppression` + 1/2 pixels (Euclidean; default 2:
//! a part every ~0.14 m along a wall of any direction at 0.05 m per pixel) from the parts
//! already taken (the suppression over position; raster rather than strongest-first order
//! keeps the density of parts along a wall independent of its direction). A part's first confidence is its response (clamped to 1), its second 1.
//! Orientations are undirected: a layer-1 part at `theta` is the same edge as at
//! `theta + 180`.

use serde::{Deserialize, Serialize};

use super::image::ScanImage;
use super::Part;

/// Gabor orientations of layer 1.
pub const ORIENTATIONS: usize = 18;
/// Filter support radius in pixels (9 x 9).
const RADIUS: i64 = 4;
const WIDTH: usize = (2 * RADIUS + 1) as usize;

/// Layer-1 settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self")]
pub struct Layer1Params {
    /// Gaussian sigma (pixels). By default, 1.5.
    pub sigma: f32,
    /// Wavelength (pixels). By default, 6.
    pub wavelength: f32,
    /// Aspect ratio along the edge. By default, 0.5.
    pub aspect: f32,
    /// Smallest response kept. By default, 0.5.
    pub threshold: f32,
    /// Non-maximum suppression radius (pixels). By default, 2.
    pub suppression: usize,
    /// Where edges are placed and how their orientation is measured. By default,
    /// [`Placement::Contour`]; files written before it existed read as [`Placement::Raster`].
    #[serde(default = "Placement::legacy")]
    pub placement: Placement,
}

placekit_core::postcard_layout!(Layer1Params { sigma: f32, wavelength: f32, aspect: f32, threshold: f32, suppression: usize } since { placement: Placement::Raster });

/// Where layer-1 parts are placed and how their orientations are measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Placement {
    /// Greedy non-maximum suppression of the Gabor maxima in raster order, orientation the
    /// best filter's (10-degree steps). The raster decides where along a wall parts fall, so
    /// a turn of the robot moves them by up to half their spacing and their orientations by
    /// up to 5 degrees.
    Raster,
    /// Along the scan's runs of joined returns, every `suppression + 1` pixels of arc length
    /// from the run's first return, each kept if its pixel's best Gabor response reaches the
    /// threshold; the orientation is that of a local line fit (principal axis of the run
    /// within two pixels either side). Positions and orientations then turn exactly with the
    /// robot: only the responses see the raster.
    Contour,
    /// As [`Placement::Contour`], the orientation the best filter's.
    ContourFilter,
}

impl Placement {
    fn legacy() -> Placement {
        Placement::Raster
    }
}

impl Default for Layer1Params {
    fn default() -> Self {
        Layer1Params {
            sigma: 1.5,
            wavelength: 6.0,
            aspect: 0.5,
            threshold: 0.5,
            suppression: 2,
            placement: Placement::Contour,
        }
    }
}

/// The 18 filters, ready to apply.
#[derive(Clone, Debug)]
pub struct GaborBank {
    /// `ORIENTATIONS` kernels of `WIDTH * WIDTH` values, row-major, row 0 at the top.
    kernels: Vec<[f32; WIDTH * WIDTH]>,
    params: Layer1Params,
}

thread_local! {
    /// The bank of the last layer-1 settings this thread applied: a library's scans share
    /// one, and building it (18 kernels of exponentials and cosines) cost more than a scan's
    /// layer-2 and layer-3 inference together.
    static BANK: std::cell::RefCell<Option<GaborBank>> = const { std::cell::RefCell::new(None) };
}

impl GaborBank {
    /// Runs `f` on the bank of `params`, built once per thread and settings.
    pub fn with_cached<T>(params: &Layer1Params, f: impl FnOnce(&GaborBank) -> T) -> T {
        BANK.with(|cell| {
            let bank = match cell.take() {
                Some(bank) if &bank.params == params => bank,
                _ => GaborBank::new(params),
            };
            let out = f(&bank);
            cell.replace(Some(bank));
            out
        })
    }

    /// Builds and normalises the filters.
    pub fn new(params: &Layer1Params) -> GaborBank {
        let mut kernels = Vec::with_capacity(ORIENTATIONS);
        for o in 0..ORIENTATIONS {
            let theta = (o as f32 * 10.0).to_radians();
            let (c, s) = (theta.cos(), theta.sin());
            let mut k = [0f32; WIDTH * WIDTH];
            for row in 0..WIDTH {
                for col in 0..WIDTH {
                    // Image x to the right, y up (row 0 at the top).
                    let (x, y) = (col as f32 - RADIUS as f32, RADIUS as f32 - row as f32);
                    let along = x * c + y * s;
                    let across = -x * s + y * c;
                    let g = (-(across * across + (params.aspect * along).powi(2))
                        / (2.0 * params.sigma * params.sigma))
                        .exp()
                        * (std::f32::consts::TAU * across / params.wavelength).cos();
                    k[row * WIDTH + col] = g;
                }
            }
            let mean = k.iter().sum::<f32>() / k.len() as f32;
            k.iter_mut().for_each(|v| *v -= mean);
            // The response to a one-pixel line along theta through the centre.
            let mut line = [0f32; WIDTH * WIDTH];
            let steps = 4 * WIDTH;
            for t in 0..=steps {
                let d = -(RADIUS as f32) * 1.5 + 3.0 * RADIUS as f32 * t as f32 / steps as f32;
                let (x, y) = ((d * c).round() as i64, (d * s).round() as i64);
                if x.abs() <= RADIUS && y.abs() <= RADIUS {
                    line[((RADIUS - y) as usize) * WIDTH + (x + RADIUS) as usize] = 1.0;
                }
            }
            let unit: f32 = k.iter().zip(&line).map(|(a, b)| a * b).sum();
            if unit > 0.0 {
                k.iter_mut().for_each(|v| *v /= unit);
            }
            kernels.push(k);
        }
        GaborBank {
            kernels,
            params: params.clone(),
        }
    }

    /// The responses of every filter at pixel `(x, y)`.
    pub fn responses(&self, img: &ScanImage, x: i64, y: i64) -> [f32; ORIENTATIONS] {
        let mut window = [0f32; WIDTH * WIDTH];
        let side = img.side() as i64;
        let px = img.pixels();
        for dy in -RADIUS..=RADIUS {
            let yy = y + dy;
            if yy < 0 || yy >= side {
                continue;
            }
            for dx in -RADIUS..=RADIUS {
                let xx = x + dx;
                if xx >= 0 && xx < side && px[(yy * side + xx) as usize] != 0 {
                    window[((dy + RADIUS) as usize) * WIDTH + (dx + RADIUS) as usize] = 1.0;
                }
            }
        }
        let mut out = [0f32; ORIENTATIONS];
        for (o, k) in self.kernels.iter().enumerate() {
            out[o] = k.iter().zip(&window).map(|(a, b)| a * b).sum();
        }
        out
    }

    /// The layer-1 parts of an image.
    pub fn parts(&self, img: &ScanImage) -> Vec<Part> {
        match self.params.placement {
            Placement::Raster => self.raster_parts(img),
            Placement::Contour | Placement::ContourFilter => self.contour_parts(img),
        }
    }

    /// The best orientation and response at pixel `(x, y)`.
    fn best(&self, img: &ScanImage, x: i64, y: i64) -> (usize, f32) {
        let r = self.responses(img, x, y);
        let (mut o, mut v) = (0, r[0]);
        for (k, &rk) in r.iter().enumerate().skip(1) {
            if rk > v {
                (o, v) = (k, rk);
            }
        }
        (o, v)
    }

    /// [`Placement::Contour`] and [`Placement::ContourFilter`].
    fn contour_parts(&self, img: &ScanImage) -> Vec<Part> {
        let res = img.resolution();
        let step = (self.params.suppression as f32 + 1.0) * res;
        let fit = 2.0 * res;
        let side = img.side() as i64;
        let c = (img.side() / 2) as f32;
        let mut parts = Vec::new();
        for chain in img.chains() {
            let arc = Arc::new(chain);
            let mut s = 0.0;
            while s <= arc.length + 1e-6 {
                let (x, y) = arc.at(s);
                let (px, py) = ((c + x / res).round() as i64, (c - y / res).round() as i64);
                s += step;
                if px < 0 || py < 0 || px >= side || py >= side {
                    continue;
                }
                let (o, v) = self.best(img, px, py);
                if v < self.params.threshold {
                    continue;
                }
                let theta = match self.params.placement {
                    Placement::ContourFilter => (o as f32 * 10.0).to_radians(),
                    _ => arc
                        .direction(s - step, fit)
                        .unwrap_or((o as f32 * 10.0).to_radians()),
                };
                parts.push(Part {
                    layer: 1,
                    kind: 0,
                    x,
                    y,
                    theta,
                    response: v.min(1.0),
                    precision: 1.0,
                    undirected: true,
                    seq: parts.len() as u32,
                });
            }
        }
        parts
    }

    /// [`Placement::Raster`].
    fn raster_parts(&self, img: &ScanImage) -> Vec<Part> {
        let side = img.side();
        let mut best = vec![0f32; side * side];
        let mut orient = vec![0u8; side * side];
        let mut order: Vec<u32> = img.on_pixels().to_vec();
        order.sort_unstable();
        for &at in &order {
            let (x, y) = ((at as usize % side) as i64, (at as usize / side) as i64);
            let (o, v) = self.best(img, x, y);
            best[at as usize] = v;
            orient[at as usize] = o as u8;
        }
        // Greedy non-maximum suppression in raster order: each kept pixel blocks a disc
        // around it, so a straight wall (a plateau of equal responses) still yields a part
        // every s + 1 pixels.
        let s = self.params.suppression as i64;
        let ranked: Vec<u32> = order
            .iter()
            .copied()
            .filter(|&at| best[at as usize] >= self.params.threshold)
            .collect();
        // Raster order, not strongest first: along a line the taken parts then follow each
        // other at the suppression distance, so a wall gives as many parts per metre whatever
        // its direction (strongest-first leaves gaps of up to twice the distance where the
        // responses vary, as they do along a rasterised diagonal).
        let mut taken = vec![false; side * side];
        let mut parts = Vec::new();
        for at in ranked {
            let (x, y) = ((at as usize % side) as i64, (at as usize / side) as i64);
            let mut free = true;
            // A disc of radius s + 1/2, so that parts are as dense along a diagonal wall
            // (whose pixels are sqrt 2 apart) as along an axis-aligned one.
            let r2 = (s as f32 + 0.5).powi(2);
            'window: for yy in (y - s).max(0)..=(y + s).min(side as i64 - 1) {
                for xx in (x - s).max(0)..=(x + s).min(side as i64 - 1) {
                    let d2 = ((xx - x).pow(2) + (yy - y).pow(2)) as f32;
                    if d2 < r2 && taken[yy as usize * side + xx as usize] {
                        free = false;
                        break 'window;
                    }
                }
            }
            if !free {
                continue;
            }
            taken[at as usize] = true;
            let v = best[at as usize];
            let (px, py) = img.position(x as usize, y as usize);
            parts.push(Part {
                layer: 1,
                kind: 0,
                x: px,
                y: py,
                theta: (orient[at as usize] as f32 * 10.0).to_radians(),
                response: v.min(1.0),
                precision: 1.0,
                undirected: true,
                seq: 0,
            });
        }
        // Raster order, so that the output does not depend on ties in the ranking.
        parts.sort_by(|a, b| b.y.total_cmp(&a.y).then(a.x.total_cmp(&b.x)));
        for (k, p) in parts.iter_mut().enumerate() {
            p.seq = k as u32;
        }
        parts
    }
}

/// A run of joined returns as a polyline parametrised by arc length.
struct Arc<'a> {
    points: &'a [(f32, f32)],
    /// Arc length at each point.
    at: Vec<f32>,
    length: f32,
}

impl<'a> Arc<'a> {
    fn new(points: &'a [(f32, f32)]) -> Arc<'a> {
        let mut at = Vec::with_capacity(points.len());
        let mut l = 0.0;
        for (i, p) in points.iter().enumerate() {
            if i > 0 {
                let q = points[i - 1];
                l += ((p.0 - q.0).powi(2) + (p.1 - q.1).powi(2)).sqrt();
            }
            at.push(l);
        }
        Arc {
            points,
            at,
            length: l,
        }
    }

    /// The point at arc length `s` (clamped to the ends).
    fn at(&self, s: f32) -> (f32, f32) {
        let n = self.points.len();
        if n == 1 || s <= 0.0 {
            return self.points[0];
        }
        if s >= self.length {
            return self.points[n - 1];
        }
        let i = self.at.partition_point(|&a| a <= s).clamp(1, n - 1);
        let (a, b) = (self.points[i - 1], self.points[i]);
        let span = self.at[i] - self.at[i - 1];
        let t = if span > 0.0 {
            (s - self.at[i - 1]) / span
        } else {
            0.0
        };
        (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1))
    }

    /// The undirected direction, in [0, pi), of the principal axis of the polyline between arc
    /// lengths `s - r` and `s + r` (sampled every `r / 8`); none for a single point.
    fn direction(&self, s: f32, r: f32) -> Option<f32> {
        if self.length <= 0.0 {
            return None;
        }
        let (lo, hi) = ((s - r).max(0.0), (s + r).min(self.length));
        let samples = 17;
        let pts: Vec<(f64, f64)> = (0..samples)
            .map(|k| {
                let p = self.at(lo + (hi - lo) * k as f32 / (samples - 1) as f32);
                (p.0 as f64, p.1 as f64)
            })
            .collect();
        let n = pts.len() as f64;
        let (mx, my) = pts
            .iter()
            .fold((0.0, 0.0), |(a, b), p| (a + p.0 / n, b + p.1 / n));
        let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
        for p in &pts {
            let (dx, dy) = (p.0 - mx, p.1 - my);
            sxx += dx * dx;
            syy += dy * dy;
            sxy += dx * dy;
        }
        if sxx + syy <= 0.0 {
            return None;
        }
        let a = 0.5 * (2.0 * sxy).atan2(sxx - syy);
        Some((a.rem_euclid(std::f64::consts::PI) as f32).min(std::f32::consts::PI - 1e-6))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scan::{Scan, ScanGeometry};
    use crate::shop::image::ImageParams;

    #[test]
    fn a_wall_gives_parts_along_it_with_its_orientation() {
        // A full-circle scan of a 4 m x 4 m square room: walls at 0 and 90 degrees.
        let beams = 720;
        let step = std::f64::consts::TAU / beams as f64;
        let ranges: Vec<f32> = (0..beams)
            .map(|i| {
                let a = i as f64 * step;
                let (c, s) = (a.cos().abs(), a.sin().abs());
                (2.0 / c.max(s)) as f32
            })
            .collect();
        let g = ScanGeometry {
            beams,
            start_angle: 0.0,
            angle_step: step as f32,
            max_range: 10.0,
        };
        let scan = Scan::new(ranges, g, 0.0, None).unwrap();
        let img = ScanImage::draw(&scan, &ImageParams::default()).unwrap();
        let parts = GaborBank::new(&Layer1Params::default()).parts(&img);
        assert!(parts.len() > 40, "{} parts", parts.len());
        // The thread's cached bank gives the same parts, and follows a change of settings.
        let other = Layer1Params {
            sigma: Layer1Params::default().sigma * 1.5,
            ..Layer1Params::default()
        };
        let fresh_other = GaborBank::new(&other).parts(&img);
        assert_ne!(fresh_other, parts);
        for p in [
            &Layer1Params::default(),
            &other,
            &other,
            &Layer1Params::default(),
        ] {
            let want = if p == &other { &fresh_other } else { &parts };
            assert_eq!(&GaborBank::with_cached(p, |b| b.parts(&img)), want);
        }
        // The wall at x = 2 runs vertically: its parts are at 90 degrees.
        let east: Vec<&Part> = parts
            .iter()
            .filter(|p| p.x > 1.9 && p.y.abs() < 1.5)
            .collect();
        assert!(!east.is_empty());
        for p in east {
            assert!(
                (p.theta.to_degrees() - 90.0).abs() < 1.0,
                "{}",
                p.theta.to_degrees()
            );
            assert!(p.response > 0.5);
        }
        let north: Vec<&Part> = parts
            .iter()
            .filter(|p| p.y > 1.9 && p.x.abs() < 1.5)
            .collect();
        // Undirected: 0 and 180 degrees are the same edge.
        assert!(north.iter().all(|p| {
            let d = p.theta.to_degrees().rem_euclid(180.0);
            d.min(180.0 - d) < 1.0
        }));
    }
}
