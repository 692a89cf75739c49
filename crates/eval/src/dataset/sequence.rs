//! Ordered frame sequences with per-frame labels.
//!
//! Three formats are read (see `../shared/data/README.md` for the real files):
//!
//! - **CSV** `path,label[,segment[,time]]`: one frame per row, an optional header row
//!   (`path,label...`), relative paths resolved against the CSV's folder, an empty label for
//!   an unlabelled frame, an optional integer segment (a new segment is a new recording: the
//!   temporal filter restarts there) and an optional time stamp in seconds (a camera track
//!   of a multi-modal tour: fusion orders the frames of several sensors by it);
//! - **VPC `label.txt`** (Wu et al. 2009, Sec. III): per floor a line `N/`, a frame-count
//!   line, `start end category` lines (1-based, inclusive), closed by `-1 -1 end`; a second
//!   `-1 -1 end` ends the file and free text may follow. Frames covered by no range are
//!   unlabelled. Each floor becomes one segment. There are no image paths (the frames are not
//!   distributed with the labels);
//! - **COLD `places.lst`** (Pronobis & Caputo 2009): `t<time>_x<x>_y<y>_a<theta>.jpeg ROOM`,
//!   the image name resolved against the list's folder, the room code as label.
//!
//! Labels are kept as written. Which of them are scored is the evaluator's business: frames
//! whose label is not an evaluated class (`transition`, a room the model does not know, none)
//! stay in the sequence, so a temporal filter sees them, but do not count.

use std::path::{Path, PathBuf};

use placekit_core::{Error, Result};
use placekit_laser::scan_set::ScanSet;

/// The most frames a sequence file may declare (10 million: 93 hours at 30 frames per second;
/// about 0.6 GB of frames). A larger count in a VPC `label.txt` is a damaged file, refused
/// before anything is allocated.
pub const MAX_FRAMES: usize = 10_000_000;

/// One frame of a sequence.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// The image, when the sequence has images.
    pub path: Option<PathBuf>,
    /// The ground-truth label, if any.
    pub label: Option<String>,
    /// Recording segment (floor, run): integrators restart when it changes.
    pub segment: u32,
    /// Time stamp in seconds, when the format gives one (COLD).
    pub time: Option<f64>,
}

/// An ordered sequence of frames.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Sequence {
    /// The frames in time order.
    pub frames: Vec<Frame>,
}

/// The sequence formats [`Sequence::read`] understands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SequenceFormat {
    /// `path,label[,segment[,time]]` rows.
    Csv,
    /// The VPC dataset's frame-range `label.txt`.
    VpcLabels,
    /// The COLD database's `places.lst`.
    ColdPlaces,
}

impl SequenceFormat {
    /// The format a file name suggests: `*.lst` COLD, `label.txt` / `labels.txt` VPC, else CSV.
    pub fn guess(path: &Path) -> SequenceFormat {
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        if name.ends_with(".lst") {
            SequenceFormat::ColdPlaces
        } else if name == "label.txt" || name == "labels.txt" {
            SequenceFormat::VpcLabels
        } else {
            SequenceFormat::Csv
        }
    }
}

fn read_text(path: &Path) -> Result<String> {
    placekit_core::bounded_read::read_text(path, placekit_core::bounded_read::SEQUENCE)
}

impl Sequence {
    /// Image files and folders (a folder's images in name order) as one unlabelled sequence.
    /// A path that does not exist stays a frame (reading it is the frame's error).
    pub fn of_images(inputs: &[PathBuf]) -> Result<Sequence> {
        let mut frames = Vec::new();
        for p in inputs {
            let files = if p.is_dir() {
                super::folder::list_images(p)?
            } else if p.is_file() || !p.exists() {
                vec![p.clone()]
            } else {
                return Err(Error::usage(format!(
                    "{}: not a file or folder",
                    p.display()
                )));
            };
            frames.extend(files.into_iter().map(|path| Frame {
                path: Some(path),
                label: None,
                segment: 0,
                time: None,
            }));
        }
        Ok(Sequence { frames })
    }

    /// Reads `path` in the format its name suggests ([`SequenceFormat::guess`]).
    pub fn read(path: &Path) -> Result<Sequence> {
        Sequence::read_as(path, SequenceFormat::guess(path))
    }

