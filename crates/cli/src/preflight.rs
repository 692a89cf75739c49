//! Checks of every output path a command was given, run before the command's work: a folder
//! that does not exist, a file that is the command's own input (`eval --model M --json M`), or a
//! plot with an unknown extension fails in milliseconds (exit 2), not after hours of training.

use std::path::Path;

use anyhow::Result;
use placekit::core::fsio::check_output;
use placekit::eval::plot::check_path as check_plot;

use crate::args::{Cli, Command};

/// Checks the output paths of `cli`'s command against its inputs.
pub fn check(cli: &Cli) -> Result<()> {
    let files = |o: Option<&Path>, inputs: &[&Path]| o.map_or(Ok(()), |p| check_output(p, inputs));
    let plots = |o: Option<&Path>, inputs: &[&Path]| o.map_or(Ok(()), |p| check_plot(p, inputs));
    match &cli.command {
        Command::Train(c) => {
            let mut inputs: Vec<&Path> = c.laser.laser_log.iter().map(|p| p.as_path()).collect();
            inputs.extend(c.model.descriptor.parts.as_deref());
            check_output(&c.out, &inputs)?;
        }
        Command::Eval(c) => {
            let mut inputs: Vec<&Path> = c.sequence.iter().map(|p| p.as_path()).collect();
            inputs.extend(c.model.as_deref());
            inputs.extend(c.laser.laser_log.iter().map(|p| p.as_path()));
            inputs.extend(c.test_laser_log.iter().map(|p| p.as_path()));
            files(c.json.as_deref(), &inputs)?;
            plots(c.plot.as_deref(), &inputs)?;
            plots(c.map.as_deref(), &inputs)?;
        }
        Command::Classify(c) => {
            let mut inputs: Vec<&Path> = vec![&c.model];
            inputs.extend(c.sequence.as_deref());
            inputs.extend(c.list.as_deref());
            plots(c.plot.as_deref(), &inputs)?;
            plots(c.map.as_deref(), &inputs)?;
        }
        Command::Describe(c) => {
            let inputs: Vec<&Path> = c.images.iter().map(|p| p.as_path()).collect();
            plots(c.picture.as_deref(), &inputs)?;
        }
        Command::DescribeModel(c) => files(c.umatrix.as_deref(), &[&c.model])?,
        Command::MakeTour(c) => check_output(&c.out, &[&c.labels])?,
        Command::LearnParts(c) => {
            let inputs: Vec<&Path> = c.laser.laser_log.iter().map(|p| p.as_path()).collect();
            check_output(&c.out, &inputs)?;
            plots(c.picture.as_deref(), &inputs)?;
        }
        // Folders they create (demo, simulate) or nothing written (compare).
        Command::Demo(_) | Command::Simulate(_) | Command::Compare(_) => {}
    }
    Ok(())
}
