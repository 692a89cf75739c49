//! `placekit simulate`: laser scans in floor plans or labelled maps, written as DR rows (the
//! library's [`record`]).

use anyhow::Result;
use placekit::eval::dataset::ScanSet;
use placekit::exploratory::DR_CATEGORIES;
use placekit::laser::io::carmen::CarmenOptions;
use placekit::laser::recordings::{
    check_worlds, plan_files, plan_id, record, RecordingParams, Walk, WorldSource,
};
use placekit::laser::sensor::SensorModel;
use placekit::laser::tour::TourParams;
use placekit::laser::world::floorplan;
use placekit::Progress;

use crate::args::{SimTour, SimulateCmd};
use crate::progress::Bars;
use crate::usage::usage;

/// `simulate`.
pub(crate) fn simulate(c: SimulateCmd, bars: &Bars) -> Result<()> {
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
    // Worlds, in order: plans (after --skip, up to --limit), maps, or generated apartments
    // (named by number).
    let sources: Vec<WorldSource> = if let Some(n) = c.generated {
        check_worlds(n)?;
        (c.skip..c.skip.saturating_add(n))
            .map(WorldSource::Generated)
            .collect()
    } else if c.plans.is_empty() {
        c.map.iter().cloned().map(WorldSource::Map).collect()
    } else {
        plan_files(&c.plans)?
            .into_iter()
            .skip(c.skip)
            .take(c.limit.unwrap_or(usize::MAX))
            .map(|path| WorldSource::Plan {
                id: plan_id(&path, &c.plans),
                path,
            })
            .collect()
    };
    if sources.is_empty() {
        return Err(usage("no floor plans or maps found"));
    }
    let params = RecordingParams {
        walk: match c.tour {
            SimTour::Rooms => Walk::Rooms,
            SimTour::CrossRoom => Walk::CrossRoom { visits: c.visits },
            SimTour::RandomPoses => Walk::RandomPoses {
                scans: c.scans.unwrap_or(2000),
            },
        },
        tour: TourParams {
            radius: c.radius,
            scans: c.scans.filter(|_| c.tour == SimTour::Rooms),
            doors_open: c.doors_open,
            seed: c.seed,
            ..TourParams::default()
        },
        categories: if c.categories.is_empty() {
            DR_CATEGORIES.iter().map(|s| s.to_string()).collect()
        } else {
            c.categories.clone()
        },
        plan: floorplan::FloorplanParams {
            door_width: c.door_width,
            icons: !c.no_icons,
            furniture: floorplan::FurnitureParams {
                per_room: c.furniture,
                seed: c.seed,
                ..Default::default()
            },
            ..Default::default()
        },
        map_resolution: c.map_resolution,
        seed: c.seed,
        gzip: c.gzip,
        sensor,
    };
    bars.stage("simulating", sources.len());
    let recorded = record(&sources, &params, &c.out, &|| bars.advance(1))?;
    bars.finish();
    crate::output::print_notes(recorded.notes.iter(), " notes");
    outln!(
        "simulated {} world(s) with the {} ({}): {} file(s), {} scans in {}",
        sources.len(),
        params.sensor.name,
        params.sensor.geometry.summary(),
        recorded.files,
        recorded.scans,
        c.out.display()
    );
    Ok(())
}
