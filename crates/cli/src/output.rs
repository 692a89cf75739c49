//! How results are printed: frame lines (CSV or JSON lines), reports, descriptor vectors.
//!
//! Everything goes to stdout through [`out!`] / [`outln!`], which return a write error instead of
//! panicking as `print!` does: a closed pipe (`placekit eval ... | head -1`) then ends the command
//! quietly (see `main`).

/// `print!` that returns the write error (`?`) instead of panicking on a closed stdout.
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        write!(std::io::stdout().lock(), $($arg)*)?;
    }};
}

/// `println!` that returns the write error (`?`) instead of panicking on a closed stdout.
macro_rules! outln {
    () => {{
        use std::io::Write as _;
        writeln!(std::io::stdout().lock())?;
    }};
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout().lock(), $($arg)*)?;
    }};
}

use std::io::Write;
use std::path::Path;

use anyhow::Result;
use placekit::core::ClassSet;
use placekit::eval::metrics::Report;
use placekit::eval::report::Section;
use placekit::FrameOutput;
use serde::Serialize;

use crate::args::{EvalCmd, FrameFormat};

/// Writes one line per frame: its answer (status `ok`), or why it has none (status `error`:
/// an unreadable image, a path that is not UTF-8); a JSON line names the classes of its
/// posterior arrays.
pub struct FrameWriter<W: Write> {
    out: W,
    format: FrameFormat,
    classes: ClassSet,
}

#[derive(Serialize)]
struct FrameLine<'a> {
    frame: usize,
    path: &'a str,
    status: &'static str,
    label: Option<&'a str>,
    predicted: &'a str,
    posterior: f64,
    filtered: &'a str,
    filtered_posterior: f64,
    classes: &'a [String],
    posteriors: Vec<f64>,
    filtered_posteriors: Vec<f64>,
}

#[derive(Serialize)]
struct ErrorLine<'a> {
    frame: usize,
    path: &'a str,
    status: &'static str,
    error: &'a str,
}

impl<W: Write> FrameWriter<W> {
    pub fn new(mut out: W, format: FrameFormat, classes: ClassSet) -> Result<Self> {
        if format == FrameFormat::Csv {
            writeln!(
                out,
                "frame,path,label,predicted,posterior,filtered,filtered_posterior,status"
            )?;
        }
        Ok(FrameWriter {
            out,
            format,
            classes,
        })
    }

    pub fn write(
        &mut self,
        frame: usize,
        path: &Path,
        label: Option<&str>,
        o: &FrameOutput,
    ) -> Result<()> {
        let p = path.to_string_lossy();
        match self.format {
            FrameFormat::Csv => {
                writeln!(
                    self.out,
                    "{frame},{},{},{},{:.6},{},{:.6},ok",
                    csv_field(&p),
                    csv_field(label.unwrap_or("")),
                    self.classes.name(o.predicted),
                    o.log_posterior[o.predicted].exp(),
                    self.classes.name(o.filtered),
                    o.filtered_log_posterior[o.filtered].exp()
                )?;
            }
            FrameFormat::Jsonl => {
                let line = FrameLine {
                    frame,
                    path: &p,
                    status: "ok",
                    label,
                    predicted: self.classes.name(o.predicted),
                    posterior: o.log_posterior[o.predicted].exp(),
                    filtered: self.classes.name(o.filtered),
                    filtered_posterior: o.filtered_log_posterior[o.filtered].exp(),
                    classes: self.classes.names(),
                    posteriors: o.posterior(),
                    filtered_posteriors: o.filtered_posterior(),
                };
                serde_json::to_writer(&mut self.out, &line)?;
                writeln!(self.out)?;
            }
        }
        Ok(())
    }

    /// A frame without an answer: its number, its path as given and the error.
    pub fn write_error(&mut self, frame: usize, path: &str, error: &str) -> Result<()> {
        match self.format {
            FrameFormat::Csv => writeln!(
                self.out,
                "{frame},{},,,,,,{}",
                csv_field(path),
                csv_field(&format!("error: {error}"))
            )?,
            FrameFormat::Jsonl => {
                let line = ErrorLine {
                    frame,
                    path,
                    status: "error",
                    error,
                };
                serde_json::to_writer(&mut self.out, &line)?;
                writeln!(self.out)?;
            }
        }
        Ok(())
    }

    pub fn flush(&mut self) -> Result<()> {
        self.out.flush()?;
        Ok(())
    }
}

/// Prints the first 10 of `notes` on stderr, then how many more there are (`... and N
/// more{what}`).
pub fn print_notes<T: std::fmt::Display>(notes: impl IntoIterator<Item = T>, what: &str) {
    let mut n = 0;
    for note in notes {
        if n < 10 {
            eprintln!("placekit: {note}");
        }
        n += 1;
    }
    if n > 10 {
        eprintln!("placekit: ... and {} more{what}", n - 10);
    }
}

/// `s` as one CSV field (quoted when it holds a comma, a quote or a newline).
pub fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// A sequence's report: the filtered figures at the top level, the unfiltered ones nested.
#[derive(Serialize)]
pub struct SequenceReport<'a> {
    #[serde(flatten)]
    pub filtered: &'a Report,
    pub unfiltered: &'a Report,
}

/// Prints a run's two reports under their headings (per frame, then with temporal
/// integration), the confusion matrix of one of them when `confusion` is given, writes both
/// as a [`SequenceReport`] to `c.json`, and records both for `placekit report`.
pub fn print_run_reports(
    (unfiltered_heading, unfiltered): (&str, &Report),
    (filtered_heading, filtered): (&str, &Report),
    confusion: Option<(&str, &Report)>,
    c: &EvalCmd,
) -> Result<()> {
    outln!("{unfiltered_heading}");
    out!("{}", unfiltered.table());
    outln!("{filtered_heading}");
    out!("{}", filtered.table());
    if let Some((heading, r)) = confusion {
        out!("{heading}");
        out!("{}", r.confusion_table());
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
    for (heading, r) in [
        (unfiltered_heading, unfiltered),
        (filtered_heading, filtered),
    ] {
        c.record.section(|| Section::Accuracy {
            heading: heading.trim_end_matches(':').into(),
            report: r.clone(),
        });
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