    /// Reads `path` in the given format.
    pub fn read_as(path: &Path, format: SequenceFormat) -> Result<Sequence> {
        let text = read_text(path)?;
        let base = path.parent().unwrap_or(Path::new("."));
        match format {
            SequenceFormat::Csv => Sequence::parse_csv(&text, base, path),
            SequenceFormat::VpcLabels => Sequence::parse_vpc_labels(&text, path),
            SequenceFormat::ColdPlaces => Sequence::parse_cold_places(&text, base, path),
        }
    }

    /// Parses CSV rows; `origin` names the file in errors.
    pub fn parse_csv(text: &str, base: &Path, origin: &Path) -> Result<Sequence> {
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .trim(csv::Trim::All)
            .from_reader(text.as_bytes());
        let mut frames = Vec::new();
        for (i, rec) in reader.records().enumerate() {
            let line = i + 1;
            let rec = rec.map_err(|e| Error::dataset(origin, Some(line), e.to_string()))?;
            if rec.iter().all(|f| f.is_empty()) {
                continue;
            }
            if i == 0 && rec.get(0) == Some("path") {
                continue;
            }
            if !(2..=4).contains(&rec.len()) {
                return Err(Error::dataset(
                    origin,
                    Some(line),
                    format!(
                        "expected `path,label[,segment[,time]]` (an empty label for an unlabelled frame), found {} field{}",
                        rec.len(),
                        if rec.len() == 1 { "" } else { "s" }
                    ),
                ));
            }
            let p = rec.get(0).unwrap_or("");
            if p.is_empty() {
                return Err(Error::dataset(origin, Some(line), "empty path"));
            }
            let label = rec.get(1).filter(|l| !l.is_empty()).map(str::to_string);
            let segment = match rec.get(2).filter(|s| !s.is_empty()) {
                Some(s) => s.parse().map_err(|_| {
                    Error::dataset(
                        origin,
                        Some(line),
                        format!("segment `{s}` is not an integer"),
                    )
                })?,
                None => 0,
            };
            let time = match rec.get(3).filter(|s| !s.is_empty()) {
                Some(s) => Some(s.parse::<f64>().ok().filter(|t| t.is_finite()).ok_or_else(
                    || {
                        Error::dataset(
                            origin,
                            Some(line),
                            format!("time `{s}` is not a finite number of seconds"),
                        )
                    },
                )?),
                None => None,
            };
            let path = Path::new(p);
            frames.push(Frame {
                path: Some(if path.is_absolute() {
                    path.to_path_buf()
                } else {
                    base.join(path)
                }),
                label,
                segment,
                time,
            });
        }
        Ok(Sequence { frames })
    }

