//! The single-scan geometric features of Mozos, Stachniss & Burgard (ICRA 2005, "Supervised
//! learning of places from range data using AdaBoost", Sec. IV): set A on the raw beams
//! ([`beams`]) and set B on the polygon they span ([`polygon`]), one vector per scan for the
//! boosted classifier.
//!
//! Defaults (placekit's, where the paper gives none): max-range cut `c` = 3 m (a room's
//! scale, below the Hokuyo's 5.6 m range); gap thresholds 0.25, 0.5, 1 and 2 m (0.5 m is
//! Mozos' and ipa_room_segmentation's); relative-gap thresholds 0.5 and 0.8; the second
//! minimum at least 45 degrees from the first. No-return beams take the sensor's maximum
//! range.
//!
//! Degenerate scans are refused with a named error, never turned into NaN: fewer than
//! [`MIN_BEAMS`] beams, or a polygon of (almost) zero area (every beam at zero range).

pub mod beams;
pub mod fourier;
pub mod lines;
pub mod polygon;
pub mod reference;

use placekit_core::{Error, Result};
use serde::{Deserialize, Serialize};

use crate::scan::Scan;

/// Fewest beams a scan needs for the features (a polygon needs three vertices).
pub const MIN_BEAMS: usize = 3;
/// Smallest polygon area (m²) a scan may span: below it every beam is at (almost) zero range.
pub const MIN_AREA: f64 = 1e-6;

/// Settings of the Mozos features.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self")]
pub struct MozosParams {
    /// The max-range cut `c` of features 3, 4, 7 and 8 (metres). By default, 3.
    pub cut: f32,
    /// Gap thresholds (metres). By default, 0.25, 0.5, 1, 2.
    pub gaps: Vec<f32>,
    /// Relative-gap thresholds on `min / max` of neighbouring beams. By default, 0.5, 0.8.
    pub ratios: Vec<f32>,
    /// Smallest angle between the two minima (degrees). By default, 45.
    pub min_separation_deg: f32,
    /// Also compute set B (the polygon). By default, on.
    pub polygon: bool,
    /// Also the beams on extracted lines and the number of lines ([`lines`]), with these
    /// settings. By default, none (files written before they existed read so).
    #[serde(default)]
    pub lines: Option<lines::LineParams>,
    /// Also this many Fourier descriptors of the polygon ([`fourier`]; Mozos et al.: 200).
    /// By default, 0 (files written before they existed read so).
    #[serde(default)]
    pub fourier: usize,
}

placekit_core::postcard_layout!(MozosParams { cut: f32, gaps: Vec<f32>, ratios: Vec<f32>, min_separation_deg: f32, polygon: bool } since { lines: None, fourier: 0 });

impl Default for MozosParams {
    fn default() -> Self {
        MozosParams {
            cut: 3.0,
            gaps: vec![0.25, 0.5, 1.0, 2.0],
            ratios: vec![0.5, 0.8],
            min_separation_deg: 45.0,
            polygon: true,
            lines: None,
            fourier: 0,
        }
    }
}

impl MozosParams {
    /// Checks the settings.
    pub fn check(&self) -> Result<()> {
        if !(self.cut.is_finite() && self.cut > 0.0) {
            return Err(Error::param("mozos-cut", "a positive number of metres"));
        }
        if self
            .gaps
            .iter()
            .chain(&self.ratios)
            .any(|t| !t.is_finite() || *t <= 0.0)
        {
            return Err(Error::param("mozos-gaps", "positive thresholds"));
        }
        if !(0.0..=180.0).contains(&self.min_separation_deg) {
            return Err(Error::param(
                "mozos-separation",
                "an angle in [0, 180] degrees",
            ));
        }
        if self.fourier > fourier::SAMPLES - 2 {
            return Err(Error::param(
                "mozos-fourier",
                format!("at most {} descriptors", fourier::SAMPLES - 2),
            ));
        }
        if self.fourier > 0 && !self.polygon {
            return Err(Error::param(
                "mozos-fourier",
                "Fourier descriptors describe the polygon: not with the beam features only",
            ));
        }
        if let Some(l) = &self.lines {
            let positive = |x: f64| x.is_finite() && x > 0.0;
            let valid = positive(l.tolerance)
                && positive(l.gap)
                && l.min_length.is_finite()
                && l.min_length >= 0.0
                && l.min_points >= 2;
            if !valid {
                return Err(Error::param(
                    "mozos-lines",
                    "positive tolerance and gap, a length of at least 0, at least 2 points",
                ));
            }
        }
        Ok(())
    }

