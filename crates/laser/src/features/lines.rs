//! The line feature of Mozos, Stachniss & Burgard (2005, Sec. IV-A, after Sack & Burgard
//! 2004): how many of a scan's beams lie on straight lines extracted from it, and how many
//! lines there are.
//!
//! Lines are extracted by split-and-merge (iterative end-point fit): the returns, in beam
//! order, are cut into runs wherever neighbours are farther apart than [`LineParams::gap`];
//! a run is split at its point farthest from the chord between its end points while that
//! distance exceeds [`LineParams::tolerance`]; a piece with at least
//! [`LineParams::min_points`] returns and [`LineParams::min_length`] between its ends is a
//! line; neighbouring lines of one run whose union still fits within the tolerance are
//! merged. The paper gives no thresholds; placekit's are those of a SICK or Hokuyo indoors
//! (5 cm, 30 cm gaps, 5 points, 30 cm).

use serde::{Deserialize, Serialize};

/// Line extraction settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LineParams {
    /// Largest distance of a point from its line (metres). By default, 0.05.
    pub tolerance: f64,
    /// Neighbouring returns farther apart than this are not on one line (metres). By
    /// default, 0.3.
    pub gap: f64,
    /// Fewest returns on a line. By default, 5.
    pub min_points: usize,
    /// Shortest line, end to end (metres). By default, 0.3.
    pub min_length: f64,
}

impl Default for LineParams {
    fn default() -> Self {
        LineParams {
            tolerance: 0.05,
            gap: 0.3,
            min_points: 5,
            min_length: 0.3,
        }
    }
}

/// The names of the line features, in order.
pub(crate) const LINE_FEATURE_NAMES: &[&str] = &["beams_on_lines", "lines"];

/// The distance of `p` from the line through `a` and `b` (from `a` when they coincide).
fn distance_to_chord(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len = (dx * dx + dy * dy).sqrt();
    if len < 1e-12 {
        return ((p.0 - a.0).powi(2) + (p.1 - a.1).powi(2)).sqrt();
    }
    ((p.0 - a.0) * dy - (p.1 - a.1) * dx).abs() / len
}

/// Whether every point of `pts` lies within `tolerance` of the chord of its end points.
fn fits(pts: &[(f64, f64)], tolerance: f64) -> bool {
    let (a, b) = (pts[0], pts[pts.len() - 1]);
    pts.iter().all(|&p| distance_to_chord(p, a, b) <= tolerance)
}

/// The lines of one run of points as (first, last) index pairs, inclusive, in order.
fn split(pts: &[(f64, f64)], p: &LineParams) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut stack = vec![(0, pts.len() - 1)];
    while let Some((lo, hi)) = stack.pop() {
        if hi + 1 - lo < p.min_points.max(2) {
            continue;
        }
        let (a, b) = (pts[lo], pts[hi]);
        let (far, d) = (lo + 1..hi).fold((lo, 0.0), |best, i| {
            let d = distance_to_chord(pts[i], a, b);
            if d > best.1 {
                (i, d)
            } else {
                best
            }
        });
        if d > p.tolerance {
            // The right half first on the stack: the left is popped first, in order.
            stack.push((far, hi));
            stack.push((lo, far));
        } else {
            let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
            if len >= p.min_length {
                out.push((lo, hi));
            }
        }
    }
    // Merge neighbours (sharing their split point or adjacent) that still fit as one.
    let mut merged: Vec<(usize, usize)> = Vec::with_capacity(out.len());
    for seg in out {
        match merged.last_mut() {
            Some(last) if seg.0 <= last.1 + 1 && fits(&pts[last.0..=seg.1], p.tolerance) => {
                last.1 = seg.1;
            }
            _ => merged.push(seg),
        }
    }
    merged
}

/// Appends (beams on lines, lines) of the returns `pts` (in beam order; no-returns left out)
/// to `out`.
pub(crate) fn line_features(pts: &[(f64, f64)], p: &LineParams, out: &mut Vec<f64>) {
    let (mut beams, mut lines) = (0usize, 0usize);
    let mut start = 0;
    for i in 1..=pts.len() {
        let cut = i == pts.len() || {
            let (a, b) = (pts[i - 1], pts[i]);
            (a.0 - b.0).powi(2) + (a.1 - b.1).powi(2) > p.gap * p.gap
        };
        if cut {
            let mut last = None;
            for (lo, hi) in split(&pts[start..i], p) {
                // A split point is shared by two pieces that were not merged: count it once.
                beams += hi + 1 - lo - usize::from(last == Some(lo));
                lines += 1;
                last = Some(hi);
            }
            start = i;
        }
    }
    out.extend([beams as f64, lines as f64]);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(pts: &[(f64, f64)]) -> (f32, f32) {
        let mut out = Vec::new();
        line_features(pts, &LineParams::default(), &mut out);
        (out[0] as f32, out[1] as f32)
    }

    #[test]
    fn a_straight_wall_is_one_line_of_all_its_points() {
        let wall: Vec<(f64, f64)> = (0..40).map(|i| (-1.0 + 0.05 * i as f64, 2.0)).collect();
        assert_eq!(run(&wall), (40.0, 1.0));
    }

    #[test]
    fn a_corner_is_two_lines_and_noise_within_tolerance_does_not_split() {
        let mut pts: Vec<(f64, f64)> = (0..30)
            .map(|i| (0.05 * i as f64, 2.0 + 0.01 * (i % 2) as f64))
            .collect();
        pts.extend((1..30).map(|i| (1.45, 2.0 - 0.05 * i as f64)));
        // 59 points, the corner's shared by both lines and counted once.
        assert_eq!(run(&pts), (59.0, 2.0));
    }

    #[test]
    fn scattered_points_and_gaps_make_no_lines() {
        // Clutter: a zig-zag whose every point is off the chord by more than the tolerance.
        let zig: Vec<(f64, f64)> = (0..30)
            .map(|i| (0.05 * i as f64, if i % 2 == 0 { 1.0 } else { 1.2 }))
            .collect();
        assert_eq!(run(&zig), (0.0, 0.0));
        // Points 0.5 m apart: every run is one point.
        let sparse: Vec<(f64, f64)> = (0..10).map(|i| (0.5 * i as f64, 1.0)).collect();
        assert_eq!(run(&sparse), (0.0, 0.0));
    }
}
