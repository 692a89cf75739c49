//! A category per room from the frames seen in it (issue 28, item 3; beyond the four papers,
//! which decide per scan or per recorded room, never per room of a map).
//!
//! Every frame with a pose (a scan of a corrected log, a simulated scan, a camera frame with
//! the robot's pose) lands in the room of the map its pose falls in and adds its per-class
//! posterior to that room's evidence. A room's category is then decided from its evidence
//! by one of three rules ([`Aggregation`]): the mean of the posteriors (a soft vote, the
//! default: consecutive frames of one room are near-copies, so the product of their
//! posteriors, which assumes them independent, is over-confident by hundreds of nats and
//! lets one stretch of confident errors decide), the majority of per-frame decisions, or the
//! product (the sum of log-posteriors, the naive Bayes reading). The confidence is the
//! winning class's share of the room's evidence over the classes a room may take (a
//! `doorway` place class, for instance, is a frame's category but never a room's).
//!
//! The same accumulator serves a whole run (offline, every frame before any decision) and a
//! stream (online: the room's category so far, after each frame).

use placekit_core::{Error, Result};

use crate::grid::OccupancyGrid;
use crate::room_map::RoomMap;

/// How a room's frames decide its category.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Aggregation {
    /// The mean of the frames' posteriors (a soft vote).
    #[default]
    MeanPosterior,
    /// The majority of the frames' decisions (arg max of each posterior).
    Vote,
    /// The product of the posteriors (the sum of their logarithms).
    Product,
}

impl Aggregation {
    /// Every rule, for ablations.
    pub const ALL: [Aggregation; 3] = [
        Aggregation::MeanPosterior,
        Aggregation::Vote,
        Aggregation::Product,
    ];

    /// Its name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Aggregation::MeanPosterior => "mean",
            Aggregation::Vote => "vote",
            Aggregation::Product => "product",
        }
    }

    /// The rule named `s` (`mean`, `vote`, `product`).
    pub fn parse(s: &str) -> Result<Aggregation> {
        Aggregation::ALL
            .into_iter()
            .find(|a| a.name() == s)
            .ok_or_else(|| {
                Error::param(
                    "room-decision",
                    format!("`{s}`: one of mean, vote, product"),
                )
            })
    }
}

/// A room's decided category.
#[derive(Clone, Debug, PartialEq)]
pub struct RoomCategory {
    /// The room's id.
    pub room: u32,
    /// The class index decided.
    pub class: usize,
    /// Its share of the room's evidence, in (0, 1].
    pub confidence: f64,
    /// How many frames the room saw.
    pub frames: usize,
    /// The room's belief over the classes (0 for the classes a room may not take), summing
    /// to one.
    pub belief: Vec<f64>,
}

/// The evidence of every room of a map, frame by frame.
#[derive(Clone, Debug)]
pub struct RoomEvidence {
    classes: usize,
    /// Per room (index = id, 0 unused) and class: the sum of posteriors, of votes and of
    /// log-posteriors.
    mean: Vec<f64>,
    votes: Vec<f64>,
    log: Vec<f64>,
    frames: Vec<usize>,
}

/// The smallest posterior the product reads (a frame that rules a class out entirely would
/// otherwise rule it out for the room whatever every other frame says).
const FLOOR: f64 = 1e-12;

impl RoomEvidence {
    /// No evidence yet for `rooms` rooms (ids 1..=`rooms`) over `classes` classes.
    pub fn new(rooms: usize, classes: usize) -> Result<RoomEvidence> {
        if classes == 0 {
            return Err(Error::param("classes", "a room category needs classes"));
        }
        let n = (rooms + 1) * classes;
        Ok(RoomEvidence {
            classes,
            mean: vec![0.0; n],
            votes: vec![0.0; n],
            log: vec![0.0; n],
            frames: vec![0; rooms + 1],
        })
    }

    /// The number of classes.
    pub fn classes(&self) -> usize {
        self.classes
    }

    /// The number of rooms.
    pub fn rooms(&self) -> usize {
        self.frames.len() - 1
    }

    /// Adds one frame's `posterior` (one probability per class) to `room`.
    pub fn add(&mut self, room: u32, posterior: &[f64]) -> Result<()> {
        self.add_many(room, posterior, 1)
    }