    /// Parses a VPC `label.txt`.
    pub fn parse_vpc_labels(text: &str, origin: &Path) -> Result<Sequence> {
        let err = |line: usize, m: String| Error::dataset(origin, Some(line), m);
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty());
        let mut frames = Vec::new();
        let mut segment = 0u32;
        let mut ended = false;
        while let Some((ln, floor)) = lines.next() {
            if is_end(floor) {
                ended = true;
                break;
            }
            if !floor.ends_with('/') {
                return Err(err(
                    ln,
                    format!("expected a floor line like `1/`, found `{floor}`"),
                ));
            }
            let (ln, count) = lines
                .next()
                .ok_or_else(|| err(ln, "file ends before the frame count".into()))?;
            let count: usize = count
                .parse()
                .map_err(|_| err(ln, format!("expected a frame count, found `{count}`")))?;
            if frames.len().saturating_add(count) > MAX_FRAMES {
                return Err(err(
                    ln,
                    format!(
                        "{count} frames (with the floors before, over the limit of {MAX_FRAMES}: {} GB in memory); a damaged frame count?",
                        (frames.len().saturating_add(count)) as f64
                            * std::mem::size_of::<Frame>() as f64
                            / 1e9
                    ),
                ));
            }
            let mut labels: Vec<Option<String>> = vec![None; count];
            let mut closed = false;
            for (ln, l) in lines.by_ref() {
                if is_end(l) {
                    closed = true;
                    break;
                }
                let f: Vec<&str> = l.split_whitespace().collect();
                if f.len() != 3 {
                    return Err(err(
                        ln,
                        format!("expected `start end category`, found `{l}`"),
                    ));
                }
                let start: usize = f[0]
                    .parse()
                    .map_err(|_| err(ln, format!("bad start frame `{}`", f[0])))?;
                let end: usize = f[1]
                    .parse()
                    .map_err(|_| err(ln, format!("bad end frame `{}`", f[1])))?;
                if start == 0 || start > end || end > count {
                    return Err(err(
                        ln,
                        format!("range {start}..{end} outside frames 1..{count}"),
                    ));
                }
                if let Some(k) = labels[start - 1..end].iter().position(Option::is_some) {
                    return Err(err(
                        ln,
                        format!(
                            "range {start}..{end} overlaps an earlier one at frame {} (`{}`)",
                            start + k,
                            labels[start - 1 + k].as_deref().unwrap_or("")
                        ),
                    ));
                }
                for slot in &mut labels[start - 1..end] {
                    *slot = Some(f[2].to_string());
                }
            }
            if !closed {
                return Err(err(
                    ln,
                    format!("floor `{floor}` is not closed by `-1 -1 end`"),
                ));
            }
            frames.extend(labels.into_iter().map(|label| Frame {
                path: None,
                label,
                segment,
                time: None,
            }));
            segment += 1;
        }
        if !ended {
            return Err(Error::dataset(
                origin,
                None,
                "file is truncated: no final `-1 -1 end`",
            ));
        }
        Ok(Sequence { frames })
    }

    /// Parses a COLD `places.lst`.
    pub fn parse_cold_places(text: &str, base: &Path, origin: &Path) -> Result<Sequence> {
        let mut frames = Vec::new();
        for (i, l) in text.lines().enumerate() {
            let l = l.trim();
            if l.is_empty() {
                continue;
            }
            let mut f = l.split_whitespace();
            let (name, room) = match (f.next(), f.next(), f.next()) {
                (Some(n), Some(r), None) => (n, r),
                _ => {
                    return Err(Error::dataset(
                        origin,
                        Some(i + 1),
                        format!("expected `IMAGE ROOM`, found `{l}`"),
                    ))
                }
            };
            let line = i + 1;
            let stamp = name
                .strip_prefix('t')
                .and_then(|s| s.split('_').next())
                .ok_or_else(|| {
                    Error::dataset(
                        origin,
                        Some(line),
                        format!("`{name}` is not a COLD image name `t<seconds>_x<x>_y<y>_a<angle>.jpeg`"),
                    )
                })?;
            let time = stamp
                .parse::<f64>()
                .ok()
                .filter(|t| t.is_finite())
                .ok_or_else(|| {
                    Error::dataset(
                        origin,
                        Some(line),
                        format!("time stamp `{stamp}` is not a number"),
                    )
                })?;
            if let Some(prev) = frames.last().and_then(|f: &Frame| f.time) {
                if time < prev {
                    return Err(Error::dataset(
                        origin,
                        Some(line),
                        format!("time goes backwards: {time} after {prev}"),
                    ));
                }
            }
            let time = Some(time);
            frames.push(Frame {
                path: Some(base.join(name)),
                label: Some(room.to_string()),
                segment: 0,
                time,
            });
        }
        if frames.is_empty() {
            return Err(Error::dataset(origin, None, "the list has no images"));
        }
        Ok(Sequence { frames })
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// Whether a temporal integrator restarts before frame `i`: at a new segment, and with
    /// `at_label_changes` (a window with oracle reset) wherever the label changes.
    pub fn restarts_at(&self, i: usize, at_label_changes: bool) -> bool {
        match (
            i.checked_sub(1).and_then(|p| self.frames.get(p)),
            self.frames.get(i),
        ) {
            (Some(prev), Some(f)) => {
                f.segment != prev.segment || (at_label_changes && f.label != prev.label)
            }
            _ => false,
        }
    }

    /// True if there is no frame.
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// The sequence cut into more segments: a new one also starts at every frame `cuts` marks
    /// (segments renumbered from 0 in order), so that an integrator restarts there too.
    pub fn cut_at(&self, cuts: &[bool]) -> Sequence {
        let mut segment = 0u32;
        let frames = self
            .frames
            .iter()
            .enumerate()
            .map(|(i, f)| {
                if i > 0 && (f.segment != self.frames[i - 1].segment || cuts.get(i) == Some(&true))
                {
                    segment += 1;
                }
                Frame {
                    segment,
                    ..f.clone()
                }
            })
            .collect();
        Sequence { frames }
    }

    /// The frames of each segment, in order: one range per run of consecutive frames of the
    /// same segment number.
    pub fn segments(&self) -> Vec<std::ops::Range<usize>> {
        let mut out = Vec::new();
        let mut start = 0;
        while start < self.frames.len() {
            let segment = self.frames[start].segment;
            let end = (start..self.frames.len())
                .find(|&i| self.frames[i].segment != segment)
                .unwrap_or(self.frames.len());
            out.push(start..end);
            start = end;
        }
        out
    }

    /// The sequence with every absolute image path rewritten relative to the folder `dir`
    /// (itself absolute), so that a file written in `dir` survives a move of the data and its
    /// folder together; relative paths stay as they are.
    pub fn relative_to(mut self, dir: &Path) -> Sequence {
        for f in &mut self.frames {
            if let Some(p) = f.path.as_mut().filter(|p| p.is_absolute()) {
                *p = relative_path(p, dir);
            }
        }
        self
    }

    /// Writes the sequence as `path,label,segment` CSV, with a fourth column `time` when a
    /// frame has a time stamp (frames without a path are an error). Times are written in
    /// Rust's shortest round-trip notation: read back, they are the same numbers.
    pub fn to_csv(&self) -> Result<String> {
        let mut w = csv::Writer::from_writer(Vec::new());
        let io = |e: csv::Error| Error::InvalidData(e.to_string());
        let timed = self.frames.iter().any(|f| f.time.is_some());
        let header: &[&str] = if timed {
            &["path", "label", "segment", "time"]
        } else {
            &["path", "label", "segment"]
        };
        w.write_record(header).map_err(io)?;
        for (i, f) in self.frames.iter().enumerate() {
            let p = f
                .path
                .as_ref()
                .ok_or_else(|| Error::InvalidData(format!("frame {i} has no image path")))?;
            let (path, segment) = (p.to_string_lossy(), f.segment.to_string());
            let mut row = vec![path.as_ref(), f.label.as_deref().unwrap_or(""), &segment];
            let time = f.time.map(|t| t.to_string()).unwrap_or_default();
            if timed {
                row.push(&time);
            }
            w.write_record(&row).map_err(io)?;
        }
        let bytes = w
            .into_inner()
            .map_err(|e| Error::InvalidData(e.to_string()))?;
        String::from_utf8(bytes).map_err(|e| Error::InvalidData(e.to_string()))
    }
}

