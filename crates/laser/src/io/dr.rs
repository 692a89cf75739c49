//! The Domestic Rooms (DR) row format (Uršič et al. 2013, Sec. 5: "Rows of the file represent
//! consecutive observations, while each contains the following information: timestamp,
//! corresponding room type, odometry reading, sensor characteristics and range
//! measurements"; one file per room, one folder per room type).
//!
//! The paper names the columns but not their layout, and the dataset is not available here;
//! placekit writes and reads them as one row of white-space separated fields:
//!
//! ```text
//! timestamp room_type odom_x odom_y odom_theta start_angle angle_step max_range n r_1 .. r_n
//! ```
//!
//! (seconds; a room type without spaces; metres and radians; the sensor as its first beam's
//! angle, the step between beams and its maximum range; then the beam count and the ranges in
//! metres, a no-return written as the maximum range). Lines starting with `#` are comments.
//! A dataset is a folder `DIR/<room_type>/<room>.txt` (or `.txt.gz`), one room per file;
//! simulated tours that cross rooms are single files whose room type changes along the rows.
//! Ranges are written in Rust's shortest round-trip notation, so a file read back gives the
//! same scans bit for bit.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use placekit_core::{Error, Result};

use super::{
    field, ranges, read_text, scan_from, split_fields, write_text, LineErrors, ReadOptions,
    SkippedLine,
};
use crate::scan::{Pose, Scan, ScanGeometry};

/// The header comment written at the top of every file.
pub const HEADER: &str = "# placekit DR rows: timestamp room_type odom_x odom_y odom_theta start_angle angle_step max_range n r_1 .. r_n";

/// One row: a scan and the room it was taken in.
#[derive(Clone, Debug, PartialEq)]
pub struct DrRow {
    /// The scan (its pose is the row's odometry).
    pub scan: Scan,
    /// The room type.
    pub room: String,
}

/// A DR file's rows.
#[derive(Clone, Debug, Default)]
pub struct DrFile {
    /// Rows in file order.
    pub rows: Vec<DrRow>,
    /// Lines a lenient read skipped.
    pub skipped: Vec<SkippedLine>,
}

/// One room of a DR dataset folder.
#[derive(Clone, Debug)]
pub struct Room {
    /// The room type (its folder's name).
    pub category: String,
    /// The file stem, unique within the dataset.
    pub name: String,
    /// The file.
    pub path: PathBuf,
    /// Its scans in order.
    pub scans: Vec<Scan>,
    /// Lines a lenient read skipped.
    pub skipped: Vec<SkippedLine>,
}

/// Reads a DR file (`.gz` transparently).
pub fn read(path: &Path, options: ReadOptions) -> Result<DrFile> {
    parse(&read_text(path)?, path, options)
}

/// Parses DR rows; `path` names the file in errors.
pub fn parse(text: &str, path: &Path, options: ReadOptions) -> Result<DrFile> {
    let mut errors = LineErrors::new(path, options);
    let mut rows = Vec::new();
    let mut fields = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        split_fields(line, &mut fields);
        if let Some(row) = errors.check(i + 1, parse_row(&fields))? {
            rows.push(row);
        }
    }
    Ok(DrFile {
        rows,
        skipped: errors.skipped,
    })
}

fn parse_row(f: &[&str]) -> std::result::Result<DrRow, String> {
    let n: usize = field(f, 8, "the beam count")?;
    if n == 0 || n > 100_000 {
        return Err(format!("beam count {n}: expected 1 to 100000"));
    }
    if f.len() != 9 + n {
        return Err(format!(
            "a row with {n} beams has {} fields; this one has {}",
            9 + n,
            f.len()
        ));
    }
    let timestamp: f64 = field(f, 0, "the time stamp")?;
    let room = f[1].to_string();
    let pose = Pose::new(
        field(f, 2, "odometry x")?,
        field(f, 3, "odometry y")?,
        field(f, 4, "odometry theta")?,
    );
    let geometry = ScanGeometry {
        beams: n,
        start_angle: field(f, 5, "the start angle")?,
        angle_step: field(f, 6, "the angle step")?,
        max_range: field(f, 7, "the maximum range")?,
    };
    let scan = scan_from(ranges(f, 9, n)?, geometry, timestamp, pose)?;
    Ok(DrRow { scan, room })
}

/// The rows as text (with the header comment).
pub fn to_string(rows: &[DrRow]) -> Result<String> {
    let mut s = String::with_capacity(rows.len() * 4096);
    s.push_str(HEADER);
    s.push('\n');
    for row in rows {
        if row.room.is_empty() || row.room.chars().any(char::is_whitespace) {
            return Err(Error::InvalidData(format!(
                "room type `{}` must be one word",
                row.room
            )));
        }
        let g = row.scan.geometry();
        let p = row.scan.pose.unwrap_or_default();
        let _ = write!(
            s,
            "{} {} {} {} {} {} {} {} {}",
            row.scan.timestamp,
            row.room,
            p.x,
            p.y,
            p.theta,
            g.start_angle,
            g.angle_step,
            g.max_range,
            g.beams
        );
        for &r in row.scan.ranges() {
            let r = if r.is_finite() { r } else { g.max_range };
            let _ = write!(s, " {r}");
        }
        s.push('\n');
    }
    Ok(s)
}

