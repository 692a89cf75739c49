//! The Spatial Hierarchy of Parts (sHoP) of Uršič, Tabernik, Boben, Skočaj, Leonardis &
//! Kristan (IJARS 2013, Sec. 3), after the lHoP of Fidler, Boben & Leonardis: a library of
//! rotation-invariant parts learned layer by layer from scans drawn as images.
//!
//! - [`image`]: the scan image (points joined by lines);
//! - [`layer1`]: 18 oriented Gabor filters with non-maximum suppression: the fixed first layer;
//! - [`PartLibrary`]: layers 2 and up, each part a composition of two parts of the layer
//!   below, learned by the paper's four steps ([`PartLibrary::learn`]) and found in new scans
//!   by inference ([`PartLibrary::infer`]).
//!
//! **Parts.** A library part of layer k + 1 ([`Composition`]) is two parts of layer k: a
//! central part of type `central` and a neighbour of type `neighbour` (types ordered,
//! `central <= neighbour`, the paper's `type1 <= type2`), the neighbour at `(dx, dy)` in the
//! central part's own frame (its orientation as the x axis) and turned by `dtheta` against
//! it. Describing the neighbour in the central part's frame is what makes a part rotation
//! invariant (the paper's Eqs. 5-7 rotate one part into another for the same purpose): a part
//! is stored once, whatever its orientation in the images. An inferred part ([`Part`]) has a
//! type, a position (the geometric mean of its two subparts' positions, the paper's `G`), an
//! orientation (its central part's) and two confidences: `response`, the mean of its subparts'
//! responses (at layer 1 the Gabor response), and `precision`, how precisely it rotates into
//! the library part (1 for a perfect match, 0 at the tolerance), times its subparts' mean
//! precision. A part's confidence is their product. Layer-1 orientations are undirected (an
//! edge at 10 degrees is the edge at 190): a layer-1 central part offers both frames at
//! inference, and learning uses the one that puts the neighbour ahead of it (dx >= 0).
//!
//! **Learning layer k + 1** from the layer-k parts of every training image (Sec. 3.2.3):
//! 1. *Finding neighbourhoods*: for every pair of parts closer than `radius`, the neighbour's
//!    position in the central part's frame goes into the histogram (cells of `grid` metres)
//!    of its (central type, neighbour type, relative orientation in `angle_bin` steps). Doing
//!    this in the central part's frame sums all orientations of the same pair at once.
//! 2. *Finding local maxima* of the histograms (3 x 3 cells x 3 neighbouring orientation
//!    bins, at least `min_count`).
//! 3. *Forming the sequence of candidates*: each maximum counts the pairs in its 3 x 3 x 3
//!    window (the matching tolerance of the paper's recount) and is placed at their mean
//!    position; candidates are sorted by count.
//! 4. *Adding parts*: the `parts` most frequent candidates are layer k + 1.
//!
//! **Inference** of layer k + 1 from layer k: for every layer-k part and every library part
//! whose central type it has, the neighbour is looked for within `position_tolerance` of its
//! predicted position and `angle_tolerance` of its predicted orientation (the best match is
//! taken); instances of one type closer than the position tolerance keep only the most
//! confident (non-maximum suppression). Defaults, per layer (2, 3, 4): radius 0.4 / 0.8 /
//! 1.6 m, grid 0.05 / 0.1 / 0.2 m, angle bins 10 / 20 / 30 degrees, position tolerance 0.075
//! / 0.15 / 0.3 m, angle tolerance 15 / 20 / 30 degrees, parts kept 12 / 200 / 200 (the paper:
//! "12 parts in Layer 2", 80, 200 or 500 in layer 3), minimum count 5.

pub mod image;
pub mod layer1;

use std::collections::HashMap;

use rustc_hash::FxHashMap;

use placekit_core::{Error, Result};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::scan::Scan;
use image::{ImageParams, ScanImage};
use layer1::{GaborBank, Layer1Params, ORIENTATIONS};

/// A part found in a scan.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Part {
    /// Its layer (1 = Gabor edges).
    pub layer: u8,
    /// Its type in its layer's library (0 for every layer-1 edge, whose orientation is its
    /// Gabor filter).
    pub kind: u32,
    /// Position in the robot's frame (metres, x forward).
    pub x: f32,
    /// Position in the robot's frame (metres, y left).
    pub y: f32,
    /// Orientation in radians (undirected, in [0, pi), at layer 1).
    pub theta: f32,
    /// First confidence: from the edge responses.
    pub response: f32,
    /// Second confidence: how precisely it rotates into its library part.
    pub precision: f32,
    /// Whether its orientation is undirected (`theta` and `theta + pi` are the same part):
    /// layer-1 edges, and parts that are their own reversal ([`Composition::symmetric`]).
    pub undirected: bool,
    /// Its place in the scan's order: at layer 1 the edge's index along the runs of returns
    /// (beam order, which a turn of the robot does not change), above the smaller of its
    /// subparts'. Ties between equally confident parts are broken by it.
    pub seq: u32,
}

