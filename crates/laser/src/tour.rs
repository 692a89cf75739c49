//! Simulated robot tours through a [`World`], scanning at a fixed rate.
//!
//! - [`room_tour`]: a random, collision-free walk inside one room, with its doors closed, as
//!   the Domestic Rooms recordings were made (Uršič et al. 2013, Sec. 5: "manually driven
//!   through different rooms using a joystick ... at speeds between 0.1 and 0.5 m/s ... 10
//!   frames per second ... all of the doors were closed"; 100 to 600 scans per room, "dependent
//!   on room size": by default 30 scans per square metre of floor, clamped to 100..600).
//! - [`cross_room_tour`]: a walk through open doors from room to room, with the true region's
//!   category at every pose (unlabelled in doors and unlabelled space), for temporal filtering.
//!
//! The robot is a disc of `radius` metres (default 0.2, a Pioneer P3-DX is 0.45 m wide):
//! every pose keeps its centre at least that far from anything blocking. Its speed is drawn
//! from the speed range and redrawn every few seconds; its heading turns smoothly (a random
//! turn rate, redrawn with the speed) and, when the next step would collide or leave the room,
//! it turns in place to a random free direction. Everything is drawn from one seeded
//! generator: the same world, parameters and seed give the same tour.

use std::collections::VecDeque;

use placekit_core::{Error, Result, SplitMix64};
use serde::{Deserialize, Serialize};

use crate::scan::{Pose, Scan};
use crate::sensor::SensorModel;
use crate::world::World;

/// How a tour moves and scans.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TourParams {
    /// Scans per second. By default, 10 (the DR recordings).
    pub rate_hz: f64,
    /// Speed range in m/s. By default, 0.1 to 0.5 (the DR recordings).
    pub speed: (f64, f64),
    /// Robot radius in metres. By default, 0.2.
    pub radius: f64,
    /// Scans of a room tour; `None`: 30 per square metre of the room, clamped to 100..600.
    pub scans: Option<usize>,
    /// Room tours: leave the doors open (the robot still stays in its room, but sees
    /// through them). By default, closed, as the DR recordings.
    pub doors_open: bool,
    /// Seed of the walk and of the sensor noise.
    pub seed: u64,
}

impl Default for TourParams {
    fn default() -> Self {
        TourParams {
            rate_hz: 10.0,
            speed: (0.1, 0.5),
            radius: 0.2,
            scans: None,
            doors_open: false,
            seed: 0,
        }
    }
}

impl TourParams {
    fn check(&self) -> Result<()> {
        if !(self.rate_hz.is_finite() && self.rate_hz > 0.0) {
            return Err(Error::param(
                "rate",
                "a positive number of scans per second",
            ));
        }
        if !(self.speed.0 > 0.0 && self.speed.1 >= self.speed.0 && self.speed.1.is_finite()) {
            return Err(Error::param("speed", "0 < min <= max m/s"));
        }
        if !(self.radius.is_finite() && self.radius >= 0.0) {
            return Err(Error::param("radius", "a non-negative number of metres"));
        }
        Ok(())
    }
}

/// One step of a tour: the scan and the category of the region the robot stood in.
#[derive(Clone, Debug, PartialEq)]
pub struct TourStep {
    /// The scan (its pose is the true pose).
    pub scan: Scan,
    /// The category of the region at the pose, if any.
    pub label: Option<String>,
    /// The region index at the pose, if any.
    pub region: Option<usize>,
}

/// Scans per room by floor area: 30 per square metre, clamped to the DR range 100..600.
pub fn scans_for_area(area_m2: f64) -> usize {
    ((area_m2 * 30.0).round() as usize).clamp(100, 600)
}

/// The walker shared by both tours: pose, speed, turn rate and the generator.
struct Walker<'a> {
    world: &'a World,
    params: &'a TourParams,
    rng: SplitMix64,
    pose: Pose,
    speed: f64,
    turn: f64,
    until_redraw: usize,
}

