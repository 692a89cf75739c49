//! Where a run's laser scans come from: CARMEN logs, DR row files or DR folders, their label
//! files, the reading options, and the part of a recording a run uses (a `--split` by pose).
//!
//! [`ScanInput`] is at the same time the CLI's laser flags (`--laser-log`, `--labels`,
//! `--max-range`, `--lenient`, `--split`, `--part`, `--scan-stride`: with the `cli` feature it
//! derives `clap::Args`) and what the library reads from, so that every command and binding
//! reads scans, and takes a part of them, the same way (issue 26: readers with their sensor,
//! one definition of each setting). The fields' doc comments are the flags' `--help` text,
//! written for a terminal (`DIR/<room_type>/<room>.txt`), hence the lint allowed.
#![allow(rustdoc::invalid_html_tags)]

use std::path::PathBuf;

use placekit_core::{Error, Result};
use placekit_eval::dataset::{PoseSplit, ScanSet, Side};
use placekit_laser::io::carmen::CarmenOptions;
use placekit_laser::io::ReadOptions;

use crate::progress::Progress;

/// The defaults the flags show (`--help`) and start from.
#[cfg(feature = "cli")]
fn d() -> ScanInput {
    ScanInput::default()
}

/// Laser scans: logs, DR files or DR folders, and label files.
#[derive(Debug, Clone)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct ScanInput {
    /// Laser data: a CARMEN log (.log, .log.gz), a DR row file, or a DR folder
    /// (DIR/<room_type>/<room>.txt). Repeat it for several.
    #[cfg_attr(feature = "cli", arg(long))]
    pub laser_log: Vec<PathBuf>,
    /// Per-scan labels by time stamp (CSV logger_timestamp,label) for the CARMEN logs, in
    /// the order of --laser-log.
    #[cfg_attr(feature = "cli", arg(long))]
    pub labels: Vec<PathBuf>,
    /// Readings at or beyond this range (metres) are no-returns [default: the log's
    /// robot_front_laser_max, else 81.9].
    #[cfg_attr(feature = "cli", arg(long))]
    pub max_range: Option<f32>,
    /// Skip bad lines of logs and label files, training images that cannot be read and the
    /// damaged chunks of a bag (and say how many), instead of failing.
    #[cfg_attr(feature = "cli", arg(long))]
    pub lenient: bool,
    /// Use only the scans whose pose lies on one side of a line: AXIS:VALUE with AXIS x or y
    /// and VALUE a coordinate in metres or `median`; with --part.
    #[cfg_attr(feature = "cli", arg(long))]
    pub split: Option<PoseSplit>,
    /// With --split: below (coordinate < VALUE) or above.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().part))]
    pub part: Side,
    /// Train on every n-th labelled scan (consecutive scans at 10 Hz are nearly the same).
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().scan_stride))]
    pub scan_stride: usize,
}

impl Default for ScanInput {
    /// No data; the part below a split; every scan.
    fn default() -> Self {
        ScanInput {
            laser_log: Vec::new(),
            labels: Vec::new(),
            max_range: None,
            lenient: false,
            split: None,
            part: Side::Below,
            scan_stride: 1,
        }
    }
}

impl ScanInput {
    /// Whether any laser data was given (the run is then over scans).
    pub fn is_given(&self) -> bool {
        !self.laser_log.is_empty()
    }

    /// Every `laser_log` (a CARMEN log takes the next `labels` file), then the `split` part.
    pub fn read(&self, progress: &dyn Progress) -> Result<ScanSet> {
        self.selected(self.read_whole(&self.laser_log, &self.labels, progress)?)
    }

    /// The `split` / `part` part of `set` (all of it without a split).
    pub fn selected(&self, set: ScanSet) -> Result<ScanSet> {
        match &self.split {
            Some(s) => s.part(&set, self.part),
            None => Ok(set),
        }
    }

    /// Every log, DR file or folder of `logs` (with `labels`), whole, with these reading
    /// options; the lines `lenient` skipped are noted (how many, and the first).
    pub fn read_whole(
        &self,
        logs: &[PathBuf],
        labels: &[PathBuf],
        progress: &dyn Progress,
    ) -> Result<ScanSet> {
        self.check()?;
        let options = CarmenOptions {
            read: ReadOptions {
                lenient: self.lenient,
            },
            max_range: self.max_range,
        };
        let set = ScanSet::read_all(logs, labels, options)?;
        if let Some((file, first)) = set.skipped.first() {
            progress.note(&format!(
                "skipped {} bad line(s) (--lenient); first: {file}:{}: {}",
                set.skipped.len(),
                first.line,
                first.message
            ));
        }
        Ok(set)
    }

    /// The reading options' own checks (before any file is read): a finite positive range
    /// limit and a stride of at least 1 (`--scan-stride 0` used to mean 1, `--max-range nan`
    /// was taken as given, silently; issue 29).
    pub fn check(&self) -> Result<()> {
        if let Some(r) = self.max_range.filter(|r| !(r.is_finite() && *r > 0.0)) {
            // NaN, 0 or below made every reading a no-return, silently.
            return Err(Error::param(
                "max-range",
                format!("{r}: metres, finite and > 0"),
            ));
        }
        if self.scan_stride == 0 {
            return Err(Error::param(
                "scan-stride",
                "0: train on every n-th labelled scan, n >= 1",
            ));
        }
        Ok(())
    }

    /// The training stride, at least 1.
    pub fn stride(&self) -> usize {
        self.scan_stride.max(1)
    }

    /// The stride in words: `every scan`, `every 3rd scan`.
    pub fn stride_words(&self) -> String {
        let n = self.stride();
        let suffix = match (n % 10, n % 100) {
            (_, 11..=13) => "th",
            (1, _) => "st",
            (2, _) => "nd",
            (3, _) => "rd",
            _ => "th",
        };
        match n {
            1 => "every scan".to_string(),
            n => format!("every {n}{suffix} scan"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::progress::NoProgress;

    #[test]
    fn no_laser_data_is_a_named_error() {
        let e = ScanInput::default().read(&NoProgress).unwrap_err();
        assert!(e.to_string().contains("no laser data"), "{e}");
    }

    #[test]
    fn a_zero_stride_is_refused_before_reading_and_strides_read_as_words() {
        let zero = ScanInput {
            laser_log: vec!["/nonexistent.log".into()],
            scan_stride: 0,
            ..ScanInput::default()
        };
        for r in [f32::NAN, 0.0, -1.0, f32::INFINITY] {
            let e = ScanInput {
                max_range: Some(r),
                ..zero.clone()
            }
            .read(&NoProgress)
            .unwrap_err();
            assert!(
                matches!(
                    e,
                    Error::InvalidParameter {
                        name: "max-range",
                        ..
                    }
                ),
                "{e}"
            );
        }
        let e = zero.read(&NoProgress).unwrap_err();
        assert!(
            matches!(
                e,
                Error::InvalidParameter {
                    name: "scan-stride",
                    ..
                }
            ),
            "{e}"
        );
        let words = |n| {
            ScanInput {
                scan_stride: n,
                ..ScanInput::default()
            }
            .stride_words()
        };
        assert_eq!(
            [1, 2, 3, 4, 11, 12, 13, 21, 22, 101].map(words),
            [
                "every scan",
                "every 2nd scan",
                "every 3rd scan",
                "every 4th scan",
                "every 11th scan",
                "every 12th scan",
                "every 13th scan",
                "every 21st scan",
                "every 22nd scan",
                "every 101st scan"
            ]
            .map(String::from)
        );
    }
}
