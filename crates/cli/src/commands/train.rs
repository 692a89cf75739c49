//! `placekit train`: the library's [`train`](placekit::training::train) (labelled images or,
//! with `--laser-log`, scans), the model written, what was trained printed.

use anyhow::Result;
use placekit::eval::report::Outcome;
use placekit::training::TrainRequest;

use crate::progress::Bars;

pub(crate) fn train(c: TrainRequest, bars: &Bars) -> Result<()> {
    let mut outcome = Outcome::new();
    placekit::training::train(&c, &mut outcome, bars)?;
    out!("{}", outcome.printed());
    Ok(())
}
