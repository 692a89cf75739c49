//! The Histogram of Compositions (Uršič et al. 2013, Sec. 4.1): the parts of one layer of the
//! hierarchy found in a scan, turned into a reference orientation, counted in regions around
//! the robot.
//!
//! 1. The parts of the chosen layer are inferred ([`PartLibrary::infer`]); on "layer 0", the
//!    paper's baseline without the hierarchy, the scan's points themselves.
//! 2. Their positions are rotated about the robot into a reference orientation by principal
//!    component analysis: the first principal axis of the positions becomes the x axis,
//!    pointing from the robot towards their centroid (the sign PCA leaves open: a rotation by
//!    180 degrees, never a reflection; when the centroid is within 5 cm of the robot along
//!    the axis, towards the side of positive third moment). By default the axes are the scan
//!    points' (as layer 0's), not the layer's parts' ([`Alignment`]).
//! 3. Regions (Fig. 5): circles of radius 0.8, 1.5 and 2.5 m around the robot and lines from
//!    it at 20, 90, 160, 200, 270 and 340 degrees make 6 sectors x 4 rings = 24 regions (the
//!    last ring is everything beyond 2.5 m); the long-range variant for 30-80 m lasers adds
//!    circles at 6 and 10 m: 6 x 6 = 36 regions (Sec. 6.2.1).
//! 4. One histogram per region over the layer's part types; a bin sums the confidences of the
//!    parts of its type in its region (response times precision). Layer 0 counts points (one
//!    bin); layer 1's types are the 18 edge orientations relative to the reference axis, each
//!    edge shared linearly between the two nearest (placekit's choice: the reference axis is
//!    continuous, the filters 10 degrees apart). The histograms are concatenated, region by
//!    region (ring-major, sectors in angle order).
//!
//! [`PartTypes::Pooled`] (placekit's ablation, not the paper's) counts the layer's parts in one
//! bin per region whatever their type: the density of the layer's structure. On the Freiburg
//! 079 log it is what the learned layers' types add to that density that a linear SVM
//! over-fits (docs/experiments.md, "The part hierarchy, diagnosed").

use placekit_core::{Error, Result};
use serde::{Deserialize, Serialize};

use crate::scan::Scan;
use crate::shop::layer1::ORIENTATIONS;
use crate::shop::{Part, PartLibrary};

/// Sector boundaries in degrees, counter-clockwise from the reference axis (Fig. 5).
pub const SECTOR_LINES_DEG: [f32; 6] = [20.0, 90.0, 160.0, 200.0, 270.0, 340.0];
/// Ring radii of the 24-region HoC (metres).
pub const RINGS: [f32; 3] = [0.8, 1.5, 2.5];
/// Ring radii of the long-range, 36-region HoC (metres).
pub const LONG_RANGE_RINGS: [f32; 5] = [0.8, 1.5, 2.5, 6.0, 10.0];

/// HoC settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self")]
pub struct HocParams {
    /// The layer whose parts are counted: 0 (scan points), 1 (edges), 2, 3, ... By default, 3.
    pub layer: usize,
    /// The 36-region variant with circles at 6 and 10 m. By default, off.
    pub long_range: bool,
    /// Whose principal axes give the reference orientation. By default, the scan's points
    /// (files written before the choice existed read as the parts').
    #[serde(default = "Alignment::legacy")]
    pub align: Alignment,
    /// Layers 2 and up: orientation bins per part type (the part's direction relative to
    /// the reference axis, over 180 degrees for symmetric parts, 360 for the others, each
    /// part shared linearly between the two nearest bins). 1: the paper's histogram of
    /// types alone. Placekit's addition: layer 1's types are orientations, so without it
    /// the higher layers know less of a wall's direction than layer 1 does.
    #[serde(default = "one")]
    pub orientations: usize,
    /// Whether a region keeps a bin per part type (the paper) or pools the types.
    #[serde(default)]
    pub types: PartTypes,
    /// Whether a part near a region's border counts in its region only (the paper) or is
    /// shared with the region across the border. Left out of model files when hard, so
    /// that their bytes stay those of files written before the choice existed.
    #[serde(default, skip_serializing_if = "RegionBorders::is_hard")]
    pub borders: RegionBorders,
}

