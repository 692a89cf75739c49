//! Room segmentation on the 20 ipa_room_segmentation test maps (Bormann et al., ICRA 2016),
//! scored as the paper's evaluation scores it: every method at least as good as the peer's own
//! code on both measures, on the plain and the furnished maps (the peer's figures, with its
//! authors' defaults: morphological 98.1 / 88.5 % plain, 84.6 / 90.5 % furnished; distance
//! 96.9 / 88.4 %, 76.1 / 88.4 %; Voronoi 94.9 / 94.9 %, 87.0 / 94.4 %), the target on
//! the furnished maps (recall 88 %, precision 94 % with one method: Voronoi), and a labelled
//! map that reads back as it was written.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use placekit::map::benchmark::{run, Variant};
use placekit::map::segment::{segment, Method, SegmentParams};

fn maps_dir() -> Option<std::path::PathBuf> {
    Some(common::data_dir()?.join("laser/labelled-maps-ipa/test-maps"))
}

#[test]
fn every_method_matches_or_beats_ipa_on_the_plain_and_furnished_maps() {
    let Some(dir) = maps_dir() else { return };
    // (variant, method, the peer's recall and precision)
    let peer = [
        (Variant::Plain, Method::Morphological, 0.981, 0.885),
        (Variant::Plain, Method::Distance, 0.969, 0.884),
        (Variant::Furnished, Method::Morphological, 0.846, 0.905),
        (Variant::Furnished, Method::Distance, 0.761, 0.884),
        (Variant::Plain, Method::Voronoi, 0.949, 0.949),
        // The peer's 87.0 / 94.4 %, and the target above it.
        (Variant::Furnished, Method::Voronoi, 0.88, 0.944),
    ];
    // The six runs side by side (the test checks scores, not times).
    let scores: Vec<(f64, f64)> = std::thread::scope(|scope| {
        let runs: Vec<_> = peer
            .iter()
            .map(|&(variant, method, _, _)| {
                let dir = &dir;
                scope.spawn(move || {
                    let (results, missing) = run(dir, variant, &SegmentParams::of(method)).unwrap();
                    assert!(missing.is_empty(), "{missing:?}");
                    assert_eq!(results.len(), 20);
                    let n = results.len() as f64;
                    (
                        results.iter().map(|m| m.score.recall).sum::<f64>() / n,
                        results.iter().map(|m| m.score.precision).sum::<f64>() / n,
                    )
                })
            })
            .collect();
        runs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for ((variant, method, recall, precision), (r, p)) in peer.into_iter().zip(scores) {
        eprintln!("{variant:?} {method:?}: recall {r:.4}, precision {p:.4}");
        assert!(
            r >= recall && p >= precision,
            "{variant:?} {method:?}: recall {r:.4} (ipa {recall}), precision {p:.4} (ipa {precision})"
        );
    }
}

#[test]
fn a_labelled_map_reads_back_room_for_room() {
    let Some(dir) = maps_dir() else { return };
    let grid = placekit::map::ipa::load_map(&dir.join("office_a.png")).unwrap();
    let rooms = segment(&grid, &SegmentParams::of(Method::Voronoi)).unwrap();
    assert!(rooms.rooms() >= 20, "{} rooms", rooms.rooms());
    // Every room reached from another is behind a doorway, and doorways are door-sized.
    let doors = placekit::map::doorway::doorways(&grid, &rooms);
    assert!(
        doors.len() + 1 >= rooms.rooms(),
        "{} doorways, {} rooms",
        doors.len(),
        rooms.rooms()
    );
    let narrow = doors.iter().filter(|d| d.width < 2.5).count();
    assert!(
        narrow * 4 >= doors.len() * 3,
        "{narrow} of {} doorways under 2.5 m",
        doors.len()
    );
    let out = tempfile::tempdir().unwrap();
    let png = out.path().join("rooms.png");
    placekit::map::output::write_labels(&grid, &rooms, &png).unwrap();
    let back = image::open(&png).unwrap().into_luma16();
    assert!(back
        .as_raw()
        .iter()
        .zip(rooms.labels())
        .all(|(&a, &b)| a as u32 == b));
    let yaml = std::fs::read_to_string(png.with_extension("yaml")).unwrap();
    assert!(
        yaml.contains("resolution: 0.05") && yaml.contains(&format!("rooms: {}", rooms.rooms()))
    );
    // The map itself round-trips as a ROS map.
    let ros = out.path().join("office_a.yaml");
    placekit::map::ros_map::save(&grid, &ros).unwrap();
    assert_eq!(placekit::map::ros_map::load(&ros).unwrap(), grid);
}
