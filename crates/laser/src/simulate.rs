//! Simulated laser datasets, written in the Domestic Rooms row format so that simulated and
//! real data go through the same readers (issue 11, item 2; Uršič et al. 2013, Sec. 5).
//!
//! - [`simulate_rooms`]: every room of the chosen categories of a floor plan, each toured on
//!   its own with its doors closed ([`crate::tour::room_tour`]): one DR file per room, as the
//!   DR dataset is organised. A region is toured when exactly one of its labels is a chosen
//!   category (an open kitchen-living room labelled both is left out when both are chosen),
//!   it has at least `min_area` square metres and the robot fits in it somewhere.
//! - [`random_poses`]: scans at poses drawn uniformly over the cells of a world where the
//!   robot fits, headings uniform, doors open: the single-shot data of a labelled map (Mozos et
//!   al. 2005 label every pose of their maps).
//!
//! Every plan, room and pose draws from generators derived from the seed and its own index,
//! so a dataset is the same whatever the number of threads.

use placekit_core::{Error, Result, SplitMix64};
use serde::{Deserialize, Serialize};

use crate::io::dr::DrRow;
use crate::scan::Pose;
use crate::sensor::SensorModel;
use crate::tour::{room_tour, TourParams};
use crate::world::World;

/// The label written for poses in no region.
pub const NO_ROOM: &str = "transition";

/// Which rooms of a world are toured, and how.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RoomsParams {
    /// The categories toured (empty: every category).
    pub categories: Vec<String>,
    /// Smallest room toured (m²). By default, 1.5.
    pub min_area: f64,
    /// The sensor.
    pub sensor: SensorModel,
    /// The walk (its seed is combined with the room's index).
    pub tour: TourParams,
}

impl Default for RoomsParams {
    fn default() -> Self {
        RoomsParams {
            categories: Vec::new(),
            min_area: 1.5,
            sensor: SensorModel::hokuyo_urg04lx(),
            tour: TourParams::default(),
        }
    }
}

/// One toured room.
#[derive(Clone, Debug)]
pub struct SimulatedRoom {
    /// Its category.
    pub category: String,
    /// The region's name in its world.
    pub region: String,
    /// The scans, each labelled with the category.
    pub rows: Vec<DrRow>,
}

/// The category a region is toured as, if any.
fn toured_category(labels: &[String], categories: &[String]) -> Option<String> {
    let mut chosen: Vec<&String> = labels
        .iter()
        .filter(|l| categories.is_empty() || categories.contains(l))
        .collect();
    chosen.dedup();
    chosen.sort();
    chosen.dedup();
    match chosen.as_slice() {
        [one] => Some((*one).clone()),
        _ => None,
    }
}

/// Tours every eligible room of `world`; the reasons rooms were left out come second.
pub fn simulate_rooms(
    world: &mut World,
    params: &RoomsParams,
) -> Result<(Vec<SimulatedRoom>, Vec<String>)> {
    let mut out = Vec::new();
    let mut skipped = Vec::new();
    let res2 = world.resolution().powi(2);
    for k in 0..world.regions().len() {
        let r = world.regions()[k].clone();
        let Some(category) = toured_category(&r.labels, &params.categories) else {
            if r.labels
                .iter()
                .filter(|l| params.categories.contains(l))
                .count()
                > 1
            {
                skipped.push(format!(
                    "{}: labelled {} (ambiguous)",
                    r.name,
                    r.labels.join("+")
                ));
            }
            continue;
        };
        let area = r.cells as f64 * res2;
        if area < params.min_area {
            skipped.push(format!(
                "{}: {area:.1} m² is under {} m²",
                r.name, params.min_area
            ));
            continue;
        }
        let tour = TourParams {
            seed: SplitMix64::derive(params.tour.seed, k as u64).next_u64(),
            ..params.tour.clone()
        };
        match room_tour(world, k, &params.sensor, &tour) {
            Ok(steps) => out.push(SimulatedRoom {
                category: category.clone(),
                region: r.name.clone(),
                rows: steps
                    .into_iter()
                    .map(|s| DrRow {
                        scan: s.scan,
                        room: category.clone(),
                    })
                    .collect(),
            }),
            Err(Error::InvalidData(m)) => skipped.push(m),
            Err(e) => return Err(e),
        }
    }
    Ok((out, skipped))
}

/// `n` scans at random poses where a robot of `radius` metres fits (doors open), each
/// labelled with its region's category ([`NO_ROOM`] outside every region).
pub fn random_poses(
    world: &mut World,
    sensor: &SensorModel,
    n: usize,
    radius: f64,
    seed: u64,
) -> Result<Vec<DrRow>> {
    sensor.check()?;
    world.set_doors_open(true);
    let world: &World = world;
    let mut cells = Vec::new();
    for j in 0..world.height() {
        for i in 0..world.width() {
            if !world.is_blocked(i, j) && world.clearance(i, j) as f64 >= radius {
                cells.push((i, j));
            }
        }
    }
    if cells.is_empty() {
        return Err(Error::InvalidData(format!(
            "{}: no place where a robot of radius {radius} m fits",
            world.name
        )));
    }
    use rayon::prelude::*;
    (0..n)
        .into_par_iter()
        .map(|s| {
            let mut g = SplitMix64::derive(seed, s as u64);
            let (i, j) = cells[g.below(cells.len())];
            let r = world.resolution();
            let x = (i as f64 + g.next_f64()) * r;
            let y = (j as f64 + g.next_f64()) * r;
            let theta = g.uniform(-std::f64::consts::PI, std::f64::consts::PI);
            let scan = world.scan(Pose::new(x, y, theta), sensor, s as f64 * 0.1, &mut g)?;
            let room = world.category_at(x, y).unwrap_or(NO_ROOM).to_string();
            Ok(DrRow { scan, room })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::floorplan::{build, parse_plan, FloorplanParams};

    #[test]
    fn rooms_of_chosen_categories_are_toured() {
        let plan = "0 0 800 0 wall 1 1\n0 300 800 300 wall 1 1\n0 0 0 300 wall 1 1\n800 0 800 300 wall 1 1\n400 0 400 300 wall 1 1\n400 100 400 185 door 1 1\n150 150 200 200 bedroom 1 1\n600 150 650 200 bathroom 1 1\n";
        let mut w = build(
            &parse_plan(plan, std::path::Path::new("p")).unwrap(),
            "p",
            &FloorplanParams::default(),
        )
        .unwrap();
        let p = RoomsParams {
            categories: vec!["bathroom".into()],
            tour: TourParams {
                scans: Some(120),
                ..TourParams::default()
            },
            ..RoomsParams::default()
        };
        let (rooms, skipped) = simulate_rooms(&mut w, &p).unwrap();
        assert_eq!(rooms.len(), 1);
        assert!(skipped.is_empty());
        assert_eq!(rooms[0].category, "bathroom");
        assert_eq!(rooms[0].rows.len(), 120);
        let a = random_poses(&mut w, &p.sensor, 50, 0.2, 4).unwrap();
        let b = random_poses(&mut w, &p.sensor, 50, 0.2, 4).unwrap();
        assert_eq!(a, b);
        assert!(a.iter().any(|r| r.room == "bedroom") && a.iter().any(|r| r.room == "bathroom"));
        assert_eq!(
            toured_category(
                &["kitchen".into(), "living_room".into()],
                &["kitchen".into(), "living_room".into()]
            ),
            None
        );
        assert_eq!(
            toured_category(&["kitchen".into(), "entrance".into()], &["kitchen".into()]),
            Some("kitchen".into())
        );
    }
}
