//! Voronoi segmentation (Bormann et al. 2016, section III-C, after Thrun's critical points;
//! ipa's `voronoi_segmentation.cpp` and `abstract_voronoi_segmentation.cpp`):
//!
//! 1. the generalized Voronoi graph of the free space: here the cells whose nearest obstacle
//!    cell differs from a neighbour's by more than [`GRAPH_JUMP`] cells (the discrete medial
//!    axis, ipa draws the Voronoi facets of the contour points; both keep only what lies at
//!    least 3 cells from the walls of the closed map), thinned to one cell (Zhang and Suen) and
//!    pruned of its dead ends back to their junctions;
//! 2. critical points: the graph is walked in neighbourhoods of `neighborhood_index / d`
//!    cells (d the clearance), at most `max_iterations` rings, each giving its point of least
//!    clearance;
//! 3. critical lines from each to its two nearest wall points (the second at least the
//!    clearance away from the first), where two critical points closer than
//!    `min_critical_point_distance_factor` x clearance keep the one whose lines open wider;
//! 4. the regions the lines cut, within the area limits, grown by the wavefront, and merged
//!    by ipa's five rules (small rooms with one neighbour, tiny rooms, parts of a room, rooms
//!    sharing much of their border, rooms a neighbour mostly surrounds).

use crate::morphology::{components, contour_areas, distance_transform, erode};
use placekit_core::distance_transform::nearest_blocked;

/// How far (cells) the nearest obstacle of two neighbouring cells must be apart for the cells
/// to be on the Voronoi graph: farther than two steps along one wall.
pub const GRAPH_JUMP: f64 = 3.0;

/// The Voronoi method's parameters (ipa's defaults: `room_segmentation_action_server_params`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VoronoiParams {
    /// Graph cells per neighbourhood, divided by the clearance (280).
    pub neighborhood_index: f64,
    /// The most rings a neighbourhood grows (150).
    pub max_iterations: usize,
    /// Critical points closer than this times the clearance compete (0.5).
    pub min_critical_point_distance_factor: f64,
    /// Rooms smaller than this (m²) with one neighbour are merged into it (12.5).
    pub max_area_for_merging: f64,
}

impl Default for VoronoiParams {
    fn default() -> Self {
        VoronoiParams {
            neighborhood_index: 280.0,
            max_iterations: 150,
            min_critical_point_distance_factor: 0.5,
            max_area_for_merging: 12.5,
        }
    }
}

fn dilate(mask: &[bool], width: usize) -> Vec<bool> {
    let inverse: Vec<bool> = mask.iter().map(|&m| !m).collect();
    erode(&inverse, width).iter().map(|&m| !m).collect()
}

/// The 8 neighbours of cell `i` inside the map.
fn neighbours8(i: usize, width: usize, height: usize) -> impl Iterator<Item = usize> {
    crate::morphology::neighbours(i, width, height).filter(move |&j| j != i)
}

/// Zhang and Suen's thinning of `mask` to lines one cell wide.
fn thin(mask: &mut [bool], width: usize) {
    let height = mask.len() / width;
    let at = |m: &[bool], x: isize, y: isize| {
        x >= 0
            && y >= 0
            && (x as usize) < width
            && (y as usize) < height
            && m[y as usize * width + x as usize]
    };
    // Only the line cells can change: scan them, not the map.
    let mut cells: Vec<usize> = (0..mask.len()).filter(|&i| mask[i]).collect();
    loop {
        let mut changed = false;
        for pass in 0..2 {
            let mut remove = Vec::new();
            for &i in &cells {
                if !mask[i] {
                    continue;
                }
                let (x, y) = ((i % width) as isize, (i / width) as isize);
                // P2..P9 clockwise from the top.
                let p = [
                    at(mask, x, y - 1),
                    at(mask, x + 1, y - 1),
                    at(mask, x + 1, y),
                    at(mask, x + 1, y + 1),
                    at(mask, x, y + 1),
                    at(mask, x - 1, y + 1),
                    at(mask, x - 1, y),
                    at(mask, x - 1, y - 1),
                ];
                let b = p.iter().filter(|&&v| v).count();
                let a = (0..8).filter(|&k| !p[k] && p[(k + 1) % 8]).count();
                let (c, d) = if pass == 0 {
                    (p[0] && p[2] && p[4], p[2] && p[4] && p[6])
                } else {
                    (p[0] && p[2] && p[6], p[0] && p[4] && p[6])
                };
                if (2..=6).contains(&b) && a == 1 && !c && !d {
                    remove.push(i);
                }
            }
            changed |= !remove.is_empty();
            for i in remove {
                mask[i] = false;
            }
        }
        if !changed {
            break;
        }
        cells.retain(|&i| mask[i]);
    }
}