impl Part {
    /// The period of its orientation: pi when undirected, 2 pi otherwise.
    pub fn period(&self) -> f32 {
        if self.undirected {
            std::f32::consts::PI
        } else {
            std::f32::consts::TAU
        }
    }

    /// The product of the two confidences.
    pub fn confidence(&self) -> f32 {
        self.response * self.precision
    }
}

/// A library part of layer 2 or above.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self")]
pub struct Composition {
    /// Type of the central subpart (layer below).
    pub central: u32,
    /// Type of the neighbour subpart (layer below), `central <= neighbour`.
    pub neighbour: u32,
    /// The neighbour's position in the central part's frame (metres).
    pub dx: f32,
    /// The neighbour's position in the central part's frame (metres).
    pub dy: f32,
    /// The neighbour's orientation minus the central part's (radians).
    pub dtheta: f32,
    /// How many training pairs it gathered.
    pub count: u64,
    /// The central part's most frequent orientation in the training images (radians): the
    /// orientation the part is drawn in.
    pub orientation: f32,
    /// Whether the part is its own reversal: the neighbour, taken as the central part, sees
    /// the central part where the central part sees it (a straight continuation of two
    /// edges, two parts facing each other). Such a part is found from both ends at the same
    /// place, with orientations 180 degrees apart: its orientation is undirected. Libraries
    /// written before this field read it as false (every part above layer 1 directed).
    #[serde(default)]
    pub symmetric: bool,
}

placekit_core::postcard_layout!(Composition { central: u32, neighbour: u32, dx: f32, dy: f32, dtheta: f32, count: u64, orientation: f32 } since { symmetric: false });

/// How one layer is learned and inferred.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LayerParams {
    /// Neighbourhood radius (metres).
    pub radius: f32,
    /// Cell of the position histograms (metres).
    pub grid: f32,
    /// Relative-orientation bin (degrees).
    pub angle_bin_deg: f32,
    /// Matching tolerance on position (metres).
    pub position_tolerance: f32,
    /// Matching tolerance on orientation (degrees).
    pub angle_tolerance_deg: f32,
    /// Parts kept.
    pub parts: usize,
    /// Fewest pairs a histogram maximum needs.
    pub min_count: u64,
}

impl LayerParams {
    /// The defaults of layer `layer` (2, 3, 4, ...: each doubles the scale of the one below).
    pub fn for_layer(layer: usize) -> LayerParams {
        let k = layer.saturating_sub(2).min(4) as i32;
        let scale = 2f32.powi(k);
        LayerParams {
            radius: 0.4 * scale,
            grid: 0.05 * scale,
            angle_bin_deg: [10.0, 20.0, 30.0, 30.0, 30.0][k as usize],
            position_tolerance: 0.075 * scale,
            angle_tolerance_deg: [15.0, 20.0, 30.0, 30.0, 30.0][k as usize],
            parts: if layer == 2 { 12 } else { 200 },
            min_count: 5,
        }
    }

    fn check(&self) -> Result<()> {
        let ok = |v: f32| v.is_finite() && v > 0.0;
        if !(ok(self.radius)
            && ok(self.grid)
            && ok(self.angle_bin_deg)
            && ok(self.position_tolerance)
            && ok(self.angle_tolerance_deg))
        {
            return Err(Error::param(
                "shop-layer",
                "radius, grid, bins and tolerances must be positive",
            ));
        }
        if self.parts == 0 {
            return Err(Error::param("shop-parts", "at least one part per layer"));
        }
        if self.radius / self.grid > 200.0 {
            return Err(Error::param(
                "shop-layer",
                "radius over grid is above 200 cells",
            ));
        }
        Ok(())
    }
}

/// A learned layer.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Layer {
    /// Its settings.
    pub params: LayerParams,
    /// Its parts, most frequent first; a part's type is its index.
    pub parts: Vec<Composition>,
}

