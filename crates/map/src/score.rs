//! A segmentation scored against ground-truth rooms as ipa_room_segmentation's
//! `evaluation_segmentation.cpp` scores it (Bormann et al. 2016, section IV): segments and
//! rooms of 100 cells or fewer are left out; a ground-truth room's recall is the largest
//! share of it one segment covers, a segment's precision the largest share of it one room
//! covers. The paper's table reports the averages over rooms and over segments ("micro" in
//! the code); the pooled ratios ("macro": all best overlaps over all cells) come beside them.

use placekit_core::{Error, Result};

use crate::ipa::{drop_small, MIN_PIXELS};

/// How well a segmentation matches the ground truth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmentationScore {
    /// The mean over ground-truth rooms of each one's recall.
    pub recall: f64,
    /// The mean over segments of each one's precision.
    pub precision: f64,
    /// All rooms' best overlaps over all rooms' cells.
    pub recall_pooled: f64,
    /// All segments' best overlaps over all segments' cells.
    pub precision_pooled: f64,
    /// Ground-truth rooms scored.
    pub rooms: usize,
    /// Segments scored.
    pub segments: usize,
}

/// Scores `segments` (a label per cell, 0 = none) against `truth` (the same, rooms
/// 1..=`rooms`), both over the same cells.
pub fn score(segments: &[u32], truth: &[u32]) -> Result<SegmentationScore> {
    if segments.len() != truth.len() {
        return Err(Error::InvalidData(format!(
            "a segmentation of {} cells against a ground truth of {}: the maps differ in size",
            segments.len(),
            truth.len()
        )));
    }
    let count = |labels: &[u32]| {
        let n = labels.iter().copied().max().unwrap_or(0) as usize;
        let mut s = vec![0usize; n + 1];
        for &l in labels {
            s[l as usize] += 1;
        }
        s
    };
    let (seg, n_seg) = drop_small(segments, &count(segments), MIN_PIXELS);
    let (gt, n_gt) = drop_small(truth, &count(truth), MIN_PIXELS);
    if n_gt == 0 {
        return Err(Error::InvalidData(
            "the ground truth has no room of more than 100 cells".into(),
        ));
    }
    let mut overlap = vec![0usize; (n_seg + 1) * (n_gt + 1)];
    for (&s, &g) in seg.iter().zip(&gt) {
        overlap[s as usize * (n_gt + 1) + g as usize] += 1;
    }
    let (seg_size, gt_size) = (count(&seg), count(&gt));
    let at = |s: usize, g: usize| overlap[s * (n_gt + 1) + g];
    let (mut recall, mut recall_hits) = (0.0, 0usize);
    for (g, &size) in gt_size.iter().enumerate().skip(1) {
        let best = (1..=n_seg).map(|s| at(s, g)).max().unwrap_or(0);
        recall += best as f64 / size as f64;
        recall_hits += best;
    }
    let (mut precision, mut precision_hits) = (0.0, 0usize);
    for (s, &size) in seg_size.iter().enumerate().skip(1) {
        let best = (1..=n_gt).map(|g| at(s, g)).max().unwrap_or(0);
        precision += best as f64 / size as f64;
        precision_hits += best;
    }
    let seg_cells: usize = seg_size.iter().skip(1).sum();
    let gt_cells: usize = gt_size.iter().skip(1).sum();
    Ok(SegmentationScore {
        recall: recall / n_gt as f64,
        // No segment at all: nothing claimed, nothing wrong (ipa divides by zero here).
        precision: if n_seg == 0 {
            0.0
        } else {
            precision / n_seg as f64
        },
        recall_pooled: recall_hits as f64 / gt_cells as f64,
        precision_pooled: if seg_cells == 0 {
            0.0
        } else {
            precision_hits as f64 / seg_cells as f64
        },
        rooms: n_gt,
        segments: n_seg,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two rooms of 200 cells side by side.
    fn truth() -> Vec<u32> {
        (0..400).map(|i| if i % 20 < 10 { 1 } else { 2 }).collect()
    }

    #[test]
    fn the_truth_scores_one() {
        let t = truth();
        let s = score(&t, &t).unwrap();
        assert_eq!(
            (s.recall, s.precision, s.rooms, s.segments),
            (1.0, 1.0, 2, 2)
        );
    }

    #[test]
    fn one_segment_over_both_rooms_has_full_recall_and_half_precision() {
        let t = truth();
        let s = score(&vec![7; 400], &t).unwrap();
        assert_eq!(s.recall, 1.0);
        assert_eq!(s.precision, 0.5);
        assert_eq!(s.precision_pooled, 0.5);
    }

    #[test]
    fn over_segmentation_costs_recall_and_tiny_segments_are_left_out() {
        let t = truth();
        // Room 1 cut in two (100 + 100 cells: 100 or fewer are dropped, so one is 101).
        let s: Vec<u32> = (0..400)
            .map(|i| match (i % 20 < 10, i / 20 < 10) {
                (true, true) => 1,
                (true, false) => 3,
                _ => 2,
            })
            .collect();
        let r = score(&s, &t).unwrap();
        // Both halves have exactly 100 cells: not segments; room 1's recall is 0.
        assert_eq!(r.segments, 1);
        assert_eq!(r.recall, 0.5);
        assert_eq!(r.precision, 1.0);
    }

    #[test]
    fn maps_of_different_sizes_are_an_error() {
        assert!(score(&[1; 10], &[1; 11]).is_err());
    }
}
