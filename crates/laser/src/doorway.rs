//! Doorways from the scan's own geometry (issue 27, item 6): where the robot passes through a
//! narrow opening, the place has probably changed, so a temporal integrator may restart there
//! instead of waiting for its evidence to say so (Wu et al. 2009 name door detection as the
//! way to find place boundaries; Mozos et al. 2005 learn a doorway class, which needs
//! labelled doorways).
//!
//! The free width across the robot ([`passage_width`]): on each side, the nearest return's
//! lateral distance among the beams within `side_degrees` of the perpendicular (±90°), a
//! no-return counting as the sensor's range; left plus right. A doorway (0.7-0.9 m) is far
//! narrower than a room and usually narrower than a corridor. [`door_crossings`] marks the
//! first scan after a stretch of scans narrower than `max_width`: the robot has come out of
//! the opening, into what is probably another place.

use serde::{Deserialize, Serialize};

use crate::scan::Scan;

/// How a doorway is recognised.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DoorParams {
    /// The widest opening taken for a doorway, metres. By default 1.0 (doors are 0.7-0.9 m).
    pub max_width: f32,
    /// Beams within this many degrees of each perpendicular measure the side's clearance. By
    /// default 20.
    pub side_degrees: f32,
}

impl Default for DoorParams {
    fn default() -> Self {
        DoorParams {
            max_width: 1.0,
            side_degrees: 20.0,
        }
    }
}

/// The free width across the robot at `scan` (metres), or `None` when the scan's fan does not
/// reach both perpendiculars (a forward-looking 180° scanner reaches them at its edges).
pub fn passage_width(scan: &Scan, params: &DoorParams) -> Option<f32> {
    let half = std::f32::consts::FRAC_PI_2;
    let window = params.side_degrees.to_radians();
    let max = scan.geometry().max_range;
    let side = |sign: f32| -> Option<f32> {
        let mut nearest: Option<f32> = None;
        for (i, &r) in scan.ranges().iter().enumerate() {
            let a = scan.angle(i);
            if (a - sign * half).abs() <= window {
                let r = if r.is_finite() { r } else { max };
                let lateral = r * a.sin().abs();
                nearest = Some(nearest.map_or(lateral, |n: f32| n.min(lateral)));
            }
        }
        nearest
    };
    Some(side(1.0)? + side(-1.0)?)
}

/// Per scan, whether it is the first after a passage through a doorway (a run of scans of
/// [`passage_width`] under `max_width`, followed by a wider one).
pub fn door_crossings(scans: &[&Scan], params: &DoorParams) -> Vec<bool> {
    let mut inside = false;
    scans
        .iter()
        .map(|s| {
            let narrow = passage_width(s, params).is_some_and(|w| w < params.max_width);
            let crossed = inside && !narrow;
            inside = narrow;
            crossed
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scan::ScanGeometry;

    /// A 360-beam scan (1° apart from -180°) in a passage `left` + `right` metres wide, walls
    /// parallel to the heading, open ahead and behind.
    fn in_passage(left: f32, right: f32) -> Scan {
        let g = ScanGeometry {
            beams: 360,
            start_angle: -std::f32::consts::PI,
            angle_step: std::f32::consts::PI / 180.0,
            max_range: 5.6,
        };
        let ranges = (0..360)
            .map(|i| {
                let a = g.start_angle + i as f32 * g.angle_step;
                let d = if a.sin() > 0.0 { left } else { right };
                let r = d / a.sin().abs();
                if r.is_finite() && r < 5.6 {
                    r
                } else {
                    f32::INFINITY
                }
            })
            .collect();
        Scan::new(ranges, g, 0.0, None).unwrap()
    }

    #[test]
    fn the_width_across_the_robot_is_that_of_its_passage() {
        let p = DoorParams::default();
        let w = passage_width(&in_passage(0.4, 0.45), &p).unwrap();
        assert!((w - 0.85).abs() < 1e-3, "{w}");
        let room = passage_width(&in_passage(2.0, 1.5), &p).unwrap();
        assert!((room - 3.5).abs() < 1e-2, "{room}");
        // A scanner looking 60° either side of ahead sees neither perpendicular.
        let g = ScanGeometry {
            beams: 121,
            start_angle: -std::f32::consts::FRAC_PI_3,
            angle_step: std::f32::consts::PI / 180.0,
            max_range: 5.6,
        };
        let narrow = Scan::new(vec![1.0; 121], g, 0.0, None).unwrap();
        assert_eq!(passage_width(&narrow, &p), None);
    }

    #[test]
    fn a_crossing_is_the_first_scan_out_of_a_doorway() {
        let (room, door) = (in_passage(1.5, 1.5), in_passage(0.4, 0.4));
        let walk = [&room, &room, &door, &door, &room, &room, &door, &room];
        let crossed = door_crossings(&walk, &DoorParams::default());
        assert_eq!(
            crossed,
            [false, false, false, false, true, false, false, true]
        );
    }
}