/// Library learning settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LibraryParams {
    /// How scans become images.
    pub image: ImageParams,
    /// Layer 1.
    pub layer1: Layer1Params,
    /// Layers 2, 3, ... to learn.
    pub layers: Vec<LayerParams>,
}

impl LibraryParams {
    /// Layers 2 to `top` with the defaults, layer 3 keeping `layer3_parts`.
    pub fn up_to(top: usize, layer3_parts: usize) -> LibraryParams {
        LibraryParams {
            image: ImageParams::default(),
            layer1: Layer1Params::default(),
            layers: (2..=top)
                .map(|l| {
                    let mut p = LayerParams::for_layer(l);
                    if l == 3 {
                        p.parts = layer3_parts;
                    }
                    p
                })
                .collect(),
        }
    }
}

impl Default for LibraryParams {
    fn default() -> Self {
        LibraryParams::up_to(3, 200)
    }
}

/// A learned hierarchy of parts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PartLibrary {
    /// How scans become images.
    pub image: ImageParams,
    /// Layer 1 (fixed, not learned).
    pub layer1: Layer1Params,
    /// Layers 2, 3, ...
    pub layers: Vec<Layer>,
    /// Training scans the library was learned from.
    pub trained_on: usize,
}

/// Angle `a` into [0, period).
fn wrap(a: f32, period: f32) -> f32 {
    let r = a.rem_euclid(period);
    if r >= period {
        0.0
    } else {
        r
    }
}

/// The smallest angle between `a` and `b` modulo `period`.
pub(crate) fn angle_error(a: f32, b: f32, period: f32) -> f32 {
    let d = wrap(a - b, period);
    d.min(period - d)
}

/// The period of an orientation: pi when undirected, 2 pi otherwise.
fn period(undirected: bool) -> f32 {
    if undirected {
        std::f32::consts::PI
    } else {
        std::f32::consts::TAU
    }
}

/// Parts bucketed on a square grid, for neighbour queries.
struct Buckets {
    cell: f32,
    map: FxHashMap<(i32, i32), Vec<u32>>,
}

impl Buckets {
    fn new(parts: &[Part], cell: f32) -> Buckets {
        let mut map: FxHashMap<(i32, i32), Vec<u32>> = FxHashMap::default();
        for (i, p) in parts.iter().enumerate() {
            map.entry(((p.x / cell).floor() as i32, (p.y / cell).floor() as i32))
                .or_default()
                .push(i as u32);
        }
        Buckets { cell, map }
    }

    /// Indices of parts possibly within `r` of `(x, y)` (r <= cell), in increasing order.
    fn near(&self, x: f32, y: f32) -> Vec<u32> {
        let (cx, cy) = (
            (x / self.cell).floor() as i32,
            (y / self.cell).floor() as i32,
        );
        let mut out = Vec::new();
        for dy in -1..=1 {
            for dx in -1..=1 {
                if let Some(v) = self.map.get(&(cx + dx, cy + dy)) {
                    out.extend_from_slice(v);
                }
            }
        }
        out.sort_unstable();
        out
    }
}

/// Confidences closer than this are ties for suppression.
const CONFIDENCE_STEP: f32 = 1.0 / 64.0;

/// Keeps, per type, the most confident of instances closer than `radius` whose orientations
/// differ by at most `angle` (a part seen along a wall in both directions is two instances,
/// as a turn of the robot must not decide which of them survives). Confidences are
/// compared in steps of [`CONFIDENCE_STEP`] and ties go to the earlier in the scan's order
/// ([`Part::seq`]): along a wall, where a part is found at every edge with about the same
/// confidence, which instances survive then depends on where the runs of returns begin, not
/// on the raster (the robot's heading).
fn suppress(mut parts: Vec<Part>, radius: f32, angle: f32) -> Vec<Part> {
    let mut order: Vec<usize> = (0..parts.len()).collect();
    // Each part's confidence and its level, once (not at every comparison of the sort).
    let confidence: Vec<f32> = parts.iter().map(Part::confidence).collect();
    let level: Vec<i64> = confidence
        .iter()
        .map(|&c| (c / CONFIDENCE_STEP).round() as i64)
        .collect();
    order.sort_by(|&a, &b| {
        level[b]
            .cmp(&level[a])
            .then(parts[a].seq.cmp(&parts[b].seq))
            .then(confidence[b].total_cmp(&confidence[a]))
            .then(a.cmp(&b))
    });
    let mut kept: Vec<Part> = Vec::new();
    let buckets_cell = radius.max(1e-3);
    let mut grid: FxHashMap<(u32, i32, i32), Vec<usize>> = FxHashMap::default();
    for i in order {
        let p = parts[i];
        let (cx, cy) = (
            (p.x / buckets_cell).floor() as i32,
            (p.y / buckets_cell).floor() as i32,
        );
        let clash = (-1..=1).any(|dy| {
            (-1..=1).any(|dx| {
                grid.get(&(p.kind, cx + dx, cy + dy)).is_some_and(|v| {
                    v.iter().any(|&k| {
                        let q = &kept[k];
                        (q.x - p.x).powi(2) + (q.y - p.y).powi(2) < radius * radius
                            && angle_error(q.theta, p.theta, p.period()) <= angle
                    })
                })
            })
        });
        if !clash {
            grid.entry((p.kind, cx, cy)).or_default().push(kept.len());
            kept.push(p);
        }
    }
    // Back to a deterministic order: by type, then the scan's order.
    kept.sort_by(|a, b| {
        a.kind
            .cmp(&b.kind)
            .then(a.seq.cmp(&b.seq))
            .then(a.x.total_cmp(&b.x))
            .then(a.y.total_cmp(&b.y))
    });
    parts.clear();
    kept
}

