//! `eval --protocol exploratory`: room categorization over random splits of whole rooms
//! (Uršič et al. 2013, Sec. 5.1), the scans of each room decided together.

use anyhow::Result;
use placekit::eval::report::{Outcome, Section};
use placekit::exploratory::{
    exploratory, room_laser_params, scored_classes, ExploratoryParams, RoomDecision,
};
use placekit::summary;

use crate::args::EvalCmd;
use crate::inputs::read_scans;
use crate::output::write_json;
use crate::progress::Bars;

use super::protocol_config;

pub(super) fn eval_exploratory(out: &mut Outcome, c: &EvalCmd, bars: &Bars) -> Result<()> {
    let set = read_scans(&c.laser.laser_log, &c.laser.labels, &c.laser)?;
    let classes = scored_classes(&set, c.classes.classes.as_deref())?;
    let decision = c.room_decision;
    let (config, params) = room_laser_params(&c.train.config()?, decision, &classes)?;
    out.set_model(protocol_config(&config)?);
    let ep = ExploratoryParams {
        trials: c.trials,
        train_fraction: c.train_fraction,
        decision,
        train_stride: c.laser.scan_stride,
        seed: config.seed,
    };
    let report = exploratory(&params, &set, &classes, &ep, bars)?;
    bars.finish();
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
    if let Some(j) = &c.json {
        write_json(j, &report)?;
    }
    let table = report.table();
    out.section(
        table.clone(),
        Section::Text {
            heading: format!("exploratory room categorization over {} trials", c.trials),
            text: table,
        },
    );
    Ok(())
}
