//! Worlds from hand-labelled occupancy maps: the place-labelled maps of ipa_room_segmentation
//! (Bormann et al., ICRA 2016) in `../shared/data/laser/labelled-maps-ipa/place-labelled`, grey
//! PNGs at 0.05 m per pixel whose free pixels carry their place category: 77 room, 115
//! corridor (hallway), 179 doorway; 0 is occupied or outside the building; 255 is free but
//! unlabelled. Any other grey value (a few stray pixels in the files) counts as free and
//! unlabelled.
//!
//! Every 4-connected patch of one category is one region (`room#3`, `corridor#1`, ...), so the
//! rooms of a building are told apart by the doorways between them. Image row 0 is the top
//! of the map (the world's largest y).

use std::path::Path;

use placekit_core::{Error, Result};

use super::{components, Region, World};

/// Metres per pixel of the ipa_room_segmentation maps.
pub const IPA_RESOLUTION: f64 = 0.05;

/// Grey value of room pixels.
pub const ROOM: u8 = 77;
/// Grey value of corridor pixels.
pub const CORRIDOR: u8 = 115;
/// Grey value of doorway pixels.
pub const DOORWAY: u8 = 179;
/// Grey value of occupied or outside pixels.
pub const OCCUPIED: u8 = 0;

/// The category of a grey value (`None` for occupied or unlabelled pixels).
pub fn category(value: u8) -> Option<&'static str> {
    match value {
        ROOM => Some("room"),
        CORRIDOR => Some("corridor"),
        DOORWAY => Some("doorway"),
        _ => None,
    }
}

/// Reads a labelled map PNG (`resolution` metres per pixel).
pub fn load(path: &Path, resolution: f64) -> Result<World> {
    let img = image::ImageReader::open(path)
        .map_err(|e| Error::io(path, e))?
        .with_guessed_format()
        .map_err(|e| Error::io(path, e))?;
    let (w, h) = img.into_dimensions().map_err(|e| Error::Decode {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    // From the header, before the pixels are decoded.
    super::check_size(&path.display().to_string(), w as usize, h as usize)?;
    let grey = image::open(path)
        .map_err(|e| Error::Decode {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?
        .into_luma8();
    from_grey(
        &path.display().to_string(),
        grey.width() as usize,
        grey.height() as usize,
        grey.as_raw(),
        resolution,
    )
}

/// A world from grey values, row 0 at the top.
pub fn from_grey(
    name: &str,
    width: usize,
    height: usize,
    px: &[u8],
    resolution: f64,
) -> Result<World> {
    if px.len() != width * height {
        return Err(Error::InvalidData(format!(
            "{name}: {} pixels for {width} x {height}",
            px.len()
        )));
    }
    if !px.contains(&OCCUPIED) {
        // A map without a wall gives scans without returns (a 1x1 map did, exit 0; issue 29).
        return Err(Error::InvalidData(format!(
            "{name}: no occupied pixel (grey {OCCUPIED}): a map needs walls to be scanned"
        )));
    }
    // World cell (i, j) is image pixel (i, height - 1 - j).
    let value = |c: usize| px[(height - 1 - c / width) * width + c % width];
    let blocked: Vec<bool> = (0..width * height).map(|c| value(c) == OCCUPIED).collect();
    let (component, count) = components(
        width,
        height,
        |c| category(value(c)).is_some(),
        |a, b| value(a) == value(b),
    );
    let mut regions: Vec<Region> = Vec::with_capacity(count);
    let mut seen = vec![false; count + 1];
    let mut per_category = std::collections::BTreeMap::<&str, usize>::new();
    // Components are numbered in raster order, so regions are too.
    for (c, &k) in component.iter().enumerate() {
        if k == 0 || seen[k as usize] {
            continue;
        }
        seen[k as usize] = true;
        let cat = category(value(c)).unwrap_or("free");
        let n = per_category.entry(cat).or_default();
        *n += 1;
        regions.push(Region {
            category: cat.to_string(),
            labels: vec![cat.to_string()],
            name: format!("{cat}#{n}"),
            cells: 0,
        });
    }
    World::from_regions(
        name, width, height, resolution, &blocked, component, regions,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patches_become_regions_and_row_zero_is_the_top() {
        // 6 x 4: a wall border, a room on the left, a doorway, a corridor on the right.
        #[rustfmt::skip]
        let px: Vec<u8> = vec![
            0,   0,   0,   0,   0, 0,
            0,  77, 179, 115, 115, 0,
            0,  77,   0, 115, 115, 0,
            0,   0,   0,   0,   0, 0,
        ];
        let w = from_grey("m", 6, 4, &px, 0.5).unwrap();
        let cats: Vec<&str> = w.regions().iter().map(|r| r.category.as_str()).collect();
        assert_eq!(cats, ["room", "corridor", "doorway"]);
        // Pixel (1, 1) is cell (1, 2): its centre is (0.75, 1.25).
        assert_eq!(w.category_at(0.75, 1.25), Some("room"));
        assert_eq!(w.category_at(1.25, 1.25), Some("doorway"));
        assert_eq!(w.category_at(2.25, 0.75), Some("corridor"));
        assert!(w.is_blocked(0, 0));
        assert!(from_grey("m", 6, 3, &px, 0.5).is_err());
    }

    #[test]
    fn maps_without_walls_or_over_the_cell_budget_are_refused() {
        let e = from_grey("one", 1, 1, &[255], 0.05)
            .unwrap_err()
            .to_string();
        assert!(e.contains("no occupied pixel"), "{e}");
        let e = from_grey("free", 2, 2, &[77, 77, 255, 115], 0.05)
            .unwrap_err()
            .to_string();
        assert!(e.contains("no occupied pixel"), "{e}");
        // 20 000 x 20 000: each side is allowed, the whole is not (checked before allocating).
        let e = super::super::check_size("big", 20_000, 20_000)
            .unwrap_err()
            .to_string();
        assert!(e.contains("over the budget of 50000000"), "{e}");
        assert!(super::super::check_size("ok", 7_000, 7_000).is_ok());
    }
}