/// The frames (orientations) a central part offers.
fn frames(p: &Part) -> [Option<f32>; 2] {
    if p.undirected {
        [Some(p.theta), Some(p.theta + std::f32::consts::PI)]
    } else {
        [Some(p.theta), None]
    }
}

/// Infers the parts of `layer` (parameters and library parts) from the parts one layer
/// below.
fn compose(below: &[Part], layer: &Layer, new_layer: u8) -> Vec<Part> {
    let tol = layer.params.position_tolerance;
    let tol_a = layer.params.angle_tolerance_deg.to_radians();
    let reach = layer.params.radius + tol;
    let buckets = Buckets::new(below, reach.max(tol));
    let mut by_central: FxHashMap<u32, Vec<usize>> = FxHashMap::default();
    for (k, c) in layer.parts.iter().enumerate() {
        by_central.entry(c.central).or_default().push(k);
    }
    let mut out = Vec::new();
    for (ci, c) in below.iter().enumerate() {
        let Some(comps) = by_central.get(&c.kind) else {
            continue;
        };
        // The neighbours by type (a stable sort: increasing index within a type, the order
        // every composition scans them in), and each frame's direction, once per central part.
        let mut candidates = buckets.near(c.x, c.y);
        candidates.retain(|&ni| ni as usize != ci);
        candidates.sort_by_key(|&ni| below[ni as usize].kind);
        let directions = frames(c).map(|f| f.map(|f| (f, f.cos(), f.sin())));
        for &k in comps {
            let comp = &layer.parts[k];
            let from = candidates.partition_point(|&ni| below[ni as usize].kind < comp.neighbour);
            let to = candidates.partition_point(|&ni| below[ni as usize].kind <= comp.neighbour);
            if from == to {
                continue;
            }
            for (frame, cs, sn) in directions.into_iter().flatten() {
                let qx = c.x + cs * comp.dx - sn * comp.dy;
                let qy = c.y + sn * comp.dx + cs * comp.dy;
                let want = frame + comp.dtheta;
                let mut best: Option<(f32, usize)> = None;
                for &ni in &candidates[from..to] {
                    let ni = ni as usize;
                    let n = &below[ni];
                    let e_pos = ((n.x - qx).powi(2) + (n.y - qy).powi(2)).sqrt();
                    if e_pos > tol {
                        continue;
                    }
                    let e_ang = angle_error(n.theta, want, n.period());
                    if e_ang > tol_a {
                        continue;
                    }
                    let precision = (1.0 - e_pos / tol) * (1.0 - e_ang / tol_a);
                    if best.is_none_or(|b| precision > b.0) {
                        best = Some((precision, ni));
                    }
                }
                if let Some((precision, ni)) = best {
                    let n = &below[ni];
                    out.push(Part {
                        layer: new_layer,
                        kind: k as u32,
                        x: (c.x + n.x) / 2.0,
                        y: (c.y + n.y) / 2.0,
                        theta: wrap(frame, period(comp.symmetric)),
                        response: (c.response + n.response) / 2.0,
                        precision: precision * (c.precision + n.precision) / 2.0,
                        undirected: comp.symmetric,
                        seq: c.seq.min(n.seq),
                    });
                }
            }
        }
    }
    suppress(out, tol, tol_a)
}

