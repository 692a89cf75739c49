//! CARMEN log files (the Carnegie Mellon Robot Navigation Toolkit's logger format, as in the
//! Radish repository's SLAM-corrected logs in `../shared/data/laser/carmen`).
//!
//! One message per line, fields separated by white space:
//!
//! - `FLASER n r_1 .. r_n x y theta odom_x odom_y odom_theta ipc_timestamp host logger_timestamp`:
//!   the front laser. CARMEN does not store its angles: the beams span 180 degrees from -90
//!   degrees (the robot's right), 1 degree apart for 180 or 181 beams, 0.5 for 360 or 361,
//!   0.25 for 720 or 721, else 180 / (n - 1) degrees (CARMEN's own guess by beam count). The
//!   pose is the (corrected) `x y theta`.
//! - `ROBOTLASER1 type start_angle fov resolution max_range accuracy remission_mode n r_1 .. r_n
//!   m rem_1 .. rem_m laser_x laser_y laser_theta robot_x robot_y robot_theta tv rv
//!   forward_safety side_safety turn_axis ipc_timestamp host logger_timestamp`: a laser with its
//!   own geometry; the pose is the laser's.
//! - `ODOM x y theta tv rv accel ipc_timestamp host logger_timestamp`: odometry.
//! - `PARAM robot_front_laser_max V ...` sets the front laser's maximum range; other
//!   parameters, comments (`#`) and other messages (`NEFF`, `SYNC`, `RLASER`, `TRUEPOS`, ...)
//!   are not read (they are counted in [`CarmenLog::ignored`]).
//!
//! Readings at or beyond the maximum range are no-returns: the `--max-range` the caller gives,
//! else the log's `robot_front_laser_max`, else [`DEFAULT_MAX_RANGE`] (these logs write 81.91
//! for "no return"). Time stamps are the logger's (the last field), which is what label files
//! refer to.

use std::collections::BTreeMap;
use std::path::Path;

use placekit_core::Result;

use super::{
    field, ranges, read_text, scan_from, split_fields, LineErrors, ReadOptions, SkippedLine,
};
use crate::scan::{Pose, Scan, ScanGeometry};

/// Maximum range assumed for a front laser when the log does not say: the SICK LMS's 81.91
/// m "no return" code in the Radish logs falls at or beyond it.
pub const DEFAULT_MAX_RANGE: f32 = 81.9;

/// One odometry message.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Odometry {
    /// The odometry pose.
    pub pose: Pose,
    /// Logger time stamp (seconds).
    pub timestamp: f64,
}

/// What a CARMEN log holds.
#[derive(Clone, Debug, Default)]
pub struct CarmenLog {
    /// Laser scans in log order (FLASER and ROBOTLASER1).
    pub scans: Vec<Scan>,
    /// Odometry messages in log order.
    pub odometry: Vec<Odometry>,
    /// Messages of other types and how many of each were passed over.
    pub ignored: BTreeMap<String, usize>,
    /// Lines a lenient read skipped.
    pub skipped: Vec<SkippedLine>,
}

/// Reading options of a CARMEN log.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CarmenOptions {
    /// Skip bad lines instead of failing.
    pub read: ReadOptions,
    /// Maximum range of the front laser (overrides the log's `robot_front_laser_max`).
    pub max_range: Option<f32>,
}

/// CARMEN's angular resolution for a front laser of `n` beams over 180 degrees.
pub fn flaser_step(n: usize) -> f32 {
    let deg = match n {
        180 | 181 => 1.0,
        360 | 361 => 0.5,
        720 | 721 => 0.25,
        n => 180.0 / (n.max(2) - 1) as f32,
    };
    deg.to_radians()
}

/// Reads a CARMEN log (`.gz` transparently).
pub fn read(path: &Path, options: CarmenOptions) -> Result<CarmenLog> {
    let text = read_text(path)?;
    parse(&text, path, options)
}

