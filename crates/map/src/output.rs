//! A segmentation written out: the room-id image (16-bit grey PNG, 0 = no room, with a
//! map_server-style YAML beside it giving its resolution and origin), a picture (each room in
//! its own colour, walls black, unknown grey) and a per-room summary (area, centre). Files
//! are written to a temporary name and renamed.

use std::io::Cursor;
use std::path::Path;

use placekit_core::fsio::write_atomic;
use placekit_core::{Error, Result};

use crate::grid::{Occupancy, OccupancyGrid};
use crate::room_map::RoomMap;

fn png_bytes(path: &Path, img: image::DynamicImage) -> Result<Vec<u8>> {
    let mut bytes = Vec::new();
    img.write_to(&mut Cursor::new(&mut bytes), image::ImageFormat::Png)
        .map_err(|e| Error::Output {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
    Ok(bytes)
}

/// Writes the room ids as a 16-bit grey PNG at `png` and its YAML (`png` with `.yaml`:
/// `image`, `resolution`, `origin`, `rooms`).
pub fn write_labels(grid: &OccupancyGrid, rooms: &RoomMap, png: &Path) -> Result<()> {
    write_labels_noting(grid, rooms, png, "")
}

/// [`write_labels`] with more YAML lines (`extra`, each ending in a newline) after `rooms`.
pub fn write_labels_noting(
    grid: &OccupancyGrid,
    rooms: &RoomMap,
    png: &Path,
    extra: &str,
) -> Result<()> {
    if rooms.rooms() > u16::MAX as usize {
        return Err(Error::Output {
            path: png.to_path_buf(),
            message: format!("{} rooms do not fit a 16-bit label image", rooms.rooms()),
        });
    }
    let pixels: Vec<u16> = rooms.labels().iter().map(|&l| l as u16).collect();
    let img = image::ImageBuffer::<image::Luma<u16>, _>::from_raw(
        rooms.width() as u32,
        rooms.height() as u32,
        pixels,
    )
    .ok_or_else(|| Error::InvalidData("label image of the wrong size".into()))?;
    write_atomic(png, &png_bytes(png, image::DynamicImage::ImageLuma16(img))?)?;
    let yaml = format!(
        "{}rooms: {}\n# pixel value = room id, 0 = no room\n{extra}",
        crate::ros_map::yaml_header(png, grid),
        rooms.rooms()
    );
    write_atomic(&png.with_extension("yaml"), yaml.as_bytes())
}

/// Reads a room-id image back from its YAML (as [`write_labels`] writes them, or any 8- or
/// 16-bit grey image of room ids with a map_server YAML): the map's frame (a grid of unknown
/// cells at the image's resolution and origin) and its rooms.
pub fn read_labels(yaml: &Path) -> Result<(OccupancyGrid, RoomMap)> {
    let (m, png) = crate::ros_map::read_yaml(yaml)?;
    let decode = |e: image::ImageError| Error::Decode {
        path: png.clone(),
        message: e.to_string(),
    };
    let reader = image::ImageReader::open(&png)
        .map_err(|e| Error::io(&png, e))?
        .with_guessed_format()
        .map_err(|e| Error::io(&png, e))?;
    let (w, h) = reader.into_dimensions().map_err(decode)?;
    crate::grid::check_size(&png.display().to_string(), w as usize, h as usize)?;
    let img = image::open(&png).map_err(decode)?.into_luma16();
    let labels: Vec<u32> = img.as_raw().iter().map(|&v| v as u32).collect();
    let (w, h) = (w as usize, h as usize);
    let grid = OccupancyGrid::new(
        w,
        h,
        m.resolution,
        m.origin,
        vec![Occupancy::Unknown; w * h],
    )?;
    Ok((grid, RoomMap::new(w, h, labels)?))
}

/// A room's colour: well apart hues from the golden angle, the same for the same id.
pub fn room_colour(id: u32) -> [u8; 3] {
    let h = (id as f64 * 0.618_033_988_749_895).fract() * 6.0;
    let (s, v) = (0.55, 0.92);
    let i = h.floor() as i32;
    let f = h - i as f64;
    let (p, q, t) = (v * (1.0 - s), v * (1.0 - s * f), v * (1.0 - s * (1.0 - f)));
    let (r, g, b) = match i {
        0 => (v, t, p),
        1 => (q, v, p),
        2 => (p, v, t),
        3 => (p, q, v),
        4 => (t, p, v),
        _ => (v, p, q),
    };
    [(r * 255.0) as u8, (g * 255.0) as u8, (b * 255.0) as u8]
}

/// A category's colour (class index `class`): a fixed palette of well-told-apart colours,
/// then the golden-angle hues.
pub fn category_colour(class: usize) -> [u8; 3] {
    const PALETTE: [[u8; 3]; 8] = [
        [86, 180, 233],  // sky blue
        [230, 159, 0],   // orange
        [0, 158, 115],   // bluish green
        [240, 228, 66],  // yellow
        [204, 121, 167], // reddish purple
        [0, 114, 178],   // blue
        [213, 94, 0],    // vermilion
        [150, 150, 150], // grey
    ];
    PALETTE
        .get(class)
        .copied()
        .unwrap_or_else(|| room_colour(class as u32))
}

/// Draws the rooms in colour over the map (walls black, unknown grey, unlabelled free white),
/// the `marked` cells (the doorways) in red.
pub fn write_picture(
    grid: &OccupancyGrid,
    rooms: &RoomMap,
    marked: &[usize],
    png: &Path,
) -> Result<()> {
    write_coloured(grid, rooms, |l| Some(room_colour(l)), marked, &[], png)
}

/// Draws the rooms over the map in the colour `colour` gives each room id (`None`: as
/// unlabelled free space), the `marked` cells red and the `path` (metres, in order) dark
/// blue: consecutive poses joined, unless they are more than [`PATH_GAP`] apart (a part of a
/// run left out between them).
pub fn write_coloured(
    grid: &OccupancyGrid,
    rooms: &RoomMap,
    colour: impl Fn(u32) -> Option<[u8; 3]>,
    marked: &[usize],
    path: &[(f64, f64)],
    png: &Path,
) -> Result<()> {
    let mut rgb = Vec::with_capacity(grid.cells().len() * 3);
    for (c, &l) in grid.cells().iter().zip(rooms.labels()) {
        let room = (l != 0).then(|| colour(l)).flatten();
        let px = match (room, c) {
            (None, Occupancy::Occupied) => [0, 0, 0],
            (None, Occupancy::Unknown) => [160, 160, 160],
            (None, Occupancy::Free) => [255, 255, 255],
            (Some(rgb), Occupancy::Free) => rgb,
            // Furniture given to its room: the room's colour, darker.
            (Some(rgb), _) => rgb.map(|v| v / 2),
        };
        rgb.extend_from_slice(&px);
    }
    for &i in marked {
        if let Some(px) = rgb.get_mut(3 * i..3 * i + 3) {
            px.copy_from_slice(&[220, 0, 0]);
        }
    }
    let w = grid.width();
    let mut last: Option<((usize, usize), (f64, f64))> = None;
    for &(x, y) in path {
        let Some(cell) = grid.cell_at(x, y) else {
            last = None;
            continue;
        };
        let from = match last {
            Some((c, (lx, ly))) if (x - lx).hypot(y - ly) <= PATH_GAP => c,
            _ => cell,
        };
        placekit_core::raster::line(
            (from.0 as i64, from.1 as i64),
            (cell.0 as i64, cell.1 as i64),
            |cx, cy| {
                let i = cy as usize * w + cx as usize;
                if let Some(px) = rgb.get_mut(3 * i..3 * i + 3) {
                    px.copy_from_slice(&[20, 30, 120]);
                }
            },
        );
        last = Some((cell, (x, y)));
    }
    let img = image::RgbImage::from_raw(grid.width() as u32, grid.height() as u32, rgb)
        .ok_or_else(|| Error::InvalidData("picture of the wrong size".into()))?;
    write_atomic(png, &png_bytes(png, image::DynamicImage::ImageRgb8(img))?)
}

/// The largest step between two poses a path picture joins, metres.
pub const PATH_GAP: f64 = 1.0;

/// Writes every room as a GeoJSON feature (a Polygon, or a MultiPolygon for a room of
/// several pieces; coordinates in metres in the map's frame) with `properties(id)` beside
/// its `id` and `area_m2`.
pub fn write_geojson(
    grid: &OccupancyGrid,
    rooms: &RoomMap,
    properties: impl Fn(u32) -> serde_json::Map<String, serde_json::Value>,
    path: &Path,
) -> Result<()> {
    let sizes = rooms.sizes();
    let ring = |r: &crate::polygon::Ring| -> serde_json::Value {
        r.iter().map(|&(x, y)| serde_json::json!([x, y])).collect()
    };
    let features: Vec<serde_json::Value> = crate::polygon::room_polygons(grid, rooms)
        .iter()
        .enumerate()
        .filter(|(_, pieces)| !pieces.is_empty())
        .map(|(i, pieces)| {
            let id = i as u32 + 1;
            let polys: Vec<serde_json::Value> = pieces
                .iter()
                .map(|p| {
                    std::iter::once(ring(&p.exterior))
                        .chain(p.holes.iter().map(ring))
                        .collect()
                })
                .collect();
            let geometry = if polys.len() == 1 {
                serde_json::json!({"type": "Polygon", "coordinates": polys[0]})
            } else {
                serde_json::json!({"type": "MultiPolygon", "coordinates": polys})
            };
            let mut props = serde_json::Map::new();
            props.insert("id".into(), id.into());
            props.insert(
                "area_m2".into(),
                (sizes[id as usize] as f64 * grid.cell_area()).into(),
            );
            props.extend(properties(id));
            serde_json::json!({"type": "Feature", "id": id, "geometry": geometry, "properties": props})
        })
        .collect();
    let doc = serde_json::json!({"type": "FeatureCollection", "features": features});
    let text = serde_json::to_string(&doc).map_err(|e| Error::Output {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    write_atomic(path, text.as_bytes())
}

/// One room's summary.
#[derive(Clone, Debug, PartialEq)]
pub struct RoomSummary {
    /// Its id (1, 2, ...).
    pub id: u32,
    /// Its floor area, m².
    pub area: f64,
    /// The mean position of its cells, metres in the map's frame.
    pub centre: (f64, f64),
}

/// Every room's area and centre.
pub fn summarise(grid: &OccupancyGrid, rooms: &RoomMap) -> Vec<RoomSummary> {
    let n = rooms.rooms();
    let mut sum = vec![(0usize, 0.0f64, 0.0f64); n + 1];
    for (i, &l) in rooms.labels().iter().enumerate() {
        if l == 0 {
            continue;
        }
        let (x, y) = grid.cell_centre(i % grid.width(), i / grid.width());
        let s = &mut sum[l as usize];
        *s = (s.0 + 1, s.1 + x, s.2 + y);
    }
    sum.iter()
        .enumerate()
        .skip(1)
        .filter(|(_, s)| s.0 > 0)
        .map(|(id, &(c, x, y))| RoomSummary {
            id: id as u32,
            area: c as f64 * grid.cell_area(),
            centre: (x / c as f64, y / c as f64),
        })
        .collect()
}