/// A key of the neighbourhood histograms: (central type, neighbour type, orientation bin).
type Key = (u32, u32, u32);

/// Step 1: the neighbourhood histograms of one image's parts (and, per key, a histogram of
/// the central parts' orientations in 10-degree bins).
fn neighbourhoods(parts: &[Part], p: &LayerParams, acc: &mut HashMap<Key, (Vec<u64>, [u64; 36])>) {
    let side = 2 * (p.radius / p.grid).ceil() as usize + 1;
    let half = (side / 2) as i64;
    let buckets = Buckets::new(parts, p.radius);
    for (ci, c) in parts.iter().enumerate() {
        for ni in buckets.near(c.x, c.y) {
            let ni = ni as usize;
            if ni == ci {
                continue;
            }
            let n = &parts[ni];
            if c.kind > n.kind {
                continue;
            }
            let (vx, vy) = (n.x - c.x, n.y - c.y);
            if vx * vx + vy * vy > p.radius * p.radius {
                continue;
            }
            // The central part's frame; for an undirected edge, the one with the neighbour
            // ahead of it (dx >= 0: straight continuations, the commonest pairs, never sit on
            // the boundary of that choice).
            let mut frame = c.theta;
            let (mut dx, mut dy) = rotate(vx, vy, -frame);
            if c.undirected && (dx < 0.0 || (dx == 0.0 && dy < 0.0)) {
                frame += std::f32::consts::PI;
                (dx, dy) = (-dx, -dy);
            }
            let dtheta = wrap(n.theta - frame, n.period());
            let bin = ((dtheta.to_degrees() / p.angle_bin_deg).round() as u32)
                % angle_bins(p, n.undirected);
            let (ix, iy) = (
                (dx / p.grid).round() as i64 + half,
                (dy / p.grid).round() as i64 + half,
            );
            if ix < 0 || iy < 0 || ix >= side as i64 || iy >= side as i64 {
                continue;
            }
            let entry = acc
                .entry((c.kind, n.kind, bin))
                .or_insert_with(|| (vec![0; side * side], [0; 36]));
            entry.0[iy as usize * side + ix as usize] += 1;
            let o = ((wrap(frame, std::f32::consts::TAU).to_degrees() / 10.0) as usize).min(35);
            entry.1[o] += 1;
        }
    }
}

/// Relative-orientation bins for neighbours (undirected ones span 180 degrees, the others
/// 360).
fn angle_bins(p: &LayerParams, undirected: bool) -> u32 {
    (period(undirected).to_degrees() / p.angle_bin_deg)
        .round()
        .max(1.0) as u32
}

fn rotate(x: f32, y: f32, a: f32) -> (f32, f32) {
    let (c, s) = (a.cos(), a.sin());
    (c * x - s * y, s * x + c * y)
}

