//! A map's rooms labelled by a model (issue 28, items 3-5; beyond the four papers): every scan
//! of a run with a pose is classified, lands in the room of the segmented map its pose falls
//! in, and the room's category is decided from its scans' posteriors
//! ([`placekit_map::room_category`]); or, for a map alone, from scans simulated inside each
//! room ([`label_rooms_by_simulation`]). A whole-room model (Uršič et al.'s room summary,
//! `train --per-room`) decides a room once from the summary of its scans; a camera track of the
//! same run adds its frames, placed by time ([`CameraFrames`]). With labelled scans the same
//! machinery gives each room its true category (the majority of its scans' labels), so that a
//! labelling is scored by floor area. The result answers "which room, of which kind, is this
//! pose in?" ([`LabelledMap::lookup`]) and is written as a picture, a room-id image and
//! GeoJSON; [`label_map`] runs the whole request (`placekit map`, Python's `label_map`).

use placekit_core::SplitMix64;
use placekit_core::{Error, Result};
use placekit_eval::dataset::ScanSet;
use placekit_laser::scan::Pose;
use placekit_laser::sensor::SensorModel;
use placekit_laser::world::World;
use placekit_laser::Scan;
use placekit_map::doorway::Doorway;
use placekit_map::room_category::{
    room_at, score_labels, Aggregation, LabelScore, RoomCategory, RoomEvidence,
};
use placekit_map::{output, Occupancy, OccupancyGrid, RoomMap};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

