//! Checks run before a command's work (exit 2 when they fail): every output path it was given
//! (a folder that does not exist, a file that is the command's own input as in
//! `eval --model M --json M`, a plot with an unknown extension fail in milliseconds, not after
//! hours of training), and flags that would be silently ignored (training settings given to
//! `eval --model`, whose model is already trained), and the counts of a protocol's trials
//! or splits (each trains a model: a mistyped count would run for ever).

use std::path::Path;

use anyhow::Result;
use placekit::core::fsio::check_output;
use placekit::eval::plot::check_path as check_plot;

use crate::args::{Cli, Command, TrainSettings};
use crate::usage::usage;
use placekit::config::TemporalConfig;

/// Checks the output paths of `cli`'s command against its inputs.
pub fn check(cli: &Cli) -> Result<()> {
    let files = |o: Option<&Path>, inputs: &[&Path]| o.map_or(Ok(()), |p| check_output(p, inputs));
    let plots = |o: Option<&Path>, inputs: &[&Path]| o.map_or(Ok(()), |p| check_plot(p, inputs));
    match &cli.command {
        Command::Train(c) => {
            let mut inputs: Vec<&Path> = c.laser.laser_log.iter().map(|p| p.as_path()).collect();
            inputs.extend(c.model.settings.describe.parts.as_deref());
            check_output(&c.out, &inputs)?;
        }
        Command::Report(r) => {
            check_output(&r.out, &r.eval.inputs())?;
            r.eval.check()?;
        }
        Command::Eval(c) => c.check()?,
        Command::Classify(c) => {
            let mut inputs: Vec<&Path> = c.model.iter().map(|p| p.as_path()).collect();
            inputs.extend(c.fusion.as_deref());
            inputs.extend(c.sequence.as_deref());
            inputs.extend(c.list.as_deref());
            inputs.extend(c.bag.as_deref());
            files(c.out.as_deref(), &inputs)?;
            plots(c.plot.as_deref(), &inputs)?;
            plots(c.map.as_deref(), &inputs)?;
            if c.rooms.is_some() && c.laser.laser_log.is_empty() {
                return Err(usage(
                    "--rooms follows the scans' poses through a map's rooms: it needs --laser-log",
                ));
            }
            if c.map.is_some() && c.laser.laser_log.is_empty() {
                return Err(usage(
                    "--map draws the scans' poses: it needs --laser-log (images and bag messages have no poses)",
                ));
            }
        }
        Command::Describe(c) => {
            let inputs: Vec<&Path> = c.images.iter().map(|p| p.as_path()).collect();
            plots(c.picture.as_deref(), &inputs)?;
        }
        Command::DescribeModel(c) => {
            files(c.umatrix.as_deref(), &[&c.model])?;
            // An upgrade in place is allowed (docs/reliability.md): no input to protect.
            files(c.upgrade.as_deref(), &[])?;
        }
        Command::MakeTour(c) => {
            let inputs: Vec<&Path> = c
                .labels
                .iter()
                .chain(&c.laser_tour)
                .map(|p| p.as_path())
                .collect();
            check_output(&c.out, &inputs)?
        }
        Command::LearnParts(c) => {
            let inputs: Vec<&Path> = c.laser.laser_log.iter().map(|p| p.as_path()).collect();
            check_output(&c.out, &inputs)?;
            plots(c.picture.as_deref(), &inputs)?;
        }
        Command::MakeBag(c) => {
            let mut inputs: Vec<&Path> = c.inputs.iter().map(|p| p.as_path()).collect();
            inputs.extend(c.sequence.as_deref());
            inputs.extend(c.laser.laser_log.iter().map(|p| p.as_path()));
            check_output(&c.out, &inputs)?;
        }
        // Folders they create (demo, simulate) or nothing written (compare).
        Command::SegmentMap(c) => {
            let mut inputs: Vec<&Path> = c.map.iter().map(|p| p.as_path()).collect();
            inputs.extend(c.ground_truth.as_deref());
            inputs.extend(c.laser_log.as_deref());
            files(c.labels.as_deref(), &inputs)?;
            files(c.picture.as_deref(), &inputs)?;
            files(c.save_map.as_deref(), &inputs)?;
            resolution(c.resolution)?;
        }
        Command::Map(c) => {
            let mut inputs: Vec<&Path> = c.laser.laser_log.iter().map(|p| p.as_path()).collect();
            inputs.extend(c.laser.labels.iter().map(|p| p.as_path()));
            inputs.push(&c.model);
            inputs.extend(c.map.as_deref());
            inputs.extend(c.camera_model.as_deref());
            inputs.extend(c.sequence.as_deref());
            for out in [&c.room_ids, &c.picture, &c.geojson, &c.save_map] {
                files(out.as_deref(), &inputs)?;
            }
            // Before the model is loaded (label_map checks them again for the library).
            c.laser.check()?;
            resolution(c.resolution)?;
            if c.laser.laser_log.is_empty() && !(c.simulate && c.map.is_some()) {
                return Err(usage(
                    "map labels rooms from scans with poses: it needs --laser-log (or --map with --simulate)",
                ));
            }
        }
        Command::Demo(_) | Command::Simulate(_) | Command::Compare(_) => {}
    }
    Ok(())
}

/// A map's cell size, when given.
fn resolution(r: Option<f64>) -> Result<()> {
    Ok(r.map_or(Ok(()), placekit::core::raster::check_resolution)?)
}

/// The long names of the arguments of `group` (an `Args` type) typed on the command line of
/// the subcommand whose matches are `m`.
fn typed_flags<A: clap::Args>(m: &clap::ArgMatches) -> Vec<String> {
    A::augment_args(clap::Command::new("group"))
        .get_arguments()
        .filter(|a| m.try_contains_id(a.get_id().as_str()).unwrap_or(false))
        .filter(|a| {
            m.value_source(a.get_id().as_str()) == Some(clap::parser::ValueSource::CommandLine)
        })
        .filter_map(|a| a.get_long().map(str::to_string))
        .collect()
}

/// The long names of the training flags typed on the command line of `train` or `eval`, into
/// their `TrainSettings::given` (so that they, and only they, override `--config`'s file).
pub fn note_given_flags(cli: &mut Cli, matches: &clap::ArgMatches) {
    let Some((_, m)) = matches.subcommand() else {
        return;
    };
    let given = typed_flags::<TrainSettings>(m);
    match &mut cli.command {
        Command::Train(c) => c.model.given = given,
        Command::Eval(c) => c.train.given = given,
        Command::Report(c) => c.eval.train.given = given,
        _ => {}
    }
}

/// Refuses training flags given to `eval --model` (the model is fixed: they would be ignored).
/// The temporal flags stay allowed: they override the model's integrator.
pub fn check_flags_used(matches: &clap::ArgMatches) -> Result<()> {
    let Some(("eval" | "report", m)) = matches.subcommand() else {
        return Ok(());
    };
    if !m.contains_id("model") || m.value_source("model").is_none() {
        return Ok(());
    }
    let temporal = typed_flags::<TemporalConfig>(m);
    let given: Vec<String> = typed_flags::<TrainSettings>(m)
        .into_iter()
        .filter(|f| !temporal.contains(f))
        .map(|f| format!("--{f}"))
        .collect();
    if given.is_empty() {
        return Ok(());
    }
    Err(usage(format!(
        "{} set{} how a model is trained, but `eval --model` evaluates a model already trained: drop {}, or train with them (placekit train, or eval --protocol)",
        given.join(", "),
        if given.len() == 1 { "s" } else { "" },
        if given.len() == 1 { "it" } else { "them" }
    )))
}