    /// Adds `frames` frames of the same `posterior` to `room` (a whole-room classifier's
    /// answer, for the frames it summarised).
    pub fn add_many(&mut self, room: u32, posterior: &[f64], frames: usize) -> Result<()> {
        self.add_counted(room, posterior, frames as f64, frames)
    }

    /// Adds one frame of another sensor whose evidence weighs `weight` frames (a camera
    /// frame beside the scans).
    pub fn add_weighted(&mut self, room: u32, posterior: &[f64], weight: f64) -> Result<()> {
        if !(weight.is_finite() && weight > 0.0) {
            return Err(Error::param("weight", format!("{weight}: a weight > 0")));
        }
        self.add_counted(room, posterior, weight, 1)
    }

    fn add_counted(&mut self, room: u32, posterior: &[f64], n: f64, frames: usize) -> Result<()> {
        let r = room as usize;
        if r == 0 || r >= self.frames.len() {
            return Err(Error::param(
                "room",
                format!("room {room} of a map of {} rooms", self.rooms()),
            ));
        }
        if posterior.len() != self.classes {
            return Err(Error::InvalidData(format!(
                "a posterior of {} classes for a map labelled with {}",
                posterior.len(),
                self.classes
            )));
        }
        if posterior.iter().any(|p| !(p.is_finite() && *p >= 0.0)) {
            return Err(Error::InvalidData(format!(
                "a frame's posterior {posterior:?} is not a probability per class"
            )));
        }
        let total: f64 = posterior.iter().sum();
        if total <= 0.0 {
            return Err(Error::InvalidData(
                "a frame's posterior sums to zero".into(),
            ));
        }
        let at = r * self.classes;
        let best = placekit_core::logspace::arg_max(posterior);
        for (c, &p) in posterior.iter().enumerate() {
            let p = p / total;
            self.mean[at + c] += n * p;
            self.log[at + c] += n * p.max(FLOOR).ln();
        }
        self.votes[at + best] += n;
        self.frames[r] += frames;
        Ok(())
    }

    /// How many frames `room` saw.
    pub fn frames(&self, room: u32) -> usize {
        self.frames.get(room as usize).copied().unwrap_or(0)
    }

    /// The category of `room` by `rule` over the classes `allowed` marks (all when empty);
    /// `None` when the room saw no frame.
    pub fn category(&self, room: u32, rule: Aggregation, allowed: &[bool]) -> Option<RoomCategory> {
        let frames = self.frames(room);
        if frames == 0 {
            return None;
        }
        let k = self.classes;
        let at = room as usize * k;
        let ok = |c: usize| allowed.is_empty() || allowed.get(c).copied().unwrap_or(false);
        let mut belief: Vec<f64> = match rule {
            Aggregation::MeanPosterior => self.mean[at..at + k].to_vec(),
            Aggregation::Vote => self.votes[at..at + k].to_vec(),
            Aggregation::Product => {
                let logs = &self.log[at..at + k];
                let top = (0..k)
                    .filter(|&c| ok(c))
                    .map(|c| logs[c])
                    .fold(f64::NEG_INFINITY, f64::max);
                logs.iter().map(|l| (l - top).exp()).collect()
            }
        };
        for (c, b) in belief.iter_mut().enumerate() {
            if !ok(c) {
                *b = 0.0;
            }
        }
        let total: f64 = belief.iter().sum();
        if total <= 0.0 {
            // Every frame voted for a class a room may not take: the soft evidence decides.
            return (rule == Aggregation::Vote)
                .then(|| self.category(room, Aggregation::MeanPosterior, allowed))
                .flatten();
        }
        belief.iter_mut().for_each(|b| *b /= total);
        let class = placekit_core::logspace::arg_max(&belief);
        Some(RoomCategory {
            room,
            class,
            confidence: belief[class],
            frames,
            belief,
        })
    }

    /// [`RoomEvidence::category`] of every room, in id order (`None` for rooms no frame saw).
    pub fn categories(&self, rule: Aggregation, allowed: &[bool]) -> Vec<Option<RoomCategory>> {
        (1..=self.rooms() as u32)
            .map(|r| self.category(r, rule, allowed))
            .collect()
    }
}

