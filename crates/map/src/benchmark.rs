//! The benchmark of Bormann et al. (ICRA 2016) over ipa_room_segmentation's 20 test maps: each
//! map in one variant (plain, furnished, furnished with trash bins) segmented by a method and
//! scored against the plain map's ground truth, timed on one thread (the map's reading and the
//! scoring not included, as in the paper's runtime column).

use std::path::{Path, PathBuf};
use std::time::Instant;

use placekit_core::{Error, Result};

use crate::ipa::{load_ground_truth, load_map, TEST_MAPS};
use crate::score::{score, SegmentationScore};
use crate::segment::{segment, SegmentParams};

/// Which version of each test map is segmented.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variant {
    /// The map as scanned.
    Plain,
    /// With furniture drawn in (`_furnitures`).
    Furnished,
    /// With furniture and trash bins (`_furnitures_trashbins`).
    FurnishedTrashBins,
}

impl Variant {
    /// Every variant.
    pub const ALL: [Variant; 3] = [
        Variant::Plain,
        Variant::Furnished,
        Variant::FurnishedTrashBins,
    ];

    /// The variant's name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Variant::Plain => "plain",
            Variant::Furnished => "furnished",
            Variant::FurnishedTrashBins => "trashbins",
        }
    }

    /// The variant of a name.
    pub fn parse(name: &str) -> Result<Variant> {
        Variant::ALL
            .into_iter()
            .find(|v| v.name() == name)
            .ok_or_else(|| {
                Error::param(
                    "variant",
                    format!("`{name}`: one of plain, furnished, trashbins"),
                )
            })
    }

    /// The file of map `name` in this variant.
    pub fn file(self, dir: &Path, name: &str) -> PathBuf {
        let suffix = match self {
            Variant::Plain => "",
            Variant::Furnished => "_furnitures",
            Variant::FurnishedTrashBins => "_furnitures_trashbins",
        };
        dir.join(format!("{name}{suffix}.png"))
    }
}

/// One map's result.
#[derive(Clone, Debug)]
pub struct MapResult {
    /// The map's plain name.
    pub map: String,
    /// Its scores.
    pub score: SegmentationScore,
    /// Seconds the segmentation took.
    pub seconds: f64,
    /// The ground truth's cells per map cell along a side (1 but for a map stored smaller).
    pub scale: f64,
}

/// Segments every test map of `dir` present in `variant` (a map missing in that variant, as
/// lab_d_scan with trash bins, is left out and named in the second list).
pub fn run(
    dir: &Path,
    variant: Variant,
    params: &SegmentParams,
) -> Result<(Vec<MapResult>, Vec<String>)> {
    let mut results = Vec::new();
    let mut missing = Vec::new();
    for name in TEST_MAPS {
        let map_file = variant.file(dir, name);
        let gt_file = dir.join(format!("{name}_gt_segmentation.png"));
        if !map_file.is_file() {
            missing.push(name.to_string());
            continue;
        }
        let mut grid = load_map(&map_file)?;
        let (truth, width, _) = load_ground_truth(&gt_file)?;
        let height = truth.len() / width;
        // One map (lab_b_scan with trash bins) is stored at 2/3 of its ground truth's size:
        // segmented at its own cell size, its rooms scaled back (nearest cell) to be scored.
        let scale = width as f64 / grid.width() as f64;
        let scaled = (grid.width(), grid.height()) != (width, height);
        if scaled && (scale - height as f64 / grid.height() as f64).abs() > 0.01 {
            return Err(Error::dataset(
                &gt_file,
                None,
                format!(
                    "{width} x {height}, not a scale of {}'s {} x {}",
                    map_file.display(),
                    grid.width(),
                    grid.height()
                ),
            ));
        }
        grid.resolution *= scale;
        let start = Instant::now();
        let rooms = segment(&grid, params)?;
        let seconds = start.elapsed().as_secs_f64();
        let labels: Vec<u32> = if scaled {
            (0..height)
                .flat_map(|y| (0..width).map(move |x| (x, y)))
                .map(|(x, y)| {
                    let gx = (x * grid.width() / width).min(grid.width() - 1);
                    let gy = (y * grid.height() / height).min(grid.height() - 1);
                    rooms.labels()[gy * grid.width() + gx]
                })
                .collect()
        } else {
            rooms.labels().to_vec()
        };
        results.push(MapResult {
            map: name.to_string(),
            score: score(&labels, &truth)?,
            seconds,
            scale,
        });
    }
    if results.is_empty() {
        return Err(Error::dataset(
            dir,
            None,
            "none of the 20 ipa test maps is here (lab_ipa.png, lab_ipa_gt_segmentation.png, ...)",
        ));
    }
    Ok((results, missing))
}
