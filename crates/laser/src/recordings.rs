//! Simulated recordings written as DR files: many worlds (generated apartments, R2V floor
//! plans, labelled maps) each walked by a simulated sensor, in parallel. This is what
//! `placekit simulate` runs (issue 26: the orchestration belongs with the sensor, not in the
//! command line).
//!
//! A world's walk is one of [`Walk`]: its rooms toured one by one ([`simulate_rooms`], one
//! file per room under `out/<category>/`, the Domestic Rooms layout of Uršič et al. 2013), a
//! walk across rooms through open doors ([`cross_room_tour`]), or random poses
//! ([`random_poses`]), one file per world. World `i` draws from a generator derived from the
//! seed and `i`, so the files do not depend on the thread count. A plan that cannot be read or
//! a world too small for a tour is a note, not an error: a batch of 120 plans goes on.

use std::path::{Path, PathBuf};

use placekit_core::{Error, Result, SplitMix64};
use rayon::prelude::*;

use crate::io::dr::{self, DrRow};
use crate::sensor::SensorModel;
use crate::simulate::{random_poses, simulate_rooms, RoomsParams, NO_ROOM};
use crate::tour::{cross_room_tour, TourParams};
use crate::world::{floorplan, generated, labelled_map, World};

/// Where a world comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum WorldSource {
    /// Procedurally generated apartment number `k` ([`generated::apartment`]).
    Generated(usize),
    /// An R2V floor plan, with the id its files are named by.
    Plan {
        /// The plan file.
        path: PathBuf,
        /// A file-name-safe id ([`plan_id`]).
        id: String,
    },
    /// A labelled occupancy map (an ipa_room_segmentation PNG).
    Map(PathBuf),
}

/// What the robot does in each world.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Walk {
    /// Every room of the chosen categories toured on its own (`scans` per room, or the
    /// density default of [`TourParams`]).
    Rooms,
    /// A walk through open doors visiting `visits` rooms.
    CrossRoom {
        /// Rooms visited.
        visits: usize,
    },
    /// Scans at `scans` random poses over the whole world, doors open.
    RandomPoses {
        /// Scans per world.
        scans: usize,
    },
}

/// The settings of a batch of recordings.
#[derive(Clone, Debug)]
pub struct RecordingParams {
    /// The simulated sensor.
    pub sensor: SensorModel,
    /// What the robot does.
    pub walk: Walk,
    /// The tours' settings (radius, scans per room, open doors); its seed is replaced per
    /// world.
    pub tour: TourParams,
    /// The room categories a room walk tours.
    pub categories: Vec<String>,
    /// How plans and generated apartments become worlds (door width, icons, furniture; the
    /// furniture's seed is replaced per world).
    pub plan: floorplan::FloorplanParams,
    /// Metres per pixel of the labelled maps.
    pub map_resolution: f64,
    /// The seed every world's generator derives from.
    pub seed: u64,
    /// Write `.txt.gz` instead of `.txt`.
    pub gzip: bool,
}

/// What a batch wrote.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Recorded {
    /// DR files written.
    pub files: usize,
    /// Scans in them.
    pub scans: usize,
    /// What was left out and why (rooms dropped, plans unreadable, worlds without a tour), in
    /// world order.
    pub notes: Vec<String>,
}

/// The most worlds one batch walks (issue 29: `--generated 1000000000` asked for 24 GB).
pub const MAX_WORLDS: usize = 100_000;

/// Checks a number of worlds before their sources are listed.
pub fn check_worlds(n: usize) -> Result<()> {
    if n > MAX_WORLDS {
        return Err(Error::param(
            "generated",
            format!("{n} worlds; at most {MAX_WORLDS} in one batch"),
        ));
    }
    Ok(())
}