/// How a part near the border between two regions is counted (step 3).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RegionBorders {
    /// In the region it falls in (the paper's Fig. 5).
    #[default]
    Hard,
    /// Shared linearly with the neighbouring region within [`SOFT_BORDER_DEG`] of a sector
    /// line and [`SOFT_BORDER_RADIAL`] (relative) of a circle, half and half on the border
    /// itself: a part that a degree of heading or a centimetre of position moves across a
    /// border moves only a little of its weight (placekit's ablation).
    Soft,
}

impl RegionBorders {
    /// The paper's borders (what files written before the choice existed hold).
    pub fn is_hard(&self) -> bool {
        *self == RegionBorders::Hard
    }
}

placekit_core::keyword_enum!(RegionBorders { Hard => "hard", Soft => "soft" });

/// Half-width of a soft sector border, in degrees (the smallest sector spans 40).
pub const SOFT_BORDER_DEG: f32 = 10.0;
/// Half-width of a soft circle border, relative to the circle's radius.
pub const SOFT_BORDER_RADIAL: f32 = 0.1;

fn one() -> usize {
    1
}

placekit_core::postcard_layout!(HocParams { layer: usize, long_range: bool } since { align: Alignment::Parts, orientations: 1, types: PartTypes::Separate, borders: RegionBorders::Hard });

/// Whether the parts of a region are counted per type (step 4).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PartTypes {
    /// One bin per part type of the layer (the paper; on layer 1, per edge orientation).
    #[default]
    Separate,
    /// One bin for every type (per orientation bin with [`HocParams::orientations`] on
    /// layers 2 and up): a region's bin is the sum of what its separate bins would hold.
    Pooled,
}

placekit_core::keyword_enum!(PartTypes { Separate => "separate", Pooled => "pooled" });

/// Whose principal axes turn a scan's parts into the reference orientation (step 2).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Alignment {
    /// The positions of the layer's parts, as the paper words it ("the positions of parts
    /// ... are rotated into a reference position, with the use of PCA"). A few hundred
    /// sampled positions: under a turn of the robot the axis of a near-square room wanders
    /// (layer-1 HoC cosine 0.93 over 36 re-raycast headings).
    Parts,
    /// The scan's points (every return, as layer 0): one frame for every layer, as steady
    /// as layer 0's (layer-1 cosine 0.99 over the same headings).
    #[default]
    Points,
}

impl Alignment {
    /// The alignment of files written before the choice existed.
    pub fn legacy() -> Self {
        Alignment::Parts
    }
}

placekit_core::keyword_enum!(Alignment { Parts => "parts", Points => "points" });

impl Default for HocParams {
    fn default() -> Self {
        HocParams {
            layer: 3,
            long_range: false,
            align: Alignment::Points,
            orientations: 1,
            types: PartTypes::Separate,
            borders: RegionBorders::Hard,
        }
    }
}

impl HocParams {
    /// The ring radii.
    pub fn rings(&self) -> &'static [f32] {
        if self.long_range {
            &LONG_RANGE_RINGS
        } else {
            &RINGS
        }
    }

    /// Number of regions (24 or 36).
    pub fn regions(&self) -> usize {
        SECTOR_LINES_DEG.len() * (self.rings().len() + 1)
    }

    /// Bins per region with `library`.
    pub fn bins(&self, library: &PartLibrary) -> usize {
        let types = match self.types {
            PartTypes::Separate => library.layer_size(self.layer),
            PartTypes::Pooled => 1,
        };
        types
            * if self.layer >= 2 {
                self.orientations
            } else {
                1
            }
    }

    /// The descriptor's length with `library`.
    pub fn len(&self, library: &PartLibrary) -> usize {
        self.regions() * self.bins(library)
    }

    /// Checks the settings against `library`.
    pub fn check(&self, library: &PartLibrary) -> Result<()> {
        if self.orientations == 0 || self.orientations > 36 {
            return Err(Error::param(
                "hoc-orientations",
                format!("{}: 1 to 36 bins", self.orientations),
            ));
        }
        if self.layer > library.top() {
            return Err(Error::param(
                "hoc-layer",
                format!(
                    "layer {}: the part library has layers 0 to {}",
                    self.layer,
                    library.top()
                ),
            ));
        }
        Ok(())
    }
}

