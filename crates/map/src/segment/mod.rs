//! Room segmentation of an occupancy grid: the classical methods of Bormann, Jordan, Li,
//! Hampp and Hägele, "Room Segmentation: Survey, Implementation, and Analysis" (ICRA 2016),
//! as its ipa_room_segmentation code runs them, with its authors' default parameters.
//!
//! - [`morphological`]: erode the free space step by step; a patch that breaks off with a
//!   room's area is a room seed.
//! - [`distance`]: threshold the distance transform at every level; the level with the most
//!   room-sized patches gives the seeds.
//! - [`voronoi`]: cut the free space at the critical points of its Voronoi graph (Thrun) and
//!   merge the regions by ipa's rules: the best of the three on the benchmark.
//!
//! Every method then grows its seeds over the free space ([`crate::morphology::wavefront`]);
//! placekit's own steps follow ([`SegmentParams`]: furniture, unreached patches, islands).

pub mod distance;
pub mod merge;
pub mod morphological;
pub mod voronoi;

use placekit_core::{Error, Result};

use crate::grid::OccupancyGrid;
pub use crate::room_map::RoomMap;

/// A segmentation method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Erosion until patches of a room's area break off.
    Morphological,
    /// Distance-transform thresholds, the one with the most room-sized patches.
    Distance,
    /// The Voronoi graph cut at its critical points (Thrun), the regions merged.
    Voronoi,
}

impl Method {
    /// Every method, in the paper's order.
    pub const ALL: [Method; 3] = [Method::Morphological, Method::Distance, Method::Voronoi];

    /// The method's name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Method::Morphological => "morphological",
            Method::Distance => "distance",
            Method::Voronoi => "voronoi",
        }
    }

    /// The method of a name.
    pub fn parse(name: &str) -> Result<Method> {
        Method::ALL
            .into_iter()
            .find(|m| m.name() == name)
            .ok_or_else(|| {
                Error::param(
                    "method",
                    format!("`{name}`: one of morphological, distance, voronoi"),
                )
            })
    }

    /// The island merge's share of a border that works best with it on the ipa benchmark
    /// (docs/experiments.md, section 7): 0.2 for Voronoi (better on both measures than 0.3),
    /// 0.3 for the others (0.2 costs them 1-2.5 points of precision).
    pub fn default_island_share(self) -> f64 {
        match self {
            Method::Voronoi => 0.2,
            Method::Morphological | Method::Distance => 0.3,
        }
    }

    /// The room-area limits (m²) its authors' defaults give it
    /// (`room_segmentation_action_server_params.yaml`).
    pub fn default_areas(self) -> (f64, f64) {
        match self {
            Method::Morphological => (0.8, 47.0),
            Method::Distance => (0.35, 163.0),
            Method::Voronoi => (0.1, 1_000_000.0),
        }
    }
}

/// How a map is segmented.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmentParams {
    /// The method.
    pub method: Method,
    /// The smallest area (m²) a seed patch may have.
    pub min_area: f64,
    /// The largest area (m²) a seed patch may have.
    pub max_area: f64,
    /// Enclosed obstacles (furniture, pillars) join the room around them
    /// ([`crate::morphology::fill_enclosed`]); ipa's methods leave them out.
    pub fill_enclosed: bool,
    /// Free patches no seed reached (a closet behind a closed door, too small to seed) are
    /// rooms of their own; ipa's methods leave them unlabelled.
    pub fill_unreached: bool,
    /// A room whose border is more than this share contact with one other room is merged
    /// into it ([`merge::merge_islands`]); `None` keeps every seed's room.
    pub merge_islands: Option<f64>,
}

impl SegmentParams {
    /// `method` with its authors' default limits.
    pub fn of(method: Method) -> SegmentParams {
        let (min_area, max_area) = method.default_areas();
        SegmentParams {
            method,
            min_area,
            max_area,
            fill_enclosed: true,
            fill_unreached: true,
            merge_islands: Some(method.default_island_share()),
        }
    }

