//! A map's rooms labelled by a model (issue 28, items 3-4): every scan of a run with a pose is
//! classified, lands in the room of the segmented map its pose falls in, and the room's
//! category is decided from its scans' posteriors ([`placekit_map::room_category`]). With
//! labelled scans the same machinery gives each room its true category (the majority of its
//! scans' labels), so that a labelling is scored by floor area. The result answers "which
//! room, of which kind, is this pose in?" ([`LabelledMap::lookup`]).

use placekit_core::{Error, Result};
use placekit_eval::dataset::ScanSet;
use placekit_map::doorway::Doorway;
use placekit_map::room_category::{
    room_at, score_labels, Aggregation, LabelScore, RoomCategory, RoomEvidence,
};
use placekit_map::{OccupancyGrid, RoomMap};
use rayon::prelude::*;

use crate::describe::{Descriptor, Frame};
use crate::pipeline::Model;

/// The place classes that are a frame's category but never a room's.
pub const NOT_ROOM_CATEGORIES: [&str; 1] = ["doorway"];

/// How a map's rooms are labelled.
#[derive(Clone, Debug, PartialEq)]
pub struct RoomLabelParams {
    /// How a room's scans decide its category.
    pub rule: Aggregation,
    /// A pose in no room's cell joins the nearest room within this distance, metres.
    pub reach: f64,
    /// The classes a room may take (by default the model's, less [`NOT_ROOM_CATEGORIES`]).
    pub room_classes: Option<Vec<String>>,
    /// Divide each scan's posterior by the model's training class frequencies (then
    /// renormalise): every category equally likely a priori. Off by default: on the R2V
    /// tours it cost 21 points of floor area (bedrooms, the largest rooms, then lose to
    /// living rooms and corridors).
    pub equal_priors: bool,
}

impl Default for RoomLabelParams {
    /// The mean of the posteriors; 0.3 m (a robot's radius) of reach; every class but
    /// `doorway`.
    fn default() -> Self {
        RoomLabelParams {
            rule: Aggregation::MeanPosterior,
            reach: 0.3,
            room_classes: None,
            equal_priors: false,
        }
    }
}

/// What a pose is in.
#[derive(Clone, Debug, PartialEq)]
pub struct PlaceAt {
    /// The room's id.
    pub room: u32,
    /// Its category's name, when some frame saw the room.
    pub category: Option<String>,
    /// The category's confidence (0 without one).
    pub confidence: f64,
}

/// A segmented map with a category per room.
#[derive(Clone, Debug)]
pub struct LabelledMap {
    /// The occupancy grid.
    pub grid: OccupancyGrid,
    /// Its rooms.
    pub rooms: RoomMap,
    /// The doorways between them.
    pub doorways: Vec<Doorway>,
    /// The class names (the model's).
    pub classes: Vec<String>,
    /// Which of them a room may take.
    pub allowed: Vec<bool>,
    /// The rule that decides.
    pub rule: Aggregation,
    /// Every room's evidence.
    pub evidence: RoomEvidence,
    /// Every room's true category from its labelled scans (the majority of their labels),
    /// when the scans carried labels.
    pub truth: Option<RoomEvidence>,
    /// The poses of the run, metres, in order (the robot's path).
    pub path: Vec<(f64, f64)>,
    /// Scans without a pose, or whose pose is in no room within reach.
    pub unplaced: usize,
    reach: f64,
}

impl LabelledMap {
    /// Every room's decided category, in id order (`None` for rooms no scan saw).
    pub fn categories(&self) -> Vec<Option<RoomCategory>> {
        self.evidence.categories(self.rule, &self.allowed)
    }

    /// Every room's true category, in id order, when the scans had labels.
    pub fn true_categories(&self) -> Option<Vec<Option<RoomCategory>>> {
        self.truth
            .as_ref()
            .map(|t| t.categories(Aggregation::Vote, &self.allowed))
    }

    /// The floor area labelled right, when the scans had labels.
    pub fn score(&self) -> Option<LabelScore> {
        let truth = self.true_categories()?;
        Some(score_labels(
            &self.grid,
            &self.rooms,
            &self.categories(),
            &truth,
        ))
    }

    /// The room (and its category) of the position (`x`, `y`), metres in the map's frame.
    pub fn lookup(&self, x: f64, y: f64) -> Option<PlaceAt> {
        let room = room_at(&self.grid, &self.rooms, x, y, self.reach)?;
        let c = self.evidence.category(room, self.rule, &self.allowed);
        Some(PlaceAt {
            room,
            category: c.as_ref().map(|c| self.classes[c.class].clone()),
            confidence: c.map_or(0.0, |c| c.confidence),
        })
    }
}

/// Which of `model`'s classes a room may take.
fn allowed_classes(model: &Model, params: &RoomLabelParams) -> Result<Vec<bool>> {
    let names = model.classes().names();
    let allowed: Vec<bool> = match &params.room_classes {
        Some(want) => {
            for w in want {
                if !names.contains(w) {
                    return Err(Error::param(
                        "room-classes",
                        format!(
                            "`{w}` is not one of the model's classes ({})",
                            names.join(", ")
                        ),
                    ));
                }
            }
            names.iter().map(|n| want.contains(n)).collect()
        }
        None => names
            .iter()
            .map(|n| !NOT_ROOM_CATEGORIES.contains(&n.as_str()))
            .collect(),
    };
    if !allowed.contains(&true) {
        return Err(Error::param(
            "room-classes",
            "no class left that a room may take",
        ));
    }
    Ok(allowed)
}

