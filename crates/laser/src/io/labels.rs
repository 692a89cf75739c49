//! Place labels attached to scans by time stamp, as in
//! `../shared/data/laser/carmen/freiburg-079-place-labels.csv`: a CSV file with the header
//! `logger_timestamp,label` and one row per labelled scan.
//!
//! A scan takes the label of the row whose time stamp is nearest to its own, if that row is
//! within [`MATCH_TOLERANCE`] seconds; otherwise it stays unlabelled (and is not scored).

use std::path::Path;

use placekit_core::{Error, Result};

use super::{field, finite_time, read_text, LineErrors, ReadOptions, SkippedLine};
use crate::scan::Scan;

/// The largest time difference (seconds) between a scan and the label row it takes: the label
/// files print time stamps to 6 significant digits, so 1 ms is generous for logs whose scans
/// come 0.2 s apart.
pub const MATCH_TOLERANCE: f64 = 1e-3;

/// Labels by time stamp, sorted by time.
#[derive(Clone, Debug, Default)]
pub struct TimedLabels {
    /// (time stamp, label) in increasing time.
    pub rows: Vec<(f64, String)>,
    /// Lines a lenient read skipped.
    pub skipped: Vec<SkippedLine>,
}

impl TimedLabels {
    /// Reads a label file.
    pub fn read(path: &Path, options: ReadOptions) -> Result<TimedLabels> {
        TimedLabels::parse(&read_text(path)?, path, options)
    }

    /// Parses label rows; `path` names the file in errors.
    pub fn parse(text: &str, path: &Path, options: ReadOptions) -> Result<TimedLabels> {
        let mut errors = LineErrors::new(path, options);
        let mut rows = Vec::new();
        for (i, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty()
                || line.starts_with('#')
                || (i == 0 && line.starts_with("logger_timestamp"))
            {
                continue;
            }
            let parsed = (|| {
                let f: Vec<&str> = line.split(',').map(str::trim).collect();
                if f.len() != 2 {
                    return Err(format!(
                        "expected `timestamp,label`, found {} fields",
                        f.len()
                    ));
                }
                let t = finite_time(field(&f, 0, "the time stamp")?)?;
                if f[1].is_empty() {
                    return Err("empty label".into());
                }
                Ok((t, f[1].to_string()))
            })();
            if let Some(row) = errors.check(i + 1, parsed)? {
                rows.push(row);
            }
        }
        if rows.is_empty() {
            return Err(Error::dataset(path, None, "no labels in this file"));
        }
        rows.sort_by(|a, b| a.0.total_cmp(&b.0));
        Ok(TimedLabels {
            rows,
            skipped: errors.skipped,
        })
    }

    /// The label nearest in time to `t`, if within [`MATCH_TOLERANCE`].
    pub fn at(&self, t: f64) -> Option<&str> {
        let i = self.rows.partition_point(|(s, _)| *s < t);
        [i.checked_sub(1), Some(i)]
            .into_iter()
            .flatten()
            .filter_map(|k| self.rows.get(k))
            .map(|(s, l)| ((s - t).abs(), l))
            .filter(|(d, _)| *d <= MATCH_TOLERANCE)
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, l)| l.as_str())
    }

    /// One label (or none) per scan.
    pub fn attach(&self, scans: &[Scan]) -> Vec<Option<String>> {
        scans
            .iter()
            .map(|s| self.at(s.timestamp).map(str::to_string))
            .collect()
    }

    /// The distinct labels, sorted.
    pub fn names(&self) -> Vec<String> {
        let mut n: Vec<String> = self.rows.iter().map(|(_, l)| l.clone()).collect();
        n.sort();
        n.dedup();
        n
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_attach_by_nearest_time_within_tolerance() {
        let l = TimedLabels::parse(
            "logger_timestamp,label\n0.227623,corridor\n1.5,room\n",
            Path::new("l.csv"),
            ReadOptions::default(),
        )
        .unwrap();
        assert_eq!(l.at(0.227623), Some("corridor"));
        assert_eq!(l.at(1.5004), Some("room"));
        assert_eq!(l.at(1.0), None);
        assert_eq!(l.names(), ["corridor", "room"]);
    }

    #[test]
    fn bad_label_lines_are_named_or_skipped() {
        let text = "logger_timestamp,label\n0.1,room\nabc,room\n0.3\n0.4,\n";
        let e = TimedLabels::parse(text, Path::new("l.csv"), ReadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("l.csv:3"), "{e}");
        let l =
            TimedLabels::parse(text, Path::new("l.csv"), ReadOptions { lenient: true }).unwrap();
        assert_eq!(l.rows.len(), 1);
        assert_eq!(l.skipped.len(), 3);
        // A time stamp that cannot order frames, in the words of the logs' own check.
        for stamp in ["nan", "inf", "-inf"] {
            let text = format!("logger_timestamp,label\n0.1,room\n{stamp},room\n");
            let e = TimedLabels::parse(&text, Path::new("l.csv"), ReadOptions::default())
                .unwrap_err()
                .to_string();
            assert!(
                e.contains("l.csv:3") && e.contains("not a finite number"),
                "{e}"
            );
        }
    }
}