/// Plan files (`.txt`) under `paths`: files as given, folders searched recursively, each
/// folder's entries sorted by name.
pub fn plan_files(paths: &[PathBuf]) -> Result<Vec<PathBuf>> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) -> Result<()> {
        let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
            .map_err(|e| Error::io(dir, e))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                walk(&p, out)?;
            } else if p.extension().is_some_and(|e| e == "txt") {
                out.push(p);
            }
        }
        Ok(())
    }
    let mut out = Vec::new();
    for p in paths {
        if p.is_dir() {
            walk(p, &mut out)?;
        } else {
            out.push(p.clone());
        }
    }
    Ok(out)
}

/// A file-name-safe id of plan `p`: its path below the first of `roots` (folders) that holds
/// it, without extension, `/` as `-`.
pub fn plan_id(p: &Path, roots: &[PathBuf]) -> String {
    let rel = roots
        .iter()
        .filter(|r| r.is_dir())
        .find_map(|r| p.strip_prefix(r).ok())
        .unwrap_or(p);
    rel.with_extension("")
        .to_string_lossy()
        .replace(['/', '\\'], "-")
}

impl RecordingParams {
    /// Checks the settings that would make every world record nothing (issue 29, class 8).
    pub fn check(&self) -> Result<()> {
        self.sensor.check()?;
        let positive = |name: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::param(
                    name,
                    format!("{v}: must be a finite number > 0"),
                ))
            }
        };
        positive("door-width", self.plan.door_width)?;
        positive("map-resolution", self.map_resolution)?;
        positive("radius", self.tour.radius)?;
        // Counts are bounded too: every scan is held while its world is recorded (10^9 scans
        // per room asked for 128 GB at once; issue 29, class 3).
        let hint = "about 3 KB each while a world is recorded";
        match self.walk {
            Walk::Rooms if self.categories.is_empty() => {
                Err(Error::param("categories", "no room category to tour"))
            }
            Walk::Rooms => self.tour.scans.map_or(Ok(()), |n| {
                placekit_core::check_count(
                    "scans",
                    n,
                    MAX_SCANS_PER_ROOM,
                    "0 scans per room: give at least 1",
                    hint,
                )
            }),
            Walk::RandomPoses { scans } => placekit_core::check_count(
                "scans",
                scans,
                MAX_SCANS_PER_WORLD,
                "0 scans per world: give at least 1",
                hint,
            ),
            Walk::CrossRoom { visits } => placekit_core::check_count(
                "visits",
                visits,
                MAX_VISITS,
                "a tour visits at least 1 room",
                "each visit records a walk to a room",
            ),
        }
    }
}

/// The most scans recorded in one room of a rooms tour.
pub const MAX_SCANS_PER_ROOM: usize = 100_000;
/// The most scans recorded at random poses in one world.
pub const MAX_SCANS_PER_WORLD: usize = 1_000_000;
/// The most rooms one cross-room tour visits.
pub const MAX_VISITS: usize = 100_000;

/// Walks every world of `sources` as `params` says and writes its DR files under `out`
/// (created); `on_world` is called as each world is done (for a progress bar). A batch that
/// writes no file at all is an error that says why (the notes of its first worlds).
pub fn record(
    sources: &[WorldSource],
    params: &RecordingParams,
    out: &Path,
    on_world: &(dyn Fn() + Sync),
) -> Result<Recorded> {
    params.check()?;
    check_worlds(sources.len())?;
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let results: Vec<Result<Recorded>> = sources
        .par_iter()
        .enumerate()
        .map(|(i, source)| {
            let r = record_world(i, source, params, out);
            on_world();
            r
        })
        .collect();
    let mut total = Recorded::default();
    for r in results {
        let r = r?;
        total.files += r.files;
        total.scans += r.scans;
        total.notes.extend(r.notes);
    }
    if total.files == 0 {
        let why = match total.notes.len() {
            0 => "no world has a room of the chosen categories".to_string(),
            n => format!(
                "{}{}",
                total.notes[..n.min(3)].join("; "),
                if n > 3 {
                    format!("; and {} more", n - 3)
                } else {
                    String::new()
                }
            ),
        };
        return Err(Error::InvalidData(format!(
            "0 recordings from {} world(s): {why}",
            sources.len()
        )));
    }
    Ok(total)
}