    /// Number of features.
    pub fn len(&self) -> usize {
        beams::beam_feature_count(self.gaps.len(), self.ratios.len())
            + if self.polygon {
                polygon::POLYGON_FEATURE_NAMES.len() + self.fourier
            } else {
                0
            }
            + self
                .lines
                .as_ref()
                .map_or(0, |_| lines::LINE_FEATURE_NAMES.len())
    }

    /// Always false.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The features' names, in order.
    pub fn names(&self) -> Vec<String> {
        let mut n = beams::beam_feature_names(&self.gaps, &self.ratios);
        if self.polygon {
            n.extend(polygon::POLYGON_FEATURE_NAMES.iter().map(|s| s.to_string()));
            n.extend(fourier::fourier_feature_names(self.fourier));
        }
        if self.lines.is_some() {
            n.extend(lines::LINE_FEATURE_NAMES.iter().map(|s| s.to_string()));
        }
        n
    }

    /// The feature vector of one scan.
    ///
    /// Each beam's direction is computed once per scan geometry (a log's scans share one) and
    /// kept with the scratch buffers in a per-thread workspace, so a scan costs no
    /// trigonometry and no allocation beyond its output. The features are the numbers of
    /// [`reference::describe_reference`] (the tests compare every one to 1e-9 relative).
    pub fn describe(&self, scan: &Scan) -> Result<Vec<f32>> {
        let out: Vec<f32> = self
            .describe_f64(scan)?
            .into_iter()
            .map(|x| x as f32)
            .collect();
        self.refuse_non_finite(scan, out.iter().map(|v| v.is_finite()))?;
        Ok(out)
    }

    /// An error naming the first feature of `scan` that is not finite (`finite` says, per
    /// feature, whether it is).
    fn refuse_non_finite(&self, scan: &Scan, finite: impl Iterator<Item = bool>) -> Result<()> {
        match finite.enumerate().find(|&(_, ok)| !ok) {
            Some((i, _)) => Err(Error::InvalidData(format!(
                "scan at t = {}: feature `{}` is not finite",
                scan.timestamp,
                self.names()[i]
            ))),
            None => Ok(()),
        }
    }

    /// The features of `scan` in `f64`, before they are rounded to `f32` (what the tests
    /// compare with the reference).
    pub fn describe_f64(&self, scan: &Scan) -> Result<Vec<f64>> {
        WORKSPACE.with(|w| self.describe_in(scan, &mut w.borrow_mut()))
    }

    fn describe_in(&self, scan: &Scan, w: &mut Workspace) -> Result<Vec<f64>> {
        let n = scan.len();
        check_beams(scan)?;
        let g = scan.geometry();
        let r_max = g.max_range as f64;
        w.directions_of(scan);
        let Workspace {
            angle,
            cos,
            sin,
            l,
            scratch,
            polygon: v,
            ..
        } = w;
        l.clear();
        let mut no_returns = 0;
        l.extend(scan.ranges().iter().map(|&r| {
            if r.is_finite() {
                (r as f64).min(r_max)
            } else {
                no_returns += 1;
                r_max
            }
        }));
        let mut out = Vec::with_capacity(self.len());
        let settings = beams::BeamSettings {
            cut: self.cut as f64,
            gaps: &self.gaps,
            ratios: &self.ratios,
            min_separation: (self.min_separation_deg as f64).to_radians(),
            full_circle: g.is_full_circle(),
        };
        beams::beam_features(l, angle, no_returns, &settings, scratch, &mut out);
        if self.polygon {
            v.clear();
            if !g.is_full_circle() {
                v.push((0.0, 0.0));
            }
            v.extend(
                l.iter()
                    .zip(cos.iter().zip(sin.iter()))
                    .map(|(&d, (&c, &s))| (d * c, d * s)),
            );
            let area = polygon::polygon_features(v, scratch, &mut out);
            if area < MIN_AREA {
                return Err(Error::InvalidData(format!(
                    "degenerate scan at t = {}: its polygon has zero area (every beam at zero range)",
                    scan.timestamp
                )));
            }
            if self.fourier > 0 {
                fourier::fourier_features(v, self.fourier, &mut out);
            }
        }
        if let Some(p) = &self.lines {
            let ranges = scan.ranges();
            let returns: Vec<(f64, f64)> = (0..n)
                .filter(|&i| ranges[i].is_finite() && (ranges[i] as f64) < r_max)
                .map(|i| (l[i] * cos[i], l[i] * sin[i]))
                .collect();
            lines::line_features(&returns, p, &mut out);
        }
        debug_assert_eq!(out.len(), self.len());
        debug_assert_eq!(self.len(), self.names().len());
        Ok(out)
    }
}

