//! One 2-D laser scan: ranges over a fan of equally spaced beams, as every planar laser range
//! finder reports them (Mozos et al. 2005, Sec. III: "a scan is a set of beams b_i = (alpha_i,
//! d_i)"; Uršič et al. 2013, Sec. 3.2: the scans of a Hokuyo URG, 240 degrees, 5.6 m).
//!
//! A beam without a return (the sensor saw nothing within its range, or reported its
//! maximum-range code) is kept as such: its range is `f32::INFINITY`, never a made-up
//! distance. What a descriptor does with no-returns is the descriptor's documented choice.
//! Ranges are checked when a scan is built: NaN and negative values are refused.

use placekit_core::{Error, Result};
use serde::{Deserialize, Serialize};

/// A planar pose: position in metres and heading in radians (counter-clockwise from +x).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
pub struct Pose {
    /// x in metres.
    pub x: f64,
    /// y in metres.
    pub y: f64,
    /// Heading in radians.
    pub theta: f64,
}

impl Pose {
    /// A pose.
    pub fn new(x: f64, y: f64, theta: f64) -> Pose {
        Pose { x, y, theta }
    }
}

/// The geometry of a scan's beams: how many, where they start, how far apart, how far the
/// sensor sees. Two scans with the same geometry can be compared beam by beam.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScanGeometry {
    /// Number of beams.
    pub beams: usize,
    /// Angle of the first beam in radians, relative to the robot's heading.
    pub start_angle: f32,
    /// Angle between consecutive beams in radians (> 0: beams run counter-clockwise).
    pub angle_step: f32,
    /// The sensor's maximum range in metres: readings at or beyond it are no-returns.
    pub max_range: f32,
}

impl ScanGeometry {
    /// The angle spanned from the first to the last beam.
    pub fn span(&self) -> f32 {
        self.angle_step * (self.beams.saturating_sub(1)) as f32
    }

    /// True when the beams cover the full circle (the last beam is one step short of the
    /// first), so that the first and last beams are neighbours.
    pub fn is_full_circle(&self) -> bool {
        let full = self.angle_step * self.beams as f32;
        (full - std::f32::consts::TAU).abs() <= 0.5 * self.angle_step
    }

    /// Whether `other` has the same beams (count exactly, angles within 1e-4 rad, range
    /// within 1 mm).
    pub fn matches(&self, other: &ScanGeometry) -> bool {
        self.beams == other.beams
            && (self.start_angle - other.start_angle).abs() < 1e-4
            && (self.angle_step - other.angle_step).abs() < 1e-6
            && (self.max_range - other.max_range).abs() < 1e-3
    }

    /// A one-line description, in degrees.
    pub fn summary(&self) -> String {
        format!(
            "{} beams over {:.1} deg from {:.1} deg, {:.3} deg apart, range {} m",
            self.beams,
            self.span().to_degrees(),
            self.start_angle.to_degrees(),
            self.angle_step.to_degrees(),
            self.max_range
        )
    }

    fn check(&self) -> Result<()> {
        if self.beams == 0 {
            return Err(Error::InvalidData("a scan needs at least one beam".into()));
        }
        if !(self.angle_step.is_finite() && self.angle_step > 0.0) {
            return Err(Error::InvalidData(format!(
                "angle step {} rad: expected a positive number",
                self.angle_step
            )));
        }
        if !self.start_angle.is_finite() {
            return Err(Error::InvalidData("start angle is not finite".into()));
        }
        if self.span() > std::f32::consts::TAU + 1e-3 {
            return Err(Error::InvalidData(format!(
                "{} beams {} deg apart span more than a full circle",
                self.beams,
                self.angle_step.to_degrees()
            )));
        }
        if !(self.max_range.is_finite() && self.max_range > 0.0) {
            return Err(Error::InvalidData(format!(
                "maximum range {} m: expected a positive number",
                self.max_range
            )));
        }
        Ok(())
    }
}

/// One laser scan.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Scan {
    ranges: Vec<f32>,
    geometry: ScanGeometry,
    /// Time stamp in seconds (the logger's time for logs).
    pub timestamp: f64,
    /// The robot's pose when the scan was taken, when known (corrected pose of a CARMEN log,
    /// odometry of a DR row, the true pose of a simulation).
    pub pose: Option<Pose>,
}

/// A time stamp that orders frames: NaN or an infinity is refused (a NaN used to sort scans
/// anywhere; issue 29). Every scan's, and the label files' and odometry's of a log.
pub(crate) fn finite_time(t: f64) -> std::result::Result<f64, String> {
    if t.is_finite() {
        Ok(t)
    } else {
        Err(format!("the time stamp {t} is not a finite number"))
    }
}