/// World `i` built and walked; its files written.
fn record_world(
    i: usize,
    source: &WorldSource,
    params: &RecordingParams,
    out: &Path,
) -> Result<Recorded> {
    let seed = SplitMix64::derive(params.seed, i as u64).next_u64();
    let plan = floorplan::FloorplanParams {
        furniture: floorplan::FurnitureParams {
            seed,
            ..params.plan.furniture.clone()
        },
        ..params.plan.clone()
    };
    let (mut world, id): (World, String) = match source {
        WorldSource::Generated(k) => {
            let p = floorplan::FloorplanParams {
                scale: Some(1.0),
                ..plan
            };
            let rows = generated::apartment(*k as u64);
            (
                floorplan::build(&rows, &format!("apartment {k}"), &p)?,
                format!("apartment-{k}"),
            )
        }
        WorldSource::Map(path) => {
            let w = labelled_map::load(path, params.map_resolution)?;
            let id = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            (w, id)
        }
        WorldSource::Plan { path, id } => match floorplan::load(path, &plan) {
            Ok(w) => (w, id.clone()),
            Err(e) => {
                return Ok(Recorded {
                    notes: vec![format!("{}: {e}", path.display())],
                    ..Recorded::default()
                })
            }
        },
    };
    let mut notes: Vec<String> = world
        .dropped
        .iter()
        .map(|(l, why)| format!("{id}: {l} dropped: {why}"))
        .collect();
    let ext = if params.gzip { "txt.gz" } else { "txt" };
    let tour = TourParams {
        seed,
        ..params.tour.clone()
    };
    let (files, scans) = match params.walk {
        Walk::Rooms => {
            let rooms_params = RoomsParams {
                categories: params.categories.clone(),
                sensor: params.sensor.clone(),
                tour,
                ..RoomsParams::default()
            };
            let (rooms, skipped) = simulate_rooms(&mut world, &rooms_params)?;
            notes.extend(skipped.into_iter().map(|s| format!("{id}: {s}")));
            let mut n = 0;
            for r in &rooms {
                let dir = out.join(&r.category);
                std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
                let name = format!("{id}-{}.{ext}", r.region.replace('#', ""));
                dr::write(&dir.join(name), &r.rows)?;
                n += r.rows.len();
            }
            (rooms.len(), n)
        }
        Walk::CrossRoom { visits } => {
            let steps = match cross_room_tour(&mut world, &params.sensor, &tour, visits) {
                Ok(s) => s,
                Err(Error::InvalidData(m)) => {
                    notes.push(format!("{id}: no tour: {m}"));
                    return Ok(Recorded {
                        notes,
                        ..Recorded::default()
                    });
                }
                Err(e) => return Err(e),
            };
            let rows: Vec<DrRow> = steps
                .into_iter()
                .map(|s| DrRow {
                    scan: s.scan,
                    room: s.label.unwrap_or_else(|| NO_ROOM.into()),
                })
                .collect();
            dr::write(&out.join(format!("{id}.{ext}")), &rows)?;
            (1, rows.len())
        }
        Walk::RandomPoses { scans } => {
            let rows = random_poses(&mut world, &params.sensor, scans, tour.radius, seed)?;
            dr::write(&out.join(format!("{id}.{ext}")), &rows)?;
            (1, rows.len())
        }
    };
    Ok(Recorded {
        files,
        scans,
        notes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(walk: Walk) -> RecordingParams {
        RecordingParams {
            sensor: SensorModel::hokuyo_urg04lx(),
            walk,
            tour: TourParams {
                scans: Some(8),
                ..TourParams::default()
            },
            categories: vec!["bedroom".into(), "corridor".into()],
            plan: floorplan::FloorplanParams::default(),
            map_resolution: 0.05,
            seed: 5,
            gzip: false,
        }
    }

    #[test]
    fn recordings_are_the_same_whatever_the_threads_and_read_back() {
        let sources = [WorldSource::Generated(3), WorldSource::Generated(4)];
        let p = params(Walk::Rooms);
        let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
        let ra = record(&sources, &p, a.path(), &|| {}).unwrap();
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let rb = one
            .install(|| record(&sources, &p, b.path(), &|| {}))
            .unwrap();
        assert_eq!(ra, rb);
        // Two bedrooms and a corridor per generated apartment, 8 scans each.
        assert_eq!((ra.files, ra.scans), (6, 48));
        for f in [
            "bedroom/apartment-3-bedroom1.txt",
            "bedroom/apartment-3-bedroom2.txt",
            "corridor/apartment-4-corridor1.txt",
        ] {
            let (x, y) = (a.path().join(f), b.path().join(f));
            assert_eq!(
                std::fs::read(&x).unwrap(),
                std::fs::read(&y).unwrap(),
                "{f}"
            );
            let rows = dr::read(&x, crate::io::ReadOptions::default())
                .unwrap()
                .rows;
            assert_eq!(rows.len(), 8, "{f}");
            assert!(rows.iter().all(|r| f.starts_with(&r.room)), "{f}");
        }
    }

    #[test]
    fn settings_that_record_nothing_are_errors() {
        let dir = tempfile::tempdir().unwrap();
        let sources = [WorldSource::Generated(3)];
        let record_with = |p: RecordingParams| {
            record(&sources, &p, &dir.path().join("out"), &|| {})
                .unwrap_err()
                .to_string()
        };
        let mut p = params(Walk::Rooms);
        p.tour.scans = Some(0);
        assert!(record_with(p).contains("`scans`"));
        assert!(record_with(params(Walk::RandomPoses { scans: 0 })).contains("`scans`"));
        assert!(record_with(params(Walk::CrossRoom { visits: 0 })).contains("`visits`"));
        assert!(record_with(params(Walk::CrossRoom {
            visits: 1_000_000_000
        }))
        .contains("use 1..=100000"));
        assert!(record_with(params(Walk::RandomPoses {
            scans: 1_000_000_000
        }))
        .contains("use 1..=1000000"));
        let mut p = params(Walk::Rooms);
        p.plan.door_width = 0.0;
        assert!(record_with(p).contains("`door-width`"));
        // Valid settings, but no world has a room to tour: an error saying so, not 0 files.
        let mut p = params(Walk::Rooms);
        p.categories = vec!["garage".into()];
        let e = record_with(p);
        assert!(e.contains("0 recordings from 1 world"), "{e}");
        assert!(
            !dir.path().join("out").exists()
                || std::fs::read_dir(dir.path().join("out")).unwrap().count() == 0
        );
    }

    #[test]
    fn an_unreadable_plan_is_a_note_and_the_batch_goes_on() {
        let dir = tempfile::tempdir().unwrap();
        let bad = dir.path().join("bad.txt");
        std::fs::write(&bad, "not a plan\n").unwrap();
        let plans = plan_files(&[dir.path().to_path_buf()]).unwrap();
        assert_eq!(plans, vec![bad.clone()]);
        let sources = [
            WorldSource::Plan {
                path: bad.clone(),
                id: plan_id(&bad, &[dir.path().to_path_buf()]),
            },
            WorldSource::Generated(3),
        ];
        let out = dir.path().join("out");
        let r = record(
            &sources,
            &params(Walk::RandomPoses { scans: 20 }),
            &out,
            &|| {},
        )
        .unwrap();
        assert_eq!((r.files, r.scans), (1, 20));
        assert_eq!(r.notes.len(), 1);
        assert!(r.notes[0].contains("bad.txt"), "{:?}", r.notes);
    }
}
