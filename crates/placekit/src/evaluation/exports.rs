//! What an evaluation writes beside its [`Outcome`]: JSON files, and the report pieces shared
//! by its protocols (a test's table, a run's two reports).

use std::path::{Path, PathBuf};

use placekit_core::{Error, Result};
use placekit_eval::metrics::Report;
use placekit_eval::report::{Outcome, Section};
use serde::Serialize;

use super::{EvalRequest, RunCalibration};
use crate::experiment::SmoothedRun;

/// `value` as the protocol's JSON report: kept in `out` (Python's dict) and, with `--json`,
/// written there (atomically), pretty-printed.
pub(super) fn export_json<T: Serialize>(
    out: &mut Outcome,
    r: &EvalRequest,
    value: &T,
) -> Result<()> {
    let mut text = serde_json::to_string_pretty(value)
        .map_err(|e| Error::InvalidData(format!("cannot write JSON: {e}")))?;
    text.push('\n');
    let written = match &r.json {
        Some(path) => placekit_core::fsio::write_atomic(path, text.as_bytes()),
        None => Ok(()),
    };
    out.set_json(text);
    written
}

/// `dir/name.png` -> `dir/name-3.png`.
pub fn numbered(p: &Path, k: usize) -> PathBuf {
    let stem = p
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let ext = p
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    p.with_file_name(format!("{stem}-{k}{ext}"))
}

/// A sequence's report: the filtered figures at the top level, the unfiltered ones nested
/// (and, smoothed offline, the forward-backward and Viterbi ones).
#[derive(Serialize)]
pub struct SequenceReport<'a> {
    /// With temporal integration.
    #[serde(flatten)]
    pub filtered: &'a Report,
    /// Frame by frame.
    pub unfiltered: &'a Report,
    /// Each frame decided by its forward-backward marginal (with `--smooth`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub smoothed: Option<Report>,
    /// The frames' classes on Viterbi's path (with `--smooth`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub viterbi: Option<Report>,
    /// How far the posteriors can be believed.
    pub calibration: &'a RunCalibration,
}

/// A run's two reports under their headings (per frame, then with temporal integration), the
/// smoothed ones when there are, the confusion matrix of one of them when `confusion` is
/// given; all written as a [`SequenceReport`] to `--json`.
pub(super) fn run_reports(
    out: &mut Outcome,
    (unfiltered_heading, unfiltered): (&str, &Report),
    (filtered_heading, filtered): (&str, &Report),
    (smoothed, calibration): (Option<&SmoothedRun>, &RunCalibration),
    confusion: Option<(&str, &Report)>,
    r: &EvalRequest,
) -> Result<()> {
    out.accuracy(unfiltered_heading, unfiltered);
    out.accuracy(filtered_heading, filtered);
    let offline = smoothed.map(|s| (s.smoothed.report(), s.viterbi.report(), s.params.p_stay));
    if let Some((s, v, p_stay)) = &offline {
        out.accuracy(
            &format!("smoothed offline (forward-backward, p_stay {p_stay})"),
            s,
        );
        out.accuracy(&format!("Viterbi path (offline, p_stay {p_stay})"), v);
    }
    out.text(calibration.text());
    if let Some((heading, report)) = confusion {
        out.text(format!("{heading}{}", report.confusion_table()));
    }
    export_json(
        out,
        r,
        &SequenceReport {
            filtered,
            unfiltered,
            smoothed: offline.as_ref().map(|o| o.0.clone()),
            viterbi: offline.map(|o| o.1),
            calibration,
        },
    )
}

/// One evaluation's table (and confusion matrix with `--confusion`), on the page under
/// `heading`; its JSON written.
pub(super) fn test_report(
    out: &mut Outcome,
    report: &Report,
    r: &EvalRequest,
    heading: &str,
) -> Result<()> {
    let mut text = report.table();
    if r.confusion {
        text.push_str(&report.confusion_table());
    }
    out.section(
        text,
        Section::Accuracy {
            heading: heading.into(),
            report: report.clone(),
        },
    );
    export_json(out, r, report)
}
