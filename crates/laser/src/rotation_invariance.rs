//! Rotation-invariance diagnostics of the part hierarchy (Uršič et al. 2013, Sec. 3.2.2: "the
//! learned rotationally invariant parts"): what a turn of the robot does to the parts found
//! in a scan and to its Histogram of Compositions.
//!
//! A scan turned by `delta` ([`Scan::with_start_angle`]) is the same scene seen under another
//! heading: every return is where it was, rotated about the robot. Parts that are rotation
//! invariant are then the same parts, rotated by `delta`, and the HoC (which rotates the parts
//! into their principal axes first) is the same vector. Only the raster of the scan image
//! differs. Three measures, per layer:
//!
//! - [`part_stability`]: the share of a scan's parts found again in the turned scan with the
//!   same type, within the layer's position tolerance (after turning back) and orientation
//!   tolerance (modulo the part's own period: 180 degrees for undirected ones);
//! - [`heading_cosines`]: the cosine similarity between the HoC of a scan and the HoCs of the
//!   same scan under `headings` evenly spaced headings;
//! - parts per scan, the length of [`PartLibrary::infer`]'s answer.

use placekit_core::Result;

use crate::hoc::{describe, HocParams};
use crate::scan::Scan;
use crate::shop::{angle_error, Part, PartLibrary};

/// Parts of one layer found in a scan and in the same scan turned.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stability {
    /// Parts in the original scan.
    pub parts: usize,
    /// Of those, how many have a counterpart of the same type in the turned scan.
    pub stable: usize,
}

impl Stability {
    /// `stable / parts` (1 when there are no parts).
    pub fn fraction(&self) -> f64 {
        if self.parts == 0 {
            1.0
        } else {
            self.stable as f64 / self.parts as f64
        }
    }
}

impl std::ops::Add for Stability {
    type Output = Stability;

    /// The sum of two counts.
    fn add(self, other: Stability) -> Stability {
        Stability {
            parts: self.parts + other.parts,
            stable: self.stable + other.stable,
        }
    }
}

/// The position and orientation tolerances parts of `layer` are compared with: the layer's
/// own matching tolerances (layer 1: half a layer-2 position tolerance and 10 degrees, the
/// filters' spacing).
fn tolerances(library: &PartLibrary, layer: usize) -> (f32, f32) {
    match layer {
        0 | 1 => {
            let p = library
                .layers
                .first()
                .map_or(0.075, |l| l.params.position_tolerance);
            (p, 10f32.to_radians())
        }
        k => {
            let p = &library.layers[k - 2].params;
            (p.position_tolerance, p.angle_tolerance_deg.to_radians())
        }
    }
}

/// Whether `q` (of the turned scan, already turned back) matches `p`.
fn matches(p: &Part, q: &Part, library: &PartLibrary, tol: (f32, f32)) -> bool {
    p.kind == q.kind
        && (p.x - q.x).powi(2) + (p.y - q.y).powi(2) <= tol.0 * tol.0
        && angle_error(p.theta, q.theta, library.orientation_period(p)) <= tol.1
}

/// The parts of `layer` in `scan` that are found again in `scan` turned by `delta` radians.
pub fn part_stability(
    library: &PartLibrary,
    scan: &Scan,
    layer: usize,
    delta: f32,
) -> Result<Stability> {
    let a = library.infer(scan, layer)?;
    let turned = scan.with_start_angle(scan.geometry().start_angle + delta)?;
    let (c, s) = (delta.cos(), delta.sin());
    // A return at angle phi in the original is at phi + delta in the turned scan: turn the
    // turned scan's parts back by -delta.
    let b: Vec<Part> = library
        .infer(&turned, layer)?
        .into_iter()
        .map(|q| Part {
            x: c * q.x + s * q.y,
            y: -s * q.x + c * q.y,
            theta: q.theta - delta,
            ..q
        })
        .collect();
    let tol = tolerances(library, layer);
    let stable = a
        .iter()
        .filter(|p| b.iter().any(|q| matches(p, q, library, tol)))
        .count();
    Ok(Stability {
        parts: a.len(),
        stable,
    })
}

/// The cosine similarity between two vectors (1 for two zero vectors).
pub fn cosine(a: &[f32], b: &[f32]) -> f64 {
    let dot: f64 = a.iter().zip(b).map(|(x, y)| *x as f64 * *y as f64).sum();
    let n = |v: &[f32]| v.iter().map(|x| (*x as f64).powi(2)).sum::<f64>().sqrt();
    let (na, nb) = (n(a), n(b));
    if na == 0.0 && nb == 0.0 {
        1.0
    } else {
        dot / (na * nb).max(1e-300)
    }
}

