//! Room outlines as polygons in metres: the boundary of each room's cells traced into rings
//! (the exterior counter-clockwise, holes clockwise, as GeoJSON's right-hand rule wants),
//! collinear vertices dropped, a room of several pieces a multi-polygon.
//!
//! Each room cell side that faces another room, a wall or the map's edge is one directed
//! edge with the room on its left; edges are chained end to start. Where two of a room's
//! cells touch only at a corner the chain turns left, so each ring is simple (two rings may
//! share that vertex).

use std::collections::HashMap;

use crate::grid::OccupancyGrid;
use crate::room_map::RoomMap;

/// A ring of vertices, metres in the map's frame, closed (the last vertex is the first).
pub type Ring = Vec<(f64, f64)>;

/// One piece of a room: its exterior ring and its holes.
#[derive(Clone, Debug, PartialEq)]
pub struct Polygon {
    /// Counter-clockwise.
    pub exterior: Ring,
    /// Clockwise, each inside the exterior.
    pub holes: Vec<Ring>,
}

/// A vertex of the cell grid: column, row counted from the bottom (y up).
type Vertex = (i64, i64);

/// The signed area of a closed ring of grid vertices (positive counter-clockwise).
fn signed_area(ring: &[Vertex]) -> i64 {
    ring.windows(2)
        .map(|w| w[0].0 * w[1].1 - w[1].0 * w[0].1)
        .sum()
}

/// Whether `p` (a grid vertex doubled, to sit at a cell centre) is inside `ring` (even-odd).
fn contains(ring: &[Vertex], p: (i64, i64)) -> bool {
    let mut inside = false;
    for w in ring.windows(2) {
        let ((x0, y0), (x1, y1)) = ((2 * w[0].0, 2 * w[0].1), (2 * w[1].0, 2 * w[1].1));
        if (y0 > p.1) != (y1 > p.1) {
            let x = x0 + (p.1 - y0) * (x1 - x0) / (y1 - y0);
            if p.0 < x {
                inside = !inside;
            }
        }
    }
    inside
}

/// Drops the vertices where a ring goes straight on; keeps it closed.
fn simplify(ring: &[Vertex]) -> Vec<Vertex> {
    let n = ring.len() - 1; // the last repeats the first
    let turn = |i: usize| {
        let (a, b, c) = (ring[(i + n - 1) % n], ring[i], ring[(i + 1) % n]);
        (b.0 - a.0) * (c.1 - b.1) - (b.1 - a.1) * (c.0 - b.0) != 0
    };
    let mut out: Vec<Vertex> = (0..n).filter(|&i| turn(i)).map(|i| ring[i]).collect();
    out.push(out[0]);
    out
}

/// Every room's outline (index 0 = room 1), as pieces in the order of their lowest cell.
pub fn room_polygons(grid: &OccupancyGrid, rooms: &RoomMap) -> Vec<Vec<Polygon>> {
    let (w, h) = (rooms.width(), rooms.height());
    let labels = rooms.labels();
    // The room of the cell at column x, row j counted from the bottom.
    let at = |x: i64, j: i64| -> u32 {
        if x < 0 || j < 0 || x >= w as i64 || j >= h as i64 {
            0
        } else {
            labels[(h - 1 - j as usize) * w + x as usize]
        }
    };
    // Per room: start vertex -> the ends of the edges leaving it.
    let mut edges: Vec<HashMap<Vertex, Vec<Vertex>>> = vec![HashMap::new(); rooms.rooms()];
    for j in 0..h as i64 {
        for x in 0..w as i64 {
            let r = at(x, j);
            if r == 0 {
                continue;
            }
            let e = &mut edges[r as usize - 1];
            let mut add = |a: Vertex, b: Vertex| e.entry(a).or_default().push(b);
            if at(x, j - 1) != r {
                add((x, j), (x + 1, j));
            }
            if at(x + 1, j) != r {
                add((x + 1, j), (x + 1, j + 1));
            }
            if at(x, j + 1) != r {
                add((x + 1, j + 1), (x, j + 1));
            }
            if at(x - 1, j) != r {
                add((x, j + 1), (x, j));
            }
        }
    }
    let to_metres = |v: Vertex| -> (f64, f64) {
        let (u, t) = (v.0 as f64 * grid.resolution, v.1 as f64 * grid.resolution);
        let (s, c) = grid.origin[2].sin_cos();
        (
            grid.origin[0] + c * u - s * t,
            grid.origin[1] + s * u + c * t,
        )
    };
    edges
        .into_iter()
        .map(|mut e| {
            let mut starts: Vec<Vertex> = e.keys().copied().collect();
            starts.sort_unstable_by_key(|v| (v.1, v.0));
            let mut exteriors = Vec::new();
            let mut holes = Vec::new();
            for s in starts {
                while e.get(&s).is_some_and(|v| !v.is_empty()) {
                    let Some(ring) = trace(&mut e, s) else {
                        continue;
                    };
                    let ring = simplify(&ring);
                    if signed_area(&ring) > 0 {
                        exteriors.push(ring);
                    } else {
                        holes.push(ring);
                    }
                }
            }
            let mut pieces: Vec<(Vec<Vertex>, Vec<Vec<Vertex>>)> =
                exteriors.into_iter().map(|x| (x, Vec::new())).collect();
            for hole in holes {
                // The hole's first edge has the room on its left: the cell there is the room's.
                // (Doubled coordinates: the centre of the cell left of its first unit edge.)
                let (a, b) = (hole[0], hole[1]);
                let d = ((b.0 - a.0).signum(), (b.1 - a.1).signum());
                let probe = (2 * a.0 + d.0 - d.1, 2 * a.1 + d.1 + d.0);
                // The smallest exterior around it (pieces nest: a room inside a room's hole).
                let owner = pieces
                    .iter()
                    .enumerate()
                    .filter(|(_, (x, _))| contains(x, probe))
                    .min_by_key(|(_, (x, _))| signed_area(x))
                    .map(|(i, _)| i);
                if let Some(i) = owner {
                    pieces[i].1.push(hole);
                }
            }
            pieces
                .into_iter()
                .map(|(x, hs)| Polygon {
                    exterior: x.into_iter().map(to_metres).collect(),
                    holes: hs
                        .into_iter()
                        .map(|r| r.into_iter().map(to_metres).collect())
                        .collect(),
                })
                .collect()
        })
        .collect()
}

