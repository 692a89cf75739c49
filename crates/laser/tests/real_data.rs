//! The laser readers and worlds on the real files in `../shared/data/laser`: every CARMEN
//! log reads without a bad line, the Freiburg 079 labels attach to its scans, R2V plans and
//! the ipa labelled maps become worlds whose rooms a simulated robot can tour.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::PathBuf;

// The same place and rules for the real data as placekit's own tests.
#[path = "../../placekit/tests/common/mod.rs"]
mod common;
use common::data_dir;

use placekit_laser::features::MozosParams;
use placekit_laser::io::carmen::{self, CarmenOptions};
use placekit_laser::io::labels::TimedLabels;
use placekit_laser::io::ReadOptions;
use placekit_laser::sensor::SensorModel;
use placekit_laser::tour::{room_tour, TourParams};
use placekit_laser::world::{floorplan, labelled_map};

#[test]
fn every_carmen_log_reads_and_079_labels_attach() {
    let Some(data) = data_dir() else { return };
    let dir = data.join("laser/carmen");
    let mut logs: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().ends_with(".log.gz"))
        .collect();
    logs.sort();
    assert_eq!(logs.len(), 13);
    for p in &logs {
        let log = carmen::read(p, CarmenOptions::default()).unwrap();
        assert!(log.skipped.is_empty());
        assert!(
            log.scans.len() > 200,
            "{}: {}",
            p.display(),
            log.scans.len()
        );
        assert!(log.scans.iter().all(|s| s.pose.is_some()));
        // The geometric features exist for every scan of every log.
        let f = MozosParams::default();
        for s in log.scans.iter().step_by(50) {
            f.describe(s).unwrap();
        }
    }
    let log = carmen::read(
        &dir.join("freiburg-079-corrected.log.gz"),
        CarmenOptions::default(),
    )
    .unwrap();
    assert_eq!(log.scans.len(), 4791);
    assert_eq!(log.scans[0].len(), 360);
    let labels = TimedLabels::read(
        &dir.join("freiburg-079-place-labels.csv"),
        ReadOptions::default(),
    )
    .unwrap();
    let attached = labels.attach(&log.scans);
    let count = |l: &str| attached.iter().filter(|a| a.as_deref() == Some(l)).count();
    assert_eq!(
        (count("corridor"), count("room"), count("doorway")),
        (1874, 2740, 177)
    );
    assert!(
        log.scans[0].ranges().iter().any(|r| r.is_infinite()),
        "81.91 is a no-return"
    );
}

#[test]
fn r2v_plans_become_tourable_worlds() {
    let Some(data) = data_dir() else { return };
    let plan = data.join("laser/floorplans-r2v/plans/03/b1/679c72ca802a4390dc1b2d60f792/0004.txt");
    let mut world = floorplan::load(&plan, &floorplan::FloorplanParams::default()).unwrap();
    let cats: Vec<&str> = world
        .regions()
        .iter()
        .map(|r| r.category.as_str())
        .collect();
    assert!(
        cats.contains(&"bedroom") && cats.contains(&"bathroom"),
        "{cats:?}"
    );
    let bedroom = cats.iter().position(|c| *c == "bedroom").unwrap();
    let area = world.regions()[bedroom].cells as f64 * world.resolution().powi(2);
    assert!((5.0..40.0).contains(&area), "a bedroom of {area} m²");
    let tour = room_tour(
        &mut world,
        bedroom,
        &SensorModel::hokuyo_urg04lx(),
        &TourParams::default(),
    )
    .unwrap();
    assert!((100..=600).contains(&tour.len()));
    assert!(tour.iter().all(|s| s.label.as_deref() == Some("bedroom")));
}

#[test]
fn ipa_labelled_maps_become_worlds() {
    let Some(data) = data_dir() else { return };
    let w = labelled_map::load(
        &data.join("laser/labelled-maps-ipa/place-labelled/training_Fr101.png"),
        labelled_map::IPA_RESOLUTION,
    )
    .unwrap();
    assert_eq!((w.width(), w.height()), (1344, 800));
    let count = |c: &str| {
        w.regions()
            .iter()
            .filter(|r| r.category == c && r.cells > 400)
            .count()
    };
    // Building 101: one long corridor, eight rooms (seven of over 1 m²), their doorways.
    assert_eq!(count("corridor"), 1);
    assert!(
        count("room") >= 7 && count("doorway") >= 6,
        "{:?}",
        w.regions().len()
    );
}