/// Parses a CARMEN log's text; `path` names it in errors.
pub fn parse(text: &str, path: &Path, options: CarmenOptions) -> Result<CarmenLog> {
    let mut errors = LineErrors::new(path, options.read);
    let mut log = CarmenLog::default();
    let mut front_max = options.max_range;
    let mut fields = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line_no = i + 1;
        split_fields(line, &mut fields);
        let Some(&kind) = fields.first() else {
            continue;
        };
        if kind.starts_with('#') {
            continue;
        }
        match kind {
            "PARAM" => {
                if options.max_range.is_none() && fields.get(1) == Some(&"robot_front_laser_max") {
                    if let Some(v) =
                        errors.check(line_no, field::<f32>(&fields, 2, "the maximum range"))?
                    {
                        front_max = Some(v);
                    }
                }
            }
            "FLASER" => {
                let max = front_max.unwrap_or(DEFAULT_MAX_RANGE);
                if let Some(s) = errors.check(line_no, parse_flaser(&fields, max))? {
                    log.scans.push(s);
                }
            }
            "ROBOTLASER1" => {
                if let Some(s) = errors.check(line_no, parse_robotlaser(&fields))? {
                    log.scans.push(s);
                }
            }
            "ODOM" => {
                if let Some(o) = errors.check(line_no, parse_odom(&fields))? {
                    log.odometry.push(o);
                }
            }
            // A message kind is a short word; a longer "kind" is a damaged line, counted by
            // its start (a 400 KB word must not become a 400 KB note).
            other => {
                let kind: String = other.chars().take(32).collect();
                *log.ignored.entry(kind).or_default() += 1
            }
        }
    }
    log.skipped = errors.skipped;
    Ok(log)
}

fn parse_flaser(fields: &[&str], max_range: f32) -> std::result::Result<Scan, String> {
    let n: usize = field(fields, 1, "the beam count")?;
    if n == 0 || n > 100_000 {
        return Err(format!("beam count {n}: expected 1 to 100000"));
    }
    let expected = n + 11;
    if fields.len() != expected {
        return Err(format!(
            "FLASER with {n} beams has {expected} fields; this line has {}",
            fields.len()
        ));
    }
    let r = ranges(fields, 2, n)?;
    let at = 2 + n;
    let pose = Pose::new(
        field(fields, at, "x")?,
        field(fields, at + 1, "y")?,
        field(fields, at + 2, "theta")?,
    );
    let timestamp: f64 = field(fields, expected - 1, "the logger time stamp")?;
    let geometry = ScanGeometry {
        beams: n,
        start_angle: -std::f32::consts::FRAC_PI_2,
        angle_step: flaser_step(n),
        max_range,
    };
    scan_from(r, geometry, timestamp, pose)
}

fn parse_robotlaser(fields: &[&str]) -> std::result::Result<Scan, String> {
    let start: f32 = field(fields, 2, "the start angle")?;
    let resolution: f32 = field(fields, 4, "the angular resolution")?;
    let max_range: f32 = field(fields, 5, "the maximum range")?;
    let n: usize = field(fields, 8, "the beam count")?;
    if n == 0 || n > 100_000 {
        return Err(format!("beam count {n}: expected 1 to 100000"));
    }
    let r = ranges(fields, 9, n)?;
    let m: usize = field(fields, 9 + n, "the remission count")?;
    if m > 100_000 {
        return Err(format!("remission count {m}: expected at most 100000"));
    }
    let at = 10 + n + m;
    let expected = at + 14;
    if fields.len() != expected {
        return Err(format!(
            "ROBOTLASER1 with {n} beams and {m} remissions has {expected} fields; this line has {}",
            fields.len()
        ));
    }
    let pose = Pose::new(
        field(fields, at, "laser x")?,
        field(fields, at + 1, "laser y")?,
        field(fields, at + 2, "laser theta")?,
    );
    let timestamp: f64 = field(fields, expected - 1, "the logger time stamp")?;
    let geometry = ScanGeometry {
        beams: n,
        start_angle: start,
        angle_step: resolution,
        max_range,
    };
    scan_from(r, geometry, timestamp, pose)
}

