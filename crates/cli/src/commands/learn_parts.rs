//! `placekit learn-parts`: the library's
//! [`learn_parts`](placekit::part_learning::learn_parts), a compositional hierarchy of parts
//! (sHoP) learned from scans and written.

use anyhow::Result;
use placekit::part_learning::PartLearningRequest;

use crate::progress::Bars;

/// `learn-parts`.
pub(crate) fn learn_parts(c: PartLearningRequest, bars: &Bars) -> Result<()> {
    let (_, text) = placekit::part_learning::learn_parts(&c, bars)?;
    out!("{text}");
    Ok(())
}
