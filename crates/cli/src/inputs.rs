//! What a command reads besides its model: image files and folders given as inputs, and the
//! laser logs, DR files and folders of `--laser-log` (with `--labels`, then the `--split`
//! part).

use std::path::PathBuf;

use anyhow::Result;
use placekit::eval::dataset::folder::list_images;
use placekit::eval::dataset::{Frame, ScanSet, Sequence};
use placekit::laser::io::carmen::CarmenOptions;
use placekit::laser::io::ReadOptions;

use crate::args::LaserArgs;
use crate::usage::usage;

/// Image files and folders (a folder's images in name order) as one unlabelled sequence.
pub(crate) fn frames_from_inputs(inputs: &[PathBuf]) -> Result<Sequence> {
    let mut frames = Vec::new();
    for p in inputs {
        let files = if p.is_dir() {
            list_images(p)?
        } else if p.is_file() || !p.exists() {
            vec![p.clone()]
        } else {
            return Err(usage(format!("{}: not a file or folder", p.display())));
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

/// Reads every `--laser-log` (a CARMEN log takes the next `--labels` file), then keeps the
/// `--split` part.
pub(crate) fn read_scans(logs: &[PathBuf], labels: &[PathBuf], a: &LaserArgs) -> Result<ScanSet> {
    selected(read_all(logs, labels, a)?, a)
}

/// The `--split` / `--part` part of `set` (all of it without `--split`).
pub(crate) fn selected(set: ScanSet, a: &LaserArgs) -> Result<ScanSet> {
    Ok(match &a.split {
        Some(s) => s.part(&set, a.part)?,
        None => set,
    })
}

/// Reads every log, DR file or folder of `logs`, whole, and says how many lines `--lenient`
/// skipped.
pub(crate) fn read_all(logs: &[PathBuf], labels: &[PathBuf], a: &LaserArgs) -> Result<ScanSet> {
    let options = CarmenOptions {
        read: ReadOptions { lenient: a.lenient },
        max_range: a.max_range,
    };
    let set = ScanSet::read_all(logs, labels, options)?;
    if !set.skipped.is_empty() {
        errln!(
            "placekit: skipped {} bad line(s) (--lenient); first: {}:{}: {}",
            set.skipped.len(),
            set.skipped[0].0,
            set.skipped[0].1.line,
            set.skipped[0].1.message
        );
    }
    Ok(set)
}