/// Steps 2 to 4: local maxima, candidates by count, the most frequent kept. Maxima are
/// taken over position and relative orientation together (3 x 3 cells x 3 orientation bins,
/// orientation bins wrapping around), so that the raster's jitter of an edge's orientation
/// (a wall at 15 degrees read as 10 and 20) does not split one composition into several.
fn select(
    acc: &HashMap<Key, (Vec<u64>, [u64; 36])>,
    p: &LayerParams,
    undirected: &[bool],
) -> Vec<Composition> {
    let side = 2 * (p.radius / p.grid).ceil() as usize + 1;
    let half = (side / 2) as f32;
    let undirected_type = |t: u32| undirected.get(t as usize).copied().unwrap_or(false);
    let mut keys: Vec<&Key> = acc.keys().collect();
    keys.sort_unstable();
    let empty = vec![0u64; side * side];
    let at = |c: u32, n: u32, b: i64| -> &Vec<u64> {
        let b = b.rem_euclid(angle_bins(p, undirected_type(n)) as i64) as u32;
        acc.get(&(c, n, b)).map_or(&empty, |e| &e.0)
    };
    let mut candidates: Vec<(u64, Key, usize, Composition)> = Vec::new();
    for key in keys {
        let bins = angle_bins(p, undirected_type(key.1));
        let (h, orient) = &acc[key];
        let orientation = (0..36)
            .max_by_key(|&o| (orient[o], std::cmp::Reverse(o)))
            .unwrap_or(0) as f32
            * 10.0
            + 5.0;
        for iy in 0..side {
            for ix in 0..side {
                let v = h[iy * side + ix];
                if v < p.min_count {
                    continue;
                }
                let mut is_max = true;
                let (mut sum, mut mx, mut my) = (0u64, 0f64, 0f64);
                'window: for db in -1i64..=1 {
                    if bins < 3 && db != 0 {
                        continue;
                    }
                    let hb = at(key.0, key.1, key.2 as i64 + db);
                    for dy in -1i64..=1 {
                        for dx in -1i64..=1 {
                            let (x, y) = (ix as i64 + dx, iy as i64 + dy);
                            if x < 0 || y < 0 || x >= side as i64 || y >= side as i64 {
                                continue;
                            }
                            let u = hb[y as usize * side + x as usize];
                            let earlier = (db, dy, dx) < (0, 0, 0);
                            if (db, dx, dy) != (0, 0, 0) && (u > v || (u == v && earlier)) {
                                is_max = false;
                                break 'window;
                            }
                            sum += u;
                            if db == 0 {
                                mx += u as f64 * x as f64;
                                my += u as f64 * y as f64;
                            }
                        }
                    }
                }
                if !is_max {
                    continue;
                }
                let own: u64 = (-1i64..=1)
                    .flat_map(|dy| (-1i64..=1).map(move |dx| (dx, dy)))
                    .filter_map(|(dx, dy)| {
                        let (x, y) = (ix as i64 + dx, iy as i64 + dy);
                        (x >= 0 && y >= 0 && x < side as i64 && y < side as i64)
                            .then(|| h[y as usize * side + x as usize])
                    })
                    .sum();
                let (cx, cy) = (mx / own.max(1) as f64, my / own.max(1) as f64);
                candidates.push((
                    sum,
                    *key,
                    iy * side + ix,
                    Composition {
                        central: key.0,
                        neighbour: key.1,
                        dx: (cx as f32 - half) * p.grid,
                        dy: (cy as f32 - half) * p.grid,
                        dtheta: (key.2 as f32 * p.angle_bin_deg).to_radians(),
                        count: sum,
                        orientation: orientation.to_radians(),
                        symmetric: false,
                    },
                ));
            }
        }
    }
    candidates.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    candidates
        .into_iter()
        .take(p.parts)
        .map(|c| {
            let mut comp = c.3;
            comp.symmetric = is_symmetric(&comp, undirected_type(comp.central), p);
            comp
        })
        .collect()
}

/// Whether `c` is its own reversal within the layer's tolerances: seen from the neighbour
/// (same type as the central part), in the neighbour's frame (either of its two frames when
/// its type is undirected), the central part lies at `(dx, dy)` turned by `dtheta`.
fn is_symmetric(c: &Composition, undirected: bool, p: &LayerParams) -> bool {
    if c.central != c.neighbour {
        return false;
    }
    let per = period(undirected);
    // The neighbour's frame g = f + dtheta (or g + pi); the central part, at -R(f) d from
    // it, sits at -R(-dtheta) d in that frame, turned by -dtheta.
    let (rx, ry) = rotate(c.dx, c.dy, -c.dtheta);
    let flips: &[f32] = if undirected { &[1.0, -1.0] } else { &[1.0] };
    flips.iter().any(|&f| {
        let (vx, vy) = (-f * rx, -f * ry);
        let e_pos = ((vx - c.dx).powi(2) + (vy - c.dy).powi(2)).sqrt();
        let e_ang = angle_error(-c.dtheta, c.dtheta, per);
        e_pos <= p.position_tolerance && e_ang <= p.angle_tolerance_deg.to_radians()
    })
}