/// `path` relative to `dir` (both absolute): `..` for each component of `dir` past their
/// common prefix, then the rest of `path`.
pub fn relative_path(path: &Path, dir: &Path) -> PathBuf {
    let (p, d): (Vec<_>, Vec<_>) = (path.components().collect(), dir.components().collect());
    let common = p.iter().zip(&d).take_while(|(a, b)| a == b).count();
    let mut out = PathBuf::new();
    for _ in common..d.len() {
        out.push("..");
    }
    for c in &p[common..] {
        out.push(c);
    }
    out
}

fn is_end(line: &str) -> bool {
    let f: Vec<&str> = line.split_whitespace().collect();
    f.len() == 3 && f[0] == "-1" && f[1] == "-1" && f[2] == "end"
}

/// A scan set as a frame sequence (no image paths): its labels, one segment per group (the
/// integrators restart at each), the scans' time stamps.
impl From<&ScanSet> for Sequence {
    fn from(set: &ScanSet) -> Sequence {
        Sequence {
            frames: set
                .scans
                .iter()
                .zip(&set.labels)
                .zip(&set.group)
                .map(|((s, l), &g)| Frame {
                    path: None,
                    label: l.clone(),
                    segment: g as u32,
                    time: Some(s.timestamp),
                })
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scan_set_is_a_sequence_of_one_segment_per_group() {
        use placekit_laser::{Scan, ScanGeometry};
        let g = ScanGeometry {
            beams: 2,
            start_angle: 0.0,
            angle_step: 0.1,
            max_range: 5.0,
        };
        let scan = |t| Scan::new(vec![1.0, 2.0], g, t, None).unwrap();
        let set = ScanSet {
            scans: vec![scan(0.5), scan(0.6), scan(7.0)],
            labels: vec![Some("room".into()), None, Some("corridor".into())],
            group: vec![0, 0, 1],
            groups: vec!["a".into(), "b".into()],
            skipped: Vec::new(),
        };
        let seq = Sequence::from(&set);
        let seg: Vec<u32> = seq.frames.iter().map(|f| f.segment).collect();
        assert_eq!(seg, [0, 0, 1]);
        assert_eq!(seq.frames[1].label, None);
        assert_eq!(seq.frames[2].time, Some(7.0));
        assert!(seq.frames.iter().all(|f| f.path.is_none()));
    }

    #[test]
    fn vpc_labels_floors_gaps_and_notes() {
        let text = "1/\n5\n1 2 kitchen\n4 5 transition\n-1 -1 end\n0/\n2\n1 2 bedroom\n-1 -1 end\n-1 -1 end\n\nNOTES: a) 3 - 4 ignored\n";
        let s = Sequence::parse_vpc_labels(text, Path::new("label.txt")).unwrap();
        let labels: Vec<Option<&str>> = s.frames.iter().map(|f| f.label.as_deref()).collect();
        assert_eq!(
            labels,
            vec![
                Some("kitchen"),
                Some("kitchen"),
                None,
                Some("transition"),
                Some("transition"),
                Some("bedroom"),
                Some("bedroom")
            ]
        );
        assert_eq!(s.frames[5].segment, 1);
    }

    #[test]
    fn vpc_labels_errors_name_the_line() {
        let e = Sequence::parse_vpc_labels("1/\n5\n1 9 kitchen\n", Path::new("h/label.txt"))
            .unwrap_err();
        assert!(e.to_string().contains("h/label.txt:3"), "{e}");
        let e =
            Sequence::parse_vpc_labels("1/\n5\n1 2 kitchen\n-1 -1 end\n", Path::new("label.txt"))
                .unwrap_err();
        assert!(e.to_string().contains("truncated"), "{e}");
        let e =
            Sequence::parse_vpc_labels("1/\n5\n1 2 kitchen\n", Path::new("label.txt")).unwrap_err();
        assert!(e.to_string().contains("not closed"), "{e}");
        let e = Sequence::parse_vpc_labels(
            "1/\n4000000000\n1 2 kitchen\n-1 -1 end\n-1 -1 end\n",
            Path::new("label.txt"),
        )
        .unwrap_err();
        assert!(
            e.to_string().contains("label.txt:2: 4000000000 frames"),
            "{e}"
        );
        let e = Sequence::parse_vpc_labels(
            "1/\n9\n1 5 kitchen\n4 9 bedroom\n-1 -1 end\n-1 -1 end\n",
            Path::new("label.txt"),
        )
        .unwrap_err();
        assert!(
            e.to_string()
                .contains("label.txt:4: range 4..9 overlaps an earlier one at frame 4 (`kitchen`)"),
            "{e}"
        );
    }

    #[test]
    fn paths_relative_to_a_folder() {
        let r = |p: &str, d: &str| relative_path(Path::new(p), Path::new(d));
        assert_eq!(
            r("/data/rooms6/test/a.jpg", "/data/tours"),
            Path::new("../rooms6/test/a.jpg")
        );
        assert_eq!(r("/data/x/a.jpg", "/data/x"), Path::new("a.jpg"));
        assert_eq!(r("/a.jpg", "/u/v"), Path::new("../../a.jpg"));
    }

    #[test]
    fn csv_rows_need_a_label_column_and_at_most_a_segment_and_a_time() {
        let parse = |t: &str| Sequence::parse_csv(t, Path::new("."), Path::new("s.csv"));
        assert!(parse("a.jpg,kitchen\nb.jpg,,1\n").is_ok());
        for bad in ["a.jpg\n", "a.jpg,kitchen,0,1.5,extra\n"] {
            let e = parse(bad).unwrap_err().to_string();
            assert!(
                e.contains("s.csv:1: expected `path,label[,segment[,time]]`"),
                "{e}"
            );
        }
        for bad in ["a.jpg,k,0,soon\n", "a.jpg,k,0,NaN\n", "a.jpg,k,0,inf\n"] {
            let e = parse(bad).unwrap_err().to_string();
            assert!(e.contains("s.csv:1: time `"), "{e}");
        }
    }

    #[test]
    fn cuts_add_segments() {
        let mut s = Sequence::of_images(&[PathBuf::from("a.jpg"), PathBuf::from("b.jpg")]).unwrap();
        s.frames.extend(s.frames.clone());
        s.frames[2].segment = 7;
        s.frames[3].segment = 7;
        let cut = s.cut_at(&[false, true, false, false]);
        let segs: Vec<u32> = cut.frames.iter().map(|f| f.segment).collect();
        assert_eq!(segs, [0, 1, 2, 2]);
        assert_eq!(cut.segments(), vec![0..1, 1..2, 2..4]);
    }

    #[test]
    fn timed_csv_round_trips_its_times_bit_for_bit() {
        let s = Sequence::parse_csv(
            "a.jpg,kitchen,0,0.1\nb.jpg,,0,1700000000.2000000477\nc.jpg,bath,1\n",
            Path::new("/d"),
            Path::new("t.csv"),
        )
        .unwrap();
        assert_eq!(s.frames[0].time, Some(0.1));
        assert_eq!(s.frames[2].time, None);
        let text = s.to_csv().unwrap();
        assert!(text.starts_with("path,label,segment,time\n"), "{text}");
        let back = Sequence::parse_csv(&text, Path::new("/e"), Path::new("u.csv")).unwrap();
        assert_eq!(back, s);
    }

    #[test]
    fn cold_lists_need_numeric_rising_times_and_images() {
        let parse = |t: &str| {
            Sequence::parse_cold_places(t, Path::new("."), Path::new("places.lst"))
                .unwrap_err()
                .to_string()
        };
        assert!(parse("tabc_x0_y0_a0.jpeg CR-A\n").contains("places.lst:1: time stamp `abc`"));
        assert!(parse("t5.0_x0_y0_a0.jpeg CR-A\nt4.0_x0_y0_a0.jpeg CR-A\n")
            .contains("places.lst:2: time goes backwards"));
        assert!(parse("\n\n").contains("no images"));
        assert!(parse("image.jpeg CR-A\n").contains("not a COLD image name"));
    }

    #[test]
    fn csv_with_header_relative_paths_segments_and_round_trip() {
        let s = Sequence::parse_csv(
            "path,label\na.jpg,kitchen\n/abs/b.jpg,\nc.png,bedroom,3\n",
            Path::new("/data"),
            Path::new("x.csv"),
        )
        .unwrap();
        assert_eq!(s.frames.len(), 3);
        assert_eq!(s.frames[0].path.as_deref(), Some(Path::new("/data/a.jpg")));
        assert_eq!(s.frames[1].path.as_deref(), Some(Path::new("/abs/b.jpg")));
        assert_eq!(s.frames[1].label, None);
        assert_eq!(s.frames[2].segment, 3);
        let back = Sequence::parse_csv(
            &s.to_csv().unwrap(),
            Path::new("/elsewhere"),
            Path::new("y.csv"),
        )
        .unwrap();
        assert_eq!(back, s);
        let e = Sequence::parse_csv("a.jpg,k,notanumber\n", Path::new("."), Path::new("x.csv"))
            .unwrap_err();
        assert!(e.to_string().contains("x.csv:1"), "{e}");
    }

    #[test]
    fn cold_places_parse_times() {
        let s = Sequence::parse_cold_places(
            "t1152886489.631946_x0.2_y0.0_a0.0.jpeg CR-A\nt1152886489.835959_x0.2_y0.0_a0.0.jpeg PA\n",
            Path::new("/seq/localization"),
            Path::new("places.lst"),
        )
        .unwrap();
        assert_eq!(s.frames[1].label.as_deref(), Some("PA"));
        assert!((s.frames[0].time.unwrap() - 1152886489.631946).abs() < 1e-6);
        assert!(Sequence::parse_cold_places(
            "just-one-field\n",
            Path::new("."),
            Path::new("p.lst")
        )
        .is_err());
    }
}
