//! A category per room on the real Freiburg 079 log (issue 28, item 3): the map built from the
//! corrected log, cut into rooms (Voronoi), each room labelled from the scans whose poses fall
//! in it by a model that never saw them (trained on the other half of the building, Mozos et
//! al.'s features and AdaBoost). Measured (docs/experiments.md, section 7): 100 % of the
//! floor area right on both halves with the mean of the posteriors; the target is
//! 95 %. The room outlines as polygons cover each room's cells exactly, and a pose looks up
//! the room it is in.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod b79;
mod common;

use placekit::eval::dataset::ScanSet;
use placekit::experiment::train_scan_set;
use placekit::map::room_category::{Aggregation, LabelScore};
use placekit::map::segment::{segment, Method, SegmentParams};
use placekit::room_labels::{
    label_rooms, label_rooms_by_simulation, LabelledMap, RoomLabelParams, SimulatedScans,
};
use placekit::{NoProgress, TrainParams};

/// Each half's rooms labelled by the model of the other half (from the half's scans, or from
/// scans simulated in the map's rooms).
fn labelled_halves(set: &ScanSet, rule: Aggregation, simulate: bool) -> Vec<LabelledMap> {
    let grid = placekit::map::from_scans::build(&set.scans, &Default::default()).unwrap();
    let rooms = segment(&grid, &SegmentParams::of(Method::Voronoi)).unwrap();
    let doors = placekit::map::doorway::doorways(&grid, &rooms);
    let (left, right) = b79::median_halves(set);
    let classes = left.classes(None).unwrap();
    let params = RoomLabelParams {
        rule,
        ..Default::default()
    };
    [(&left, &right), (&right, &left)]
        .into_iter()
        .map(|(train, test)| {
            let model = train_scan_set(
                &TrainParams::mozos_adaboost(),
                train,
                &classes,
                1,
                &NoProgress,
            )
            .unwrap();
            let map = (grid.clone(), rooms.clone(), doors.clone());
            if simulate {
                let sim = SimulatedScans::default();
                label_rooms_by_simulation(&model, map.0, map.1, map.2, &sim, Some(test), &params)
                    .unwrap()
            } else {
                label_rooms(&model, test, map.0, map.1, map.2, &params).unwrap()
            }
        })
        .collect()
}

#[test]
fn freiburg_079_rooms_and_corridors_are_labelled_right_by_floor_area() {
    let Some(data) = common::data_dir() else {
        return;
    };
    let set = b79::freiburg_079(&data);
    let maps = labelled_halves(&set, Aggregation::MeanPosterior, false);
    let total = checked_score(&maps);
    // Both halves' rooms: 21 rooms, 447 m² seen (measured: all right).
    assert!(total.rooms >= 15, "{total:?}");
    assert!(
        total.area_share() >= 0.95,
        "{:.1} % of the floor area labelled right (target 95 %): {total:?}",
        100.0 * total.area_share()
    );
    // A pose looks up its room and the room's category.
    let m = &maps[0];
    let cats = m.categories();
    let mut looked = 0;
    for s in b79::median_halves(&set).1.scans.iter().step_by(97) {
        let p = s.pose.unwrap();
        let at = m.lookup(p.x, p.y).expect("a pose of the log is in a room");
        let c = cats[at.room as usize - 1]
            .as_ref()
            .expect("a room its scans saw");
        assert_eq!(at.category.as_deref(), Some(m.classes[c.class].as_str()));
        assert_eq!(at.confidence, c.confidence);
        looked += 1;
    }
    assert!(looked > 20);
    assert!(m.lookup(1e6, 1e6).is_none());
}

#[test]
fn freiburg_079_rooms_are_labelled_right_from_scans_simulated_in_the_map() {
    let Some(data) = common::data_dir() else {
        return;
    };
    let set = b79::freiburg_079(&data);
    let maps = labelled_halves(&set, Aggregation::MeanPosterior, true);
    let total = checked_score(&maps);
    // Measured: 100 %, every room of the map seen (20 to 600 simulated SICK scans each).
    assert!(total.area_share() >= 0.95, "{total:?}");
    for m in &maps {
        let seen = m.categories().iter().filter(|c| c.is_some()).count();
        assert!(
            seen + 5 >= m.rooms.rooms(),
            "{seen} of {} rooms simulated",
            m.rooms.rooms()
        );
        assert!(m.evidence_frames() >= 20 * seen);
    }
}

/// Both halves' scores added up, after checking what every labelled map must hold.
fn checked_score(maps: &[LabelledMap]) -> LabelScore {
    let mut total = LabelScore {
        rooms: 0,
        right: 0,
        area: 0.0,
        area_right: 0.0,
    };
    for m in maps {
        let s = m.score().expect("labelled scans give every room a truth");
        eprintln!("{s:?}");
        total.add(&s);
        // Only doorway classes are left out of a room's category.
        assert_eq!(m.allowed, [true, false, true]);
        assert_eq!(
            m.unplaced, 0,
            "every pose of the log is in a room of its own map"
        );
        for c in m.categories().into_iter().flatten() {
            assert_ne!(m.classes[c.class], "doorway");
            assert!(c.confidence > 0.5 && c.confidence <= 1.0, "{c:?}");
        }
    }
    total
}

#[test]
fn room_outlines_cover_their_cells_and_the_geojson_carries_every_room() {
    let Some(data) = common::data_dir() else {
        return;
    };
    let set = b79::freiburg_079(&data);
    let grid = placekit::map::from_scans::build(&set.scans, &Default::default()).unwrap();
    let rooms = segment(&grid, &SegmentParams::of(Method::Voronoi)).unwrap();
    let polys = placekit::map::polygon::room_polygons(&grid, &rooms);
    let sizes = rooms.sizes();
    let shoelace = |r: &Vec<(f64, f64)>| {
        r.windows(2)
            .map(|w| w[0].0 * w[1].1 - w[1].0 * w[0].1)
            .sum::<f64>()
            / 2.0
    };
    assert_eq!(polys.len(), rooms.rooms());
    for (i, pieces) in polys.iter().enumerate() {
        let area: f64 = pieces
            .iter()
            .map(|p| shoelace(&p.exterior) + p.holes.iter().map(shoelace).sum::<f64>())
            .sum();
        let cells = sizes[i + 1] as f64 * grid.cell_area();
        assert!(
            (area - cells).abs() < 1e-6,
            "room {}: {area} m² against {cells} m² of cells",
            i + 1
        );
        for p in pieces {
            assert!(shoelace(&p.exterior) > 0.0);
            assert!(p.holes.iter().all(|h| shoelace(h) < 0.0));
        }
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("rooms.geojson");
    placekit::map::output::write_geojson(
        &grid,
        &rooms,
        |id| {
            let mut m = serde_json::Map::new();
            m.insert("category".into(), format!("c{id}").into());
            m
        },
        &path,
    )
    .unwrap();
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(doc["type"], "FeatureCollection");
    let features = doc["features"].as_array().unwrap();
    assert_eq!(features.len(), rooms.rooms());
    for f in features {
        let id = f["properties"]["id"].as_u64().unwrap();
        assert_eq!(f["properties"]["category"], format!("c{id}"));
        let area = f["properties"]["area_m2"].as_f64().unwrap();
        assert!((area - sizes[id as usize] as f64 * grid.cell_area()).abs() < 1e-9);
        assert!(["Polygon", "MultiPolygon"].contains(&f["geometry"]["type"].as_str().unwrap()));
    }
}
