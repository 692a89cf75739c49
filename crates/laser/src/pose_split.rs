//! A recording cut in two by a line through the map: the scans whose pose lies on one side.
//!
//! Uršič et al. (2013, Sec. 5) and Mozos et al. (2005, Sec. V) train on one part of a building
//! and test on the other. `AXIS:VALUE` (`x:median`, `y:12.5`) names the line: the scans with
//! the pose coordinate below VALUE are one part ([`Side::Below`]), the rest the other.
//! Both types read and print that text ([`FromStr`] and [`Display`](fmt::Display)
//! round-trip), so the CLI, the Python package and configuration files speak the same
//! language.

use std::fmt;
use std::str::FromStr;

use crate::scan_set::ScanSet;
use crate::Scan;
use placekit_core::{Error, Result};

/// The pose coordinate a split compares.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    /// The map's x.
    X,
    /// The map's y.
    Y,
}

/// Where the line lies on its axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SplitAt {
    /// The median coordinate of the scans (half below, half above).
    Median,
    /// A coordinate in metres.
    Value(f64),
}

/// A line through the map: `AXIS:VALUE`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoseSplit {
    /// The coordinate compared.
    pub axis: Axis,
    /// The line's coordinate.
    pub at: SplitAt,
}

/// One side of a [`PoseSplit`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Side {
    /// Coordinates below the line.
    #[default]
    Below,
    /// Coordinates at or above it.
    Above,
}

impl Side {
    /// The other side.
    pub fn other(self) -> Side {
        match self {
            Side::Below => Side::Above,
            Side::Above => Side::Below,
        }
    }
}

impl FromStr for PoseSplit {
    type Err = Error;

    fn from_str(s: &str) -> Result<PoseSplit> {
        let bad = |m: String| Error::param("split", format!("`{s}`: {m}"));
        let (axis, value) = s
            .split_once(':')
            .ok_or_else(|| bad("expected x:VALUE, y:VALUE, x:median".into()))?;
        let axis = match axis {
            "x" => Axis::X,
            "y" => Axis::Y,
            _ => return Err(bad("the axis is x or y".into())),
        };
        let at = match value {
            "median" => SplitAt::Median,
            v => match v.parse::<f64>() {
                Ok(c) if c.is_finite() => SplitAt::Value(c),
                _ => return Err(bad(format!("`{v}` is not a coordinate"))),
            },
        };
        Ok(PoseSplit { axis, at })
    }
}

impl fmt::Display for PoseSplit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let axis = match self.axis {
            Axis::X => "x",
            Axis::Y => "y",
        };
        match self.at {
            SplitAt::Median => write!(f, "{axis}:median"),
            SplitAt::Value(v) => write!(f, "{axis}:{v}"),
        }
    }
}

impl FromStr for Side {
    type Err = Error;

    fn from_str(s: &str) -> Result<Side> {
        match s {
            "below" => Ok(Side::Below),
            "above" => Ok(Side::Above),
            other => Err(Error::param(
                "part",
                format!("`{other}`: expected below or above"),
            )),
        }
    }
}

impl fmt::Display for Side {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Side::Below => "below",
            Side::Above => "above",
        })
    }
}

impl PoseSplit {
    fn coordinate(&self, s: &Scan) -> Option<f64> {
        let p = s.pose?;
        Some(match self.axis {
            Axis::X => p.x,
            Axis::Y => p.y,
        })
    }

    /// The line's coordinate for `set` (the median of its scans' coordinates, or the value).
    pub fn line(&self, set: &ScanSet) -> Result<f64> {
        let mut coords: Vec<f64> = set
            .scans
            .iter()
            .filter_map(|s| self.coordinate(s))
            .collect();
        if coords.len() != set.len() || coords.is_empty() {
            return Err(Error::param(
                "split",
                format!("{self} needs a pose for every scan"),
            ));
        }
        Ok(match self.at {
            SplitAt::Median => {
                coords.sort_by(f64::total_cmp);
                coords[coords.len() / 2]
            }
            SplitAt::Value(v) => v,
        })
    }

    /// The scans of `set` on `side` of the line, in order (an error if there are none).
    pub fn part(&self, set: &ScanSet, side: Side) -> Result<ScanSet> {
        let at = self.line(set)?;
        let below = side == Side::Below;
        let keep: Vec<usize> = (0..set.len())
            .filter(|&i| {
                self.coordinate(&set.scans[i])
                    .is_some_and(|c| (c < at) == below)
            })
            .collect();
        if keep.is_empty() {
            return Err(Error::param(
                "split",
                format!("{self} --part {side} keeps no scan"),
            ));
        }
        Ok(set.select(&keep))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scan::Pose;

    #[test]
    fn splits_and_sides_read_what_they_print() {
        for text in ["x:median", "y:median", "x:12.5", "y:-3", "x:0"] {
            let s: PoseSplit = text.parse().unwrap();
            assert_eq!(s.to_string(), text);
            assert_eq!(s.to_string().parse::<PoseSplit>().unwrap(), s);
        }
        for side in [Side::Below, Side::Above] {
            assert_eq!(side.to_string().parse::<Side>().unwrap(), side);
            assert_eq!(side.other().other(), side);
        }
        for bad in ["x", "z:1", "x:", "x:abc", "x:NaN", "x:inf", ":3"] {
            let e = bad.parse::<PoseSplit>().unwrap_err().to_string();
            assert!(e.contains(bad), "{e}");
        }
        assert!("left"
            .parse::<Side>()
            .unwrap_err()
            .to_string()
            .contains("below or above"));
    }

    fn set(xs: &[Option<f64>]) -> ScanSet {
        let g = crate::ScanGeometry {
            beams: 4,
            start_angle: -1.0,
            angle_step: 0.5,
            max_range: 10.0,
        };
        let mut set = ScanSet::default();
        set.groups.push("log".into());
        for (i, x) in xs.iter().enumerate() {
            let pose = x.map(|x| Pose::new(x, -x, 0.0));
            set.scans
                .push(Scan::new(vec![1.0; 4], g, i as f64, pose).unwrap());
            set.labels.push(Some("room".into()));
            set.group.push(0);
        }
        set
    }

    #[test]
    fn the_two_parts_cover_the_set_at_the_median_or_a_value() {
        let s = set(&[Some(4.0), Some(1.0), Some(3.0), Some(2.0), Some(5.0)]);
        let times = |p: &ScanSet| p.scans.iter().map(|s| s.timestamp).collect::<Vec<_>>();
        let median: PoseSplit = "x:median".parse().unwrap();
        assert_eq!(median.line(&s).unwrap(), 3.0);
        assert_eq!(times(&median.part(&s, Side::Below).unwrap()), [1.0, 3.0]);
        assert_eq!(
            times(&median.part(&s, Side::Above).unwrap()),
            [0.0, 2.0, 4.0]
        );
        let y: PoseSplit = "y:-1.5".parse().unwrap();
        assert_eq!(
            times(&y.part(&s, Side::Below).unwrap()),
            [0.0, 2.0, 3.0, 4.0]
        );
        let far: PoseSplit = "x:100".parse().unwrap();
        assert!(far
            .part(&s, Side::Above)
            .unwrap_err()
            .to_string()
            .contains("keeps no scan"));
        let unposed = set(&[Some(1.0), None]);
        assert!(median
            .part(&unposed, Side::Below)
            .unwrap_err()
            .to_string()
            .contains("needs a pose for every scan"));
    }
}