/// The share of each class among the model's training frames, when it learned them from
/// unequal shares (`None`: equal shares, or none recorded).
fn training_frequencies(model: &Model) -> Option<Vec<f64>> {
    let n = &model.provenance().images_per_class;
    let total: usize = n.iter().sum();
    if n.len() != model.classes().len() || n.contains(&0) || n.iter().all(|&c| c == n[0]) {
        return None;
    }
    Some(n.iter().map(|&c| c as f64 / total as f64).collect())
}

/// Labels the `rooms` of `grid` from `model`'s per-scan posteriors over `scans` (their poses
/// place them; their labels, when present, give each room its truth).
pub fn label_rooms(
    model: &Model,
    scans: &ScanSet,
    grid: OccupancyGrid,
    rooms: RoomMap,
    doorways: Vec<Doorway>,
    params: &RoomLabelParams,
) -> Result<LabelledMap> {
    if !(params.reach.is_finite() && params.reach >= 0.0) {
        return Err(Error::param("reach", "a distance in metres, >= 0"));
    }
    let allowed = allowed_classes(model, params)?;
    let k = model.classes().len();
    let correction = if params.equal_priors {
        training_frequencies(model)
    } else {
        None
    };
    let mut evidence = RoomEvidence::new(rooms.rooms(), k)?;
    let labelled = scans.labels.iter().any(Option::is_some);
    let mut truth = labelled
        .then(|| RoomEvidence::new(rooms.rooms(), k))
        .transpose()?;
    // Where each scan is.
    let mut path = Vec::with_capacity(scans.scans.len());
    let mut room_of = Vec::with_capacity(scans.scans.len());
    let mut one_hot = vec![0.0; k];
    for (i, scan) in scans.scans.iter().enumerate() {
        let room = scan.pose.and_then(|pose| {
            path.push((pose.x, pose.y));
            room_at(&grid, &rooms, pose.x, pose.y, params.reach)
        });
        if let (Some(room), Some(t), Some(label)) =
            (room, truth.as_mut(), scans.labels[i].as_deref())
        {
            if let Some(c) = model.classes().index_of(label) {
                one_hot.iter_mut().for_each(|v| *v = 0.0);
                one_hot[c] = 1.0;
                t.add(room, &one_hot)?;
            }
        }
        room_of.push(room);
    }
    let unplaced = room_of.iter().filter(|r| r.is_none()).count();
    let correct = |post: &[f64]| -> Vec<f64> {
        match &correction {
            Some(f) => post.iter().zip(f).map(|(p, f)| p / f).collect(),
            None => post.to_vec(),
        }
    };
    if matches!(model.descriptor(), Descriptor::RoomSummary(_)) {
        // A whole-room model: one answer per room, from the summary of its scans.
        let mut members: Vec<Vec<usize>> = vec![Vec::new(); rooms.rooms() + 1];
        for (i, r) in room_of.iter().enumerate() {
            if let Some(r) = r {
                members[*r as usize].push(i);
            }
        }
        let answers: Vec<(u32, Vec<f64>, usize)> = members
            .par_iter()
            .enumerate()
            .filter(|(_, m)| !m.is_empty())
            .map(|(r, m)| -> Result<(u32, Vec<f64>, usize)> {
                let frames: Vec<Frame<'_>> =
                    m.iter().map(|&i| Frame::Scan(&scans.scans[i])).collect();
                let summary = model
                    .describer()?
                    .describe_room(model.image_loader(), &frames)?;
                let ll = model.description_log_likelihood(&summary)?;
                let post: Vec<f64> = model.log_posterior(&ll).iter().map(|l| l.exp()).collect();
                Ok((r as u32, post, m.len()))
            })
            .collect::<Result<_>>()?;
        for (r, post, n) in answers {
            evidence.add_many(r, &correct(&post), n)?;
        }
    } else {
        // Each scan's posterior, in parallel chunks (a stream each: the posterior of one scan
        // does not depend on the others'), in order.
        const CHUNK: usize = 256;
        let posteriors: Vec<Vec<f64>> = scans
            .scans
            .par_chunks(CHUNK)
            .map(|chunk| -> Result<Vec<Vec<f64>>> {
                let mut stream = model.stream()?;
                chunk
                    .iter()
                    .map(|s| Ok(stream.push_scan(s)?.posterior()))
                    .collect()
            })
            .collect::<Result<Vec<_>>>()?
            .into_iter()
            .flatten()
            .collect();
        for (room, post) in room_of.iter().zip(&posteriors) {
            if let Some(r) = room {
                evidence.add(*r, &correct(post))?;
            }
        }
    }
    Ok(LabelledMap {
        grid,
        rooms,
        doorways,
        classes: model.classes().names().to_vec(),
        allowed,
        rule: params.rule,
        evidence,
        truth,
        path,
        unplaced,
        reach: params.reach,
    })
}