/// The pruned Voronoi graph of `free`: a flag per cell.
pub fn voronoi_graph(free: &[bool], width: usize) -> Vec<bool> {
    let height = free.len() / width;
    let closed = dilate(&erode(free, width), width);
    let inside = erode(&erode(&closed, width), width);
    let blocked: Vec<bool> = free.iter().map(|&f| !f).collect();
    let nearest = nearest_blocked(&blocked, width, height);
    let far = |a: usize, b: usize| {
        let (dx, dy) = (
            (a % width) as f64 - (b % width) as f64,
            (a / width) as f64 - (b / width) as f64,
        );
        dx * dx + dy * dy > GRAPH_JUMP * GRAPH_JUMP
    };
    let mut graph = vec![false; free.len()];
    for i in 0..free.len() {
        if !inside[i] || !free[i] {
            continue;
        }
        let (x, y) = (i % width, i / width);
        let Some(a) = nearest[i] else { continue };
        let right = (x + 1 < width).then(|| i + 1);
        let down = (y + 1 < height).then(|| i + width);
        for j in [right, down].into_iter().flatten() {
            if let Some(b) = nearest[j] {
                if inside[j] && far(a, b) {
                    graph[i] = true;
                    graph[j] = true;
                }
            }
        }
    }
    thin(&mut graph, width);
    // Dead ends pruned back to the junctions of the thinned graph.
    let degree = |g: &[bool], i: usize| neighbours8(i, width, height).filter(|&j| g[j]).count();
    let node: Vec<bool> = (0..graph.len())
        .map(|i| graph[i] && degree(&graph, i) > 2)
        .collect();
    let mut queue: Vec<usize> = (0..graph.len())
        .filter(|&i| graph[i] && !node[i] && degree(&graph, i) <= 1)
        .collect();
    while let Some(i) = queue.pop() {
        if !graph[i] || node[i] || degree(&graph, i) > 1 {
            continue;
        }
        graph[i] = false;
        for j in neighbours8(i, width, height) {
            if graph[j] && !node[j] && degree(&graph, j) <= 1 {
                queue.push(j);
            }
        }
    }
    graph
}

