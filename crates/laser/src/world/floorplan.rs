//! Worlds from R2V vector floor plans (Liu, Wu, Kohli & Furukawa, ICCV 2017: the LIFULL
//! annotations in `../shared/data/laser/floorplans-r2v/plans/**.txt`).
//!
//! Each row is `x_min y_min x_max y_max category d1 d2` in pixels. `wall` and `door` rows are
//! segments from `(x_min, y_min)` to `(x_max, y_max)`; a room row (bedroom, bathroom, kitchen,
//! living_room, corridor, restroom, washing_room, closet, balcony, entrance, stairs) is a small
//! box somewhere inside its room; icon rows (bathtub, toilet, washing_basin, cooking_counter,
//! ...) are boxes. Plans have no metric scale: by default one pixel is
//! `door_width / median door length` metres with a door width of 0.85 m (the and the
//! R2V README's "roughly 0.8-0.9 m").
//!
//! Building the world:
//! 1. walls are drawn as bands `wall_thickness` wide (default 0.10 m) on a raster of
//!    `resolution` metres (default 0.05 m) with a 1 m margin around the plan;
//! 2. doors are carved through them as door cells (a band two cells wider than the walls);
//! 3. with [`FloorplanParams::icons`], the furniture icons (bathtub, toilet, washing basin,
//!    cooking counter) become furniture cells;
//! 4. each room box seeds a flood fill (4-neighbours) over the cells that are not walls or
//!    doors: its region. A fill that reaches the raster's border leaked out of the plan
//!    through a gap in the walls (a door missing from a wall, an unclosed room): that room is
//!    **dropped** and listed in [`World::dropped`] (the documented repair: a room whose
//!    boundary is open is not used, rather than labelling the outside as a room). A box whose
//!    space an earlier box already filled adds its label to that region's `labels` (e.g. an
//!    open kitchen and entrance).
//! 5. random furniture ([`FurnitureParams`]): axis-aligned rectangles pushed against a wall of
//!    their room, away from its doors (the DR paper: living-room "walls" are mostly sofas).
//!
//! Plans whose geometry cannot be a floor plan (no walls, no doors and no scale given, a side
//! over [`super::MAX_SIDE`] cells) are refused with a named error.

use std::path::Path;

use placekit_core::{Error, Result, SplitMix64};
use serde::{Deserialize, Serialize};

use super::{components, Cell, Region, World};

/// Room categories of R2V plans.
pub const ROOM_CATEGORIES: &[&str] = &[
    "bedroom",
    "bathroom",
    "kitchen",
    "living_room",
    "corridor",
    "restroom",
    "washing_room",
    "closet",
    "balcony",
    "entrance",
    "stairs",
];

/// Icon categories drawn as furniture with [`FloorplanParams::icons`].
pub const FURNITURE_ICONS: &[&str] = &["bathtub", "toilet", "washing_basin", "cooking_counter"];

/// Random furniture placed in every room.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FurnitureParams {
    /// Pieces per room (fewer when they do not fit). By default, 0.
    pub per_room: usize,
    /// Side lengths in metres, drawn uniformly in this range. By default, 0.4 to 2.0 m.
    pub size: (f64, f64),
    /// Keep pieces this far (metres) from doors. By default, 0.9 m.
    pub door_clearance: f64,
    /// Seed of the placements.
    pub seed: u64,
}

impl Default for FurnitureParams {
    fn default() -> Self {
        FurnitureParams {
            per_room: 0,
            size: (0.4, 2.0),
            door_clearance: 0.9,
            seed: 0,
        }
    }
}

/// How a floor plan becomes a world.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FloorplanParams {
    /// Metres per pixel; `None`: `door_width` over the median door length.
    pub scale: Option<f64>,
    /// The width of a door (metres), for the automatic scale. By default, 0.85 m.
    pub door_width: f64,
    /// Raster resolution (metres per cell). By default, 0.05 m.
    pub resolution: f64,
    /// Wall thickness (metres). By default, 0.10 m.
    pub wall_thickness: f64,
    /// Draw the plan's furniture icons as obstacles. By default, on.
    pub icons: bool,
    /// Random furniture.
    pub furniture: FurnitureParams,
}