impl<'a> Walker<'a> {
    fn redraw(&mut self) {
        self.speed = self.rng.uniform(self.params.speed.0, self.params.speed.1);
        self.turn = self.rng.uniform(-0.6, 0.6);
        self.until_redraw = (self.rng.uniform(2.0, 6.0) * self.params.rate_hz) as usize;
    }

    /// One step of a random walk that keeps to `allowed` positions.
    fn wander(&mut self, allowed: &dyn Fn(&World, f64, f64) -> bool) {
        if self.until_redraw == 0 {
            self.redraw();
        }
        self.until_redraw -= 1;
        let dt = 1.0 / self.params.rate_hz;
        let step = self.speed * dt;
        let theta = self.pose.theta + self.turn * dt;
        let (nx, ny) = (
            self.pose.x + step * theta.cos(),
            self.pose.y + step * theta.sin(),
        );
        if allowed(self.world, nx, ny) {
            self.pose = Pose::new(nx, ny, wrap(theta));
            return;
        }
        // Blocked: turn in place towards a random direction that is free one step ahead.
        for _ in 0..16 {
            let t = wrap(
                self.pose.theta
                    + self.rng.uniform(0.5, 3.0) * if self.rng.below(2) == 0 { 1.0 } else { -1.0 },
            );
            let (tx, ty) = (
                self.pose.x + 3.0 * step * t.cos(),
                self.pose.y + 3.0 * step * t.sin(),
            );
            if allowed(self.world, tx, ty) {
                self.pose.theta = t;
                self.turn = -self.turn;
                return;
            }
        }
        self.pose.theta = wrap(self.pose.theta + std::f64::consts::PI);
    }

    fn scan(&mut self, sensor: &SensorModel, t: f64) -> Result<TourStep> {
        let scan = self.world.scan(self.pose, sensor, t, &mut self.rng)?;
        let region = self.world.region_at(self.pose.x, self.pose.y);
        Ok(TourStep {
            scan,
            label: region.map(|k| self.world.regions()[k].category.clone()),
            region,
        })
    }
}

fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let r = a.rem_euclid(t);
    if r > std::f64::consts::PI {
        r - t
    } else {
        r
    }
}

/// A random walk inside region `region` with the world's doors closed (or open, with
/// [`TourParams::doors_open`]).
pub fn room_tour(
    world: &mut World,
    region: usize,
    sensor: &SensorModel,
    params: &TourParams,
) -> Result<Vec<TourStep>> {
    params.check()?;
    sensor.check()?;
    let Some(r) = world.regions().get(region) else {
        return Err(Error::param(
            "room",
            format!("region {region} does not exist"),
        ));
    };
    let area = r.cells as f64 * world.resolution().powi(2);
    let name = r.name.clone();
    world.set_doors_open(params.doors_open);
    let world: &World = world;
    let cells = world.standing_cells(region, params.radius);
    if cells.is_empty() {
        return Err(Error::InvalidData(format!(
            "{}: room {name} has no place where a robot of radius {} m fits",
            world.name, params.radius
        )));
    }
    let n = params.scans.unwrap_or_else(|| scans_for_area(area));
    let mut rng = SplitMix64::derive(params.seed, region as u64);
    let (i, j) = cells[rng.below(cells.len())];
    let (x, y) = world.cell_centre(i, j);
    let theta = rng.uniform(-std::f64::consts::PI, std::f64::consts::PI);
    let mut walker = Walker {
        world,
        params,
        rng,
        pose: Pose::new(x, y, theta),
        speed: 0.0,
        turn: 0.0,
        until_redraw: 0,
    };
    let radius = params.radius;
    let inside =
        move |w: &World, x: f64, y: f64| w.region_at(x, y) == Some(region) && w.fits(x, y, radius);
    let mut out = Vec::with_capacity(n);
    for s in 0..n {
        out.push(walker.scan(sensor, s as f64 / params.rate_hz)?);
        walker.wander(&inside);
    }
    Ok(out)
}