/// Room seeds over the cells of `free` (`width` wide): a label per cell (0 = none).
pub fn seeds(
    free: &[bool],
    width: usize,
    cell_area: f64,
    (min, max): (f64, f64),
    p: &VoronoiParams,
) -> Vec<u32> {
    let height = free.len() / width;
    let mut graph = voronoi_graph(free, width);
    let clearance: Vec<u8> = distance_transform(free, width)
        .iter()
        .map(|&d| d.round_ties_even().min(255.0) as u8)
        .collect();
    // 2. Critical points: one per neighbourhood walked along the graph.
    let mut critical = Vec::new();
    for start in 0..graph.len() {
        if !graph[start] {
            continue;
        }
        let eps = (p.neighborhood_index / clearance[start].max(1) as f64) as usize;
        let mut members = vec![start];
        let mut ring = vec![start];
        graph[start] = false;
        let mut found = 0;
        for _ in 0..p.max_iterations {
            let mut next = Vec::new();
            for &i in &ring {
                for j in neighbours8(i, width, height) {
                    if graph[j] {
                        graph[j] = false;
                        next.push(j);
                    }
                }
            }
            found += next.len();
            members.extend_from_slice(&next);
            ring = next;
            if found > eps || ring.is_empty() {
                break;
            }
        }
        members.sort_unstable();
        let mut best = start;
        for &m in &members {
            if clearance[m] < clearance[best] {
                best = m;
            }
        }
        critical.push(best);
    }
    // 3. Critical lines to the two nearest wall points (free cells on the free space's border).
    let border: Vec<(f64, f64)> = (0..free.len())
        .filter(|&i| {
            free[i] && {
                let (x, y) = (i % width, i / width);
                x == 0
                    || y == 0
                    || x + 1 == width
                    || y + 1 == height
                    || !free[i - 1]
                    || !free[i + 1]
                    || !free[i - width]
                    || !free[i + width]
            }
        })
        .map(|i| ((i % width) as f64, (i / width) as f64))
        .collect();
    struct Line {
        at: (f64, f64),
        ends: [(f64, f64); 2],
        angle: f64,
        length: f64,
        clearance: f64,
    }
    let buckets = Buckets::new(&border, width, height);
    let mut lines = Vec::new();
    for &c in &critical {
        let at = ((c % width) as f64, (c / width) as f64);
        let d = clearance[c] as f64;
        let Some((first, d1)) = buckets.nearest(at, |_, _| true) else {
            continue;
        };
        let second = buckets.nearest(at, |q, dq| {
            let apart = ((q.0 - first.0).powi(2) + (q.1 - first.1).powi(2)).sqrt();
            dq > d1 && apart > d
        });
        let Some((second, d2)) = second else { continue };
        let (v1, v2) = (
            (first.0 - at.0, first.1 - at.1),
            (second.0 - at.0, second.1 - at.1),
        );
        let cos = ((v1.0 * v2.0 + v1.1 * v2.1) / (d1 * d2).max(1e-9)).clamp(-1.0, 1.0);
        lines.push(Line {
            at,
            ends: [first, second],
            angle: cos.acos().to_degrees(),
            length: d1 + d2,
            clearance: d,
        });
    }
    let mut cut = free.to_vec();
    for (i, a) in lines.iter().enumerate() {
        let draw = lines.iter().enumerate().all(|(j, b)| {
            if i == j {
                return true;
            }
            let apart = ((a.at.0 - b.at.0).powi(2) + (a.at.1 - b.at.1).powi(2)).sqrt();
            if apart >= a.clearance * p.min_critical_point_distance_factor {
                return true;
            }
            if a.angle < b.angle {
                return false;
            }
            !(a.angle == b.angle && a.length > b.length && (b.length > 3.0 || i > j))
        });
        if draw {
            for end in a.ends {
                draw_line(&mut cut, width, a.at, end);
            }
        }
    }
    // 4. The regions the lines cut.
    let (patches, sizes) = components(&cut, width);
    let areas = contour_areas(&patches, &sizes, width);
    let mut id = vec![0u32; sizes.len()];
    let mut next = 0;
    for (l, &a) in areas.iter().enumerate().skip(1) {
        let a = a * cell_area;
        if min <= a && a <= max {
            next += 1;
            id[l] = next;
        }
    }
    patches.iter().map(|&l| id[l as usize]).collect()
}

/// Points in square buckets, for nearest-point searches that look only as far as they must.
struct Buckets {
    size: usize,
    columns: usize,
    rows: usize,
    cells: Vec<Vec<(f64, f64)>>,
}

impl Buckets {
    const SIZE: usize = 16;

    fn new(points: &[(f64, f64)], width: usize, height: usize) -> Buckets {
        let size = Self::SIZE;
        let (columns, rows) = (width.div_ceil(size), height.div_ceil(size));
        let mut cells = vec![Vec::new(); columns * rows];
        for &p in points {
            cells[(p.1 as usize / size) * columns + p.0 as usize / size].push(p);
        }
        Buckets {
            size,
            columns,
            rows,
            cells,
        }
    }

    /// The nearest point to `at` that `keep` (given the point and its distance) accepts, in
    /// the order a scan of every point would find it (the first of equals by bucket order).
    fn nearest(
        &self,
        at: (f64, f64),
        keep: impl Fn((f64, f64), f64) -> bool,
    ) -> Option<((f64, f64), f64)> {
        let (bx, by) = (at.0 as usize / self.size, at.1 as usize / self.size);
        let mut best: Option<((f64, f64), f64)> = None;
        for ring in 0..self.columns.max(self.rows) {
            // Every point in ring r is at least (r - 1) * size away.
            if let Some((_, d)) = best {
                if ((ring as f64) - 1.0) * self.size as f64 > d {
                    break;
                }
            }
            let (x0, x1) = (bx.saturating_sub(ring), (bx + ring).min(self.columns - 1));
            let (y0, y1) = (by.saturating_sub(ring), (by + ring).min(self.rows - 1));
            for y in y0..=y1 {
                for x in x0..=x1 {
                    if x.abs_diff(bx) != ring && y.abs_diff(by) != ring {
                        continue;
                    }
                    for &q in &self.cells[y * self.columns + x] {
                        let dq = ((q.0 - at.0).powi(2) + (q.1 - at.1).powi(2)).sqrt();
                        if keep(q, dq) && best.is_none_or(|(_, b)| dq < b) {
                            best = Some((q, dq));
                        }
                    }
                }
            }
        }
        best
    }
}