/// The region of a point in the reference frame.
pub fn region(x: f32, y: f32, rings: &[f32]) -> usize {
    let (r, deg) = polar(x, y);
    ring_of(r, rings) * SECTOR_LINES_DEG.len() + sector_of(deg)
}

/// A point's distance from the robot and its direction in degrees, 0..360.
fn polar(x: f32, y: f32) -> (f32, f32) {
    (
        (x * x + y * y).sqrt(),
        y.atan2(x).to_degrees().rem_euclid(360.0),
    )
}

/// The ring at distance `r`: how many circles lie at or inside it.
fn ring_of(r: f32, rings: &[f32]) -> usize {
    rings.iter().take_while(|&&b| r >= b).count()
}

/// The sector at `deg`: sector k spans [line k-1, line k); sector 0 wraps around 0 degrees,
/// [340, 20).
fn sector_of(deg: f32) -> usize {
    SECTOR_LINES_DEG.iter().take_while(|&&l| deg >= l).count() % SECTOR_LINES_DEG.len()
}

/// The reference angle of points (radians): the first principal axis, pointing from the robot
/// (the origin) towards the points' centroid. 0 for fewer than two points.
pub fn reference_angle(points: &[(f32, f32)]) -> f32 {
    let n = points.len() as f64;
    if points.len() < 2 {
        return 0.0;
    }
    let (mx, my) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), p| (a + p.0 as f64, b + p.1 as f64));
    let (mx, my) = (mx / n, my / n);
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    for p in points {
        let (dx, dy) = (p.0 as f64 - mx, p.1 as f64 - my);
        sxx += dx * dx;
        syy += dy * dy;
        sxy += dx * dy;
    }
    let angle = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    let (c, s) = (angle.cos(), angle.sin());
    // The axis points from the robot towards the centroid of the points when they lie
    // clearly to one side of it (more than 5 cm along the axis), else to the side of positive
    // third moment about the centroid.
    let along = mx * c + my * s;
    let forward = if along.abs() > 0.05 {
        along > 0.0
    } else {
        points
            .iter()
            .map(|p| ((p.0 as f64 - mx) * c + (p.1 as f64 - my) * s).powi(3))
            .sum::<f64>()
            >= 0.0
    };
    (if forward {
        angle
    } else {
        angle + std::f64::consts::PI
    }) as f32
}

/// Counts of the parts (or points, each with weight 1 and type 0) per region and type.
fn histogram(
    items: &[(f32, f32, usize, f32)],
    angle: f32,
    rings: &[f32],
    bins: usize,
    borders: RegionBorders,
) -> Vec<f32> {
    let regions = SECTOR_LINES_DEG.len() * (rings.len() + 1);
    let mut h = vec![0f32; regions * bins];
    let (c, s) = (angle.cos(), angle.sin());
    for &(x, y, kind, w) in items {
        // Rotate by -angle: the reference axis becomes x.
        let (rx, ry) = (c * x + s * y, -s * x + c * y);
        match borders {
            RegionBorders::Hard => h[region(rx, ry, rings) * bins + kind] += w,
            RegionBorders::Soft => {
                for (r, share) in soft_regions(rx, ry, rings) {
                    h[r * bins + kind] += w * share;
                }
            }
        }
    }
    h
}

