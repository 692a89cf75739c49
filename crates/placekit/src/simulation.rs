//! Simulated recordings as one request: which worlds (R2V floor plans, labelled occupancy
//! maps, or generated apartments), which sensor, what the robot does, and where the DR files
//! go ([`SimulationRequest`]), run by the laser crate's [`record`].
//!
//! [`SimulationRequest`] is at the same time the CLI's `simulate` flags: with the `cli`
//! feature it derives `clap::Args`. Its doc comments are the flags' `--help` text, written for
//! a terminal (`OUT/<world>.txt`), hence the lint allowed.
#![allow(rustdoc::invalid_html_tags)]

use std::path::PathBuf;

use placekit_core::{Error, Result};
use placekit_eval::dataset::ScanSet;
use placekit_laser::io::carmen::CarmenOptions;
use placekit_laser::recordings::{
    check_worlds, plan_files, plan_id, record, RecordingParams, Walk, WorldSource,
};
use placekit_laser::sensor::SensorModel;
use placekit_laser::tour::TourParams;
use placekit_laser::world::floorplan;

use crate::exploratory::DR_CATEGORIES;
use crate::progress::{note_all, Progress};

/// The defaults the flags show (`--help`) and start from.
#[cfg(feature = "cli")]
fn d() -> SimulationRequest {
    SimulationRequest::default()
}

/// Scans per world of a random-poses walk without `--scans`.
pub const RANDOM_POSE_SCANS: usize = 2000;

/// Rooms a cross-room tour visits without `--visits`.
pub const CROSS_ROOM_VISITS: usize = 20;

/// What the robot does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum SimTour {
    /// Every room of the chosen categories toured on its own, doors closed: one DR file per
    /// room, OUT/<category>/<plan>-<room>.txt (the DR dataset's layout).
    Rooms,
    /// A walk through open doors across rooms: one DR file per world, OUT/<world>.txt.
    CrossRoom,
    /// Scans at random poses over the whole world, doors open: OUT/<world>.txt.
    RandomPoses,
}

/// What to simulate, and where to write it.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct SimulationRequest {
    /// R2V floor plans: plan files, or folders searched for them (sorted).
    #[cfg_attr(feature = "cli", arg(long))]
    pub plans: Vec<PathBuf>,
    /// Labelled occupancy maps (ipa_room_segmentation PNGs: 77 room, 115 corridor, 179
    /// doorway).
    #[cfg_attr(feature = "cli", arg(long))]
    pub map: Vec<PathBuf>,
    /// Metres per pixel of --map.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().map_resolution))]
    pub map_resolution: f64,
    /// Instead of plans or maps: N procedurally generated apartments (a corridor, a living
    /// room, two bedrooms, a bathroom; needs no data), numbered from --skip.
    #[cfg_attr(feature = "cli", arg(long))]
    pub generated: Option<usize>,
    /// Room tours: leave the doors open (the robot stays in its room but sees through them).
    #[cfg_attr(feature = "cli", arg(long))]
    pub doors_open: bool,
    /// The sensor's beam geometry and range taken from the first scan of this log or DR file
    /// (so that simulated scans match a real recording); noise and dropout stay --sensor's.
    #[cfg_attr(feature = "cli", arg(long))]
    pub geometry_from: Option<PathBuf>,
    /// Skip the first N plans found (to keep training and test apartments apart).
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().skip))]
    pub skip: usize,
    /// Use at most N plans.
    #[cfg_attr(feature = "cli", arg(long))]
    pub limit: Option<usize>,
    /// Where to write the DR files.
    #[cfg_attr(feature = "cli", arg(long))]
    pub out: PathBuf,
    /// What the robot does.
    #[cfg_attr(feature = "cli", arg(long, value_enum, default_value_t = d().tour))]
    pub tour: SimTour,
    /// Sensor: hokuyo (URG-04LX, 240 degrees, 5.6 m), sick (180 degrees, 1 degree, 80 m),
    /// sick-0.5, 360.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().sensor))]
    pub sensor: String,
    /// Range noise (metres, one sigma) [default: the sensor's, 0.01].
    #[cfg_attr(feature = "cli", arg(long))]
    pub noise: Option<f32>,
    /// Probability of a random no-return per beam [default: the sensor's, 0.002].
    #[cfg_attr(feature = "cli", arg(long))]
    pub dropout: Option<f64>,
    /// Room categories toured (rooms tour) [default: living_room,corridor,bathroom,bedroom].
    #[cfg_attr(feature = "cli", arg(long, value_delimiter = ','))]
    pub categories: Vec<String>,
    /// Scans per room (rooms tour; default: 30 per square metre, 100..600), per world
    /// (random poses; default 2000).
    #[cfg_attr(feature = "cli", arg(long))]
    pub scans: Option<usize>,
    /// Rooms visited by a cross-room tour.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().visits))]
    pub visits: usize,
    /// Random furniture pieces per room (plans).
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().furniture))]
    pub furniture: usize,
    /// Do not draw the plans' furniture icons (bathtub, toilet, basin, counter).
    #[cfg_attr(feature = "cli", arg(long))]
    pub no_icons: bool,
    /// Door width in metres, which sets a plan's scale.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().door_width))]
    pub door_width: f64,
    /// Robot radius in metres.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().radius))]
    pub radius: f64,
    /// Write gzipped files (.txt.gz).
    #[cfg_attr(feature = "cli", arg(long))]
    pub gzip: bool,
    /// Seed of everything random.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().seed))]
    pub seed: u64,
}