/// Marks a line two cells thick from `a` to `b` as blocked in `mask` (Bresenham's line, each
/// cell with its right, lower and lower-right neighbours: OpenCV's `line` of thickness 2).
fn draw_line(mask: &mut [bool], width: usize, a: (f64, f64), b: (f64, f64)) {
    let height = mask.len() / width;
    let round = |p: (f64, f64)| (p.0.round() as i64, p.1.round() as i64);
    placekit_core::raster::line(round(a), round(b), |x, y| {
        for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
            let (nx, ny) = (x + dx, y + dy);
            if nx >= 0 && ny >= 0 && (nx as usize) < width && (ny as usize) < height {
                mask[ny as usize * width + nx as usize] = false;
            }
        }
    });
}

/// ipa's five merging rules over grown rooms (`mergeRooms`), the rooms in ascending order of
/// area, each rule run to exhaustion (restarting from the smallest room after each merge);
/// after a merge the neighbourhood counts are added up as ipa's `mergeRoomPair` adds them.
pub fn merge_rooms(labels: &mut [u32], width: usize, cell_area: f64, p: &VoronoiParams) {
    let mut stats = RoomStats::of(labels, width);
    let rooms = stats.area.len();
    let mut into: Vec<u32> = (0..rooms as u32).collect();
    for rule in 0..5 {
        loop {
            let mut order: Vec<u32> = (1..rooms as u32)
                .filter(|&r| into[r as usize] == r && stats.area[r as usize] > 0)
                .collect();
            order.sort_by_key(|&r| (stats.area[r as usize], r));
            let merge = order
                .iter()
                .find_map(|&r| stats.merge_target(r, rule, cell_area, p).map(|t| (r, t)));
            match merge {
                Some((r, t)) => {
                    stats.merge(r, t);
                    into[r as usize] = t;
                }
                None => break,
            }
        }
    }
    let root = |mut r: u32| {
        while into[r as usize] != r {
            r = into[r as usize];
        }
        r
    };
    let mut number = vec![0u32; rooms];
    let mut next = 0;
    for l in labels.iter_mut() {
        if *l != 0 {
            let r = root(*l) as usize;
            if number[r] == 0 {
                next += 1;
                number[r] = next;
            }
            *l = number[r];
        }
    }
}

/// Per room: cells, and the distinct cells around it by what they hold (0 = wall).
struct RoomStats {
    area: Vec<usize>,
    perimeter: Vec<usize>,
    around: Vec<std::collections::BTreeMap<u32, usize>>,
}

impl RoomStats {
    fn of(labels: &[u32], width: usize) -> RoomStats {
        let height = labels.len() / width;
        let n = labels.iter().copied().max().unwrap_or(0) as usize + 1;
        let mut s = RoomStats {
            area: vec![0; n],
            perimeter: vec![0; n],
            around: vec![Default::default(); n],
        };
        let mut seen: Vec<u32> = Vec::with_capacity(8);
        for (i, &l) in labels.iter().enumerate() {
            s.area[l as usize] += 1;
            seen.clear();
            for j in neighbours8(i, width, height) {
                let r = labels[j];
                if r != 0 && r != l && !seen.contains(&r) {
                    seen.push(r);
                }
            }
            for &r in &seen {
                s.perimeter[r as usize] += 1;
                *s.around[r as usize].entry(l).or_default() += 1;
            }
        }
        s
    }

    /// Room `r` merged into `t`: the cells added, the counts around them added, each one's
    /// count of the other dropped, and every other room's counts of `r` moved to `t`.
    fn merge(&mut self, r: u32, t: u32) {
        let (ri, ti) = (r as usize, t as usize);
        self.area[ti] += self.area[ri];
        self.area[ri] = 0;
        let around_r = std::mem::take(&mut self.around[ri]);
        for (l, c) in around_r {
            if l != t {
                *self.around[ti].entry(l).or_default() += c;
            }
        }
        self.around[ti].remove(&r);
        self.perimeter[ti] = self.around[ti].values().sum();
        self.perimeter[ri] = 0;
        for (x, a) in self.around.iter_mut().enumerate() {
            if x == ti || x == ri {
                continue;
            }
            if let Some(c) = a.remove(&r) {
                *a.entry(t).or_default() += c;
            }
        }
    }

