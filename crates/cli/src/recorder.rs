//! Where an evaluation's results go besides stdout: into the sections of `placekit report`'s
//! page (the library's [`placekit::eval::report`]), or nowhere for a plain `eval`.

use std::cell::RefCell;
use std::path::Path;
use std::rc::Rc;

use anyhow::Result;
use placekit::eval::report::Section;
use placekit::{summary, Model};

/// Where an evaluation's results go besides stdout: nowhere (the default, plain `eval`), or
/// into the sections of a report. Cloning shares the same report.
#[derive(Clone, Debug, Default)]
pub struct Recorder(Option<Rc<RefCell<Recorded>>>);

/// What a report keeps of an evaluation.
#[derive(Debug, Default)]
pub struct Recorded {
    /// Tables, sweeps and figures, in the order they were printed.
    pub sections: Vec<Section>,
    /// The model's description (or a protocol's configuration).
    pub model: Option<String>,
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

    /// What was recorded, leaving the recorder empty.
    pub fn take(&self) -> Recorded {
        self.0
            .as_ref()
            .map(|r| std::mem::take(&mut *r.borrow_mut()))
            .unwrap_or_default()
    }
}

impl Recorder {
    /// Records the description of the model an evaluation runs, read from its file (after
    /// the evaluation's temporal flags).
    pub fn model_file(&self, path: &Path, model: &Model) -> Result<()> {
        self.model(|| {
            let bytes = std::fs::read(path).map_err(|e| placekit::core::Error::io(path, e))?;
            Ok(summary::model_file(model, path, &bytes))
        })
    }

    /// Records the configuration of a protocol that trains one model per fold.
    pub fn protocol_config(&self, config: &placekit::config::TrainConfig) -> Result<()> {
        self.model(|| {
            Ok(format!(
                "each fold trains its own model with this configuration (train --config accepts it):\n\n{}",
                config.to_toml()?
            ))
        })
    }
}
