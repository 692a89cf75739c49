//! How results are printed: frame lines (CSV or JSON lines), reports, descriptor vectors.
//!
//! Everything goes to stdout through [`out!`] / [`outln!`], which return a write error instead of
//! panicking as `print!` does: a closed pipe (`placekit eval ... | head -1`) then ends the command
//! quietly (see `main`).

/// `print!` that returns the write error (`?`) instead of panicking on a closed stdout.
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let mut o = $crate::output::stdout();
        write!(o, $($arg)*)?;
        o.flush()?;
    }};
}

/// `eprintln!` that never panics: with stderr closed, full or piped into a reader that
/// exited, the message is lost but the command goes on and keeps its exit code (issue 29,
/// class 2). Every message of the CLI to stderr goes through it.
macro_rules! errln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr().lock(), $($arg)*);
    }};
}

/// `println!` that returns the write error (`?`) instead of panicking on a closed stdout.
macro_rules! outln {
    () => {{
        use std::io::Write as _;
        let mut o = $crate::output::stdout();
        writeln!(o)?;
        o.flush()?;
    }};
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let mut o = $crate::output::stdout();
        writeln!(o, $($arg)*)?;
        o.flush()?;
    }};
}

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::Result;
use placekit::core::ClassSet;
use placekit::eval::dataset::Sequence;
use placekit::eval::metrics::Report;
use placekit::eval::report::{Outcome, Section};
use placekit::temporal::ChangePointParams;
use placekit::window_sweep::{window_sweep, SweepSettings};
use placekit::Model;
use serde::Serialize;

use crate::args::EvalCmd;
pub use placekit::frame_lines::{csv_field, FrameFormat, FrameWriter};

/// Standard output, buffered, whose errors say they are standard output's: a full disk under
/// `> file` reads `stdout: No space left on device`, not a bare OS message (issue 29). The
/// error keeps its kind, so a closed pipe still ends the command quietly. Every write of the
/// CLI to stdout goes through it (`out!`, `outln!`, [`frame_writer`], `describe`).
pub struct Stdout(std::io::BufWriter<std::io::StdoutLock<'static>>);

/// Standard output for one command's results (flushed when dropped, or by `flush`).
pub fn stdout() -> Stdout {
    Stdout(std::io::BufWriter::new(std::io::stdout().lock()))
}

fn named(e: std::io::Error) -> std::io::Error {
    std::io::Error::new(e.kind(), format!("stdout: {e}"))
}

impl Write for Stdout {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0.write(buf).map_err(named)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.0.flush().map_err(named)
    }
}

impl Drop for Stdout {
    fn drop(&mut self) {
        // An error here was (or will be) reported by the write or flush that met it.
        let _ = self.0.flush();
    }
}

/// A writer of `classify`'s lines to standard output, buffered.
pub fn frame_writer(format: FrameFormat, classes: ClassSet) -> Result<FrameWriter<Stdout>> {
    Ok(FrameWriter::new(stdout(), format, classes)?)
}

/// Prints the first 10 of `notes` on stderr, then how many more there are (`... and N
/// more{what}`).
pub fn print_notes<T: std::fmt::Display>(notes: impl IntoIterator<Item = T>, what: &str) {
    let mut n = 0;
    for note in notes {
        if n < 10 {
            errln!("placekit: {note}");
        }
        n += 1;
    }
    if n > 10 {
        errln!("placekit: ... and {} more{what}", n - 10);
    }
}

/// A sequence's report: the filtered figures at the top level, the unfiltered ones nested.
#[derive(Serialize)]
pub struct SequenceReport<'a> {
    #[serde(flatten)]
    pub filtered: &'a Report,
    pub unfiltered: &'a Report,
}

/// A run's two reports under their headings (per frame, then with temporal integration), the
/// confusion matrix of one of them when `confusion` is given; both written as a
/// [`SequenceReport`] to `c.json`.
pub fn run_reports(
    out: &mut Outcome,
    (unfiltered_heading, unfiltered): (&str, &Report),
    (filtered_heading, filtered): (&str, &Report),
    confusion: Option<(&str, &Report)>,
    c: &EvalCmd,
) -> Result<()> {
    out.accuracy(unfiltered_heading, unfiltered);
    out.accuracy(filtered_heading, filtered);
    if let Some((heading, r)) = confusion {
        out.text(format!("{heading}{}", r.confusion_table()));
    }
    if let Some(j) = &c.json {
        write_json(
            j,
            &SequenceReport {
                filtered,
                unfiltered,
            },
        )?;
    }
    Ok(())
}

/// Writes `value` as pretty JSON to `path` (atomically).
pub fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<()> {
    let mut s = serde_json::to_string_pretty(value)?;
    s.push('\n');
    placekit::core::fsio::write_atomic(path, s.as_bytes())?;
    Ok(())
}

/// Accuracy against the window length for each reset mode, on one evidence pass per sequence.
pub(crate) fn sweep_sequences(
    out: &mut Outcome,
    model: &Model,
    c: &EvalCmd,
    evidence: Vec<(Sequence, Vec<Vec<f64>>)>,
) -> Result<()> {
    let settings = SweepSettings {
        lengths: c.sweep_window.clone(),
        resets: c.sweep_reset.clone(),
        cusum: ChangePointParams {
            drift: c.train.settings.temporal.cusum_drift,
            threshold: c.train.settings.temporal.cusum_threshold,
        },
    };
    let r = window_sweep(model, &evidence, &settings, c.classes.classes.as_deref())?;
    let section = r.section();
    if let (
        Some(p),
        Section::Sweep {
            heading,
            x_label,
            ticks,
            series,
        },
    ) = (&c.plot, &section)
    {
        placekit::eval::plot::lines(p, heading, x_label, ticks, series)?;
    }
    out.section(r.table(evidence.len()), section);
    if let Some(j) = &c.json {
        let mut v = serde_json::to_value(&r)?;
        v["sequences"] = serde_json::json!(c.sequence);
        write_json(j, &v)?;
    }
    Ok(())
}

/// `dir/name.png` -> `dir/name-3.png`.
pub(crate) fn numbered(p: &Path, k: usize) -> PathBuf {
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

/// One evaluation's table (and confusion matrix with `--confusion`), on the page under
/// `heading`; its JSON written.
pub(crate) fn test_report(
    out: &mut Outcome,
    r: &placekit::eval::metrics::Report,
    c: &EvalCmd,
    heading: &str,
) -> Result<()> {
    let mut text = r.table();
    if c.confusion {
        text.push_str(&r.confusion_table());
    }
    out.section(
        text,
        Section::Accuracy {
            heading: heading.into(),
            report: r.clone(),
        },
    );
    if let Some(j) = &c.json {
        write_json(j, r)?;
    }
    Ok(())
}