/// The room of the position (`x`, `y`), metres in `grid`'s frame: the room of its cell, else
/// of the nearest cell with a room within `reach` metres (a pose on a room's furniture, or
/// in a doorway's wall cells the segmentation gave to no room); `None` off the map or
/// farther from every room.
pub fn room_at(grid: &OccupancyGrid, rooms: &RoomMap, x: f64, y: f64, reach: f64) -> Option<u32> {
    let (cx, cy) = grid.cell_at(x, y)?;
    if let Some(r) = rooms.room_at(cx, cy) {
        return Some(r);
    }
    let max = (reach / grid.resolution).floor() as i64;
    let (cx, cy) = (cx as i64, cy as i64);
    let mut best: Option<(i64, u32)> = None;
    for dy in -max..=max {
        for dx in -max..=max {
            let d = dx * dx + dy * dy;
            if d > max * max || best.is_some_and(|(b, _)| b <= d) {
                continue;
            }
            let (x, y) = (cx + dx, cy + dy);
            if x < 0 || y < 0 {
                continue;
            }
            if let Some(r) = rooms.room_at(x as usize, y as usize) {
                best = Some((d, r));
            }
        }
    }
    best.map(|(_, r)| r)
}

/// The room a stream is in, frame by frame (issue 28, item 5): each frame's posterior added to
/// the room of its pose, the room's category so far, and an event when the robot enters
/// another room (across a doorway; a pose in no room keeps the current one).
#[derive(Clone, Debug)]
pub struct RoomTracker {
    grid: OccupancyGrid,
    rooms: RoomMap,
    evidence: RoomEvidence,
    rule: Aggregation,
    allowed: Vec<bool>,
    reach: f64,
    current: Option<u32>,
}

/// Where one frame was.
#[derive(Clone, Debug, PartialEq)]
pub struct RoomStep {
    /// The room the robot is in (the last one entered).
    pub room: Option<u32>,
    /// `Some(previous)` when this frame entered `room` (`previous` `None` at the first room).
    pub entered_from: Option<Option<u32>>,
    /// The room's category from the frames seen in it so far, this one included.
    pub category: Option<RoomCategory>,
}

impl RoomTracker {
    /// A tracker over `rooms` of `grid` for frames of `classes` classes, deciding by `rule`
    /// over the classes `allowed` marks (all when empty); a pose in no room's cell joins the
    /// nearest within `reach` metres.
    pub fn new(
        grid: OccupancyGrid,
        rooms: RoomMap,
        classes: usize,
        rule: Aggregation,
        allowed: Vec<bool>,
        reach: f64,
    ) -> Result<RoomTracker> {
        if rooms.width() != grid.width() || rooms.height() != grid.height() {
            return Err(Error::InvalidData(format!(
                "rooms of {} x {} cells for a map of {} x {}",
                rooms.width(),
                rooms.height(),
                grid.width(),
                grid.height()
            )));
        }
        Ok(RoomTracker {
            evidence: RoomEvidence::new(rooms.rooms(), classes)?,
            grid,
            rooms,
            rule,
            allowed,
            reach,
            current: None,
        })
    }

    /// One frame at (`x`, `y`) (metres in the map's frame) with its `posterior`.
    pub fn update(&mut self, x: f64, y: f64, posterior: &[f64]) -> Result<RoomStep> {
        let here = room_at(&self.grid, &self.rooms, x, y, self.reach);
        let mut entered_from = None;
        if let Some(r) = here {
            if self.current != Some(r) {
                entered_from = Some(self.current);
                self.current = Some(r);
            }
            self.evidence.add(r, posterior)?;
        }
        Ok(RoomStep {
            room: self.current,
            entered_from,
            category: self
                .current
                .and_then(|r| self.evidence.category(r, self.rule, &self.allowed)),
        })
    }

    /// Every room's evidence so far.
    pub fn evidence(&self) -> &RoomEvidence {
        &self.evidence
    }
}