/// The share of a point in each region with soft borders: (sector, share) x (ring, share),
/// at most four regions, shares summing to 1.
pub fn soft_regions(x: f32, y: f32, rings: &[f32]) -> Vec<(usize, f32)> {
    let n = SECTOR_LINES_DEG.len();
    let (r, deg) = polar(x, y);
    let (ring, sector) = (ring_of(r, rings), sector_of(deg));
    // The nearest sector line: line k separates sector k (before it) from sector k + 1.
    let (line, d) = SECTOR_LINES_DEG
        .iter()
        .enumerate()
        .map(|(k, &l)| {
            let d = (deg - l + 180.0).rem_euclid(360.0) - 180.0;
            (k, d)
        })
        .min_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
        .unwrap_or((0, f32::INFINITY));
    let mut sectors = vec![(sector, 1.0f32)];
    if d.abs() < SOFT_BORDER_DEG {
        let other = if d >= 0.0 { line % n } else { (line + 1) % n };
        let share = 0.5 * (1.0 - d.abs() / SOFT_BORDER_DEG);
        sectors = vec![(sector, 1.0 - share), (other, share)];
    }
    // The nearest circle.
    let mut ring_shares = vec![(ring, 1.0f32)];
    if let Some((j, rel)) = rings
        .iter()
        .enumerate()
        .map(|(j, &b)| (j, (r - b) / b))
        .min_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
    {
        if rel.abs() < SOFT_BORDER_RADIAL {
            // Circle j separates ring j (inside) from ring j + 1.
            let other = if rel >= 0.0 { j } else { j + 1 };
            let share = 0.5 * (1.0 - rel.abs() / SOFT_BORDER_RADIAL);
            ring_shares = vec![(ring, 1.0 - share), (other, share)];
        }
    }
    let mut out = Vec::with_capacity(4);
    for &(rg, a) in &ring_shares {
        for &(sc, b) in &sectors {
            out.push((rg * n + sc, a * b));
        }
    }
    out
}

/// The HoC of `scan` (the library's parts; for layer 0 only its image settings are unused).
pub fn describe(library: &PartLibrary, params: &HocParams, scan: &Scan) -> Result<Vec<f32>> {
    params.check(library)?;
    let rings = params.rings();
    if params.layer == 0 {
        let pts = scan.points();
        let angle = reference_angle(&pts);
        let items: Vec<(f32, f32, usize, f32)> = pts.iter().map(|&(x, y)| (x, y, 0, 1.0)).collect();
        return Ok(histogram(&items, angle, rings, 1, params.borders));
    }
    let parts = library.infer(scan, params.layer)?;
    Ok(match params.align {
        Alignment::Parts => from_parts(&parts, params, library),
        Alignment::Points => {
            aligned_parts(&parts, reference_angle(&scan.points()), params, library)
        }
    })
}

/// The HoC of parts already inferred (of the params' layer, 1 and up), aligned by the
/// principal axes of the parts' own positions ([`Alignment::Parts`]).
pub fn from_parts(parts: &[Part], params: &HocParams, library: &PartLibrary) -> Vec<f32> {
    let pos: Vec<(f32, f32)> = parts.iter().map(|p| (p.x, p.y)).collect();
    aligned_parts(parts, reference_angle(&pos), params, library)
}

