//! # placekit-laser
//!
//! The laser half of placekit's input stage: what a 2-D laser range finder sees and how it is
//! described, up to the feature vector every classifier downstream reads.
//!
//! - [`scan`]: [`Scan`] (ranges over a fan of beams, no-returns kept as such, time stamp,
//!   pose) and its [`ScanGeometry`];
//! - [`io`]: CARMEN logs, the Domestic Rooms (DR) row format (read and write), per-scan label
//!   files; a bad line is an error naming the file and line, or skipped and counted;
//! - [`world`]: 2-D worlds from R2V vector floor plans and from hand-labelled occupancy maps,
//!   with exact grid raycasting;
//! - [`sensor`]: simulated Hokuyo URG-04LX, SICK LMS and 360-degree sensors with Gaussian
//!   range noise and random no-returns;
//! - [`tour`]: seeded random walks inside a room and through doors across rooms;
//! - [`simulate`]: per-room tours of floor plans and random poses in maps, as DR rows;
//! - [`recordings`]: batches of worlds walked in parallel and written as DR files (`simulate`);
//! - [`doorway`]: doorways from a scan's geometry (the free width across the robot), where
//!   a temporal integrator may restart;
//! - [`features`]: the single-scan geometric features of Mozos, Stachniss & Burgard (2005);
//! - [`shop`], [`hoc`]: Uršič et al.'s (2013) hierarchy of rotation-invariant parts and its
//!   Histogram of Compositions; [`rotation_invariance`]: what a turn of the robot does to both.
//!
//! ```
//! use placekit_laser::{features::MozosParams, sensor::SensorModel, world::World, Pose};
//! use placekit_core::SplitMix64;
//!
//! // A 4 m x 3 m room of 5 cm cells with walls all round.
//! let mut world = World::new("room", 82, 62, 0.05).unwrap();
//! for i in 0..82 { world.set_cell(i, 0, placekit_laser::world::Cell::Wall); world.set_cell(i, 61, placekit_laser::world::Cell::Wall); }
//! for j in 0..62 { world.set_cell(0, j, placekit_laser::world::Cell::Wall); world.set_cell(81, j, placekit_laser::world::Cell::Wall); }
//! world.update_clearance();
//! let scan = world
//!     .scan(Pose::new(2.0, 1.5, 0.0), &SensorModel::hokuyo_urg04lx(), 0.0, &mut SplitMix64::new(1))
//!     .unwrap();
//! let features = MozosParams::default().describe(&scan).unwrap();
//! assert_eq!(features.len(), MozosParams::default().len());
//! ```
#![deny(missing_docs)]

pub mod doorway;
pub mod features;
pub mod hoc;
pub mod io;
pub mod pose_split;
pub mod recordings;
pub mod rotation_invariance;
pub mod scan;
pub mod scan_set;
pub mod sensor;
pub mod shop;
pub mod simulate;
pub mod tour;
pub mod world;

pub use scan::{Pose, Scan, ScanGeometry};