/// Writes rows to `path` (atomically: a temporary file, then a rename; gzipped when the name
/// ends in `.gz`).
pub fn write(path: &Path, rows: &[DrRow]) -> Result<()> {
    write_text(path, &to_string(rows)?)
}

/// Reads a DR dataset folder: `DIR/<room_type>/<room>.txt` (or `.txt.gz`), rooms in
/// (type, name) order. The room type is the folder's name.
pub fn read_rooms(dir: &Path, options: ReadOptions) -> Result<Vec<Room>> {
    let mut rooms = Vec::new();
    let mut categories: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| Error::io(dir, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir())
        .collect();
    categories.sort();
    for cat in categories {
        let category = cat
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let mut files: Vec<PathBuf> = std::fs::read_dir(&cat)
            .map_err(|e| Error::io(&cat, e))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                let n = p.to_string_lossy();
                p.is_file() && (n.ends_with(".txt") || n.ends_with(".txt.gz"))
            })
            .collect();
        files.sort();
        if files.is_empty() {
            // An empty image class folder is an error; so is an empty room type (it used to
            // vanish from the classes without a word; issue 29).
            return Err(Error::dataset(
                &cat,
                None,
                format!("the room type `{category}` has no room files (<room>.txt or .txt.gz)"),
            ));
        }
        for path in files {
            let file = read(&path, options)?;
            if file.rows.is_empty() {
                return Err(Error::dataset(&path, None, "no scans in this room file"));
            }
            let name = path
                .file_name()
                .map(|n| {
                    n.to_string_lossy()
                        .trim_end_matches(".gz")
                        .trim_end_matches(".txt")
                        .to_string()
                })
                .unwrap_or_default();
            rooms.push(Room {
                category: category.clone(),
                name: format!("{category}/{name}"),
                path,
                scans: file.rows.into_iter().map(|r| r.scan).collect(),
                skipped: file.skipped,
            });
        }
    }
    if rooms.is_empty() {
        return Err(Error::dataset(
            dir,
            None,
            "no rooms: expected DIR/<room_type>/<room>.txt files",
        ));
    }
    Ok(rooms)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(t: f64, room: &str) -> DrRow {
        let g = ScanGeometry {
            beams: 4,
            start_angle: -1.2,
            angle_step: 0.1234567,
            max_range: 5.6,
        };
        DrRow {
            scan: Scan::new(
                vec![0.1, 1.0 / 3.0, 5.6, 2.5e-3],
                g,
                t,
                Some(Pose::new(1.5, -2.0, 0.3)),
            )
            .unwrap(),
            room: room.into(),
        }
    }

    #[test]
    fn rows_round_trip_bit_for_bit() {
        let rows = vec![row(0.1, "bedroom"), row(0.2, "corridor")];
        let text = to_string(&rows).unwrap();
        let back = parse(&text, Path::new("r.txt"), ReadOptions::default()).unwrap();
        assert_eq!(back.rows, rows);
        assert!(back.rows[0].scan.ranges()[2].is_infinite());
        assert!(to_string(&[row(0.0, "living room")]).is_err());
    }

    #[test]
    fn bad_rows_are_named_or_skipped() {
        let good = to_string(&[row(0.1, "bedroom")]).unwrap();
        let text =
            format!("{good}1 bedroom 0 0 0 0 0.1 5 3 1 2\n2 bedroom 0 0 0 0 0.1 5 2 1 nan\n");
        let e = parse(&text, Path::new("r.txt"), ReadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("r.txt:3") && e.contains("3 beams"), "{e}");
        let lenient = parse(&text, Path::new("r.txt"), ReadOptions { lenient: true }).unwrap();
        assert_eq!(lenient.rows.len(), 1);
        assert_eq!(lenient.skipped.len(), 2);
        assert_eq!(lenient.skipped[1].line, 4);
    }

    #[test]
    fn a_dataset_folder_reads_as_rooms() {
        let dir = tempfile::tempdir().unwrap();
        for (cat, name) in [("bedroom", "a"), ("bedroom", "b"), ("bathroom", "c")] {
            std::fs::create_dir_all(dir.path().join(cat)).unwrap();
            write(
                &dir.path().join(cat).join(format!("{name}.txt")),
                &[row(0.0, cat)],
            )
            .unwrap();
        }
        let rooms = read_rooms(dir.path(), ReadOptions::default()).unwrap();
        let names: Vec<&str> = rooms.iter().map(|r| r.name.as_str()).collect();
        assert_eq!(names, ["bathroom/c", "bedroom/a", "bedroom/b"]);
        assert!(read_rooms(&dir.path().join("bedroom"), ReadOptions::default()).is_err());
        // An empty room type is an error naming it, not a class that silently vanishes.
        std::fs::create_dir_all(dir.path().join("kitchen")).unwrap();
        let e = read_rooms(dir.path(), ReadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("kitchen") && e.contains("no room files"), "{e}");
    }
}
