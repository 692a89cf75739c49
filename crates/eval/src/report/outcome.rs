//! What one evaluation found, as one value: the text it prints and the sections of its report
//! page, in the order it tells them, with the description of the model it ran (issue 26,
//! "reports as values"). A command builds it once; standard output and `placekit report`'s
//! page ([`RunReport`](super::RunReport)) are two exports of it, so a result never reaches the
//! page by a second road; the protocol's own report as JSON (`--json`, Python's dict) is the
//! third. Each entry is made by one call from the result it tells (an
//! evaluation's [`Report`], a protocol's table), whose text and section say the same.

use super::Section;
use crate::metrics::Report;

/// What one evaluation found (see the module's documentation).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Outcome {
    entries: Vec<Entry>,
    model: Option<String>,
    json: Option<String>,
}

#[derive(Clone, Debug, PartialEq)]
enum Entry {
    /// Printed only: what was trained and tested, counts, notes.
    Text(String),
    /// On the page; printed as `text` when there is one (figures are not).
    Section {
        text: Option<String>,
        section: Section,
    },
}

impl Outcome {
    /// Nothing found yet.
    pub fn new() -> Self {
        Outcome::default()
    }

    /// The protocol's report as JSON text (its keys the protocol's own; what `--json` writes).
    pub fn set_json(&mut self, text: String) {
        self.json = Some(text);
    }

    /// The protocol's report as JSON text, once one was set.
    pub fn json(&self) -> Option<&str> {
        self.json.as_deref()
    }

    /// A line of text (its newline added), printed only.
    pub fn line(&mut self, line: impl Into<String>) {
        let mut line = line.into();
        line.push('\n');
        self.text(line);
    }

    /// Text printed as it is, only.
    pub fn text(&mut self, text: impl Into<String>) {
        self.entries.push(Entry::Text(text.into()));
    }

    /// A section of the page, printed as `text`.
    pub fn section(&mut self, text: impl Into<String>, section: Section) {
        self.entries.push(Entry::Section {
            text: Some(text.into()),
            section,
        });
    }

    /// A section of the page that is not printed (a figure).
    pub fn figure(&mut self, section: Section) {
        self.entries.push(Entry::Section {
            text: None,
            section,
        });
    }

    /// One evaluation under `heading`: printed as the heading, a colon and its per-class
    /// table; on the page, its accuracy section.
    pub fn accuracy(&mut self, heading: &str, report: &Report) {
        self.section(
            format!("{heading}:\n{}", report.table()),
            Section::Accuracy {
                heading: heading.into(),
                report: report.clone(),
            },
        );
    }

    /// Sets the description of the model the evaluation ran (`describe-model`'s text), or of
    /// the configuration each fold trains with; the last one set wins.
    pub fn set_model(&mut self, description: String) {
        self.model = Some(description);
    }

    /// The model's description, if one was set.
    pub fn model(&self) -> Option<&str> {
        self.model.as_deref()
    }

    /// Everything printed, in order.
    pub fn printed(&self) -> String {
        self.entries
            .iter()
            .filter_map(|e| match e {
                Entry::Text(t) => Some(t.as_str()),
                Entry::Section { text, .. } => text.as_deref(),
            })
            .collect()
    }

    /// The page's sections, in order (after [`Outcome::printed`]: the outcome is used up).
    pub fn into_sections(self) -> Vec<Section> {
        self.entries
            .into_iter()
            .filter_map(|e| match e {
                Entry::Text(_) => None,
                Entry::Section { section, .. } => Some(section),
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::Confusion;
    use placekit_core::ClassSet;

    #[test]
    fn text_and_page_are_two_exports_of_one_outcome() {
        let classes = ClassSet::new(vec!["corridor".into(), "room".into()]).unwrap();
        let mut c = Confusion::new(classes);
        c.add(0, 0);
        c.add(1, 0);
        let report = c.report();
        let mut o = Outcome::new();
        o.line("2 scored scans");
        o.accuracy("single scans", &report);
        o.figure(Section::Text {
            heading: "a figure".into(),
            text: "not printed".into(),
        });
        o.text("confusion:\n");
        assert_eq!(
            o.printed(),
            format!(
                "2 scored scans\nsingle scans:\n{}confusion:\n",
                report.table()
            )
        );
        assert_eq!(o.model(), None);
        o.set_model("first".into());
        o.set_model("classes corridor, room".into());
        assert_eq!(o.model(), Some("classes corridor, room"));
        let sections = o.into_sections();
        assert_eq!(sections.len(), 2);
        assert!(
            matches!(&sections[0], Section::Accuracy { heading, report: r } if heading == "single scans" && *r == report)
        );
        assert!(matches!(&sections[1], Section::Text { heading, .. } if heading == "a figure"));
        assert_eq!(Outcome::new().printed(), "");
    }
}
