//! Reading and writing scan logs: CARMEN logs ([`carmen`]), the Domestic Rooms row format
//! ([`dr`]) and per-scan label files ([`labels`]).
//!
//! Every reader names the file and the 1-based line of a line it cannot use. By default such a
//! line is an error; with [`ReadOptions::lenient`] it is skipped and reported in the result's
//! `skipped` list, so the caller can say how many lines were dropped. Files ending in `.gz`
//! are decompressed transparently.

pub mod carmen;
pub mod dr;
pub mod labels;
mod text_fields;

pub(crate) use text_fields::{split_fields, LogNumber};

use std::path::Path;

use placekit_core::{Error, Result};

/// How readers treat lines they cannot use.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ReadOptions {
    /// Skip (and report) bad lines instead of failing. By default, off.
    pub lenient: bool,
}

/// A line a lenient reader skipped.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SkippedLine {
    /// 1-based line number.
    pub line: usize,
    /// Why it was skipped.
    pub message: String,
}

/// Reads a text file, gunzipping it when its name ends in `.gz`, within the bound of a log
/// ([`placekit_core::bounded_read::LOG`], after decompression).
pub fn read_text(path: &Path) -> Result<String> {
    use placekit_core::bounded_read::{read_text, read_text_from, LOG};
    let gz = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("gz"));
    if gz {
        let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
        let expected = gzip_stated_size(path);
        let input = flate2::read::MultiGzDecoder::new(file);
        read_text_from(path, input, LOG, expected)
    } else {
        read_text(path, LOG)
    }
}

/// What a gzip file says it inflates to: its last member's ISIZE (the last 4 bytes), at most
/// 1032 times the compressed size (deflate's largest ratio), for reserving the text's buffer
/// once (a hint read through a handle of its own; `None` when the file cannot be measured).
fn gzip_stated_size(path: &Path) -> Option<u64> {
    use std::io::{Read as _, Seek as _, SeekFrom};
    let mut file = std::fs::File::open(path).ok()?;
    let compressed = file.metadata().ok().filter(|m| m.is_file())?.len();
    if compressed < 18 {
        return None;
    }
    let mut isize = [0u8; 4];
    file.seek(SeekFrom::End(-4)).ok()?;
    file.read_exact(&mut isize).ok()?;
    Some(u64::from(u32::from_le_bytes(isize)).min(compressed.saturating_mul(1032)))
}

/// Writes text to `path` atomically, gzipped when the name ends in `.gz`.
pub fn write_text(path: &Path, text: &str) -> Result<()> {
    let gz = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("gz"));
    if gz {
        use std::io::Write as _;
        let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
        enc.write_all(text.as_bytes())
            .and_then(|_| enc.finish())
            .map_err(|e| Error::io(path, e))
            .and_then(|bytes| placekit_core::fsio::write_atomic(path, &bytes))
    } else {
        placekit_core::fsio::write_atomic(path, text.as_bytes())
    }
}

/// Collects per-line failures: an error at once, or a skipped line in lenient mode.
pub(crate) struct LineErrors<'a> {
    path: &'a Path,
    options: ReadOptions,
    pub(crate) skipped: Vec<SkippedLine>,
}

impl<'a> LineErrors<'a> {
    pub(crate) fn new(path: &'a Path, options: ReadOptions) -> Self {
        LineErrors {
            path,
            options,
            skipped: Vec::new(),
        }
    }

    /// `Ok(Some(v))` for a good line, `Ok(None)` for a skipped bad line, `Err` otherwise.
    pub(crate) fn check<T>(
        &mut self,
        line: usize,
        parsed: std::result::Result<T, String>,
    ) -> Result<Option<T>> {
        match parsed {
            Ok(v) => Ok(Some(v)),
            Err(message) if self.options.lenient => {
                let message = placekit_core::cut_message(message);
                self.skipped.push(SkippedLine { line, message });
                Ok(None)
            }
            Err(message) => Err(Error::dataset(self.path, Some(line), message)),
        }
    }
}

/// The `n` ranges from field `first` on.
pub(crate) fn ranges(
    fields: &[&str],
    first: usize,
    n: usize,
) -> std::result::Result<Vec<f32>, String> {
    let mut out = Vec::with_capacity(n.min(fields.len().saturating_sub(first)));
    for k in first..first + n {
        out.push(field::<f32>(fields, k, "a range")?);
    }
    Ok(out)
}

/// A scan of a log line, its refusal (NaN or negative ranges, bad geometry) as the line's
/// message.
pub(crate) fn scan_from(
    ranges: Vec<f32>,
    geometry: crate::scan::ScanGeometry,
    timestamp: f64,
    pose: crate::scan::Pose,
) -> std::result::Result<crate::scan::Scan, String> {
    crate::scan::Scan::new(ranges, geometry, timestamp, Some(pose)).map_err(|e| match e {
        Error::InvalidData(m) => m,
        other => other.to_string(),
    })
}

pub(crate) use crate::scan::finite_time;

/// Parses field `i` of `fields` as a number, naming it in the error.
pub(crate) fn field<T: LogNumber>(
    fields: &[&str],
    i: usize,
    what: &str,
) -> std::result::Result<T, String> {
    let f = fields
        .get(i)
        .ok_or_else(|| format!("line ends before {what} (field {})", i + 1))?;
    T::parse_field(f).ok_or_else(|| format!("{what} `{f}` (field {}) is not a number", i + 1))
}