impl Default for SimulationRequest {
    /// No worlds yet; the laser crate's tour, floor-plan and furniture defaults, the Hokuyo.
    fn default() -> Self {
        let (tour, plan) = (TourParams::default(), floorplan::FloorplanParams::default());
        SimulationRequest {
            plans: Vec::new(),
            map: Vec::new(),
            map_resolution: placekit_laser::world::labelled_map::IPA_RESOLUTION,
            generated: None,
            doors_open: tour.doors_open,
            geometry_from: None,
            skip: 0,
            limit: None,
            out: PathBuf::new(),
            tour: SimTour::Rooms,
            sensor: SensorModel::hokuyo_urg04lx().name,
            noise: None,
            dropout: None,
            categories: Vec::new(),
            scans: None,
            visits: CROSS_ROOM_VISITS,
            furniture: plan.furniture.per_room,
            no_icons: !plan.icons,
            door_width: plan.door_width,
            radius: tour.radius,
            gzip: false,
            seed: tour.seed,
        }
    }
}

impl SimulationRequest {
    /// The sensor: `--sensor`'s, with `--noise`, `--dropout` and `--geometry-from` applied.
    pub fn sensor(&self) -> Result<SensorModel> {
        let mut sensor = SensorModel::by_name(&self.sensor)?;
        if let Some(n) = self.noise {
            sensor.noise_sd = n;
        }
        if let Some(d) = self.dropout {
            sensor.dropout = d;
        }
        if let Some(p) = &self.geometry_from {
            let set = ScanSet::read(p, None, CarmenOptions::default())?;
            let first = set.scans.first().ok_or_else(|| {
                Error::usage(format!(
                    "{}: no scans to take the geometry from",
                    p.display()
                ))
            })?;
            sensor.geometry = *first.geometry();
            sensor.name = format!("{} with the geometry of {}", sensor.name, p.display());
        }
        sensor.check()?;
        Ok(sensor)
    }

    /// The worlds, in order: plans (after `skip`, up to `limit`), maps, or generated
    /// apartments (named by number).
    pub fn worlds(&self) -> Result<Vec<WorldSource>> {
        let kinds = [
            !self.plans.is_empty(),
            !self.map.is_empty(),
            self.generated.is_some(),
        ];
        if kinds.iter().filter(|&&k| k).count() != 1 {
            return Err(Error::usage(
                "give one of --plans (R2V floor plans), --map (labelled maps) or --generated N",
            ));
        }
        let sources: Vec<WorldSource> = if let Some(n) = self.generated {
            check_worlds(n)?;
            (self.skip..self.skip.saturating_add(n))
                .map(WorldSource::Generated)
                .collect()
        } else if self.plans.is_empty() {
            self.map.iter().cloned().map(WorldSource::Map).collect()
        } else {
            plan_files(&self.plans)?
                .into_iter()
                .skip(self.skip)
                .take(self.limit.unwrap_or(usize::MAX))
                .map(|path| WorldSource::Plan {
                    id: plan_id(&path, &self.plans),
                    path,
                })
                .collect()
        };
        if sources.is_empty() {
            return Err(Error::usage("no floor plans or maps found"));
        }
        Ok(sources)
    }

    /// The recording's parameters, with `sensor`.
    pub fn params(&self, sensor: SensorModel) -> RecordingParams {
        RecordingParams {
            walk: match self.tour {
                SimTour::Rooms => Walk::Rooms,
                SimTour::CrossRoom => Walk::CrossRoom {
                    visits: self.visits,
                },
                SimTour::RandomPoses => Walk::RandomPoses {
                    scans: self.scans.unwrap_or(RANDOM_POSE_SCANS),
                },
            },
            tour: TourParams {
                radius: self.radius,
                scans: self.scans.filter(|_| self.tour == SimTour::Rooms),
                doors_open: self.doors_open,
                seed: self.seed,
                ..TourParams::default()
            },
            categories: if self.categories.is_empty() {
                DR_CATEGORIES.iter().map(|s| s.to_string()).collect()
            } else {
                self.categories.clone()
            },
            plan: floorplan::FloorplanParams {
                door_width: self.door_width,
                icons: !self.no_icons,
                furniture: floorplan::FurnitureParams {
                    per_room: self.furniture,
                    seed: self.seed,
                    ..Default::default()
                },
                ..Default::default()
            },
            map_resolution: self.map_resolution,
            seed: self.seed,
            gzip: self.gzip,
            sensor,
        }
    }
}

/// Simulates what `r` asks for and writes its DR files; notes what was left out; returns the
/// line `placekit simulate` prints.
pub fn simulate(r: &SimulationRequest, progress: &dyn Progress) -> Result<String> {
    let sources = r.worlds()?;
    let params = r.params(r.sensor()?);
    progress.stage("simulating", sources.len());
    let recorded = record(&sources, &params, &r.out, &|| progress.advance(1))?;
    progress.finish();
    note_all(progress, recorded.notes.iter(), " notes");
    Ok(format!(
        "simulated {} world(s) with the {} ({}): {} file(s), {} scans in {}",
        sources.len(),
        params.sensor.name,
        params.sensor.geometry.summary(),
        recorded.files,
        recorded.scans,
        r.out.display()
    ))
}

/// The flags' defaults are the request's `Default` (itself the laser crate's defaults).
#[cfg(all(test, feature = "cli"))]
mod tests {
    use super::*;
    use clap::{Args, Command, FromArgMatches};

    #[test]
    fn simulate_flags_default_to_the_requests_default() {
        let m = SimulationRequest::augment_args(Command::new("m"))
            .get_matches_from(["m", "--out", "o"]);
        let flags = SimulationRequest::from_arg_matches(&m).unwrap();
        let d = SimulationRequest {
            out: "o".into(),
            ..SimulationRequest::default()
        };
        assert_eq!(flags, d);
        assert_eq!(
            (d.radius, d.door_width, d.map_resolution, d.sensor.as_str()),
            (0.2, 0.85, 0.05, "hokuyo")
        );
    }
}