use crate::describe::{Descriptor, Frame};
use crate::pipeline::{describe_scans, Model};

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

    /// A room's decided category: its name, confidence and number of scans.
    fn named(&self, cats: &[Option<RoomCategory>], id: u32) -> Option<(String, f64, usize)> {
        cats.get((id as usize).checked_sub(1)?)?
            .as_ref()
            .map(|c| (self.classes[c.class].clone(), c.confidence, c.frames))
    }

    /// Writes the room ids as a 16-bit PNG with its YAML ([`output::write_labels`]), the YAML
    /// listing each room's category, confidence and scans.
    pub fn write_room_ids(&self, png: &Path) -> Result<()> {
        let cats = self.categories();
        let mut extra =
            String::from("# each room's category (confidence, scans), by id\ncategories:\n");
        for id in 1..=self.rooms.rooms() as u32 {
            extra += &match self.named(&cats, id) {
                Some((name, conf, n)) => format!(
                    "  - {{id: {id}, category: {name}, confidence: {conf:.4}, scans: {n}}}\n"
                ),
                None => format!("  - {{id: {id}, category: null}}\n"),
            };
        }
        output::write_labels_noting(&self.grid, &self.rooms, png, &extra)
    }

    /// Draws the labelled map as a PNG: each room in its category's colour (paler the less
    /// sure), rooms no scan saw as free space, doorways red, the path dark blue.
    pub fn write_picture(&self, png: &Path) -> Result<()> {
        let cats = self.categories();
        let marked: Vec<usize> = self
            .doorways
            .iter()
            .flat_map(|d| d.cells.iter().copied())
            .collect();
        let colour = |id: u32| {
            cats.get(id as usize - 1)?.as_ref().map(|cat| {
                let base = output::category_colour(cat.class);
                let keep = 0.35 + 0.65 * cat.confidence;
                base.map(|v| (255.0 - keep * (255.0 - v as f64)).round() as u8)
            })
        };
        output::write_coloured(&self.grid, &self.rooms, colour, &marked, &self.path, png)
    }

    /// Writes the rooms as GeoJSON polygons in metres, each with its category (null when no
    /// scan saw it), confidence, scans and area.
    pub fn write_geojson(&self, path: &Path) -> Result<()> {
        let cats = self.categories();
        output::write_geojson(
            &self.grid,
            &self.rooms,
            |id| {
                let mut m = serde_json::Map::new();
                match self.named(&cats, id) {
                    Some((name, conf, n)) => {
                        m.insert("category".into(), name.into());
                        m.insert("confidence".into(), conf.into());
                        m.insert("scans".into(), n.into());
                    }
                    None => {
                        m.insert("category".into(), serde_json::Value::Null);
                        m.insert("scans".into(), 0.into());
                    }
                }
                m
            },
            path,
        )
    }

    /// The rooms (id, area, centre, category, confidence, scans, true category), the doorways
    /// and the score, as JSON.
    pub fn to_json(&self) -> serde_json::Value {
        let cats = self.categories();
        let truth = self.true_categories();
        let rooms: Vec<_> = output::summarise(&self.grid, &self.rooms)
            .iter()
            .map(|r| {
                let mut j = serde_json::json!({"id": r.id, "area_m2": r.area, "centre": [r.centre.0, r.centre.1]});
                if let Some((name, conf, n)) = self.named(&cats, r.id) {
                    j["category"] = name.into();
                    j["confidence"] = conf.into();
                    j["scans"] = n.into();
                }
                if let Some(t) = truth.as_ref().and_then(|t| t[r.id as usize - 1].as_ref()) {
                    j["true_category"] = self.classes[t.class].clone().into();
                }
                j
            })
            .collect();
        let doors: Vec<_> = self
            .doorways
            .iter()
            .map(|d| serde_json::json!({"rooms": [d.rooms.0, d.rooms.1], "position": [d.position.0, d.position.1], "width_m": d.width}))
            .collect();
        let mut doc = serde_json::json!({
            "room_decision": self.rule.name(),
            "scans": self.evidence_frames(),
            "unplaced_scans": self.unplaced,
            "rooms": rooms,
            "doorways": doors,
        });
        if let Some(s) = self.score() {
            doc["score"] = serde_json::json!({
                "rooms": s.rooms, "right": s.right, "area_m2": s.area,
                "area_right_m2": s.area_right, "area_share": s.area_share(),
            });
        }
        doc
    }

    /// How many scans (of the run, or simulated) the rooms' evidence came from.
    pub fn evidence_frames(&self) -> usize {
        (1..=self.rooms.rooms() as u32)
            .map(|r| self.evidence.frames(r))
            .sum()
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

impl LabelledMap {
    /// The labelled map of `model`'s classes over a segmented map, from the rooms' `evidence`
    /// and (when a run was placed on it) its truth and path.
    fn assemble(
        model: &Model,
        params: &RoomLabelParams,
        (grid, rooms, doorways): (OccupancyGrid, RoomMap, Vec<Doorway>),
        evidence: RoomEvidence,
        placed: Option<Placed>,
    ) -> Result<LabelledMap> {
        let (unplaced, truth, path) = match placed {
            Some(p) => (
                p.room_of.iter().filter(|r| r.is_none()).count(),
                p.truth,
                p.path,
            ),
            None => (0, None, Vec::new()),
        };
        Ok(LabelledMap {
            grid,
            rooms,
            doorways,
            classes: model.classes().names().to_vec(),
            allowed: room_classes(model, params)?,
            rule: params.rule,
            evidence,
            truth,
            path,
            unplaced,
            reach: params.reach,
        })
    }
}

/// Which of `model`'s classes a room may take (by `params.room_classes`, else all but
/// [`NOT_ROOM_CATEGORIES`]).
pub fn room_classes(model: &Model, params: &RoomLabelParams) -> Result<Vec<bool>> {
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

/// Where a run's scans are: the room of each (within reach), the path, and each room's truth
/// from their labels.
struct Placed {
    room_of: Vec<Option<u32>>,
    path: Vec<(f64, f64)>,
    truth: Option<RoomEvidence>,
}

fn place(
    model: &Model,
    scans: &ScanSet,
    grid: &OccupancyGrid,
    rooms: &RoomMap,
    reach: f64,
) -> Result<Placed> {
    let k = model.classes().len();
    let labelled = scans.labels.iter().any(Option::is_some);
    let mut truth = labelled
        .then(|| RoomEvidence::new(rooms.rooms(), k))
        .transpose()?;
    let mut path = Vec::with_capacity(scans.scans.len());
    let mut room_of = Vec::with_capacity(scans.scans.len());
    let mut one_hot = vec![0.0; k];
    for (i, scan) in scans.scans.iter().enumerate() {
        let room = scan.pose.and_then(|pose| {
            path.push((pose.x, pose.y));
            room_at(grid, rooms, pose.x, pose.y, reach)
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
    Ok(Placed {
        room_of,
        path,
        truth,
    })
}

/// Every room's evidence from `scans`, `room_of[i]` the room of `scans[i]`: per scan, or per
/// room from the summary of its scans for a whole-room model.
fn evidence(
    model: &Model,
    scans: &[&Scan],
    room_of: &[Option<u32>],
    rooms: usize,
    params: &RoomLabelParams,
) -> Result<RoomEvidence> {
    let k = model.classes().len();
    let correction = if params.equal_priors {
        training_frequencies(model)
    } else {
        None
    };
    let correct = |post: &[f64]| -> Vec<f64> {
        match &correction {
            Some(f) => post.iter().zip(f).map(|(p, f)| p / f).collect(),
            None => post.to_vec(),
        }
    };
    let mut evidence = RoomEvidence::new(rooms, k)?;
    if matches!(model.descriptor(), Descriptor::RoomSummary(_)) {
        // A whole-room model: one answer per room, from the summary of its scans.
        let mut members: Vec<Vec<usize>> = vec![Vec::new(); rooms + 1];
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
                let frames: Vec<Frame<'_>> = m.iter().map(|&i| Frame::Scan(scans[i])).collect();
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
        // Each scan's posterior (no temporal integration: every scan counts on its own),
        // described in parallel as every batch of scans is.
        let descriptions = describe_scans(model.descriptor(), scans, &crate::NoProgress)?;
        let posteriors: Vec<Vec<f64>> = model
            .descriptions_log_likelihoods(&descriptions)?
            .iter()
            .map(|ll| model.log_posterior(ll).iter().map(|l| l.exp()).collect())
            .collect();
        for (room, post) in room_of.iter().zip(&posteriors) {
            if let Some(r) = room {
                evidence.add(*r, &correct(post))?;
            }
        }
    }
    Ok(evidence)
}

fn check_reach(params: &RoomLabelParams) -> Result<()> {
    if !(params.reach.is_finite() && params.reach >= 0.0) {
        return Err(Error::param("reach", "a distance in metres, >= 0"));
    }
    Ok(())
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
    check_reach(params)?;
    room_classes(model, params)?;
    let placed = place(model, scans, &grid, &rooms, params.reach)?;
    let all: Vec<&Scan> = scans.scans.iter().collect();
    let evidence = evidence(model, &all, &placed.room_of, rooms.rooms(), params)?;
    LabelledMap::assemble(
        model,
        params,
        (grid, rooms, doorways),
        evidence,
        Some(placed),
    )
}

/// Scans simulated inside each room of a map, for labelling a map without a run.
#[derive(Clone, Debug, PartialEq)]
pub struct SimulatedScans {
    /// Scans per square metre of a room (the simulated Domestic Rooms' tours: 30).
    pub per_m2: f64,
    /// At least this many per room.
    pub min: usize,
    /// At most this many per room.
    pub max: usize,
    /// The robot's radius: a scan is taken only where it fits, metres.
    pub radius: f64,
    /// The seed of the poses, the noise and the dropouts.
    pub seed: u64,
}

impl Default for SimulatedScans {
    /// 30 per m², 20 to 600 per room, a robot of 0.2 m, seed 0.
    fn default() -> Self {
        SimulatedScans {
            per_m2: 30.0,
            min: 20,
            max: 600,
            radius: 0.2,
            seed: 0,
        }
    }
}

/// The most scans simulated in one room.
pub const MAX_SIMULATED_PER_ROOM: usize = 100_000;

impl SimulatedScans {
    /// Checks the settings.
    pub fn check(&self) -> Result<()> {
        if !(self.per_m2.is_finite() && self.per_m2 > 0.0) {
            return Err(Error::param(
                "simulate-density",
                format!("{}: scans per m², > 0", self.per_m2),
            ));
        }
        if self.min == 0 || self.min > self.max || self.max > MAX_SIMULATED_PER_ROOM {
            return Err(Error::param(
                "simulate",
                format!("1 <= min <= max <= {MAX_SIMULATED_PER_ROOM} scans per room"),
            ));
        }
        if !(self.radius.is_finite() && self.radius >= 0.0) {
            return Err(Error::param("radius", "metres, >= 0"));
        }
        Ok(())
    }
}

/// Scans simulated in every room of `rooms` with the beam layout `model` expects (walls:
/// every cell of `grid` that is not known free), each with its room.
fn simulate_in_rooms(
    model: &Model,
    grid: &OccupancyGrid,
    rooms: &RoomMap,
    sim: &SimulatedScans,
) -> Result<(Vec<Scan>, Vec<Option<u32>>)> {
    sim.check()?;
    let geometry = *model.descriptor().sensor().ok_or_else(|| {
        Error::param(
            "model",
            "the model records no scan geometry (not a laser model): scans cannot be simulated for it",
        )
    })?;
    let sensor = SensorModel::for_geometry(geometry);
    let (w, h) = (grid.width(), grid.height());
    // World cell (i, j) is grid cell (i, h - 1 - j).
    let at = |c: usize| (h - 1 - c / w) * w + c % w;
    let blocked: Vec<bool> = (0..w * h)
        .map(|c| grid.cells()[at(c)] != Occupancy::Free)
        .collect();
    let region: Vec<u32> = (0..w * h).map(|c| rooms.labels()[at(c)]).collect();
    let regions = (1..=rooms.rooms())
        .map(|r| placekit_laser::world::Region {
            category: "room".into(),
            labels: vec!["room".into()],
            name: format!("room#{r}"),
            cells: 0,
        })
        .collect();
    let world = World::from_regions("map", w, h, grid.resolution, &blocked, region, regions)?;
    let cells = world.standing_cells_by_region(sim.radius);
    let r = grid.resolution;
    let per_room: Vec<Vec<Scan>> = cells
        .par_iter()
        .enumerate()
        .map(|(k, cells)| -> Result<Vec<Scan>> {
            if cells.is_empty() {
                return Ok(Vec::new());
            }
            let area = cells.len() as f64 * r * r;
            let n = ((area * sim.per_m2).round() as usize).clamp(sim.min, sim.max);
            let mut g = SplitMix64::derive(sim.seed, k as u64);
            (0..n)
                .map(|s| {
                    let (i, j) = cells[g.below(cells.len())];
                    let (x, y) = ((i as f64 + g.next_f64()) * r, (j as f64 + g.next_f64()) * r);
                    let theta = g.uniform(-std::f64::consts::PI, std::f64::consts::PI);
                    let mut scan =
                        world.scan(Pose::new(x, y, theta), &sensor, s as f64 * 0.1, &mut g)?;
                    // The pose in the map's frame.
                    let (mx, my) = grid.cell_centre(i, h - 1 - j);
                    scan.pose = Some(Pose::new(mx, my, theta + grid.origin[2]));
                    Ok(scan)
                })
                .collect()
        })
        .collect::<Result<_>>()?;
    let mut scans = Vec::new();
    let mut room_of = Vec::new();
    for (k, s) in per_room.into_iter().enumerate() {
        room_of.extend(std::iter::repeat_n(Some(k as u32 + 1), s.len()));
        scans.extend(s);
    }
    Ok((scans, room_of))
}

/// Labels the `rooms` of `grid` from scans simulated inside each of them ("from a map
/// alone"); with `truth` (a labelled run with poses), its scans give each room its truth and
/// the path, as [`label_rooms`] does.
pub fn label_rooms_by_simulation(
    model: &Model,
    grid: OccupancyGrid,
    rooms: RoomMap,
    doorways: Vec<Doorway>,
    sim: &SimulatedScans,
    truth: Option<&ScanSet>,
    params: &RoomLabelParams,
) -> Result<LabelledMap> {
    check_reach(params)?;
    room_classes(model, params)?;
    let (scans, room_of) = simulate_in_rooms(model, &grid, &rooms, sim)?;
    let all: Vec<&Scan> = scans.iter().collect();
    let evidence = evidence(model, &all, &room_of, rooms.rooms(), params)?;
    let placed = truth
        .map(|t| place(model, t, &grid, &rooms, params.reach))
        .transpose()?;
    LabelledMap::assemble(model, params, (grid, rooms, doorways), evidence, placed)
}

/// The map of a run: built from its scans (log-odds along every beam that returned) at
/// `resolution` metres per cell (0.05 when not given), saved as a ROS map at `save` when given.
pub fn map_of_scans(
    scans: &[Scan],
    source: &Path,
    resolution: Option<f64>,
    save: Option<&Path>,
) -> Result<OccupancyGrid> {
    let build = placekit_map::from_scans::BuildParams {
        resolution: resolution.unwrap_or(placekit_map::ipa::RESOLUTION),
        ..Default::default()
    };
    let grid = placekit_map::from_scans::build(scans, &build)
        .map_err(|e| e.about(&source.display().to_string()))?;
    if let Some(yaml) = save {
        placekit_map::ros_map::save(&grid, yaml)?;
    }
    Ok(grid)
}

/// A labelled map as one request: the scans, the map, the segmentation, the labelling (what
/// `placekit map` and Python's `label_map` ask for).
#[derive(Clone, Debug)]
pub struct MapRequest {
    /// The run's scans (logs with poses; `--split` / `--part` choose the scans that label
    /// the rooms, the map is built from all of them).
    pub input: crate::scan_input::ScanInput,
    /// The map (a ROS map YAML or a grey image); by default built from the scans.
    pub map: Option<PathBuf>,
    /// Metres per pixel of a map image, or of the map built from the scans.
    pub resolution: Option<f64>,
    /// Where to save the map built from the scans (a ROS map YAML).
    pub save_map: Option<PathBuf>,
    /// How the map is cut into rooms.
    pub segment: placekit_map::SegmentParams,
    /// How the rooms are labelled.
    pub labels: RoomLabelParams,
    /// Label from scans simulated in each room instead of the run's.
    pub simulate: Option<SimulatedScans>,
    /// A camera's frames of the same run, whose posteriors join the rooms' evidence.
    pub camera: Option<CameraFrames>,
}

/// A camera's frames along a run (a multi-modal tour's camera track, `make-tour
/// --laser-tour`): each frame is placed at the pose of the run's latest scan at or before its
/// time stamp, and its posterior (over the camera model's classes, renamed by `class_map`
/// onto the room classes; a class with no room class drops out) joins that room's evidence
/// with `weight` (a scan weighs 1).
#[derive(Clone, Debug)]
pub struct CameraFrames {
    /// The camera model.
    pub model: Model,
    /// The camera track: a labelled sequence with time stamps.
    pub sequence: PathBuf,
    /// Camera class name -> room class name (e.g. entrance_hall -> corridor).
    pub class_map: Vec<(String, String)>,
    /// A frame's weight against a scan's.
    pub weight: f64,
}

impl LabelledMap {
    /// Adds `camera`'s frames to the rooms' evidence, placed by the poses of `run`'s scans;
    /// returns how many were placed in a room.
    pub fn add_camera_frames(
        &mut self,
        camera: &CameraFrames,
        run: &ScanSet,
        progress: &dyn crate::Progress,
    ) -> Result<usize> {
        if !(camera.weight.is_finite() && camera.weight > 0.0) {
            return Err(Error::param("camera-weight", "a weight > 0"));
        }
        let named = |e: Error| match e {
            Error::InvalidData(m) => Error::dataset(&camera.sequence, None, m),
            e => e,
        };
        let seq = placekit_eval::dataset::Sequence::read(&camera.sequence)?;
        let lls = crate::frames::LabelledFrames::Images(&seq)
            .log_likelihoods(&camera.model, progress)
            .map_err(named)?;
        // Camera class -> room class index.
        let column: Vec<Option<usize>> = camera
            .model
            .classes()
            .names()
            .iter()
            .map(|n| {
                let to = camera
                    .class_map
                    .iter()
                    .find(|(from, _)| from == n)
                    .map_or(n.as_str(), |(_, to)| to.as_str());
                self.classes.iter().position(|c| c == to)
            })
            .collect();
        if !column.iter().flatten().any(|&c| self.allowed[c]) {
            return Err(Error::param(
                "class-map",
                format!(
                    "no camera class ({}) names a room class ({}); map them with --class-map",
                    camera.model.classes().names().join(", "),
                    self.classes.join(", ")
                ),
            ));
        }
        let mut poses: Vec<(f64, placekit_laser::scan::Pose)> = run
            .scans
            .iter()
            .filter_map(|s| s.pose.map(|p| (s.timestamp, p)))
            .collect();
        poses.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut placed = 0;
        for (i, (frame, ll)) in seq.frames.iter().zip(&lls).enumerate() {
            let t = frame.time.ok_or_else(|| {
                Error::dataset(
                    &camera.sequence,
                    None,
                    format!("frame {} has no time stamp: a camera track is placed by time (make-tour --laser-tour writes them)", i + 1),
                )
            })?;
            let at = poses.partition_point(|(pt, _)| *pt <= t);
            let Some((_, pose)) = at.checked_sub(1).map(|k| poses[k]) else {
                continue;
            };
            let Some(room) = room_at(&self.grid, &self.rooms, pose.x, pose.y, self.reach) else {
                continue;
            };
            let mut post = vec![0.0; self.classes.len()];
            for (c, l) in camera.model.log_posterior(ll).iter().enumerate() {
                if let Some(r) = column[c] {
                    post[r] += l.exp();
                }
            }
            if post.iter().sum::<f64>() <= 0.0 {
                continue;
            }
            self.evidence.add_weighted(room, &post, camera.weight)?;
            placed += 1;
        }
        Ok(placed)
    }
}

/// Runs a [`MapRequest`] with `model`.
pub fn label_map(
    model: &Model,
    r: &MapRequest,
    progress: &dyn crate::Progress,
) -> Result<LabelledMap> {
    if let Some(resolution) = r.resolution {
        placekit_core::raster::check_resolution(resolution)?;
    }
    r.input.check()?;
    let whole = r
        .input
        .is_given()
        .then(|| {
            r.input
                .read_whole(&r.input.laser_log, &r.input.labels, progress)
        })
        .transpose()?;
    let source = r
        .map
        .as_ref()
        .or(r.input.laser_log.first())
        .ok_or_else(|| {
            Error::usage("a labelled map needs scans with poses, or a map with simulated scans")
        })?;
    let grid = match (&r.map, &whole) {
        (Some(m), _) => placekit_map::load(m, r.resolution)?,
        (None, Some(w)) => map_of_scans(&w.scans, source, r.resolution, r.save_map.as_deref())?,
        (None, None) => unreachable!("a source is a map or a log"),
    };
    let scans = whole.map(|w| r.input.selected(w)).transpose()?;
    let rooms = placekit_map::segment(&grid, &r.segment)
        .map_err(|e| e.about(&source.display().to_string()))?;
    let doors = placekit_map::doorway::doorways(&grid, &rooms);
    let mut labelled = match (&r.simulate, &scans) {
        (Some(sim), _) => {
            label_rooms_by_simulation(model, grid, rooms, doors, sim, scans.as_ref(), &r.labels)?
        }
        (None, Some(s)) => label_rooms(model, s, grid, rooms, doors, &r.labels)?,
        (None, None) => {
            return Err(Error::usage(
                "a map alone is labelled from simulated scans (--simulate); give scans otherwise",
            ))
        }
    };
    if let Some(camera) = &r.camera {
        let run = scans.as_ref().ok_or_else(|| {
            Error::usage("camera frames are placed by the run's poses: they need its scans")
        })?;
        labelled.add_camera_frames(camera, run, progress)?;
    }
    Ok(labelled)
}

/// The rooms of runs as recordings: each group of `set` (a run through one building, e.g. a
/// simulated tour) drawn into its map at `resolution`, cut into rooms by `segment`, and every
/// room its scans visited made one group (`<run>#room<id>`) whose scans all carry the room's
/// majority label (doorway labels left out; rooms without a label are dropped, as are scans
/// in no room within `reach`). Whole-room models trained on these see rooms as `placekit map`
/// cuts them: doors open, entered and left along the run's path.
pub fn rooms_of_runs(
    set: &ScanSet,
    segment: &placekit_map::SegmentParams,
    resolution: Option<f64>,
    reach: f64,
) -> Result<ScanSet> {
    let mut out = ScanSet {
        scans: Vec::new(),
        labels: Vec::new(),
        group: Vec::new(),
        groups: Vec::new(),
        skipped: set.skipped.clone(),
    };
    for (g, members) in set.group_members().into_iter().enumerate() {
        let run = set.select(&members);
        let name = &set.groups[g];
        let grid = map_of_scans(&run.scans, Path::new(name), resolution, None)?;
        let rooms = placekit_map::segment(&grid, segment).map_err(|e| e.about(name))?;
        let mut per_room: Vec<Vec<usize>> = vec![Vec::new(); rooms.rooms() + 1];
        for (i, s) in run.scans.iter().enumerate() {
            if let Some(r) = s.pose.and_then(|p| room_at(&grid, &rooms, p.x, p.y, reach)) {
                per_room[r as usize].push(i);
            }
        }
        for (r, scans) in per_room.iter().enumerate().skip(1) {
            let mut counts: std::collections::BTreeMap<&str, usize> = Default::default();
            for &i in scans {
                if let Some(l) = run.labels[i].as_deref() {
                    if !NOT_ROOM_CATEGORIES.contains(&l) {
                        *counts.entry(l).or_default() += 1;
                    }
                }
            }
            // The majority, ties to the first name.
            let Some((label, _)) = counts.iter().max_by(|a, b| a.1.cmp(b.1).then(b.0.cmp(a.0)))
            else {
                continue;
            };
            let group = out.groups.len();
            out.groups.push(format!("{name}#room{r}"));
            for &i in scans {
                out.scans.push(run.scans[i].clone());
                out.labels.push(Some(label.to_string()));
                out.group.push(group);
            }
        }
    }
    Ok(out)
}