impl Default for FloorplanParams {
    fn default() -> Self {
        FloorplanParams {
            scale: None,
            door_width: 0.85,
            resolution: 0.05,
            wall_thickness: 0.10,
            icons: true,
            furniture: FurnitureParams::default(),
        }
    }
}

/// One row of a plan file.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanRow {
    /// First corner or end point (pixels).
    pub a: (f64, f64),
    /// Second corner or end point (pixels).
    pub b: (f64, f64),
    /// The row's category.
    pub category: String,
}

/// Reads a plan file's rows.
pub fn read_plan(path: &Path) -> Result<Vec<PlanRow>> {
    let text = placekit_core::bounded_read::read_text(path, placekit_core::bounded_read::DOCUMENT)?;
    parse_plan(&text, path)
}

/// Parses plan rows; `path` names the file in errors.
pub fn parse_plan(text: &str, path: &Path) -> Result<Vec<PlanRow>> {
    let mut rows = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let f: Vec<&str> = line.split_whitespace().collect();
        if f.is_empty() {
            continue;
        }
        if f.len() < 5 {
            return Err(Error::dataset(
                path,
                Some(i + 1),
                format!(
                    "expected `x_min y_min x_max y_max category ...`, found {} fields",
                    f.len()
                ),
            ));
        }
        let mut v = [0.0f64; 4];
        for (k, slot) in v.iter_mut().enumerate() {
            *slot = f[k]
                .parse()
                .ok()
                .filter(|x: &f64| x.is_finite())
                .ok_or_else(|| {
                    Error::dataset(
                        path,
                        Some(i + 1),
                        format!("coordinate `{}` is not a number", f[k]),
                    )
                })?;
        }
        rows.push(PlanRow {
            a: (v[0], v[1]),
            b: (v[2], v[3]),
            category: f[4].to_string(),
        });
    }
    Ok(rows)
}

fn length(r: &PlanRow) -> f64 {
    ((r.a.0 - r.b.0).powi(2) + (r.a.1 - r.b.1).powi(2)).sqrt()
}

/// Builds the world of a plan file.
pub fn load(path: &Path, params: &FloorplanParams) -> Result<World> {
    let rows = read_plan(path)?;
    build(&rows, &path.display().to_string(), params).map_err(|e| match e {
        Error::InvalidData(m) => Error::dataset(path, None, m),
        other => other,
    })
}