impl Scan {
    /// A scan of `ranges` (metres) over `geometry` at `timestamp` (finite). A range at or
    /// beyond the maximum range, or `f32::INFINITY`, is a no-return; NaN and negative ranges
    /// are refused.
    pub fn new(
        ranges: Vec<f32>,
        geometry: ScanGeometry,
        timestamp: f64,
        pose: Option<Pose>,
    ) -> Result<Scan> {
        geometry.check()?;
        finite_time(timestamp).map_err(Error::InvalidData)?;
        if ranges.len() != geometry.beams {
            return Err(Error::InvalidData(format!(
                "{} ranges for {} beams",
                ranges.len(),
                geometry.beams
            )));
        }
        let mut ranges = ranges;
        for (i, r) in ranges.iter_mut().enumerate() {
            if r.is_nan() || *r < 0.0 {
                return Err(Error::InvalidData(format!(
                    "beam {i}: range {r} is not a distance (NaN or negative)"
                )));
            }
            if *r >= geometry.max_range {
                *r = f32::INFINITY;
            }
        }
        if let Some(p) = pose {
            if !(p.x.is_finite() && p.y.is_finite() && p.theta.is_finite()) {
                return Err(Error::InvalidData("pose is not finite".into()));
            }
        }
        Ok(Scan {
            ranges,
            geometry,
            timestamp,
            pose,
        })
    }

    /// The ranges in metres, `f32::INFINITY` for no-returns.
    pub fn ranges(&self) -> &[f32] {
        &self.ranges
    }

    /// The beams' geometry.
    pub fn geometry(&self) -> &ScanGeometry {
        &self.geometry
    }

    /// Number of beams.
    pub fn len(&self) -> usize {
        self.ranges.len()
    }

    /// Always false: a scan has at least one beam.
    pub fn is_empty(&self) -> bool {
        self.ranges.is_empty()
    }

    /// The angle of beam `i` relative to the robot's heading, in radians.
    pub fn angle(&self, i: usize) -> f32 {
        self.geometry.start_angle + i as f32 * self.geometry.angle_step
    }

    /// Beams with a return.
    pub fn returns(&self) -> usize {
        self.ranges.iter().filter(|r| r.is_finite()).count()
    }

    /// The end points of the beams with a return, in the robot's frame (x forward, y left),
    /// in beam order.
    pub fn points(&self) -> Vec<(f32, f32)> {
        self.ranges
            .iter()
            .enumerate()
            .filter(|(_, r)| r.is_finite())
            .map(|(i, &r)| {
                let a = self.angle(i);
                (r * a.cos(), r * a.sin())
            })
            .collect()
    }

    /// The same scan seen by a robot turned by `angle` radians: every beam's direction in
    /// the world is unchanged, so in the robot's frame the beams start `angle` earlier.
    /// (Used by rotation-invariance tests: the scene is the same, the heading differs.)
    pub fn with_start_angle(&self, start_angle: f32) -> Result<Scan> {
        let geometry = ScanGeometry {
            start_angle,
            ..self.geometry
        };
        Scan::new(self.ranges.clone(), geometry, self.timestamp, self.pose)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn geometry(beams: usize, step_deg: f32) -> ScanGeometry {
        ScanGeometry {
            beams,
            start_angle: 0.0,
            angle_step: step_deg.to_radians(),
            max_range: 10.0,
        }
    }

    #[test]
    fn no_returns_are_kept_and_bad_ranges_refused() {
        let s = Scan::new(
            vec![1.0, 10.0, f32::INFINITY, 2.5],
            geometry(4, 1.0),
            0.0,
            None,
        )
        .unwrap();
        assert_eq!(s.returns(), 2);
        assert!(s.ranges()[1].is_infinite());
        assert_eq!(s.points().len(), 2);
        assert!(Scan::new(vec![1.0, f32::NAN], geometry(2, 1.0), 0.0, None).is_err());
        assert!(Scan::new(vec![1.0, -0.1], geometry(2, 1.0), 0.0, None).is_err());
        assert!(Scan::new(vec![1.0], geometry(2, 1.0), 0.0, None).is_err());
        assert!(Scan::new(vec![], geometry(0, 1.0), 0.0, None).is_err());
        // A scan's time stamp orders frames: whatever builds the scan (a log, a bag, Python).
        for t in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let e = Scan::new(vec![1.0, 2.0], geometry(2, 1.0), t, None).unwrap_err();
            assert!(e.to_string().contains("not a finite number"), "{e}");
        }
    }

    #[test]
    fn full_circle_is_recognised() {
        assert!(geometry(360, 1.0).is_full_circle());
        assert!(!geometry(181, 1.0).is_full_circle());
        assert!((geometry(181, 1.0).span().to_degrees() - 180.0).abs() < 1e-3);
    }

    #[test]
    fn points_follow_the_beam_angles() {
        let s = Scan::new(vec![1.0, 2.0], geometry(2, 90.0), 0.0, None).unwrap();
        let p = s.points();
        assert!((p[0].0 - 1.0).abs() < 1e-6 && p[0].1.abs() < 1e-6);
        assert!(p[1].0.abs() < 1e-6 && (p[1].1 - 2.0).abs() < 1e-6);
    }
}
