//! The protocols over laser scans: exploratory room categorization over random splits of
//! whole rooms, the scans of each room decided together (Uršič et al. 2013, Sec. 5.1), and
//! single-shot: train on the scans of one part of a log (`--split`) or of some logs, test every
//! scan of the other part or of `--test-laser-log` one by one (Mozos et al. 2005, Sec. VI;
//! Uršič et al. 2013, Sec. 5.2), and with the temporal integrator.

use placekit_core::{Error, Result};
use placekit_eval::report::{Outcome, Section};

use super::exports::export_json;
use super::frame_runs::{run_frames, scan_run};
use super::EvalRequest;
use crate::experiment::train_scan_set;
use crate::exploratory::{
    exploratory as run_exploratory, room_laser_params, scored_classes, ExploratoryParams,
    RoomDecision,
};
use crate::progress::Progress;
use crate::summary;

/// `--protocol exploratory`.
pub(super) fn exploratory(
    out: &mut Outcome,
    r: &EvalRequest,
    progress: &dyn Progress,
) -> Result<()> {
    let set = r.laser.read(progress)?;
    let classes = scored_classes(&set, r.classes.names())?;
    let decision = r.room_decision;
    let (config, params) = room_laser_params(&r.train.config()?, decision, &classes)?;
    out.set_model(summary::protocol_config(&config)?);
    let ep = ExploratoryParams {
        trials: r.trials,
        train_fraction: r.train_fraction,
        decision,
        train_stride: r.laser.scan_stride,
        seed: config.seed,
    };
    let report = run_exploratory(&params, &set, &classes, &ep, progress)?;
    progress.finish();
    out.line(format!(
        "exploratory room categorization: {} rooms ({}), room decided by {}",
        report.rooms_per_class.iter().sum::<usize>(),
        classes
            .names()
            .iter()
            .zip(&report.rooms_per_class)
            .map(|(n, k)| format!("{n} {k}"))
            .collect::<Vec<_>>()
            .join(", "),
        match decision {
            RoomDecision::Summary => "the mean and sd of its scans' descriptors",
            RoomDecision::MajorityVote => "a majority vote of its scans",
        }
    ));
    out.line(format!("classifier: {}", summary::training_params(&params)));
    export_json(out, r, &report)?;
    let table = report.table();
    out.section(
        table.clone(),
        Section::Text {
            heading: format!("exploratory room categorization over {} trials", r.trials),
            text: table,
        },
    );
    Ok(())
}

/// `--protocol single-shot`.
pub(super) fn single_shot(
    out: &mut Outcome,
    r: &EvalRequest,
    progress: &dyn Progress,
) -> Result<()> {
    let laser = &r.laser;
    let all = laser.read_whole(&laser.laser_log, &laser.labels, progress)?;
    let test = if !r.test_laser_log.is_empty() {
        laser.read_whole(&r.test_laser_log, &r.test_labels, progress)?
    } else if let Some(s) = &laser.split {
        s.part(&all, laser.part.other())?
    } else {
        return Err(Error::usage(
            "single-shot needs --test-laser-log, or --split to test on the other part",
        ));
    };
    let train = laser.selected(all)?;
    let classes = train.classes(r.classes.names())?;
    let (config, params) = r.train.config()?.laser_params(&classes)?;
    out.set_model(summary::protocol_config(&config)?);
    let mut model = train_scan_set(&params, &train, &classes, laser.scan_stride, progress)?;
    r.train.settings.temporal.apply_to(&mut model)?;
    let test_run = run_frames(&model, (&test).into(), r, progress)?;
    out.line(format!(
        "trained on {} scans ({} of the labelled {}), tested on {} scans; {}",
        train.labelled(&classes).0.len().div_ceil(laser.stride()),
        laser.stride_words(),
        summary::scan_counts(&train, &classes),
        test.len(),
        summary::classifier(&model)
    ));
    scan_run(out, &model, &test, &test_run, r)
}
