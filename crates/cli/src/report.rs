//! `placekit report`: runs `eval` with the same flags, and writes what it printed, with its
//! figures, the model's description and the command line, as one self-contained HTML page
//! (the library's [`placekit::eval::report`]).

use std::cell::RefCell;
use std::rc::Rc;

use anyhow::Result;
use placekit::eval::report::{RunReport, Section};

use crate::args::ReportCmd;
use crate::progress::Bars;

/// Where an evaluation's results go besides stdout: nowhere (the default, plain `eval`), or
/// into the sections of a report. Cloning shares the same report.
#[derive(Clone, Debug, Default)]
pub struct Recorder(Option<Rc<RefCell<Recorded>>>);

#[derive(Debug, Default)]
struct Recorded {
    sections: Vec<Section>,
    model: Option<String>,
}

impl Recorder {
    /// A recorder that keeps what it is given.
    pub fn enabled() -> Self {
        Recorder(Some(Rc::default()))
    }

    /// Adds the section `make` builds (not called when nothing is kept).
    pub fn section(&self, make: impl FnOnce() -> Section) {
        if let Some(r) = &self.0 {
            r.borrow_mut().sections.push(make());
        }
    }

    /// Sets the model's description (the last one given wins).
    pub fn model(&self, make: impl FnOnce() -> Result<String>) -> Result<()> {
        if let Some(r) = &self.0 {
            r.borrow_mut().model = Some(make()?);
        }
        Ok(())
    }

    fn take(&self) -> Recorded {
        self.0
            .as_ref()
            .map(|r| std::mem::take(&mut *r.borrow_mut()))
            .unwrap_or_default()
    }
}

/// `placekit report`.
pub fn report(c: ReportCmd, bars: &Bars) -> Result<()> {
    let recorder = Recorder::enabled();
    let mut eval = c.eval;
    eval.record = recorder.clone();
    crate::commands::eval(eval, bars)?;
    let recorded = recorder.take();
    if recorded.sections.is_empty() {
        anyhow::bail!("{}: the evaluation gave nothing to report", c.out.display());
    }
    let command = std::env::args_os()
        .map(|a| a.to_string_lossy().into_owned())
        .collect();
    let mut page = RunReport::new(
        c.title.unwrap_or_else(|| "placekit evaluation".into()),
        command,
    );
    page.model = recorded.model;
    page.sections = recorded.sections;
    page.write(&c.out)?;
    outln!("wrote {}", c.out.display());
    Ok(())
}
