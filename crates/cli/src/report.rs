//! `placekit report`: runs `eval` with the same flags, prints what it found, and writes it,
//! with its figures, the model's description and the command line, as one self-contained
//! HTML page (the library's [`placekit::eval::report`]): two exports of one
//! [`Outcome`](placekit::eval::report::Outcome).

use anyhow::Result;
use placekit::eval::report::RunReport;

use crate::args::ReportCmd;
use crate::progress::Bars;

/// `placekit report`.
pub fn report(c: ReportCmd, bars: &Bars) -> Result<()> {
    let mut outcome = placekit::eval::report::Outcome::new();
    placekit::evaluation::evaluate(&c.eval, &mut outcome, bars)?;
    out!("{}", outcome.printed());
    let model = outcome.model().map(str::to_string);
    let sections = outcome.into_sections();
    if sections.is_empty() {
        anyhow::bail!("{}: the evaluation gave nothing to report", c.out.display());
    }
    // The program by its name, not the path it was run from: the page says what to rerun, and
    // a path would make two machines' pages of one run differ.
    let command = std::env::args_os()
        .enumerate()
        .map(|(i, a)| {
            let a = std::path::PathBuf::from(a);
            match (i, a.file_name()) {
                (0, Some(name)) => name.to_string_lossy().into_owned(),
                _ => a.to_string_lossy().into_owned(),
            }
        })
        .collect();
    let mut page = RunReport::new(
        c.title.unwrap_or_else(|| "placekit evaluation".into()),
        command,
    );
    page.model = model;
    page.sections = sections;
    page.write(&c.out)?;
    outln!("wrote {}", c.out.display());
    Ok(())
}