impl PartLibrary {
    /// Learns layers 2, 3, ... from `scans` (the paper's four steps per layer; see the module
    /// documentation). Images are processed in parallel; counts are sums, so the library does
    /// not depend on the thread count.
    pub fn learn(scans: &[&Scan], params: &LibraryParams) -> Result<PartLibrary> {
        params.image.check()?;
        params.layers.iter().try_for_each(LayerParams::check)?;
        if scans.is_empty() {
            return Err(Error::InvalidData(
                "no scans to learn a library from".into(),
            ));
        }
        let bank = GaborBank::new(&params.layer1);
        let mut current: Vec<Vec<Part>> = scans
            .par_iter()
            .map(|s| ScanImage::draw(s, &params.image).map(|img| bank.parts(&img)))
            .collect::<Result<_>>()?;
        let mut library = PartLibrary {
            image: params.image.clone(),
            layer1: params.layer1.clone(),
            layers: Vec::new(),
            trained_on: scans.len(),
        };
        for (k, lp) in params.layers.iter().enumerate() {
            let acc = current
                .par_chunks(64)
                .map(|chunk| {
                    let mut acc = HashMap::new();
                    for parts in chunk {
                        neighbourhoods(parts, lp, &mut acc);
                    }
                    acc
                })
                .reduce(HashMap::new, |mut a, b| {
                    for (key, (h, o)) in b {
                        let e = a.entry(key).or_insert_with(|| (vec![0; h.len()], [0; 36]));
                        e.0.iter_mut().zip(&h).for_each(|(x, y)| *x += y);
                        e.1.iter_mut().zip(&o).for_each(|(x, y)| *x += y);
                    }
                    a
                });
            let undirected: Vec<bool> = match library.layers.last() {
                None => vec![true],
                Some(l) => l.parts.iter().map(|c| c.symmetric).collect(),
            };
            let parts = select(&acc, lp, &undirected);
            if parts.is_empty() {
                return Err(Error::InvalidData(format!(
                    "layer {}: no composition occurs {} times or more in {} scans",
                    k + 2,
                    lp.min_count,
                    scans.len()
                )));
            }
            let layer = Layer {
                params: lp.clone(),
                parts,
            };
            if k + 1 < params.layers.len() {
                current = current
                    .par_iter()
                    .map(|below| compose(below, &layer, (k + 2) as u8))
                    .collect();
            }
            library.layers.push(layer);
        }
        Ok(library)
    }

    /// A library of layer 1 only (for HoC on layers 0 and 1).
    pub fn layer1_only(image: ImageParams, layer1: Layer1Params) -> PartLibrary {
        PartLibrary {
            image,
            layer1,
            layers: Vec::new(),
            trained_on: 0,
        }
    }

    /// The highest layer (1 without learned layers).
    pub fn top(&self) -> usize {
        1 + self.layers.len()
    }

    /// Types in layer `layer`: 1 for layer 0 (scan points), 18 orientations for layer 1, the
    /// library's parts above.
    pub fn layer_size(&self, layer: usize) -> usize {
        match layer {
            0 => 1,
            1 => ORIENTATIONS,
            k => self.layers.get(k - 2).map_or(0, |l| l.parts.len()),
        }
    }

    /// The parts of `layer` (1 to [`PartLibrary::top`]) in a scan.
    pub fn infer(&self, scan: &Scan, layer: usize) -> Result<Vec<Part>> {
        if layer == 0 || layer > self.top() {
            return Err(Error::param(
                "hoc-layer",
                format!("layer {layer}: this library has layers 1 to {}", self.top()),
            ));
        }
        let img = ScanImage::draw(scan, &self.image)?;
        let mut parts = GaborBank::with_cached(&self.layer1, |bank| bank.parts(&img));
        for (k, l) in self.layers.iter().take(layer - 1).enumerate() {
            parts = compose(&parts, l, (k + 2) as u8);
        }
        Ok(parts)
    }

    /// Checks internal consistency (after loading).
    pub fn validate(&self) -> Result<()> {
        self.image.check()?;
        for (k, l) in self.layers.iter().enumerate() {
            l.params.check()?;
            let below = if k == 0 {
                1
            } else {
                self.layers[k - 1].parts.len()
            };
            if l.parts
                .iter()
                .any(|c| c.central as usize >= below || c.neighbour as usize >= below)
            {
                return Err(Error::InvalidData(format!(
                    "part library: layer {} refers to parts the layer below does not have",
                    k + 2
                )));
            }
        }
        Ok(())
    }

    /// The period of a part's orientation: 180 degrees for undirected parts (layer-1 edges),
    /// 360 for the others.
    pub fn orientation_period(&self, part: &Part) -> f32 {
        part.period()
    }