    /// Refuses limits that select nothing.
    pub fn check(&self) -> Result<()> {
        if !(self.min_area.is_finite() && self.min_area >= 0.0) {
            return Err(Error::param(
                "min-area",
                format!("{}: square metres, >= 0", self.min_area),
            ));
        }
        if self.max_area.is_nan() || self.max_area <= self.min_area {
            return Err(Error::param(
                "max-area",
                format!(
                    "{}: square metres, > --min-area {}",
                    self.max_area, self.min_area
                ),
            ));
        }
        Ok(())
    }
}

/// Refuses a map no room can be cut from: no free cell, no obstacle at all (nothing bounds a
/// room: not a map of a building, or its thresholds read it wrongly), or less free area than
/// the smallest room.
fn check_map(grid: &OccupancyGrid, params: &SegmentParams) -> Result<()> {
    let free = grid
        .cells()
        .iter()
        .filter(|&&c| c == crate::grid::Occupancy::Free)
        .count();
    let size = format!("a map of {} x {} cells", grid.width(), grid.height());
    if free == 0 {
        return Err(Error::InvalidData(format!(
            "{size} with no free cell: nothing to cut into rooms (are its free and occupied \
             thresholds right?)"
        )));
    }
    if free == grid.cells().len() {
        return Err(Error::InvalidData(format!(
            "{size}, every cell free: no wall bounds a room (are its thresholds right?)"
        )));
    }
    let area = free as f64 * grid.cell_area();
    if area <= params.min_area {
        return Err(Error::InvalidData(format!(
            "{size} with {area:.3} m² of free space, not more than the smallest room \
             (--min-area {} m²)",
            params.min_area
        )));
    }
    Ok(())
}

/// The smallest unreached free patch made a room, m² (half a metre square: a closet; the gaps
/// inside furniture are smaller).
pub const UNREACHED_MIN_AREA: f64 = 0.25;

/// Cuts `grid` into rooms.
pub fn segment(grid: &OccupancyGrid, params: &SegmentParams) -> Result<RoomMap> {
    params.check()?;
    check_map(grid, params)?;
    let free = grid.free_mask();
    let area = (params.min_area, params.max_area);
    let labels = match params.method {
        Method::Morphological => morphological::seeds(&free, grid.width(), grid.cell_area(), area),
        Method::Distance => distance::seeds(&free, grid.width(), grid.cell_area(), area),
        Method::Voronoi => voronoi::seeds(
            &free,
            grid.width(),
            grid.cell_area(),
            area,
            &voronoi::VoronoiParams::default(),
        ),
    };
    let mut labels = labels;
    crate::morphology::wavefront(&mut labels, &free, grid.width());
    if params.method == Method::Voronoi {
        voronoi::merge_rooms(
            &mut labels,
            grid.width(),
            grid.cell_area(),
            &voronoi::VoronoiParams::default(),
        );
    }
    if params.fill_unreached {
        label_unreached(
            &mut labels,
            &free,
            grid.width(),
            UNREACHED_MIN_AREA / grid.cell_area(),
        );
    }
    if let Some(m) = params.merge_islands {
        merge::merge_islands(&mut labels, grid.width(), m);
    }
    if params.fill_enclosed {
        crate::morphology::fill_enclosed(&mut labels, &free, grid.width());
    }
    RoomMap::new(grid.width(), grid.height(), labels)
}

