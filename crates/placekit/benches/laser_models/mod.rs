//! The laser models the benches share: room tours of generated apartments and a Mozos +
//! AdaBoost model trained on them.

#![allow(dead_code)]

use placekit::eval::dataset::ScanSet;
use placekit::experiment::train_scan_set;
use placekit::laser::simulate::{simulate_rooms, RoomsParams};
use placekit::laser::tour::TourParams;
use placekit::laser::world::{floorplan, generated};
use placekit::laser::Scan;
use placekit::{Model, NoProgress, TrainParams};

/// Room tours (doors closed) of generated apartments `apartments`, one group per room.
pub fn room_tours(apartments: std::ops::Range<u64>) -> ScanSet {
    let mut set = ScanSet::default();
    for a in apartments {
        let p = floorplan::FloorplanParams {
            scale: Some(1.0),
            ..Default::default()
        };
        let mut w = floorplan::build(&generated::apartment(a), "a", &p).unwrap();
        let rp = RoomsParams {
            tour: TourParams {
                seed: a,
                ..TourParams::default()
            },
            ..RoomsParams::default()
        };
        for room in simulate_rooms(&mut w, &rp).unwrap().0 {
            let g = set.groups.len();
            set.groups.push(room.region.clone());
            for r in room.rows {
                set.scans.push(r.scan);
                set.labels.push(Some(r.room));
                set.group.push(g);
            }
        }
    }
    set
}

/// A Mozos + AdaBoost model trained on room tours of generated apartments, and test scans.
pub fn model() -> (Model, Vec<Scan>) {
    let classes =
        placekit::core::ClassSet::new(generated::CATEGORIES.map(String::from).to_vec()).unwrap();
    let set = room_tours(0..6);
    let m = train_scan_set(
        &TrainParams::mozos_adaboost(),
        &set,
        &classes,
        2,
        &NoProgress,
    )
    .unwrap();
    let test = set.scans.iter().step_by(97).take(64).cloned().collect();
    (m, test)
}
