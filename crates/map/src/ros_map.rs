//! ROS map_server maps: a YAML file (`image`, `resolution`, `origin`, `negate`,
//! `occupied_thresh`, `free_thresh`, optional `mode`) beside a PGM or PNG image, read with
//! map_server's trinary rule (a pixel's occupancy p = (255 - v) / 255, or v / 255 with
//! `negate: 1`; p > occupied_thresh is occupied, p < free_thresh free, the rest unknown) and
//! written as map_saver writes them (PGM: 254 free, 0 occupied, 205 unknown; thresholds 0.65
//! and 0.196). Files are written to a temporary name and renamed.

use std::path::{Path, PathBuf};

use placekit_core::fsio::write_atomic;
use placekit_core::{Error, Result};

use crate::grid::{check_size, Occupancy, OccupancyGrid};

/// The longest map YAML read (a map_server YAML is a few hundred bytes).
const MAP_YAML: placekit_core::bounded_read::Bound = placekit_core::bounded_read::Bound {
    what: "map YAML",
    bytes: 64 * 1024,
};

/// A grey image file's width, height and pixels; its size checked against the map budget
/// from the header, before the pixels are decoded.
pub fn read_grey(path: &Path) -> Result<(usize, usize, Vec<u8>)> {
    let decode_error = |e: image::ImageError| Error::Decode {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let reader = image::ImageReader::open(path)
        .map_err(|e| Error::io(path, e))?
        .with_guessed_format()
        .map_err(|e| Error::io(path, e))?;
    let (w, h) = reader.into_dimensions().map_err(decode_error)?;
    check_size(&path.display().to_string(), w as usize, h as usize)?;
    let grey = image::ImageReader::open(path)
        .map_err(|e| Error::io(path, e))?
        .with_guessed_format()
        .map_err(|e| Error::io(path, e))?
        .decode()
        .map_err(decode_error)?
        .into_luma8();
    Ok((w as usize, h as usize, grey.into_raw()))
}

/// What a map YAML says.
#[derive(Clone, Debug, PartialEq)]
pub struct MapYaml {
    /// The image, as written in the file (relative to the YAML's folder unless absolute).
    pub image: PathBuf,
    /// Metres per cell.
    pub resolution: f64,
    /// The lower-left cell's pose: x, y (m), yaw (rad).
    pub origin: [f64; 3],
    /// White is occupied (1) instead of free (0).
    pub negate: bool,
    /// Occupancy over which a cell is occupied.
    pub occupied_thresh: f64,
    /// Occupancy under which a cell is free.
    pub free_thresh: f64,
}

/// Parses a map YAML's text (`path` names it in errors).
pub fn parse_yaml(text: &str, path: &Path) -> Result<MapYaml> {
    let bad = |line: Option<usize>, m: String| Error::dataset(path, line, m);
    let mut fields: Vec<(&str, &str, usize)> = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let Some((key, value)) = line.split_once(':') else {
            return Err(bad(Some(n + 1), format!("`{line}` is not `key: value`")));
        };
        fields.push((key.trim(), value.trim(), n + 1));
    }
    let get = |key: &str| {
        fields
            .iter()
            .find(|(k, _, _)| *k == key)
            .map(|&(_, v, n)| (v, n))
    };
    let number = |key: &'static str, default: Option<f64>| -> Result<f64> {
        match get(key) {
            Some((v, n)) => v
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(Some(n), format!("{key}: `{v}` is not a finite number"))),
            None => default.ok_or_else(|| bad(None, format!("no `{key}:` line"))),
        }
    };
    let (image, _) = get("image").ok_or_else(|| bad(None, "no `image:` line".into()))?;
    let image = image.trim_matches(|c| c == '"' || c == '\'');
    if image.is_empty() {
        return Err(bad(None, "`image:` names no file".into()));
    }
    let resolution = number("resolution", None)?;
    if resolution <= 0.0 {
        return Err(bad(
            None,
            format!("resolution {resolution}: metres per cell, > 0"),
        ));
    }
    let (origin_text, origin_line) =
        get("origin").ok_or_else(|| bad(None, "no `origin:` line".into()))?;
    let parts: Vec<&str> = origin_text
        .trim_start_matches('[')
        .trim_end_matches(']')
        .split(',')
        .map(str::trim)
        .collect();
    let origin: Vec<f64> = parts
        .iter()
        .map(|p| p.parse::<f64>().ok().filter(|x| x.is_finite()))
        .collect::<Option<_>>()
        .filter(|o: &Vec<f64>| o.len() == 3)
        .ok_or_else(|| {
            bad(
                Some(origin_line),
                format!("origin: `{origin_text}` is not [x, y, yaw] of finite numbers"),
            )
        })?;
    let negate = match get("negate") {
        None => false,
        Some(("0", _)) => false,
        Some(("1", _)) => true,
        Some((v, n)) => return Err(bad(Some(n), format!("negate: `{v}` is not 0 or 1"))),
    };
    if let Some((mode, n)) = get("mode") {
        if mode != "trinary" {
            return Err(bad(
                Some(n),
                format!("mode: `{mode}`; only trinary maps are read (scale and raw are not)"),
            ));
        }
    }
    let occupied_thresh = number("occupied_thresh", Some(0.65))?;
    let free_thresh = number("free_thresh", Some(0.196))?;
    if !(0.0..=1.0).contains(&free_thresh)
        || !(0.0..=1.0).contains(&occupied_thresh)
        || free_thresh > occupied_thresh
    {
        return Err(bad(
            None,
            format!(
                "free_thresh {free_thresh} and occupied_thresh {occupied_thresh}: 0 <= free <= occupied <= 1"
            ),
        ));
    }
    Ok(MapYaml {
        image: PathBuf::from(image),
        resolution,
        origin: [origin[0], origin[1], origin[2]],
        negate,
        occupied_thresh,
        free_thresh,
    })
}