/// A walk through open doors: from a random room, `visits` times a shortest path (on the
/// cells where the robot fits) to a random cell of another reachable room, then a few seconds
/// of wandering there. Labels are the true region's category at every pose.
pub fn cross_room_tour(
    world: &mut World,
    sensor: &SensorModel,
    params: &TourParams,
    visits: usize,
) -> Result<Vec<TourStep>> {
    params.check()?;
    sensor.check()?;
    world.set_doors_open(true);
    let world: &World = world;
    let w = world.width();
    let standing = world.standing_cells_by_region(params.radius);
    let rooms: Vec<usize> = (0..standing.len())
        .filter(|&k| !standing[k].is_empty())
        .collect();
    if rooms.len() < 2 {
        return Err(Error::InvalidData(format!(
            "{}: a cross-room tour needs two rooms where the robot fits",
            world.name
        )));
    }
    let mut rng = SplitMix64::new(params.seed);
    let mut current = rooms[rng.below(rooms.len())];
    let (i, j) = standing[current][rng.below(standing[current].len())];
    let (x, y) = world.cell_centre(i, j);
    let mut walker = Walker {
        world,
        params,
        rng: SplitMix64::derive(params.seed, 1),
        pose: Pose::new(x, y, 0.0),
        speed: 0.0,
        turn: 0.0,
        until_redraw: 0,
    };
    let radius = params.radius;
    let mut out = Vec::new();
    let mut t = 0.0;
    let dt = 1.0 / params.rate_hz;
    for _ in 0..visits {
        let start = world
            .cell_at(walker.pose.x, walker.pose.y)
            .ok_or_else(|| Error::InvalidData("the tour left the world".into()))?;
        let reach = reachable(world, start, radius);
        let targets: Vec<usize> = rooms
            .iter()
            .copied()
            .filter(|&k| {
                k != current
                    && standing[k]
                        .iter()
                        .any(|&(i, j)| reach[j * w + i] != u32::MAX)
            })
            .collect();
        if targets.is_empty() {
            if out.is_empty() {
                return Err(Error::InvalidData(format!(
                    "{}: no other room can be reached from room {} for a robot of radius {} m",
                    world.name,
                    world.regions()[current].name,
                    radius
                )));
            }
            break;
        }
        let next = targets[rng.below(targets.len())];
        let goals: Vec<(usize, usize)> = standing[next]
            .iter()
            .copied()
            .filter(|&(i, j)| reach[j * w + i] != u32::MAX)
            .collect();
        let goal = goals[rng.below(goals.len())];
        let path = trace_back(&reach, w, goal);
        // Follow the path at the walker's speed, heading along it.
        walker.redraw();
        let mut travelled = 0.0;
        let mut prev = (walker.pose.x, walker.pose.y);
        for &(i, j) in &path {
            let (cx, cy) = world.cell_centre(i, j);
            travelled += ((cx - prev.0).powi(2) + (cy - prev.1).powi(2)).sqrt();
            if travelled >= walker.speed * dt {
                walker.pose = Pose::new(cx, cy, (cy - prev.1).atan2(cx - prev.0));
                out.push(walker.scan(sensor, t)?);
                t += dt;
                travelled = 0.0;
            }
            prev = (cx, cy);
        }
        let (gx, gy) = world.cell_centre(goal.0, goal.1);
        walker.pose.x = gx;
        walker.pose.y = gy;
        current = next;
        let inside = move |w: &World, x: f64, y: f64| {
            w.region_at(x, y) == Some(next) && w.fits(x, y, radius)
        };
        let stay = (rng.uniform(5.0, 15.0) * params.rate_hz) as usize;
        for _ in 0..stay {
            out.push(walker.scan(sensor, t)?);
            t += dt;
            walker.wander(&inside);
        }
    }
    Ok(out)
}