    fn wall_ratio(&self, r: u32) -> f64 {
        let walls = self.around[r as usize].get(&0).copied().unwrap_or(0);
        walls as f64 / self.perimeter[r as usize].max(1) as f64
    }

    /// Neighbouring rooms by common border, largest first.
    fn neighbours(&self, r: u32) -> Vec<(u32, usize)> {
        let mut n: Vec<(u32, usize)> = self.around[r as usize]
            .iter()
            .filter(|(&l, _)| l != 0)
            .map(|(&l, &c)| (l, c))
            .collect();
        n.sort_by_key(|&(l, c)| (std::cmp::Reverse(c), l));
        n
    }

    fn share(&self, r: u32, of: u32) -> f64 {
        self.around[r as usize].get(&of).copied().unwrap_or(0) as f64
            / self.perimeter[r as usize].max(1) as f64
    }

    fn largest_shares(&self, r: u32, x: usize) -> f64 {
        self.neighbours(r)
            .iter()
            .take(x)
            .map(|&(l, _)| self.share(r, l))
            .sum()
    }

    fn merge_target(&self, r: u32, rule: usize, cell_area: f64, p: &VoronoiParams) -> Option<u32> {
        let n = self.neighbours(r);
        let &(best, _) = n.first()?;
        let area = self.area[r as usize] as f64 * cell_area;
        let ok = match rule {
            0 => n.len() == 1 && area < p.max_area_for_merging && self.wall_ratio(r) <= 0.75,
            1 => area < 2.0 && self.share(r, best) > 0.2 && self.wall_ratio(best) <= 0.8,
            2 => {
                (n.len() == 1 || self.largest_shares(r, 1) > 0.98)
                    && self.wall_ratio(r) > 0.5
                    && self.share(r, best) > 0.15
                    && !(self.neighbours(best).len() > 2 && self.largest_shares(best, 2) < 0.95)
            }
            3 => {
                return n.iter().map(|&(l, _)| l).find(|&l| {
                    let s = self.share(r, l);
                    let w = self.wall_ratio(r);
                    (s > 0.2 || (s > 0.1 && w > 1.0 - 2.0 * s - 0.05 && w < 1.0 - s))
                        && self.share(l, r) > 0.1
                })
            }
            _ => self.share(r, best) > 0.4,
        };
        ok.then_some(best)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ring_corridor_keeps_its_midline_and_a_dead_end_is_pruned() {
        // A 60 x 60 map: a square ring corridor 12 cells wide around a 24 x 24 block.
        let (w, h) = (60, 60);
        let free: Vec<bool> = (0..w * h)
            .map(|i| {
                let (x, y) = (i % w, i / w);
                let outer = (6..54).contains(&x) && (6..54).contains(&y);
                let inner = (18..42).contains(&x) && (18..42).contains(&y);
                outer && !inner
            })
            .collect();
        let graph = voronoi_graph(&free, w);
        let cells: Vec<usize> = (0..w * h).filter(|&i| graph[i]).collect();
        assert!(cells.len() > 100, "{} graph cells", cells.len());
        let d = distance_transform(&free, w);
        // On the midline: 6 cells from the walls (a cell either side of it at the corners).
        assert!(
            cells.iter().all(|&i| (d[i] - 6.0).abs() <= 1.5),
            "off the midline"
        );
        // Every cell of a cycle has two graph neighbours or more: nothing dangles.
        assert!(cells
            .iter()
            .all(|&i| neighbours8(i, w, h).filter(|&j| graph[j]).count() >= 2));

        // A closed room: its medial axis is a tree, pruned to nothing but its junctions.
        let room: Vec<bool> = (0..w * h)
            .map(|i| (6..54).contains(&(i % w)) && (16..44).contains(&(i / w)))
            .collect();
        let pruned = voronoi_graph(&room, w).iter().filter(|&&g| g).count();
        assert!(pruned < 60, "{pruned} cells left of a tree");
    }
}