/// Reads a map YAML (bounded in size) and finds its image: what it says, and the image's path
/// (it must exist).
pub fn read_yaml(yaml: &Path) -> Result<(MapYaml, PathBuf)> {
    let text = placekit_core::bounded_read::read_text(yaml, MAP_YAML)?;
    let m = parse_yaml(&text, yaml)?;
    let image = if m.image.is_absolute() {
        m.image.clone()
    } else {
        yaml.parent().unwrap_or(Path::new(".")).join(&m.image)
    };
    if !image.is_file() {
        return Err(Error::dataset(
            yaml,
            None,
            format!("its image {} does not exist", image.display()),
        ));
    }
    Ok((m, image))
}

/// Reads a map_server map from its YAML file.
pub fn load(yaml: &Path) -> Result<OccupancyGrid> {
    let (m, image) = read_yaml(yaml)?;
    let (w, h, grey) = read_grey(&image)?;
    let cells = grey
        .iter()
        .map(|&v| {
            let p = if m.negate {
                v as f64 / 255.0
            } else {
                (255 - v) as f64 / 255.0
            };
            if p > m.occupied_thresh {
                Occupancy::Occupied
            } else if p < m.free_thresh {
                Occupancy::Free
            } else {
                Occupancy::Unknown
            }
        })
        .collect();
    OccupancyGrid::new(w, h, m.resolution, m.origin, cells)
}

/// The lines every YAML beside a map image starts with: `image` (its file name, beside the
/// YAML), `resolution`, `origin`.
pub fn yaml_header(image: &Path, grid: &OccupancyGrid) -> String {
    let name = image
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    format!(
        "image: {name}\nresolution: {}\norigin: [{}, {}, {}]\n",
        grid.resolution, grid.origin[0], grid.origin[1], grid.origin[2]
    )
}

/// Writes `grid` as `yaml` and a PGM beside it (the YAML's name with `.pgm`), as map_saver
/// does; both written to temporary names and renamed.
pub fn save(grid: &OccupancyGrid, yaml: &Path) -> Result<PathBuf> {
    let pgm = yaml.with_extension("pgm");
    let mut bytes = format!("P5\n{} {}\n255\n", grid.width(), grid.height()).into_bytes();
    bytes.extend(grid.cells().iter().map(|c| match c {
        Occupancy::Free => 254u8,
        Occupancy::Occupied => 0,
        Occupancy::Unknown => 205,
    }));
    write_atomic(&pgm, &bytes)?;
    let text = format!(
        "{}negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
        yaml_header(&pgm, grid)
    );
    write_atomic(yaml, text.as_bytes())?;
    Ok(pgm)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_saved_map_reads_back_cell_for_cell() {
        let dir = tempfile::tempdir().unwrap();
        let cells: Vec<Occupancy> = (0..6 * 4)
            .map(|i| match i % 3 {
                0 => Occupancy::Free,
                1 => Occupancy::Occupied,
                _ => Occupancy::Unknown,
            })
            .collect();
        let g = OccupancyGrid::new(6, 4, 0.05, [-1.5, 2.25, 0.5], cells).unwrap();
        let yaml = dir.path().join("floor.yaml");
        save(&g, &yaml).unwrap();
        assert_eq!(load(&yaml).unwrap(), g);
    }

    #[test]
    fn bad_yaml_is_a_named_error() {
        let p = Path::new("m.yaml");
        let cases = [
            ("resolution: 0.05\norigin: [0, 0, 0]\n", "no `image:` line"),
            ("image: m.pgm\norigin: [0, 0, 0]\n", "no `resolution:` line"),
            (
                "image: m.pgm\nresolution: nan\norigin: [0,0,0]\n",
                "not a finite number",
            ),
            ("image: m.pgm\nresolution: 0.05\norigin: [0, 0]\n", "origin"),
            (
                "image: m.pgm\nresolution: 0.05\norigin: [0,0,0]\nmode: scale\n",
                "trinary",
            ),
            (
                "image: m.pgm\nresolution: 0.05\norigin: [0,0,0]\nnegate: 2\n",
                "negate",
            ),
            (
                "image: m.pgm\nresolution: 0.05\norigin: [0,0,0]\nfree_thresh: 0.9\n",
                "free_thresh",
            ),
        ];
        for (text, want) in cases {
            let e = parse_yaml(text, p).unwrap_err().to_string();
            assert!(e.contains("m.yaml") && e.contains(want), "{text:?}: {e}");
        }
    }

    #[test]
    fn a_yaml_whose_image_is_missing_names_it() {
        let dir = tempfile::tempdir().unwrap();
        let yaml = dir.path().join("m.yaml");
        std::fs::write(
            &yaml,
            "image: gone.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n",
        )
        .unwrap();
        let e = load(&yaml).unwrap_err().to_string();
        assert!(
            e.contains("gone.pgm") && e.contains("does not exist"),
            "{e}"
        );
    }

    #[test]
    fn a_huge_header_is_refused_before_decoding() {
        let dir = tempfile::tempdir().unwrap();
        let pgm = dir.path().join("big.pgm");
        let mut bytes = b"P5\n20000 20000\n255\n".to_vec();
        bytes.extend([0u8; 16]);
        std::fs::write(&pgm, bytes).unwrap();
        let e = read_grey(&pgm).unwrap_err().to_string();
        assert!(
            e.contains("big.pgm") && e.contains("over the budget"),
            "{e}"
        );
    }
}