/// Numbers every free patch without a label and of at least `min_cells` cells as a room of
/// its own, after the others (smaller ones, gaps inside furniture, stay 0).
fn label_unreached(labels: &mut [u32], free: &[bool], width: usize, min_cells: f64) {
    let open: Vec<bool> = labels
        .iter()
        .zip(free)
        .map(|(&l, &f)| f && l == 0)
        .collect();
    let (patches, sizes) = crate::morphology::components(&open, width);
    let mut id = vec![0u32; sizes.len()];
    let mut next = labels.iter().copied().max().unwrap_or(0);
    for (p, &s) in sizes.iter().enumerate().skip(1) {
        if s as f64 >= min_cells {
            next += 1;
            id[p] = next;
        }
    }
    for (l, &p) in labels.iter_mut().zip(&patches) {
        if p != 0 {
            *l = id[p as usize];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Occupancy;

    /// A 0.05 m map of `rows` ('#' wall, '.' free), each character `scale` x `scale` cells.
    fn map(rows: &[&str], scale: usize) -> OccupancyGrid {
        let (w, h) = (rows[0].len() * scale, rows.len() * scale);
        let cells = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .map(|(x, y)| match rows[y / scale].as_bytes()[x / scale] {
                b'#' => Occupancy::Occupied,
                _ => Occupancy::Free,
            })
            .collect();
        OccupancyGrid::new(w, h, 0.05, [0.0; 3], cells).unwrap()
    }

    /// Two 9 x 6 m rooms joined by a 0.75 m door, a table (a block) in the left one, or not.
    fn two_rooms(table: bool) -> OccupancyGrid {
        let table_row = if table {
            "#....##......#...........#"
        } else {
            "#............#...........#"
        };
        let mut rows = vec!["##########################"; 1];
        let body = [
            "#............#...........#",
            "#............#...........#",
            "#............#...........#",
            table_row,
            if table {
                "#....##..................#"
            } else {
                "#........................#"
            },
            "#............#...........#",
            "#............#...........#",
            "#............#...........#",
        ];
        rows.extend(body);
        rows.push("##########################");
        // 15 cells per character: 0.75 m; the rooms are 12 x 8 characters (9 x 6 m).
        map(&rows, 15)
    }

    #[test]
    fn both_methods_find_the_two_rooms_either_side_of_the_door() {
        for method in Method::ALL {
            let rooms = segment(&two_rooms(false), &SegmentParams::of(method)).unwrap();
            assert_eq!(rooms.rooms(), 2, "{method:?}");
            let left = rooms.room_at(3 * 15, 5 * 15).unwrap();
            let right = rooms.room_at(20 * 15, 5 * 15).unwrap();
            assert_ne!(left, right, "{method:?}");
        }
    }

    #[test]
    fn furniture_joins_the_room_around_it() {
        let g = two_rooms(true);
        {
            let method = Method::Morphological;
            let rooms = segment(&g, &SegmentParams::of(method)).unwrap();
            assert_eq!(rooms.rooms(), 2, "{method:?}");
            let left = rooms.room_at(3 * 15, 5 * 15).unwrap();
            let right = rooms.room_at(20 * 15, 5 * 15).unwrap();
            assert_ne!(left, right, "{method:?}");
            // The table joins the room around it; walls have no room.
            assert_eq!(
                rooms.room_at(5 * 15 + 7, 4 * 15 + 7),
                Some(left),
                "{method:?}"
            );
            assert_eq!(rooms.room_at(13 * 15 + 7, 2 * 15), None, "{method:?}");
            let faithful = SegmentParams {
                fill_enclosed: false,
                ..SegmentParams::of(method)
            };
            let rooms = segment(&g, &faithful).unwrap();
            assert_eq!(rooms.room_at(5 * 15 + 7, 4 * 15 + 7), None, "{method:?}");
        }
    }

    #[test]
    fn maps_no_room_can_be_cut_from_are_named_errors() {
        let p = SegmentParams::of(Method::Morphological);
        let e = segment(&map(&["....", "...."], 20), &p)
            .unwrap_err()
            .to_string();
        assert!(e.contains("every cell free"), "{e}");
        let e = segment(&map(&["####"], 20), &p).unwrap_err().to_string();
        assert!(e.contains("no free cell"), "{e}");
        let e = segment(&map(&["#.#"], 1), &p).unwrap_err().to_string();
        assert!(e.contains("not more than the smallest room"), "{e}");
    }

    #[test]
    fn limits_that_select_nothing_are_refused() {
        let mut p = SegmentParams::of(Method::Morphological);
        p.max_area = 0.5;
        assert!(p.check().unwrap_err().to_string().contains("max-area"));
        p.min_area = f64::NAN;
        assert!(p.check().unwrap_err().to_string().contains("min-area"));
        assert!(Method::parse("watershed").is_err());
    }
}