/// Builds a world from plan rows; `name` names it.
pub fn build(rows: &[PlanRow], name: &str, params: &FloorplanParams) -> Result<World> {
    let walls: Vec<&PlanRow> = rows.iter().filter(|r| r.category == "wall").collect();
    let doors: Vec<&PlanRow> = rows.iter().filter(|r| r.category == "door").collect();
    if walls.is_empty() {
        return Err(Error::InvalidData("the plan has no walls".into()));
    }
    let scale = match params.scale {
        Some(s) if s.is_finite() && s > 0.0 => s,
        Some(s) => {
            return Err(Error::param(
                "scale",
                format!("{s}: a positive number of metres per pixel"),
            ))
        }
        None => {
            let mut l: Vec<f64> = doors
                .iter()
                .map(|d| length(d))
                .filter(|&l| l > 0.0)
                .collect();
            if l.is_empty() {
                return Err(Error::InvalidData(
                    "the plan has no doors to take its scale from: give the scale (metres per pixel)".into(),
                ));
            }
            l.sort_by(f64::total_cmp);
            params.door_width / l[l.len() / 2]
        }
    };
    let res = params.resolution;
    let margin = 1.0;
    let (mut min_x, mut min_y, mut max_x, mut max_y) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    for r in rows {
        for p in [r.a, r.b] {
            min_x = min_x.min(p.0);
            min_y = min_y.min(p.1);
            max_x = max_x.max(p.0);
            max_y = max_y.max(p.1);
        }
    }
    let w_m = (max_x - min_x) * scale + 2.0 * margin;
    let h_m = (max_y - min_y) * scale + 2.0 * margin;
    let (width, height) = ((w_m / res).ceil() as usize, (h_m / res).ceil() as usize);
    super::check_size(name, width, height).map_err(|e| {
        let why = match e {
            Error::InvalidData(m) => m,
            other => other.to_string(),
        };
        Error::InvalidData(format!(
            "the plan is {w_m:.0} m x {h_m:.0} m at {res} m per cell (wrong scale?): {why}"
        ))
    })?;
    let mut world = World::new(name, width, height, res)?;
    // Plan pixels (y down) to metres (y up).
    let to_m = |p: (f64, f64)| {
        (
            (p.0 - min_x) * scale + margin,
            (max_y - p.1) * scale + margin,
        )
    };
    for wall in &walls {
        band(
            &mut world,
            to_m(wall.a),
            to_m(wall.b),
            params.wall_thickness,
            Cell::Wall,
        );
    }
    for door in &doors {
        band(
            &mut world,
            to_m(door.a),
            to_m(door.b),
            params.wall_thickness + 2.0 * res,
            Cell::Door,
        );
    }
    if params.icons {
        for icon in rows
            .iter()
            .filter(|r| FURNITURE_ICONS.contains(&r.category.as_str()))
        {
            rectangle(&mut world, to_m(icon.a), to_m(icon.b), Cell::Furniture);
        }
    }
    // Regions: flood fills from the room boxes over cells that are not walls or doors.
    let (w, h) = (world.width, world.height);
    let passable: Vec<bool> = world
        .cells
        .iter()
        .map(|c| !matches!(c, Cell::Wall | Cell::Door))
        .collect();
    let (component, count) = components(w, h, |c| passable[c], |_, _| true);
    let mut touches_border = vec![false; count + 1];
    for i in 0..w {
        touches_border[component[i] as usize] = true;
        touches_border[component[(h - 1) * w + i] as usize] = true;
    }
    for j in 0..h {
        touches_border[component[j * w] as usize] = true;
        touches_border[component[j * w + w - 1] as usize] = true;
    }
    let mut region_of_component = vec![0u32; count + 1];
    let mut regions: Vec<Region> = Vec::new();
    for room in rows
        .iter()
        .filter(|r| ROOM_CATEGORIES.contains(&r.category.as_str()))
    {
        let (a, b) = (to_m(room.a), to_m(room.b));
        let Some(comp) = seed_component(&world, &component, a, b) else {
            world
                .dropped
                .push((room.category.clone(), "its box has no free cell".into()));
            continue;
        };
        if touches_border[comp] {
            world.dropped.push((
                room.category.clone(),
                "its boundary is open (the fill reached the outside)".into(),
            ));
            continue;
        }
        match region_of_component[comp] {
            0 => {
                let n = regions
                    .iter()
                    .filter(|r| r.category == room.category)
                    .count();
                regions.push(Region {
                    category: room.category.clone(),
                    labels: vec![room.category.clone()],
                    name: format!("{}#{}", room.category, n + 1),
                    cells: 0,
                });
                region_of_component[comp] = regions.len() as u32;
            }
            k => regions[k as usize - 1].labels.push(room.category.clone()),
        }
    }
    let raster: Vec<u32> = component
        .iter()
        .map(|&c| region_of_component[c as usize])
        .collect();
    for &k in &raster {
        if k > 0 {
            regions[k as usize - 1].cells += 1;
        }
    }
    world.set_regions(raster, regions);
    if params.furniture.per_room > 0 {
        place_furniture(&mut world, &params.furniture)?;
    }
    world.update_clearance();
    Ok(world)
}

