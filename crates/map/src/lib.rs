//! Occupancy maps and their rooms.
//!
//! The map-level answer to "where am I?": a building's occupancy grid read in
//! ([`ros_map`]: ROS map_server YAML + PGM/PNG; [`ipa`]: the test maps of
//! ipa_room_segmentation), cut into rooms ([`segment`](mod@segment): the classical methods surveyed by
//! Bormann, Jordan, Li, Hampp and Hägele, "Room Segmentation: Survey, Implementation, and
//! Analysis", ICRA 2016) and scored against ground-truth rooms as that paper's
//! `evaluation_segmentation.cpp` scores them ([`score`]).
//!
//! The pipeline's order: [`grid`] (the map) -> [`morphology`] (erosion, distance transform,
//! connected components, wavefront growth) -> [`segment`](mod@segment) -> [`score`](mod@score).

pub mod benchmark;
pub mod doorway;
pub mod from_scans;
pub mod grid;
pub mod ipa;
pub mod morphology;
pub mod output;
pub mod polygon;
pub mod room_category;
pub mod room_map;
pub mod ros_map;
pub mod score;
pub mod segment;

pub use grid::{Occupancy, OccupancyGrid};
pub use segment::{segment, Method, RoomMap, SegmentParams};

/// Reads a map: a map_server YAML (its image beside it), or a grey image read as the ipa
/// maps are (250 and over free) at `resolution` metres per pixel (0.05 when not given).
pub fn load(
    path: &std::path::Path,
    resolution: Option<f64>,
) -> placekit_core::Result<OccupancyGrid> {
    let yaml = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("yaml") || e.eq_ignore_ascii_case("yml"));
    if let Some(r) = resolution {
        placekit_core::raster::check_resolution(r)?;
    }
    match (yaml, resolution) {
        (true, Some(_)) => Err(placekit_core::Error::usage(
            "--resolution is for map images; a map YAML gives its own",
        )),
        (true, None) => ros_map::load(path),
        (false, r) => ipa::load_map_at(path, r.unwrap_or(ipa::RESOLUTION)),
    }
}