/// How well a map's rooms were labelled: the floor area of the rooms whose decided category
/// is their true one, over the floor area of the rooms with a truth and a decision.
#[derive(Clone, Debug, PartialEq)]
pub struct LabelScore {
    /// Rooms with a truth and a decision.
    pub rooms: usize,
    /// Of which decided right.
    pub right: usize,
    /// Their floor area, m².
    pub area: f64,
    /// The floor area decided right, m².
    pub area_right: f64,
}

impl LabelScore {
    /// The share of the floor area labelled right (0 when nothing was scored).
    pub fn area_share(&self) -> f64 {
        if self.area > 0.0 {
            self.area_right / self.area
        } else {
            0.0
        }
    }

    /// Adds another map's score (floor areas add up).
    pub fn add(&mut self, other: &LabelScore) {
        self.rooms += other.rooms;
        self.right += other.right;
        self.area += other.area;
        self.area_right += other.area_right;
    }
}

/// Scores `decided` against `truth` (both per room in id order, as
/// [`RoomEvidence::categories`] gives them), each room weighted by its floor area in `grid`.
pub fn score_labels(
    grid: &OccupancyGrid,
    rooms: &RoomMap,
    decided: &[Option<RoomCategory>],
    truth: &[Option<RoomCategory>],
) -> LabelScore {
    let sizes = rooms.sizes();
    let mut s = LabelScore {
        rooms: 0,
        right: 0,
        area: 0.0,
        area_right: 0.0,
    };
    for (d, t) in decided.iter().zip(truth) {
        if let (Some(d), Some(t)) = (d, t) {
            let area = sizes[d.room as usize] as f64 * grid.cell_area();
            s.rooms += 1;
            s.area += area;
            if d.class == t.class {
                s.right += 1;
                s.area_right += area;
            }
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Occupancy;

    #[test]
    fn the_rules_differ_where_they_should() {
        let mut e = RoomEvidence::new(2, 3).unwrap();
        // Room 1: two lukewarm frames for class 0, one confident frame for class 1.
        e.add(1, &[0.5, 0.4, 0.1]).unwrap();
        e.add(1, &[0.5, 0.4, 0.1]).unwrap();
        e.add(1, &[0.001, 0.998, 0.001]).unwrap();
        let vote = e.category(1, Aggregation::Vote, &[]).unwrap();
        let mean = e.category(1, Aggregation::MeanPosterior, &[]).unwrap();
        let product = e.category(1, Aggregation::Product, &[]).unwrap();
        assert_eq!(vote.class, 0);
        assert!((vote.confidence - 2.0 / 3.0).abs() < 1e-12);
        assert_eq!(mean.class, 1, "{mean:?}");
        assert!((mean.confidence - 1.798 / 3.0).abs() < 1e-12);
        assert_eq!(product.class, 1);
        for c in [&vote, &mean, &product] {
            assert!((c.belief.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            assert_eq!(c.frames, 3);
        }
        assert!(e.category(2, Aggregation::MeanPosterior, &[]).is_none());
    }

    #[test]
    fn a_class_a_room_may_not_take_is_left_out_and_the_rest_renormalised() {
        let mut e = RoomEvidence::new(1, 3).unwrap();
        // A doorway (class 2) the frames favour, between room (0) and corridor (1).
        e.add(1, &[0.2, 0.3, 0.5]).unwrap();
        e.add(1, &[0.3, 0.2, 0.5]).unwrap();
        e.add(1, &[0.1, 0.4, 0.5]).unwrap();
        let allowed = [true, true, false];
        for rule in Aggregation::ALL {
            let c = e.category(1, rule, &allowed).unwrap();
            assert_eq!(c.class, 1, "{rule:?}");
            assert_eq!(c.belief[2], 0.0);
            assert!((c.belief.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }
        let mean = e.category(1, Aggregation::MeanPosterior, &allowed).unwrap();
        assert!((mean.confidence - 0.9 / 1.5).abs() < 1e-12);
    }

    #[test]
    fn bad_frames_are_refused() {
        let mut e = RoomEvidence::new(2, 2).unwrap();
        assert!(e.add(0, &[0.5, 0.5]).is_err());
        assert!(e.add(3, &[0.5, 0.5]).is_err());
        assert!(e.add(1, &[1.0]).is_err());
        assert!(e.add(1, &[f64::NAN, 1.0]).is_err());
        assert!(e.add(1, &[0.0, 0.0]).is_err());
        assert!(RoomEvidence::new(2, 0).is_err());
        assert_eq!(e.frames(1), 0);
    }

    #[test]
    fn a_pose_finds_its_room_or_the_nearest_within_reach() {
        // 6 x 1 cells of 1 m: room 1, a wall, two cells of none, room 2.
        let g = OccupancyGrid::new(6, 1, 1.0, [0.0; 3], vec![Occupancy::Free; 6]).unwrap();
        let r = RoomMap::new(6, 1, vec![1, 0, 0, 0, 0, 2]).unwrap();
        assert_eq!(room_at(&g, &r, 0.5, 0.5, 0.0), Some(1));
        assert_eq!(room_at(&g, &r, 1.5, 0.5, 1.0), Some(1));
        assert_eq!(room_at(&g, &r, 4.5, 0.5, 1.0), Some(2));
        assert_eq!(room_at(&g, &r, 2.5, 0.5, 1.0), None);
        assert_eq!(room_at(&g, &r, -1.0, 0.5, 5.0), None);
    }

    #[test]
    fn a_tracker_follows_the_rooms_and_says_when_it_enters_one() {
        // 5 x 1 cells of 1 m: room 1, room 1, a wall nobody's, room 2, room 2.
        let g = OccupancyGrid::new(5, 1, 1.0, [0.0; 3], vec![Occupancy::Free; 5]).unwrap();
        let r = RoomMap::new(5, 1, vec![1, 1, 0, 2, 2]).unwrap();
        let mut t = RoomTracker::new(g, r, 2, Aggregation::MeanPosterior, vec![], 0.0).unwrap();
        let s = t.update(0.5, 0.5, &[0.9, 0.1]).unwrap();
        assert_eq!((s.room, s.entered_from), (Some(1), Some(None)));
        assert_eq!(s.category.unwrap().class, 0);
        let s = t.update(1.5, 0.5, &[0.05, 0.95]).unwrap();
        assert_eq!((s.room, s.entered_from), (Some(1), None));
        // The mean of 0.9 / 0.05 and 0.1 / 0.95: class 1, just.
        let c = s.category.unwrap();
        assert_eq!((c.class, c.frames), (1, 2));
        // In the wall between: still room 1, no event, no evidence added.
        let s = t.update(2.5, 0.5, &[0.0, 1.0]).unwrap();
        assert_eq!((s.room, s.entered_from), (Some(1), None));
        assert_eq!(t.evidence().frames(1), 2);
        let s = t.update(3.5, 0.5, &[0.3, 0.7]).unwrap();
        assert_eq!((s.room, s.entered_from), (Some(2), Some(Some(1))));
        assert_eq!(s.category.unwrap().frames, 1);
        let bad = RoomMap::new(4, 1, vec![1, 1, 0, 2]).unwrap();
        let g = OccupancyGrid::new(5, 1, 1.0, [0.0; 3], vec![Occupancy::Free; 5]).unwrap();
        assert!(RoomTracker::new(g, bad, 2, Aggregation::Vote, vec![], 0.0).is_err());
    }

    #[test]
    fn the_score_weighs_rooms_by_floor_area() {
        let g = OccupancyGrid::new(4, 1, 1.0, [0.0; 3], vec![Occupancy::Free; 4]).unwrap();
        let r = RoomMap::new(4, 1, vec![1, 1, 1, 2]).unwrap();
        let cat = |room, class| {
            Some(RoomCategory {
                room,
                class,
                confidence: 1.0,
                frames: 1,
                belief: vec![],
            })
        };
        let s = score_labels(&g, &r, &[cat(1, 0), cat(2, 0)], &[cat(1, 0), cat(2, 1)]);
        assert_eq!((s.rooms, s.right), (2, 1));
        assert!((s.area_share() - 0.75).abs() < 1e-12);
        let s = score_labels(&g, &r, &[None, cat(2, 0)], &[cat(1, 0), cat(2, 0)]);
        assert_eq!((s.rooms, s.right, s.area), (1, 1, 1.0));
    }
}
