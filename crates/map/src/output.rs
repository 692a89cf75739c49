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
        "{}rooms: {}\n# pixel value = room id, 0 = no room\n",
        crate::ros_map::yaml_header(png, grid),
        rooms.rooms()
    );
    write_atomic(&png.with_extension("yaml"), yaml.as_bytes())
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

/// Draws the rooms in colour over the map (walls black, unknown grey, unlabelled free white),
/// the `marked` cells (the doorways) in red.
pub fn write_picture(
    grid: &OccupancyGrid,
    rooms: &RoomMap,
    marked: &[usize],
    png: &Path,
) -> Result<()> {
    let mut rgb = Vec::with_capacity(grid.cells().len() * 3);
    for (c, &l) in grid.cells().iter().zip(rooms.labels()) {
        let px = match (l, c) {
            (0, Occupancy::Occupied) => [0, 0, 0],
            (0, Occupancy::Unknown) => [160, 160, 160],
            (0, Occupancy::Free) => [255, 255, 255],
            (l, Occupancy::Free) => room_colour(l),
            // Furniture given to its room: the room's colour, darker.
            (l, _) => room_colour(l).map(|v| v / 2),
        };
        rgb.extend_from_slice(&px);
    }
    for &i in marked {
        if let Some(px) = rgb.get_mut(3 * i..3 * i + 3) {
            px.copy_from_slice(&[220, 0, 0]);
        }
    }
    let img = image::RgbImage::from_raw(grid.width() as u32, grid.height() as u32, rgb)
        .ok_or_else(|| Error::InvalidData("picture of the wrong size".into()))?;
    write_atomic(png, &png_bytes(png, image::DynamicImage::ImageRgb8(img))?)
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