/// The component of the first passable cell inside the box `a`-`b` (its centre first).
fn seed_component(world: &World, component: &[u32], a: (f64, f64), b: (f64, f64)) -> Option<usize> {
    let centre = ((a.0 + b.0) / 2.0, (a.1 + b.1) / 2.0);
    let at = |p: (f64, f64)| {
        world
            .cell_at(p.0, p.1)
            .map(|(i, j)| component[j * world.width + i] as usize)
            .filter(|&c| c > 0)
    };
    if let Some(c) = at(centre) {
        return Some(c);
    }
    let (x0, x1) = (a.0.min(b.0), a.0.max(b.0));
    let (y0, y1) = (a.1.min(b.1), a.1.max(b.1));
    let r = world.resolution;
    let mut y = y0;
    while y <= y1 {
        let mut x = x0;
        while x <= x1 {
            if let Some(c) = at((x, y)) {
                return Some(c);
            }
            x += r;
        }
        y += r;
    }
    None
}

/// Marks the cells whose centre is within `thickness / 2` of the segment `a`-`b`.
fn band(world: &mut World, a: (f64, f64), b: (f64, f64), thickness: f64, cell: Cell) {
    let half = thickness / 2.0;
    let r = world.resolution;
    let (w, h) = (world.width, world.height);
    let lo_i = (((a.0.min(b.0) - half) / r).floor().max(0.0)) as usize;
    let hi_i = (((a.0.max(b.0) + half) / r).ceil() as usize).min(w - 1);
    let lo_j = (((a.1.min(b.1) - half) / r).floor().max(0.0)) as usize;
    let hi_j = (((a.1.max(b.1) + half) / r).ceil() as usize).min(h - 1);
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let cells = world.cells_mut();
    for j in lo_j..=hi_j {
        for i in lo_i..=hi_i {
            let (px, py) = ((i as f64 + 0.5) * r, (j as f64 + 0.5) * r);
            let t = if len2 > 0.0 {
                (((px - a.0) * dx + (py - a.1) * dy) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let (qx, qy) = (a.0 + t * dx, a.1 + t * dy);
            if (px - qx).powi(2) + (py - qy).powi(2) <= half * half {
                cells[j * w + i] = cell;
            }
        }
    }
}

/// Marks the free cells whose centre lies in the box `a`-`b`.
fn rectangle(world: &mut World, a: (f64, f64), b: (f64, f64), cell: Cell) {
    let r = world.resolution;
    let w = world.width;
    let lo_i = ((a.0.min(b.0) / r).round().max(0.0)) as usize;
    let hi_i = ((a.0.max(b.0) / r).round() as usize).min(world.width);
    let lo_j = ((a.1.min(b.1) / r).round().max(0.0)) as usize;
    let hi_j = ((a.1.max(b.1) / r).round() as usize).min(world.height);
    let cells = world.cells_mut();
    for j in lo_j..hi_j {
        for i in lo_i..hi_i {
            if cells[j * w + i] == Cell::Free {
                cells[j * w + i] = cell;
            }
        }
    }
}

/// The half-width (metres) of the passage furniture must leave: a robot of 0.25 m radius can
/// still reach every part of its room and every door.
const PASSAGE_RADIUS: f64 = 0.25;

/// Whether the cells of region `k` (and the doors around it) where a disc of
/// `sqrt(keep_cells2)` cells fits form one connected piece that reaches every door cell next
/// to the region. Doors count as open.
fn passable(world: &World, k: usize, keep_cells2: f64) -> bool {
    let (w, h) = (world.width, world.height);
    let blocked: Vec<bool> = world
        .cells
        .iter()
        .map(|&c| matches!(c, Cell::Wall | Cell::Furniture))
        .collect();
    let d2 = super::distance_transform(&blocked, w, h);
    let region = world.region_raster();
    let want = k as u32 + 1;
    let is_door = |c: usize| world.cells[c] == Cell::Door;
    let near_region = |c: usize| {
        let (i, j) = (c % w, c / w);
        [(1i64, 0i64), (-1, 0), (0, 1), (0, -1)]
            .iter()
            .any(|&(di, dj)| {
                let (ni, nj) = (i as i64 + di, j as i64 + dj);
                ni >= 0
                    && nj >= 0
                    && (ni as usize) < w
                    && (nj as usize) < h
                    && region[nj as usize * w + ni as usize] == want
            })
    };
    let member =
        |c: usize| (region[c] == want || (is_door(c) && near_region(c))) && d2[c] >= keep_cells2;
    let (comp, count) = super::components(w, h, member, |_, _| true);
    if count != 1 {
        return count == 0 && (0..w * h).all(|c| region[c] != want);
    }
    // Every door next to the room is reached by the piece (or too narrow for anyone anyway).
    (0..w * h).all(|c| !(is_door(c) && near_region(c) && d2[c] >= keep_cells2) || comp[c] == 1)
}

/// Random rectangles pushed against a wall of their room, away from doors, never cutting the
/// room for the robot ([`PASSAGE_RADIUS`]).
fn place_furniture(world: &mut World, p: &FurnitureParams) -> Result<()> {
    if !(p.size.0 > 0.0 && p.size.1 >= p.size.0 && p.size.1.is_finite()) {
        return Err(Error::param("furniture-size", "0 < min <= max metres"));
    }
    let (w, h, r) = (world.width, world.height, world.resolution);
    // Distance to the nearest door cell, to keep doors passable.
    let doors: Vec<bool> = world.cells.iter().map(|&c| c == Cell::Door).collect();
    let door_d2 = super::distance_transform(&doors, w, h);
    let min_door_cells2 = (p.door_clearance / r).powi(2);
    let keep_cells = (PASSAGE_RADIUS / r).powi(2);
    let regions = world.regions.len();
    for k in 0..regions {
        let mut g = SplitMix64::derive(p.seed, k as u64);
        let cells: Vec<usize> = (0..w * h)
            .filter(|&c| world.region_raster()[c] == k as u32 + 1 && world.cells[c] == Cell::Free)
            .collect();
        if cells.is_empty() {
            continue;
        }
        let mut placed = 0;
        for _attempt in 0..p.per_room * 20 {
            if placed == p.per_room {
                break;
            }
            let c = cells[g.below(cells.len())];
            let sw = ((g.uniform(p.size.0, p.size.1) / r).round() as usize).max(1);
            let sh = ((g.uniform(p.size.0, p.size.1.min(1.0).max(p.size.0)) / r).round() as usize)
                .max(1);
            let (sw, sh) = if g.below(2) == 0 { (sw, sh) } else { (sh, sw) };
            let (mut i0, mut j0) = (
                (c % w).saturating_sub(sw / 2),
                (c / w).saturating_sub(sh / 2),
            );
            let fits = |world: &World, i0: usize, j0: usize| -> bool {
                if i0 + sw >= w || j0 + sh >= h {
                    return false;
                }
                (j0..j0 + sh).all(|j| {
                    (i0..i0 + sw).all(|i| {
                        let at = j * w + i;
                        world.region_raster()[at] == k as u32 + 1
                            && world.cells[at] == Cell::Free
                            && door_d2[at] >= min_door_cells2
                    })
                })
            };
            if !fits(world, i0, j0) {
                continue;
            }
            // Slide towards a wall along a random axis and direction until blocked.
            let (di, dj): (i64, i64) = match g.below(4) {
                0 => (1, 0),
                1 => (-1, 0),
                2 => (0, 1),
                _ => (0, -1),
            };
            loop {
                let (ni, nj) = (i0 as i64 + di, j0 as i64 + dj);
                if ni < 0 || nj < 0 || !fits(world, ni as usize, nj as usize) {
                    break;
                }
                (i0, j0) = (ni as usize, nj as usize);
            }
            let cells_mut = world.cells_mut();
            for j in j0..j0 + sh {
                for i in i0..i0 + sw {
                    cells_mut[j * w + i] = Cell::Furniture;
                }
            }
            if passable(world, k, keep_cells) {
                placed += 1;
            } else {
                // The piece would cut the room (or shut a door) for the robot: take it back.
                let cells_mut = world.cells_mut();
                for j in j0..j0 + sh {
                    for i in i0..i0 + sw {
                        cells_mut[j * w + i] = Cell::Free;
                    }
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two rooms side by side, 4 m x 3 m each, with a door between them (plan units: 100
    /// pixels per metre, the door 85 pixels wide), and a third room left open.
    pub(crate) const PLAN: &str = "\
0 0 800 0 wall 1 1
0 300 800 300 wall 1 1
0 0 0 300 wall 1 1
800 0 800 300 wall 1 1
400 0 400 300 wall 1 1
400 100 400 185 door 1 1
150 150 200 200 bedroom 1 1
600 150 650 200 bathroom 1 1
620 100 640 120 bathroom 1 1
900 0 900 300 wall 1 1
950 150 960 160 kitchen 1 1
";

    fn world() -> World {
        build(
            &parse_plan(PLAN, Path::new("p.txt")).unwrap(),
            "p",
            &FloorplanParams::default(),
        )
        .unwrap()
    }

    #[test]
    fn rooms_are_flood_filled_and_open_rooms_dropped() {
        let w = world();
        let names: Vec<&str> = w.regions().iter().map(|r| r.name.as_str()).collect();
        assert_eq!(names, ["bedroom#1", "bathroom#1"]);
        assert_eq!(w.regions()[1].labels, ["bathroom", "bathroom"]);
        assert_eq!(w.dropped.len(), 1, "{:?}", w.dropped);
        assert_eq!(w.dropped[0].0, "kitchen");
        // Scale 0.01 m per pixel: the bedroom is 4 m x 3 m minus walls.
        let area = w.regions()[0].cells as f64 * w.resolution().powi(2);
        assert!((area - 4.0 * 3.0).abs() < 0.8, "{area}");
        // 1 m margin: the bedroom centre (1.75 m, 1.25 m in plan metres) -> (2.75, 2.75 - ...).
        assert_eq!(w.category_at(1.0 + 1.75, 1.0 + 3.0 - 1.75), Some("bedroom"));
        assert_eq!(w.category_at(1.0 + 6.0, 1.0 + 1.5), Some("bathroom"));
    }

    #[test]
    fn doors_block_rays_when_closed_and_let_them_through_when_open() {
        let mut w = world();
        // From the bedroom, looking east through the door (plan y 100..185 -> world y
        // 1 + 3 - 1.85 .. 1 + 3 - 1.0 = 2.15 .. 3.0).
        let (x, y) = (1.0 + 2.0, 2.6);
        let closed = w.cast(x, y, 0.0, 20.0).unwrap();
        assert!((closed - 1.93).abs() < 0.1, "{closed}");
        w.set_doors_open(true);
        let open = w.cast(x, y, 0.0, 20.0).unwrap();
        assert!((open - 5.95).abs() < 0.1, "{open}");
    }

    #[test]
    fn furniture_is_seeded_and_keeps_rooms_standing() {
        let mut p = FloorplanParams::default();
        p.furniture.per_room = 3;
        p.furniture.seed = 4;
        let rows = parse_plan(PLAN, Path::new("p.txt")).unwrap();
        let a = build(&rows, "p", &p).unwrap();
        let b = build(&rows, "p", &p).unwrap();
        assert_eq!(a.cells, b.cells);
        assert!(a.cells.contains(&Cell::Furniture));
        assert!(!a.standing_cells(0, 0.2).is_empty());
    }

    #[test]
    fn degenerate_plans_are_refused() {
        let p = FloorplanParams::default();
        let no_doors = parse_plan("0 0 100 0 wall 1 1\n", Path::new("x")).unwrap();
        assert!(build(&no_doors, "x", &p)
            .unwrap_err()
            .to_string()
            .contains("scale"));
        assert!(build(&[], "x", &p).is_err());
        assert!(parse_plan("0 0 a 0 wall", Path::new("x")).is_err());
        // A plan whose scale makes it larger than the cell budget: the budget's own words.
        let wall = parse_plan("0 0 100 0 wall 1 1\n0 0 0 100 wall 1 1\n", Path::new("x")).unwrap();
        let huge = FloorplanParams {
            scale: Some(5.0),
            ..FloorplanParams::default()
        };
        let e = build(&wall, "big", &huge).unwrap_err().to_string();
        assert!(
            e.contains("wrong scale?") && e.contains("over the budget of"),
            "{e}"
        );
    }
}
