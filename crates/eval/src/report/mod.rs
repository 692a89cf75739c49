//! The report of a run as one self-contained HTML page (`placekit report`): the accuracy
//! tables, a confusion heatmap, the truth-against-prediction timeline (VPC, Wu et al. 2009,
//! Fig. 4), the accuracy against the window length L (Temporal Bag-of-Words, Guillaume et
//! al. 2011, Figs. 2 and 4), the model's description, and the command and version that made
//! it. Figures are inline SVG and the style is inline: the file is viewed with no network and
//! nothing beside it.

mod confusion;
mod html;
mod outcome;
mod text_table;

use std::fmt::Write as _;
use std::path::Path;
use std::time::SystemTime;

use placekit_core::fsio::write_atomic;
use placekit_core::Result;

pub use confusion::confusion_svg;
pub use html::escape;
pub use outcome::Outcome;
pub use text_table::text_table;

use crate::metrics::Report;
use crate::plot::{lines_svg, timeline_svg, Track};
use crate::protocol::GroupedReport;

/// One part of a report, under its own heading.
#[derive(Clone, Debug, PartialEq)]
pub enum Section {
    /// One evaluation: the mean class and overall accuracy, the per-class table and the
    /// confusion heatmap.
    Accuracy {
        /// Heading.
        heading: String,
        /// The evaluation.
        report: Report,
    },
    /// A protocol over groups (homes, sequences): class x group accuracies, the means, and the
    /// summed confusion heatmap.
    Grouped {
        /// Heading.
        heading: String,
        /// The protocol's report.
        report: GroupedReport,
    },
    /// Ground truth and predictions over frame time, one bar per track.
    Timeline {
        /// Heading.
        heading: String,
        /// Class names (colour order).
        classes: Vec<String>,
        /// The bars.
        tracks: Vec<Track>,
    },
    /// Accuracy (fractions) against a categorical x axis, one line per series, with the
    /// numbers as a table too.
    Sweep {
        /// Heading.
        heading: String,
        /// The x axis' name.
        x_label: String,
        /// The x axis' values.
        ticks: Vec<String>,
        /// (name, one accuracy per tick).
        series: Vec<(String, Vec<f64>)>,
    },
    /// Any other table (plain-text cells).
    Table {
        /// Heading.
        heading: String,
        /// Column names.
        header: Vec<String>,
        /// Rows.
        rows: Vec<Vec<String>>,
    },
    /// Preformatted text (e.g. a protocol's own text table).
    Text {
        /// Heading.
        heading: String,
        /// The text, shown as is.
        text: String,
    },
}

/// A run's report: what made it, the model, and its sections in order.
#[derive(Clone, Debug, PartialEq)]
pub struct RunReport {
    /// The page's title.
    pub title: String,
    /// The command line that made the run (program name first).
    pub command: Vec<String>,
    /// The placekit version that made it.
    pub version: String,
    /// When the report was made.
    pub created: SystemTime,
    /// The model's description (`describe-model`'s text), or the training configuration of a
    /// protocol that trains its own models.
    pub model: Option<String>,
    /// The sections, in order.
    pub sections: Vec<Section>,
}

impl RunReport {
    /// An empty report of `command`, made now by this placekit version.
    pub fn new(title: impl Into<String>, command: Vec<String>) -> Self {
        RunReport {
            title: title.into(),
            command,
            version: env!("CARGO_PKG_VERSION").to_string(),
            created: SystemTime::now(),
            model: None,
            sections: Vec::new(),
        }
    }

    /// The page.
    pub fn to_html(&self) -> Result<String> {
        let mut body = String::new();
        for s in &self.sections {
            section(&mut body, s)?;
        }
        if let Some(m) = &self.model {
            let _ = write!(
                body,
                "<section>\n<h2>Model</h2>\n<pre>{}</pre>\n</section>\n",
                escape(m.trim_end())
            );
        }
        let meta = [
            format!(
                "command: <code>{}</code>",
                escape(&shell_words(&self.command))
            ),
            format!(
                "placekit {} · written {}",
                escape(&self.version),
                utc_minutes(self.created)
            ),
        ];
        Ok(html::page(&self.title, &meta, &body))
    }

    /// Writes the page to `path` (atomically).
    pub fn write(&self, path: &Path) -> Result<()> {
        write_atomic(path, self.to_html()?.as_bytes())
    }
}

fn pct(a: f64) -> String {
    format!("{:.2}%", 100.0 * a)
}

fn pct_or_dash(a: Option<f64>) -> String {
    a.map(pct).unwrap_or_else(|| "-".into())
}