/// Refuses a scan of fewer than [`MIN_BEAMS`] beams.
fn check_beams(scan: &Scan) -> Result<()> {
    let n = scan.len();
    if n < MIN_BEAMS {
        return Err(Error::InvalidData(format!(
            "degenerate scan at t = {}: {n} beams, the features need at least {MIN_BEAMS}",
            scan.timestamp
        )));
    }
    Ok(())
}

/// Buffers of one thread's feature extraction: the beam directions of the last scan
/// geometry seen, and scratch space reused from scan to scan.
#[derive(Default)]
struct Workspace {
    /// The geometry `angle`, `cos` and `sin` were computed for: beams, start and step (bits).
    geometry: Option<(usize, u32, u32)>,
    angle: Vec<f64>,
    cos: Vec<f64>,
    sin: Vec<f64>,
    l: Vec<f64>,
    scratch: Vec<f64>,
    polygon: Vec<(f64, f64)>,
}

impl Workspace {
    /// Makes `angle`, `cos` and `sin` those of `scan`'s beams (`Scan::angle`, then `sin_cos`).
    fn directions_of(&mut self, scan: &Scan) {
        let g = scan.geometry();
        let key = (scan.len(), g.start_angle.to_bits(), g.angle_step.to_bits());
        if self.geometry == Some(key) {
            return;
        }
        self.angle.clear();
        self.cos.clear();
        self.sin.clear();
        for i in 0..scan.len() {
            let a = scan.angle(i) as f64;
            let (s, c) = a.sin_cos();
            self.angle.push(a);
            self.cos.push(c);
            self.sin.push(s);
        }
        self.geometry = Some(key);
    }
}