/// Follows edges from `start` until the chain closes, removing them; at a vertex with two
/// ways on, turns left. Every vertex a boundary edge enters has one leaving it (each cell
/// side's end is the next side's start), so the chain closes; `None` if it ever did not.
fn trace(e: &mut HashMap<Vertex, Vec<Vertex>>, start: Vertex) -> Option<Vec<Vertex>> {
    let mut ring = vec![start];
    let mut at = start;
    let mut dir: Option<(i64, i64)> = None;
    while let Some(outs) = e.get_mut(&at).filter(|o| !o.is_empty()) {
        let pick = match (dir, outs.len()) {
            (Some(d), n) if n > 1 => {
                let left = (-d.1, d.0);
                outs.iter()
                    .position(|&b| (b.0 - at.0, b.1 - at.1) == left)
                    .unwrap_or(0)
            }
            _ => 0,
        };
        let next = outs.swap_remove(pick);
        dir = Some((next.0 - at.0, next.1 - at.1));
        ring.push(next);
        at = next;
        if at == start {
            // Closed (a second way out of the start vertex begins another ring).
            return (ring.len() >= 5).then_some(ring);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Occupancy;

    fn map(w: usize, rows: &[&str]) -> (OccupancyGrid, RoomMap) {
        let labels: Vec<u32> = rows
            .iter()
            .flat_map(|r| {
                r.bytes()
                    .map(|b| if b == b'.' { 0 } else { (b - b'0') as u32 })
            })
            .collect();
        let h = rows.len();
        let g =
            OccupancyGrid::new(w, h, 0.5, [10.0, 20.0, 0.0], vec![Occupancy::Free; w * h]).unwrap();
        (g, RoomMap::new(w, h, labels).unwrap())
    }

    fn area(ring: &Ring) -> f64 {
        ring.windows(2)
            .map(|w| w[0].0 * w[1].1 - w[1].0 * w[0].1)
            .sum::<f64>()
            / 2.0
    }

    #[test]
    fn a_rectangle_is_four_corners_counter_clockwise_in_metres() {
        let (g, r) = map(4, &["....", ".11.", ".11.", "...."]);
        let p = room_polygons(&g, &r);
        assert_eq!(p.len(), 1);
        assert_eq!(p[0].len(), 1);
        let ext = &p[0][0].exterior;
        assert_eq!(ext.len(), 5);
        assert_eq!(ext.first(), ext.last());
        assert!((area(ext) - 4.0 * 0.25).abs() < 1e-12);
        // Cells 1..3 of 4 (0.5 m each) from the origin (10, 20).
        for &(x, y) in ext {
            assert!(
                [10.5, 11.5].contains(&x) && [20.5, 21.5].contains(&y),
                "{x} {y}"
            );
        }
    }

    #[test]
    fn a_ring_room_has_a_hole_and_an_l_shape_six_corners() {
        let (g, r) = map(5, &["11111", "12221", "12.21", "12221", "11111", "33..."]);
        let p = room_polygons(&g, &r);
        // Room 1: a square with room 2's square as its hole.
        assert_eq!(p[0].len(), 1);
        assert_eq!(p[0][0].holes.len(), 1);
        let hole = &p[0][0].holes[0];
        assert!(area(hole) < 0.0);
        let a1 = area(&p[0][0].exterior) + area(hole);
        assert!((a1 - 16.0 * 0.25).abs() < 1e-12, "{a1}");
        // Room 2 has the one free cell as its hole.
        assert_eq!(p[1][0].holes.len(), 1);
        assert!((area(&p[1][0].exterior) + area(&p[1][0].holes[0]) - 8.0 * 0.25).abs() < 1e-12);
        // Room 3: two cells, a rectangle.
        assert_eq!(p[2][0].exterior.len(), 5);
    }

    #[test]
    fn cells_touching_at_a_corner_are_two_simple_pieces() {
        let (g, r) = map(2, &["1.", ".1"]);
        let p = room_polygons(&g, &r);
        assert_eq!(p[0].len(), 2);
        for piece in &p[0] {
            assert_eq!(piece.exterior.len(), 5);
            assert!((area(&piece.exterior) - 0.25).abs() < 1e-12);
        }
    }
}