/// Breadth-first search (8 neighbours) from `start` over cells where the robot fits: each
/// cell's predecessor as a raster index (`u32::MAX`: unreached; the start points to itself).
fn reachable(world: &World, start: (usize, usize), radius: f64) -> Vec<u32> {
    let (w, h) = (world.width(), world.height());
    let mut pred = vec![u32::MAX; w * h];
    let s = start.1 * w + start.0;
    pred[s] = s as u32;
    let mut queue = VecDeque::from([s]);
    let ok = |i: usize, j: usize| !world.is_blocked(i, j) && world.clearance(i, j) as f64 >= radius;
    while let Some(c) = queue.pop_front() {
        let (i, j) = ((c % w) as i64, (c / w) as i64);
        for (di, dj) in [
            (1, 0),
            (-1, 0),
            (0, 1),
            (0, -1),
            (1, 1),
            (1, -1),
            (-1, 1),
            (-1, -1),
        ] {
            let (ni, nj) = (i + di, j + dj);
            if ni < 0 || nj < 0 || ni as usize >= w || nj as usize >= h {
                continue;
            }
            let n = nj as usize * w + ni as usize;
            if pred[n] == u32::MAX && ok(ni as usize, nj as usize) {
                pred[n] = c as u32;
                queue.push_back(n);
            }
        }
    }
    pred
}

/// The path from the search's start to `goal`, start first.
fn trace_back(pred: &[u32], w: usize, goal: (usize, usize)) -> Vec<(usize, usize)> {
    let mut path = Vec::new();
    let mut c = goal.1 * w + goal.0;
    while pred[c] != u32::MAX && pred[c] as usize != c {
        path.push((c % w, c / w));
        c = pred[c] as usize;
    }
    path.reverse();
    path
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::floorplan::{build, parse_plan, FloorplanParams};

    fn two_rooms() -> World {
        let plan = "0 0 800 0 wall 1 1\n0 300 800 300 wall 1 1\n0 0 0 300 wall 1 1\n800 0 800 300 wall 1 1\n400 0 400 300 wall 1 1\n400 100 400 185 door 1 1\n150 150 200 200 bedroom 1 1\n600 150 650 200 bathroom 1 1\n";
        build(
            &parse_plan(plan, std::path::Path::new("p")).unwrap(),
            "p",
            &FloorplanParams::default(),
        )
        .unwrap()
    }

    #[test]
    fn room_tours_stay_in_their_room_and_are_seeded() {
        let mut w = two_rooms();
        let sensor = SensorModel::hokuyo_urg04lx();
        let p = TourParams {
            scans: Some(150),
            seed: 9,
            ..TourParams::default()
        };
        let a = room_tour(&mut w, 0, &sensor, &p).unwrap();
        let b = room_tour(&mut w, 0, &sensor, &p).unwrap();
        assert_eq!(a, b);
        assert_eq!(a.len(), 150);
        assert!(a.iter().all(|s| s.label.as_deref() == Some("bedroom")));
        let moved = a
            .windows(2)
            .filter(|p| p[0].scan.pose != p[1].scan.pose)
            .count();
        assert!(moved > 100, "{moved}");
        for s in &a {
            let pose = s.scan.pose.unwrap();
            assert!(w.fits(pose.x, pose.y, 0.2));
            // Doors closed: no beam escapes a 4 m x 3 m room.
            assert!(s.scan.ranges().iter().all(|r| r.is_infinite() || *r < 5.1));
        }
        assert_eq!(scans_for_area(1.0), 100);
        assert_eq!(scans_for_area(10.0), 300);
    }

    #[test]
    fn cross_room_tours_pass_the_door() {
        let mut w = two_rooms();
        let sensor = SensorModel::hokuyo_urg04lx();
        let p = TourParams {
            seed: 3,
            ..TourParams::default()
        };
        let t = cross_room_tour(&mut w, &sensor, &p, 3).unwrap();
        let labels: Vec<Option<&str>> = t.iter().map(|s| s.label.as_deref()).collect();
        assert!(labels.contains(&Some("bedroom")) && labels.contains(&Some("bathroom")));
        let changes = labels.windows(2).filter(|p| p[0] != p[1]).count();
        assert!(changes >= 3, "{changes}");
    }
}