/// The HoC of parts already inferred, turned by `-angle` into the reference orientation.
pub fn aligned_parts(
    parts: &[Part],
    angle: f32,
    params: &HocParams,
    library: &PartLibrary,
) -> Vec<f32> {
    let bins = params.bins(library);
    let pooled = params.types == PartTypes::Pooled;
    let mut items: Vec<(f32, f32, usize, f32)> = Vec::with_capacity(2 * parts.len());
    for p in parts {
        if params.layer == 1 {
            // Edge orientation relative to the reference axis, shared linearly between the
            // two nearest of the 18 orientation types (the reference axis is continuous, the
            // filters 10 degrees apart: hard bins would flip with a degree of heading).
            let rel = (p.theta - angle)
                .rem_euclid(std::f32::consts::PI)
                .to_degrees()
                / 10.0;
            let lo = rel.floor();
            let t = rel - lo;
            let lo = lo as usize % ORIENTATIONS;
            if pooled {
                items.push((p.x, p.y, 0, p.confidence()));
            } else {
                items.push((p.x, p.y, lo, p.confidence() * (1.0 - t)));
                items.push((p.x, p.y, (lo + 1) % ORIENTATIONS, p.confidence() * t));
            }
        } else {
            let o = params.orientations.max(1);
            let kind = if pooled {
                0
            } else {
                (p.kind as usize).min(library.layer_size(params.layer).saturating_sub(1))
            };
            let period = library.orientation_period(p);
            let rel = (p.theta - angle).rem_euclid(period) / period * o as f32;
            let lo = rel.floor();
            let t = rel - lo;
            let lo = lo as usize % o;
            items.push((p.x, p.y, kind * o + lo, p.confidence() * (1.0 - t)));
            items.push((p.x, p.y, kind * o + (lo + 1) % o, p.confidence() * t));
        }
    }
    histogram(&items, angle, params.rings(), bins, params.borders)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shop::tests::rectangle_scan;
    use crate::shop::LibraryParams;

    #[test]
    fn regions_follow_the_papers_figure() {
        let r = &RINGS;
        assert_eq!(region(0.5, 0.0, r), 0); // ring 0, sector [340, 20)
        assert_eq!(region(0.5, 0.05, r), 0);
        assert_eq!(region(0.0, 0.5, r), 2); // 90 degrees starts sector 2
        assert_eq!(region(-0.5, 0.0, r), 3); // 180 degrees: [160, 200)
        assert_eq!(region(1.0, 0.0, r), 6); // ring 1
        assert_eq!(region(3.0, -0.1, r), 18); // ring 3 (beyond 2.5 m), sector 0
        assert_eq!(HocParams::default().regions(), 24);
        assert_eq!(
            HocParams {
                long_range: true,
                ..HocParams::default()
            }
            .regions(),
            36
        );
    }

    /// The full-circle scan from the centre of a square room of side `w`, the robot heading
    /// `heading`.
    fn square_scan(w: f32, heading: f32) -> Scan {
        rectangle_scan(w, w, w / 2.0, w / 2.0, heading)
    }

    /// Brute force: every scan point's region in the reference frame, counted.
    fn brute_layer0(scan: &Scan, rings: &[f32]) -> Vec<f32> {
        let pts = scan.points();
        let a = reference_angle(&pts);
        let mut h = vec![0f32; SECTOR_LINES_DEG.len() * (rings.len() + 1)];
        for (x, y) in pts {
            let (r, phi) = (
                (x * x + y * y).sqrt(),
                (y.atan2(x) - a).to_degrees().rem_euclid(360.0),
            );
            let ring = rings.iter().filter(|&&b| r >= b).count();
            let sector = SECTOR_LINES_DEG.iter().filter(|&&l| phi >= l).count() % 6;
            h[ring * 6 + sector] += 1.0;
        }
        h
    }

    #[test]
    fn layer0_equals_a_brute_force_count() {
        let lib = PartLibrary::layer1_only(Default::default(), Default::default());
        for (w, heading) in [(3.0, 0.2), (4.5, 1.1), (2.0, 2.9)] {
            let scan = square_scan(w, heading);
            for long_range in [false, true] {
                let p = HocParams {
                    layer: 0,
                    long_range,
                    ..HocParams::default()
                };
                let h = describe(&lib, &p, &scan).unwrap();
                let b = brute_layer0(&scan, p.rings());
                assert_eq!(h.len(), p.regions());
                // Points exactly on a line may fall on either side in the two computations.
                let diff: f32 = h.iter().zip(&b).map(|(x, y)| (x - y).abs()).sum();
                assert!(diff <= 4.0, "{h:?}\n{b:?}");
                assert_eq!(h.iter().sum::<f32>(), 720.0);
            }
        }
    }

    #[test]
    fn hoc_of_a_square_room_around_the_robot_is_symmetric() {
        // Seen from its centre, a square room looks the same turned by 90 degrees: the
        // sectors symmetric about the reference axis (1 and 5: [20, 90) and [270, 340); 2 and
        // 4: [90, 160) and [200, 270)) hold the same.
        let lib = PartLibrary::layer1_only(Default::default(), Default::default());
        let scan = square_scan(4.0, 0.37);
        for layer in [0, 1] {
            let h = describe(
                &lib,
                &HocParams {
                    layer,
                    ..HocParams::default()
                },
                &scan,
            )
            .unwrap();
            let bins = h.len() / 24;
            let total = |region: usize| h[region * bins..(region + 1) * bins].iter().sum::<f32>();
            for ring in 0..4 {
                let (a, b) = (total(ring * 6 + 1), total(ring * 6 + 5));
                let (c, d) = (total(ring * 6 + 2), total(ring * 6 + 4));
                let tol = 0.15 * (a + b + c + d).max(1.0);
                assert!(
                    (a - b).abs() <= tol && (c - d).abs() <= tol,
                    "layer {layer} ring {ring}: {a} {b} {c} {d}"
                );
            }
        }
    }

    #[test]
    fn soft_borders_share_a_part_continuously_across_a_border() {
        let r = &LONG_RANGE_RINGS;
        let at = |deg: f32, dist: f32| {
            let a = deg.to_radians();
            soft_regions(dist * a.cos(), dist * a.sin(), r)
        };
        let total = |v: &[(usize, f32)]| v.iter().map(|&(_, s)| s).sum::<f32>();
        for deg in (0..360).map(|d| d as f32 + 0.37) {
            for dist in [0.3, 0.79, 0.81, 2.0, 2.4, 5.5, 6.2, 11.0] {
                let v = at(deg, dist);
                assert!((total(&v) - 1.0).abs() < 1e-5, "{deg} {dist}: {v:?}");
                // Most of the weight stays in the hard region.
                let own = region(
                    dist * deg.to_radians().cos(),
                    dist * deg.to_radians().sin(),
                    r,
                );
                let mine: f32 = v.iter().filter(|&&(k, _)| k == own).map(|&(_, s)| s).sum();
                assert!(mine >= 0.25 - 1e-5, "{deg} {dist}: {v:?}");
            }
        }
        // Far from every border: one region, all of the weight.
        assert_eq!(
            at(55.0, 1.1),
            vec![(
                region(
                    1.1 * 55f32.to_radians().cos(),
                    1.1 * 55f32.to_radians().sin(),
                    r
                ),
                1.0
            )]
        );
        // Either side of the 90-degree line, close to it: the same two sectors, nearly half
        // and half (continuous across the line).
        let share = |v: &[(usize, f32)], k: usize| {
            v.iter()
                .filter(|&&(j, _)| j == k)
                .map(|&(_, s)| s)
                .sum::<f32>()
        };
        let (below, above) = (at(89.9, 1.1), at(90.1, 1.1));
        let (s1, s2) = (6 + 1, 6 + 2); // ring 1, sectors 1 and 2
        assert!((share(&below, s1) - share(&above, s1)).abs() < 0.02);
        assert!((share(&below, s2) - share(&above, s2)).abs() < 0.02);
        assert!((share(&below, s1) - 0.5).abs() < 0.01);
    }

    #[test]
    fn hoc_is_rotation_invariant_up_to_the_raster() {
        // A rectangular room seen with two headings: the same HoC (cosine similarity). The
        // 36-heading version with part stability is rotation_invariance's test.
        let mk = |heading: f32| rectangle_scan(5.0, 3.0, 1.7, 1.1, heading);
        let scans: Vec<Scan> = (0..8).map(|k| mk(0.4 * k as f32)).collect();
        let lib = PartLibrary::learn(
            &scans.iter().collect::<Vec<_>>(),
            &LibraryParams::up_to(3, 40),
        )
        .unwrap();
        for layer in 0..=3 {
            for align in [Alignment::Points, Alignment::Parts] {
                let p = HocParams {
                    layer,
                    align,
                    ..HocParams::default()
                };
                let a = describe(&lib, &p, &mk(0.0)).unwrap();
                let b = describe(&lib, &p, &mk(1.0)).unwrap();
                let cos = crate::rotation_invariance::cosine(&a, &b);
                // Measured: 1.00, 0.84, 0.93, 0.81 on layers 0 to 3 before issue 25's fixes
                // (raster-order edges, flipping layer-2 directions); now 1.00 / 0.99 / 0.99
                // / 0.98 aligned by the points, 1.00 / 0.96 / 0.99 / 0.98 by the parts.
                eprintln!("layer {layer}, {align}: cosine similarity {cos:.3}");
                assert!(cos > 0.94, "layer {layer}, {align}: {cos}");
                assert_eq!(a, describe(&lib, &p, &mk(0.0)).unwrap(), "deterministic");
            }
        }
    }

    /// A three-layer library learned from one 5 m x 3 m room seen under 8 headings.
    fn rooms_library() -> PartLibrary {
        let scans: Vec<_> = (0..8)
            .map(|k| rectangle_scan(5.0, 3.0, 1.7, 1.1, 0.4 * k as f32))
            .collect();
        PartLibrary::learn(
            &scans.iter().collect::<Vec<_>>(),
            &LibraryParams::up_to(3, 40),
        )
        .unwrap()
    }

    #[test]
    fn orientation_bins_share_each_part_between_the_two_nearest() {
        let lib = rooms_library();
        let scan = rectangle_scan(5.0, 3.0, 1.7, 1.1, 0.3);
        let parts = lib.infer(&scan, 2).unwrap();
        let one = HocParams {
            layer: 2,
            ..HocParams::default()
        };
        let four = HocParams {
            orientations: 4,
            ..one.clone()
        };
        assert_eq!(four.bins(&lib), 4 * one.bins(&lib));
        let angle = reference_angle(&scan.points());
        let (h1, h4) = (
            aligned_parts(&parts, angle, &one, &lib),
            aligned_parts(&parts, angle, &four, &lib),
        );
        // Summing a type's four orientation bins gives the types-only histogram back.
        for (i, v) in h1.iter().enumerate() {
            let s: f32 = h4[4 * i..4 * i + 4].iter().sum();
            assert!(
                (s - v).abs() <= 1e-4 * v.max(1.0),
                "bin {i}: {s} against {v}"
            );
        }
        assert_ne!(
            h4.iter().filter(|v| **v > 0.0).count(),
            h1.iter().filter(|v| **v > 0.0).count()
        );
        let bad = HocParams {
            orientations: 0,
            ..one
        };
        assert!(bad.check(&lib).is_err());
    }

    #[test]
    fn pooled_types_sum_the_separate_bins_of_each_region() {
        let lib = rooms_library();
        let scan = rectangle_scan(5.0, 3.0, 1.7, 1.1, 0.3);
        for (layer, orientations) in [(1, 1), (2, 1), (2, 3), (3, 1)] {
            let separate = HocParams {
                layer,
                orientations,
                ..HocParams::default()
            };
            let pooled = HocParams {
                types: PartTypes::Pooled,
                ..separate.clone()
            };
            let o = if layer >= 2 { orientations } else { 1 };
            assert_eq!(pooled.bins(&lib), o);
            assert_eq!(pooled.len(&lib), pooled.regions() * o);
            let (hs, hp) = (
                describe(&lib, &separate, &scan).unwrap(),
                describe(&lib, &pooled, &scan).unwrap(),
            );
            let types = lib.layer_size(layer);
            assert!(types > 1, "layer {layer}: {types} types");
            assert_eq!(hp.len(), pooled.len(&lib));
            for r in 0..separate.regions() {
                for b in 0..o {
                    // Region-major, then type, then orientation bin (layer 1: o = 1, its
                    // types the edge orientations).
                    let sum: f32 = (0..types).map(|t| hs[r * types * o + t * o + b]).sum();
                    let v = hp[r * o + b];
                    assert!(
                        (sum - v).abs() <= 1e-4 * v.max(1.0),
                        "layer {layer}, region {r}, bin {b}: {v} against {sum}"
                    );
                }
            }
            assert!(
                hp.iter().sum::<f32>() > 0.0,
                "layer {layer}: parts were found"
            );
        }
    }
}