fn figure(body: &mut String, svg: &str, caption: &str) {
    let _ = write!(
        body,
        "<figure>\n{svg}\n<figcaption>{}</figcaption>\n</figure>\n",
        escape(caption)
    );
}

fn section(body: &mut String, s: &Section) -> Result<()> {
    let heading = match s {
        Section::Accuracy { heading, .. }
        | Section::Grouped { heading, .. }
        | Section::Timeline { heading, .. }
        | Section::Sweep { heading, .. }
        | Section::Table { heading, .. }
        | Section::Text { heading, .. } => heading,
    };
    let _ = write!(body, "<section>\n<h2>{}</h2>\n", escape(heading));
    match s {
        Section::Accuracy { report, .. } => {
            let _ = writeln!(
                body,
                "<p class=\"summary\">mean class accuracy <b>{}</b> · overall accuracy {} · {} frames</p>",
                pct(report.mean_class_accuracy),
                pct(report.overall_accuracy),
                report.frames
            );
            let rows: Vec<Vec<String>> = report
                .classes
                .iter()
                .map(|c| {
                    let score = report.per_class.get(c);
                    vec![
                        c.clone(),
                        pct_or_dash(score.and_then(|s| s.accuracy)),
                        score.map(|s| s.count).unwrap_or(0).to_string(),
                    ]
                })
                .collect();
            body.push_str(&html::table(
                &["class".into(), "accuracy".into(), "frames".into()],
                &rows,
            ));
            figure(
                body,
                &confusion_svg(&report.classes, &report.confusion),
                "confusion matrix",
            );
        }
        Section::Grouped { report, .. } => {
            let _ = writeln!(
                body,
                "<p class=\"summary\">mean over {} groups of each group's mean class accuracy <b>{}</b> · of the overall accuracy {} · {} frames</p>",
                report.groups.len(),
                pct(report.mean_class_accuracy),
                pct(report.overall_accuracy),
                report.frames
            );
            let mut header = vec!["class".to_string()];
            header.extend(report.groups.keys().cloned());
            header.push("average".into());
            let mut rows: Vec<Vec<String>> = report
                .classes
                .iter()
                .map(|c| {
                    let mut row = vec![c.clone()];
                    row.extend(
                        report
                            .groups
                            .values()
                            .map(|g| pct_or_dash(g.per_class.get(c).and_then(|s| s.accuracy))),
                    );
                    row.push(pct_or_dash(
                        report.per_class.get(c).and_then(|s| s.accuracy),
                    ));
                    row
                })
                .collect();
            let mut mean = vec!["mean class accuracy".to_string()];
            mean.extend(report.groups.values().map(|g| pct(g.mean_class_accuracy)));
            mean.push(pct(report.mean_class_accuracy));
            rows.push(mean);
            body.push_str(&html::table(&header, &rows));
            figure(
                body,
                &confusion_svg(&report.classes, &report.confusion),
                "confusion matrix summed over the groups",
            );
        }
        Section::Timeline {
            heading,
            classes,
            tracks,
        } => {
            let svg = timeline_svg(classes, tracks, heading)?;
            figure(
                body,
                &svg,
                "one bar per track, one colour per class, grey: frames of no evaluated class",
            );
        }
        Section::Sweep {
            heading,
            x_label,
            ticks,
            series,
        } => {
            figure(body, &lines_svg(heading, x_label, ticks, series)?, x_label);
            let mut header = vec![x_label.clone()];
            header.extend(ticks.iter().cloned());
            let rows: Vec<Vec<String>> = series
                .iter()
                .map(|(name, ys)| {
                    let mut row = vec![name.clone()];
                    row.extend(ys.iter().map(|&y| pct(y)));
                    row
                })
                .collect();
            body.push_str(&html::table(&header, &rows));
        }
        Section::Table { header, rows, .. } => body.push_str(&html::table(header, rows)),
        Section::Text { text, .. } => {
            let _ = writeln!(body, "<pre>{}</pre>", escape(text.trim_end()));
        }
    }
    body.push_str("</section>\n");
    Ok(())
}

