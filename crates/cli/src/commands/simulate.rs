//! `placekit simulate`: laser scans in floor plans or labelled maps, written as DR rows.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use placekit::eval::dataset::ScanSet;
use placekit::exploratory::DR_CATEGORIES;
use placekit::laser::io::carmen::CarmenOptions;
use placekit::laser::io::dr::{self, DrRow};
use placekit::laser::sensor::SensorModel;
use placekit::laser::simulate::{random_poses, simulate_rooms, RoomsParams, NO_ROOM};
use placekit::laser::tour::{cross_room_tour, TourParams};
use placekit::laser::world::{floorplan, labelled_map, World};
use placekit::Progress;

use crate::args::{SimTour, SimulateCmd};
use crate::progress::Bars;
use crate::usage::usage;

/// Plan files under the given paths (folders searched recursively, sorted).
fn plan_files(paths: &[PathBuf]) -> Result<Vec<PathBuf>> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) -> Result<()> {
        let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
            .with_context(|| format!("{}", dir.display()))?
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

/// A file-name-safe id of a plan: its path below the common folder, `/` as `-`.
fn plan_id(p: &Path, roots: &[PathBuf]) -> String {
    let rel = roots
        .iter()
        .filter(|r| r.is_dir())
        .find_map(|r| p.strip_prefix(r).ok())
        .unwrap_or(p);
    rel.with_extension("")
        .to_string_lossy()
        .replace(['/', '\\'], "-")
}

/// `simulate`.
pub(crate) fn simulate(c: SimulateCmd, bars: &Bars) -> Result<()> {
    use rayon::prelude::*;
    let mut sensor = SensorModel::by_name(&c.sensor)?;
    if let Some(n) = c.noise {
        sensor.noise_sd = n;
    }
    if let Some(d) = c.dropout {
        sensor.dropout = d;
    }
    if let Some(p) = &c.geometry_from {
        let set = ScanSet::read(p, None, CarmenOptions::default())?;
        let first = set.scans.first().ok_or_else(|| {
            usage(format!(
                "{}: no scans to take the geometry from",
                p.display()
            ))
        })?;
        sensor.geometry = *first.geometry();
        sensor.name = format!("{} with the geometry of {}", sensor.name, p.display());
    }
    sensor.check()?;
    let kinds = [
        !c.plans.is_empty(),
        !c.map.is_empty(),
        c.generated.is_some(),
    ];
    if kinds.iter().filter(|&&k| k).count() != 1 {
        return Err(usage(
            "give one of --plans (R2V floor plans), --map (labelled maps) or --generated N",
        ));
    }
    std::fs::create_dir_all(&c.out).with_context(|| format!("{}", c.out.display()))?;
    let ext = if c.gzip { "txt.gz" } else { "txt" };
    let tour = TourParams {
        radius: c.radius,
        scans: c.scans.filter(|_| c.tour == SimTour::Rooms),
        doors_open: c.doors_open,
        seed: c.seed,
        ..TourParams::default()
    };
    // Worlds, in order: plans (after --skip, up to --limit), maps, or generated apartments
    // (named by number).
    let sources: Vec<PathBuf> = if let Some(n) = c.generated {
        (c.skip..c.skip + n)
            .map(|k| PathBuf::from(format!("apartment-{k}")))
            .collect()
    } else if c.plans.is_empty() {
        c.map.clone()
    } else {
        let all = plan_files(&c.plans)?;
        all.into_iter()
            .skip(c.skip)
            .take(c.limit.unwrap_or(usize::MAX))
            .collect()
    };
    if sources.is_empty() {
        return Err(usage("no floor plans or maps found"));
    }
    let plan_params = floorplan::FloorplanParams {
        door_width: c.door_width,
        icons: !c.no_icons,
        furniture: floorplan::FurnitureParams {
            per_room: c.furniture,
            seed: c.seed,
            ..Default::default()
        },
        ..Default::default()
    };
    let categories: Vec<String> = if c.categories.is_empty() {
        DR_CATEGORIES.iter().map(|s| s.to_string()).collect()
    } else {
        c.categories.clone()
    };
    bars.stage("simulating", sources.len());
    let results: Vec<Result<(usize, usize, Vec<String>)>> = sources
        .par_iter()
        .enumerate()
        .map(|(i, src)| -> Result<(usize, usize, Vec<String>)> {
            let seed = placekit::core::SplitMix64::derive(c.seed, i as u64).next_u64();
            let (mut world, id): (World, String) = if c.generated.is_some() {
                let k = c.skip + i;
                let p = floorplan::FloorplanParams {
                    scale: Some(1.0),
                    furniture: floorplan::FurnitureParams {
                        seed,
                        ..plan_params.furniture.clone()
                    },
                    ..plan_params.clone()
                };
                let rows = placekit::laser::world::generated::apartment(k as u64);
                (
                    floorplan::build(&rows, &format!("apartment {k}"), &p)?,
                    format!("apartment-{k}"),
                )
            } else if c.plans.is_empty() {
                let w = labelled_map::load(src, c.map_resolution)?;
                let id = src
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default();
                (w, id)
            } else {
                let p = floorplan::FloorplanParams {
                    furniture: floorplan::FurnitureParams {
                        seed,
                        ..plan_params.furniture.clone()
                    },
                    ..plan_params.clone()
                };
                match floorplan::load(src, &p) {
                    Ok(w) => (w, plan_id(src, &c.plans)),
                    Err(e) => {
                        bars.advance(1);
                        return Ok((0, 0, vec![format!("{}: {e}", src.display())]));
                    }
                }
            };
            let mut notes: Vec<String> = world
                .dropped
                .iter()
                .map(|(l, why)| format!("{id}: {l} dropped: {why}"))
                .collect();
            let (files, scans) = match c.tour {
                SimTour::Rooms => {
                    let params = RoomsParams {
                        categories: categories.clone(),
                        sensor: sensor.clone(),
                        tour: TourParams {
                            seed,
                            ..tour.clone()
                        },
                        ..RoomsParams::default()
                    };
                    let (rooms, skipped) = simulate_rooms(&mut world, &params)?;
                    notes.extend(skipped.into_iter().map(|s| format!("{id}: {s}")));
                    let mut n = 0;
                    for r in &rooms {
                        let dir = c.out.join(&r.category);
                        std::fs::create_dir_all(&dir)
                            .with_context(|| format!("{}", dir.display()))?;
                        let name = format!("{id}-{}.{ext}", r.region.replace('#', ""));
                        dr::write(&dir.join(name), &r.rows)?;
                        n += r.rows.len();
                    }
                    (rooms.len(), n)
                }
                SimTour::CrossRoom => {
                    let steps = match cross_room_tour(
                        &mut world,
                        &sensor,
                        &TourParams {
                            seed,
                            ..tour.clone()
                        },
                        c.visits,
                    ) {
                        Ok(s) => s,
                        Err(placekit::core::Error::InvalidData(m)) => {
                            bars.advance(1);
                            notes.push(format!("{id}: no tour: {m}"));
                            return Ok((0, 0, notes));
                        }
                        Err(e) => return Err(e.into()),
                    };
                    let rows: Vec<DrRow> = steps
                        .into_iter()
                        .map(|s| DrRow {
                            scan: s.scan,
                            room: s.label.unwrap_or_else(|| NO_ROOM.into()),
                        })
                        .collect();
                    dr::write(&c.out.join(format!("{id}.{ext}")), &rows)?;
                    (1, rows.len())
                }
                SimTour::RandomPoses => {
                    let rows =
                        random_poses(&mut world, &sensor, c.scans.unwrap_or(2000), c.radius, seed)?;
                    dr::write(&c.out.join(format!("{id}.{ext}")), &rows)?;
                    (1, rows.len())
                }
            };
            bars.advance(1);
            Ok((files, scans, notes))
        })
        .collect();
    bars.finish();
    let (mut files, mut scans, mut notes) = (0, 0, Vec::new());
    for r in results {
        let (f, s, n) = r?;
        files += f;
        scans += s;
        notes.extend(n);
    }
    crate::output::print_notes(notes.iter(), " notes");
    outln!(
        "simulated {} world(s) with the {} ({}): {files} file(s), {scans} scans in {}",
        sources.len(),
        sensor.name,
        sensor.geometry.summary(),
        c.out.display()
    );
    Ok(())
}