thread_local! {
    static WORKSPACE: std::cell::RefCell<Workspace> = std::cell::RefCell::default();
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scan::ScanGeometry;

    /// The scan a full-circle sensor (`beams` beams) takes at the centre of an axis-aligned
    /// `w x h` rectangle.
    fn rectangle_scan(w: f64, h: f64, beams: usize) -> Scan {
        let step = std::f64::consts::TAU / beams as f64;
        let ranges: Vec<f32> = (0..beams)
            .map(|i| {
                let a = -std::f64::consts::PI + i as f64 * step;
                let (c, s) = (a.cos().abs(), a.sin().abs());
                let tx = if c > 1e-12 {
                    w / 2.0 / c
                } else {
                    f64::INFINITY
                };
                let ty = if s > 1e-12 {
                    h / 2.0 / s
                } else {
                    f64::INFINITY
                };
                tx.min(ty) as f32
            })
            .collect();
        let g = ScanGeometry {
            beams,
            start_angle: -std::f32::consts::PI,
            angle_step: step as f32,
            max_range: 30.0,
        };
        Scan::new(ranges, g, 0.0, None).unwrap()
    }

    fn feature(p: &MozosParams, v: &[f32], name: &str) -> f32 {
        v[p.names().iter().position(|n| n == name).unwrap()]
    }

    #[test]
    fn square_and_rectangle_features_match_hand_computation() {
        let p = MozosParams::default();
        // 4 beams at -180, -90, 0, 90 degrees in a 2 m x 2 m square: every beam 1 m.
        let sq = rectangle_scan(2.0, 2.0, 4);
        let v = p.describe(&sq).unwrap();
        assert_eq!(v.len(), p.len());
        assert_eq!(feature(&p, &v, "mean_length"), 1.0);
        assert_eq!(feature(&p, &v, "sd_length"), 0.0);
        assert_eq!(feature(&p, &v, "mean_diff"), 0.0);
        assert_eq!(feature(&p, &v, "mean_ratio"), 1.0);
        assert_eq!(feature(&p, &v, "kurtosis"), 0.0);
        // The polygon of the four end points is a diamond of diagonals 2 and 2: area 2,
        // perimeter 4 sqrt 2, compactness 4 pi 2 / 32 = pi / 4.
        assert!((feature(&p, &v, "area") - 2.0).abs() < 1e-6);
        assert!((feature(&p, &v, "perimeter") - 4.0 * 2f32.sqrt()).abs() < 1e-5);
        assert!((feature(&p, &v, "compactness") - std::f32::consts::FRAC_PI_4).abs() < 1e-6);
        assert!((feature(&p, &v, "solidity") - 1.0).abs() < 1e-6);
        assert!((feature(&p, &v, "eccentricity")).abs() < 1e-3);
        assert!(feature(&p, &v, "robot_offset").abs() < 1e-6);
        // The two minima: beam 0 and the first beam 90 degrees away, points (-1, 0), (0, -1).
        assert!((feature(&p, &v, "minima_distance") - 2f32.sqrt()).abs() < 1e-6);
        assert!((feature(&p, &v, "minima_angle") - std::f32::consts::FRAC_PI_2).abs() < 1e-6);

        // 4 beams in a 4 m x 2 m rectangle: lengths 2, 1, 2, 1 (wrapping: 4 differences of 1).
        let r = rectangle_scan(4.0, 2.0, 4);
        let v = p.describe(&r).unwrap();
        assert!((feature(&p, &v, "mean_length") - 1.5).abs() < 1e-6);
        assert!((feature(&p, &v, "sd_length") - (1.0f32 / 3.0).sqrt()).abs() < 1e-6);
        assert!((feature(&p, &v, "mean_diff") - 1.0).abs() < 1e-6);
        assert_eq!(feature(&p, &v, "sd_diff"), 0.0);
        assert_eq!(feature(&p, &v, "gaps_0.5"), 4.0);
        assert_eq!(feature(&p, &v, "gaps_1"), 0.0, "d = 1 is not above 1");
        assert!((feature(&p, &v, "mean_ratio") - 0.5).abs() < 1e-6);
        assert_eq!(feature(&p, &v, "relative_gaps_0.8"), 4.0);
        assert_eq!(feature(&p, &v, "relative_gaps_0.5"), 0.0);
        // Kurtosis of {2, 1, 2, 1}: (4 * 0.5^4) / (4 * 0.25^2) - 3 = -2.
        assert!((feature(&p, &v, "kurtosis") + 2.0).abs() < 1e-6);
        // Diamond of diagonals 4 and 2: area 4; second moments of a rhombus: mu20/A = d1²/24.
        assert!((feature(&p, &v, "area") - 4.0).abs() < 1e-5);
        let major = 2.0 * (16.0f32 / 24.0).sqrt();
        let minor = 2.0 * (4.0f32 / 24.0).sqrt();
        assert!((feature(&p, &v, "major_axis") - major).abs() < 1e-5);
        assert!((feature(&p, &v, "minor_axis") - minor).abs() < 1e-5);
        assert!((feature(&p, &v, "axis_ratio") - 2.0).abs() < 1e-5);
    }

    #[test]
    fn dense_rectangle_scan_approaches_the_rectangle() {
        let p = MozosParams::default();
        let v = p.describe(&rectangle_scan(4.0, 2.0, 720)).unwrap();
        assert!((feature(&p, &v, "area") - 8.0).abs() < 0.01);
        assert!(
            (feature(&p, &v, "perimeter") - 12.0).abs() < 0.05,
            "corners are cut by the chords"
        );
        // A rectangle's Hu 1 is (w² + h²) / (12 A) = 20 / 96.
        assert!((feature(&p, &v, "hu_1") - 20.0 / 96.0).abs() < 1e-3);
        assert!((feature(&p, &v, "major_axis") - 2.0 * (16.0f32 / 12.0).sqrt()).abs() < 0.01);
    }

    /// Scans of three sensors at random poses in two generated apartments, and scans of
    /// random ranges with no-returns, zeros and repeated minima.
    fn many_scans() -> Vec<Scan> {
        use crate::sensor::SensorModel;
        use crate::world::{floorplan, generated};
        let mut scans = Vec::new();
        for (k, sensor) in [
            SensorModel::hokuyo_urg04lx(),
            SensorModel::sick_lms(true),
            SensorModel::full_circle(),
        ]
        .iter()
        .enumerate()
        {
            let p = floorplan::FloorplanParams {
                scale: Some(1.0),
                ..Default::default()
            };
            let mut world =
                floorplan::build(&generated::apartment(k as u64), "apartment", &p).unwrap();
            let rows =
                crate::simulate::random_poses(&mut world, sensor, 300, 0.2, k as u64).unwrap();
            scans.extend(rows.into_iter().map(|r| r.scan));
        }
        let mut g = placekit_core::SplitMix64::new(3);
        for (beams, full) in [
            (5, false),
            (181, false),
            (360, true),
            (683, false),
            (8, true),
        ] {
            let step = if full {
                std::f32::consts::TAU / beams as f32
            } else {
                4.0 / beams as f32
            };
            let geometry = ScanGeometry {
                beams,
                start_angle: -1.2,
                angle_step: step,
                max_range: 5.6,
            };
            for _ in 0..40 {
                let ranges = (0..beams)
                    .map(|_| match g.below(10) {
                        0 => f32::INFINITY,
                        1 => 0.0,
                        2 => 1.0,
                        _ => g.uniform(0.0, 7.0) as f32,
                    })
                    .collect();
                scans.push(Scan::new(ranges, geometry, 0.0, None).unwrap());
            }
        }
        scans
    }

    #[test]
    fn fast_path_equals_the_reference() {
        let many_thresholds = MozosParams {
            gaps: (1..=12).map(|i| i as f32 * 0.2).collect(),
            ratios: (1..=10).map(|i| i as f32 * 0.09).collect(),
            ..MozosParams::default()
        };
        let settings = [
            MozosParams::default(),
            many_thresholds,
            MozosParams {
                min_separation_deg: 0.0,
                ..MozosParams::default()
            },
            MozosParams {
                min_separation_deg: 180.0,
                polygon: false,
                ..MozosParams::default()
            },
            MozosParams {
                lines: Some(lines::LineParams::default()),
                fourier: 20,
                ..MozosParams::default()
            },
        ];
        let scans = many_scans();
        let mut compared = 0;
        for p in &settings {
            let names = p.names();
            for scan in &scans {
                let (fast, slow) = (p.describe_f64(scan), reference::describe_reference(p, scan));
                let (fast, slow) = match (fast, slow) {
                    (Ok(f), Ok(s)) => (f, s),
                    (Err(a), Err(b)) => {
                        assert_eq!(a.to_string(), b.to_string());
                        continue;
                    }
                    (f, s) => panic!("one path failed: {:?} / {:?}", f.err(), s.err()),
                };
                assert_eq!(fast.len(), slow.len());
                for ((a, b), name) in fast.iter().zip(&slow).zip(&names) {
                    assert!(
                        (a - b).abs() <= 1e-9 * b.abs(),
                        "{name}: {a} against the reference's {b}"
                    );
                }
                // And the rounded output, the one every model and golden file holds.
                let rounded: Vec<f32> = slow.iter().map(|&x| x as f32).collect();
                assert_eq!(p.describe(scan).unwrap(), rounded);
                compared += 1;
            }
        }
        assert!(
            compared > 4 * scans.len(),
            "{compared} of {} scans compared",
            scans.len()
        );
    }

    #[test]
    fn degenerate_scans_are_refused() {
        let p = MozosParams::default();
        let g = ScanGeometry {
            beams: 2,
            start_angle: 0.0,
            angle_step: 0.1,
            max_range: 5.0,
        };
        assert!(p
            .describe(&Scan::new(vec![1.0, 1.0], g, 0.0, None).unwrap())
            .is_err());
        let g = ScanGeometry { beams: 5, ..g };
        let zeros = Scan::new(vec![0.0; 5], g, 3.0, None).unwrap();
        let e = p.describe(&zeros).unwrap_err().to_string();
        assert!(e.contains("zero area") && e.contains("t = 3"), "{e}");
        // All no-returns is a valid (open) scan: beams at the maximum range.
        let open = Scan::new(vec![f32::INFINITY; 5], g, 0.0, None).unwrap();
        let v = p.describe(&open).unwrap();
        assert_eq!(feature(&p, &v, "no_returns"), 1.0);
    }
}