/// The words joined by spaces, each quoted for a POSIX shell when it needs it.
fn shell_words(words: &[String]) -> String {
    words
        .iter()
        .map(|w| {
            let plain = !w.is_empty()
                && w.chars()
                    .all(|c| c.is_ascii_alphanumeric() || "-_./:=,+@%".contains(c));
            if plain {
                w.clone()
            } else {
                format!("'{}'", w.replace('\'', r"'\''"))
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// `t` as `YYYY-MM-DD HH:MM UTC` (the proleptic Gregorian calendar; times before 1970 print
/// as 1970-01-01 00:00).
fn utc_minutes(t: SystemTime) -> String {
    let secs = t
        .duration_since(SystemTime::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    let (days, rem) = ((secs / 86_400) as i64, secs % 86_400);
    // Days since 1970-01-01 to a civil date (H. Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1_460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02} {:02}:{:02} UTC",
        rem / 3_600,
        rem % 3_600 / 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::Confusion;
    use crate::protocol::aggregate_groups;
    use placekit_core::ClassSet;
    use std::time::Duration;

    fn confusion(pairs: &[(usize, usize)]) -> Confusion {
        let classes = ClassSet::new(vec!["corridor".into(), "kitchen".into()]).unwrap();
        let mut c = Confusion::new(classes);
        for &(t, p) in pairs {
            c.add(t, p);
        }
        c
    }

    #[test]
    fn dates_are_civil_utc() {
        let at = |s: u64| utc_minutes(SystemTime::UNIX_EPOCH + Duration::from_secs(s));
        assert_eq!(at(0), "1970-01-01 00:00 UTC");
        // 2000-02-29 12:34 (a leap day of a century leap year).
        assert_eq!(at(951_827_640), "2000-02-29 12:34 UTC");
        // 2026-12-17 04:16:59 (seconds are dropped, not rounded).
        assert_eq!(at(1_797_480_960 + 59), "2026-12-17 04:16 UTC");
        assert_eq!(at(1_797_480_960 - 1), "2026-12-17 04:15 UTC");
    }

    #[test]
    fn shell_words_quote_what_a_shell_would_split() {
        let w: Vec<String> = ["placekit", "eval", "--data", "my data/x", "it's"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        assert_eq!(
            shell_words(&w),
            r#"placekit eval --data 'my data/x' 'it'\''s'"#
        );
    }

    #[test]
    fn a_page_has_every_section_its_figures_and_the_provenance() {
        let one = confusion(&[(0, 0), (0, 1), (1, 1)]);
        let grouped = aggregate_groups(&[
            ("home1".into(), one.clone()),
            ("home2".into(), confusion(&[(0, 0), (1, 0)])),
        ])
        .unwrap();
        let mut r = RunReport::new("a <run>", vec!["placekit".into(), "report".into()]);
        r.model = Some("classes corridor, kitchen\n".into());
        r.sections = vec![
            Section::Accuracy {
                heading: "test images".into(),
                report: one.report(),
            },
            Section::Grouped {
                heading: "per home".into(),
                report: grouped,
            },
            Section::Timeline {
                heading: "timeline".into(),
                classes: vec!["corridor".into(), "kitchen".into()],
                tracks: vec![Track {
                    name: "ground truth".into(),
                    labels: vec![Some(0), None, Some(1)],
                }],
            },
            Section::Sweep {
                heading: "accuracy against L".into(),
                x_label: "window length L".into(),
                ticks: vec!["1".into(), "inf".into()],
                series: vec![("window".into(), vec![0.5, 0.75])],
            },
            Section::Text {
                heading: "protocol".into(),
                text: "a < b".into(),
            },
        ];
        let page = r.to_html().unwrap();
        assert!(page.starts_with("<!DOCTYPE html>"));
        assert!(page.contains("<title>a &lt;run&gt;</title>"));
        assert_eq!(
            page.matches("<section>").count(),
            6,
            "five sections and the model"
        );
        // Two confusion heatmaps, a timeline and a line chart, all inline.
        assert_eq!(page.matches("<svg").count(), 4);
        assert_eq!(page.matches("</svg>").count(), 4);
        assert!(page.contains("mean class accuracy <b>75.00%</b>"));
        // home1: corridor 50 %, home2: corridor 100 % -> average 75 %; kitchen 100 % and 0 %.
        assert!(page.contains("<td>corridor</td><td class=\"num\">50.00%</td><td class=\"num\">100.00%</td><td class=\"num\">75.00%</td>"));
        assert!(page.contains("<td class=\"num\">50.00%</td><td class=\"num\">75.00%</td></tr>"));
        assert!(page.contains("<pre>a &lt; b</pre>"));
        assert!(page.contains("<code>placekit report</code>"));
        assert!(page.contains(&format!("placekit {}", env!("CARGO_PKG_VERSION"))));
        // Nothing is fetched when the page is viewed.
        assert!(!page.contains("src=") && !page.contains("href=") && !page.contains("@import"));
    }
}