fn parse_odom(fields: &[&str]) -> std::result::Result<Odometry, String> {
    if fields.len() != 10 {
        return Err(format!(
            "ODOM has 10 fields; this line has {}",
            fields.len()
        ));
    }
    Ok(Odometry {
        pose: Pose::new(
            field(fields, 1, "x")?,
            field(fields, 2, "y")?,
            field(fields, 3, "theta")?,
        ),
        timestamp: super::finite_time(field(fields, 9, "the logger time stamp")?)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const LOG: &str = "# a comment\n\
PARAM robot_front_laser_max 80.99 nohost 0\n\
ODOM 0.1 0.2 0.3 0 0 0 1.0 host 1.0\n\
FLASER 3 1.5 81.91 2.25 10 20 0.5 9 19 0.4 2.0 host 2.5\n\
NEFF 371 360\n\
ROBOTLASER1 0 -1.5 3.0 1.5 30 0.01 0 3 1 2 3 0 1 2 0.1 1 2 0.1 0 0 0 0 0 3.0 host 3.5\n";

    #[test]
    fn reads_flaser_robotlaser_and_odometry() {
        let log = parse(LOG, Path::new("t.log"), CarmenOptions::default()).unwrap();
        assert_eq!(log.scans.len(), 2);
        assert_eq!(log.odometry.len(), 1);
        assert_eq!(log.ignored.get("NEFF"), Some(&1));
        let f = &log.scans[0];
        assert_eq!(f.ranges()[0], 1.5);
        assert!(f.ranges()[1].is_infinite(), "81.91 >= 80.99 is a no-return");
        assert_eq!(f.timestamp, 2.5);
        assert_eq!(f.pose, Some(Pose::new(10.0, 20.0, 0.5)));
        assert!((f.geometry().start_angle + std::f32::consts::FRAC_PI_2).abs() < 1e-6);
        let r = &log.scans[1];
        assert_eq!(r.len(), 3);
        assert!((r.geometry().angle_step - 1.5).abs() < 1e-6);
        assert_eq!(r.pose, Some(Pose::new(1.0, 2.0, 0.1)));
    }

    #[test]
    fn bad_lines_are_named_or_skipped() {
        let bad = "FLASER 3 1 2 x 0 0 0 0 0 0 1 h 1\nFLASER 3 1 2 3 0 0 0 0 0 0 1 h\nFLASER 2 1 nan 0 0 0 0 0 0 1 h 1\nFLASER 2 1 -2 0 0 0 0 0 0 1 h 1\nFLASER 2 1 2 0 0 0 0 0 0 1 h 1\n";
        let e = parse(bad, Path::new("b.log"), CarmenOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("b.log:1") && e.contains("`x`"), "{e}");
        let lenient = CarmenOptions {
            read: ReadOptions { lenient: true },
            ..CarmenOptions::default()
        };
        let log = parse(bad, Path::new("b.log"), lenient).unwrap();
        assert_eq!(log.scans.len(), 1);
        assert_eq!(
            log.skipped.iter().map(|s| s.line).collect::<Vec<_>>(),
            vec![1, 2, 3, 4]
        );
        assert!(
            log.skipped[2].message.contains("NaN"),
            "{:?}",
            log.skipped[2]
        );
    }

    #[test]
    fn time_stamps_must_be_finite_and_long_garbage_is_not_echoed() {
        for stamp in ["nan", "inf", "-inf"] {
            let line = format!("FLASER 2 1 2 0 0 0 0 0 0 1 h {stamp}\n");
            let e = parse(&line, Path::new("t.log"), CarmenOptions::default())
                .unwrap_err()
                .to_string();
            assert!(
                e.contains("t.log:1") && e.contains("not a finite number"),
                "{e}"
            );
        }
        let e = parse(
            "ODOM 0 0 0 0 0 0 1 h nan\n",
            Path::new("o.log"),
            CarmenOptions::default(),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("o.log:1") && e.contains("not a finite number"),
            "{e}"
        );
        let garbage = "x".repeat(400_000);
        let line = format!("FLASER 2 1 {garbage} 0 0 0 0 0 0 1 h 1\n");
        let e = parse(&line, Path::new("g.log"), CarmenOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.len() < 1000 && e.contains("g.log:1"), "{} bytes", e.len());
        let log = parse(
            &format!("{garbage}\n"),
            Path::new("g.log"),
            CarmenOptions::default(),
        )
        .unwrap();
        assert!(log.ignored.keys().all(|k| k.len() <= 32));
    }
}
