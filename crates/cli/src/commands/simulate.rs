//! `placekit simulate`: the library's [`simulate`](placekit::simulation::simulate), laser scans
//! in floor plans, labelled maps or generated apartments written as DR rows.

use anyhow::Result;
use placekit::simulation::SimulationRequest;

use crate::progress::Bars;

/// `simulate`.
pub(crate) fn simulate(c: SimulationRequest, bars: &Bars) -> Result<()> {
    let line = placekit::simulation::simulate(&c, bars)?;
    outln!("{line}");
    Ok(())
}