/// The cosine similarity between the HoC of `scan` and the HoC of `scan` turned by each of
/// `headings` headings `k * 360 / headings` degrees, k = 1 .. headings - 1.
pub fn heading_cosines(
    library: &PartLibrary,
    params: &HocParams,
    scan: &Scan,
    headings: usize,
) -> Result<Vec<f64>> {
    let h0 = describe(library, params, scan)?;
    (1..headings)
        .map(|k| {
            let delta = std::f32::consts::TAU * k as f32 / headings as f32;
            let turned = scan.with_start_angle(scan.geometry().start_angle + delta)?;
            Ok(cosine(&h0, &describe(library, params, &turned)?))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hoc::RegionBorders;
    use crate::shop::tests::rectangle_scan;
    use crate::shop::LibraryParams;

    /// A 5 m x 3 m room seen from off its centre, under heading `heading`.
    fn room(heading: f32) -> Scan {
        rectangle_scan(5.0, 3.0, 1.7, 1.1, heading)
    }

    fn library() -> PartLibrary {
        let scans: Vec<Scan> = (0..16)
            .map(|k| {
                rectangle_scan(
                    5.0 - 0.1 * k as f32,
                    3.0 + 0.05 * k as f32,
                    1.2 + 0.1 * k as f32,
                    1.0,
                    0.39 * k as f32,
                )
            })
            .collect();
        PartLibrary::learn(
            &scans.iter().collect::<Vec<_>>(),
            &LibraryParams::up_to(3, 40),
        )
        .unwrap()
    }

    /// The minimum and the mean of `v`.
    fn min_mean(v: &[f64]) -> (f64, f64) {
        let min = v.iter().copied().fold(f64::INFINITY, f64::min);
        (min, v.iter().sum::<f64>() / v.len() as f64)
    }

    /// The issue-25 diagnostics of a 5 m x 3 m room, printed with --nocapture (the table of
    /// docs/experiments.md): per layer, the HoC cosine between the room under heading 0 and
    /// the same ranges turned by k x 10 degrees (pure rotation), and the room re-raycast under
    /// headings k x 10 + 0.3 degrees (other beams hit other points: what a turning robot
    /// sees); parts per scan; the share of parts found again under a 1-degree turn.
    #[test]
    fn parts_and_hoc_are_rotation_invariant() {
        let lib = library();
        for (layer, borders) in
            (0..=3).flat_map(|l| [(l, RegionBorders::Hard), (l, RegionBorders::Soft)])
        {
            let p = HocParams {
                layer,
                borders,
                ..HocParams::default()
            };
            let (rot_min, rot_mean) = min_mean(&heading_cosines(&lib, &p, &room(0.0), 36).unwrap());
            let h0 = describe(&lib, &p, &room(0.0)).unwrap();
            let raycast: Vec<f64> = (1..36)
                .map(|k| {
                    let h = (10.0 * k as f32 + 0.3).to_radians();
                    cosine(&h0, &describe(&lib, &p, &room(h)).unwrap())
                })
                .collect();
            let (ray_min, ray_mean) = min_mean(&raycast);
            let stability = (0..12).fold(
                Stability {
                    parts: 0,
                    stable: 0,
                },
                |st, k| {
                    let s = part_stability(
                        &lib,
                        &room(0.5 * k as f32),
                        layer.max(1),
                        1f32.to_radians(),
                    );
                    st + s.unwrap()
                },
            );
            eprintln!(
                "layer {layer} ({borders} borders): HoC cosine, turned min {rot_min:.3} mean {rot_mean:.3}, re-raycast \
                 min {ray_min:.3} mean {ray_mean:.3}; layer-{} parts per scan {:.1}, stable under \
                 1 degree {:.3}",
                layer.max(1),
                stability.parts as f64 / 12.0,
                stability.fraction()
            );
            // Measured 2026-12-22 (before the issue-25 fixes: turned min 0.24 / 0.80 / 0.60 on
            // layers 1-3, stability 0.82 / 0.64 / 0.73): turned min 1.00 / 0.99 / 0.98 / 0.97,
            // re-raycast min 1.00 / 0.99 / 0.99 / 0.96, stability 0.99 / 0.98 / 0.96.
            assert!(
                rot_min >= 0.96 && ray_min >= 0.95,
                "layer {layer}: {rot_min} {ray_min}"
            );
            assert!(
                rot_mean >= 0.98 && ray_mean >= 0.98,
                "layer {layer}: {rot_mean} {ray_mean}"
            );
            assert!(stability.fraction() >= 0.95, "layer {layer}: {stability:?}");
            assert!(stability.parts >= 12 * 50, "layer {layer}: {stability:?}");
        }
    }
}
