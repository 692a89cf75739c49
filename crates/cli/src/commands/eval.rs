//! `placekit eval`: the library's [`evaluate`](placekit::evaluation::evaluate), then what it
//! found printed: also when a later step fails (a figure, a map, a JSON file that cannot be
//! written), what was computed before it is printed, then the error.

use anyhow::Result;
use placekit::eval::report::Outcome;
use placekit::evaluation::EvalRequest;

use crate::progress::Bars;

/// `placekit eval`.
pub(crate) fn eval(c: EvalRequest, bars: &Bars) -> Result<()> {
    let mut outcome = Outcome::new();
    let result = placekit::evaluation::evaluate(&c, &mut outcome, bars);
    out!("{}", outcome.printed());
    Ok(result?)
}