    /// Parts per layer, from layer 1.
    pub fn sizes(&self) -> Vec<usize> {
        (1..=self.top()).map(|l| self.layer_size(l)).collect()
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::scan::ScanGeometry;

    /// The full-circle scan at `(x, y)` inside the axis-aligned rectangle [0, w] x [0, h],
    /// the robot heading `heading`.
    pub(crate) fn rectangle_scan(w: f32, h: f32, x: f32, y: f32, heading: f32) -> Scan {
        let beams = 720;
        let step = std::f32::consts::TAU / beams as f32;
        let ranges: Vec<f32> = (0..beams)
            .map(|i| {
                let a = heading + i as f32 * step;
                let (c, s) = (a.cos(), a.sin());
                let tx = if c > 1e-6 {
                    (w - x) / c
                } else if c < -1e-6 {
                    -x / c
                } else {
                    f32::INFINITY
                };
                let ty = if s > 1e-6 {
                    (h - y) / s
                } else if s < -1e-6 {
                    -y / s
                } else {
                    f32::INFINITY
                };
                tx.min(ty)
            })
            .collect();
        let g = ScanGeometry {
            beams,
            start_angle: 0.0,
            angle_step: step,
            max_range: 10.0,
        };
        Scan::new(ranges, g, 0.0, None).unwrap()
    }

    fn rectangle_scans() -> Vec<Scan> {
        let mut out = Vec::new();
        for (k, (w, h)) in [(3.0, 4.0), (4.0, 2.5), (2.5, 2.5), (5.0, 3.0)]
            .into_iter()
            .enumerate()
        {
            for t in 0..6 {
                let x = w * (0.3 + 0.08 * t as f32);
                let y = h * (0.6 - 0.05 * t as f32);
                out.push(rectangle_scan(w, h, x, y, 0.3 * (k * 6 + t) as f32));
            }
        }
        out
    }

    #[test]
    fn rectangles_learn_corner_parts_on_layer_2() {
        let scans = rectangle_scans();
        let refs: Vec<&Scan> = scans.iter().collect();
        let lib = PartLibrary::learn(&refs, &LibraryParams::up_to(3, 50)).unwrap();
        lib.validate().unwrap();
        assert!((4..=12).contains(&lib.layer_size(2)));
        let l2 = &lib.layers[0].parts;
        // Straight continuations (the neighbour along the edge, parallel) and corners (the
        // neighbour off the edge, turned by about 90 degrees) are both among them.
        let straight = l2
            .iter()
            .filter(|c| angle_error(c.dtheta, 0.0, std::f32::consts::PI) < 0.1 && c.dy.abs() < 0.06)
            .count();
        let corner = l2
            .iter()
            .filter(|c| {
                angle_error(c.dtheta, std::f32::consts::FRAC_PI_2, std::f32::consts::PI) < 0.2
                    && c.dy > 0.05
            })
            .count();
        assert!(straight >= 1, "{l2:#?}");
        assert!(corner >= 1, "{l2:#?}");
        // Inference is deterministic and finds parts of layers 2 and 3.
        let p3 = lib.infer(&scans[0], 3).unwrap();
        assert!(!p3.is_empty());
        assert_eq!(p3, lib.infer(&scans[0], 3).unwrap());
        assert!(lib.infer(&scans[0], 4).is_err());
    }

    #[test]
    fn the_library_does_not_depend_on_the_robots_heading() {
        let scans = rectangle_scans();
        let turned: Vec<Scan> = scans
            .iter()
            .map(|s| s.with_start_angle(1.234).unwrap())
            .collect();
        let a = PartLibrary::learn(
            &scans.iter().collect::<Vec<_>>(),
            &LibraryParams::up_to(2, 12),
        )
        .unwrap();
        let b = PartLibrary::learn(
            &turned.iter().collect::<Vec<_>>(),
            &LibraryParams::up_to(2, 12),
        )
        .unwrap();
        // The same compositions, up to the raster (a wall at 10 degrees is drawn with other
        // pixel steps than one at 0): each frequent part of one library (50 pairs or more) has
        // a counterpart in the other within 8 cm and 0.2 rad.
        let tol = 0.08;
        let found = |p: &Composition, lib: &PartLibrary| {
            lib.layers[0].parts.iter().any(|q| {
                (p.dx - q.dx).abs() < tol
                    && (p.dy - q.dy).abs() < tol
                    && angle_error(p.dtheta, q.dtheta, std::f32::consts::PI) < 0.2
            })
        };
        for (x, y) in [(&a, &b), (&b, &a)] {
            // The dominant parts (straight continuations at the two spacings) match...
            let frequent: Vec<&Composition> = x.layers[0]
                .parts
                .iter()
                .filter(|p| p.count >= 500)
                .collect();
            assert!(frequent.len() >= 2);
            for p in frequent {
                assert!(found(p, y), "{p:#?} not in {:#?}", y.layers[0].parts);
            }
            // ... and both have corners on either side (where a corner's parts fall along its
            // two walls is where the raster differs most, with 24 scans of 4 corners each).
            for side in [1.0f32, -1.0] {
                assert!(x.layers[0].parts.iter().any(|c| {
                    angle_error(c.dtheta, std::f32::consts::FRAC_PI_2, std::f32::consts::PI) < 0.2
                        && c.dy * side > 0.1
                }));
            }
        }
    }
}
