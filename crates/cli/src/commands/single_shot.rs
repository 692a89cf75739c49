//! `eval --protocol single-shot`: train on the scans of one part of a log (`--split`) or of
//! some logs, test every scan of the other part or of `--test-laser-log` one by one (Mozos et
//! al. 2005, Sec. VI; Uršič et al. 2013, Sec. 5.2), and with the temporal integrator.

use anyhow::Result;
use placekit::eval::report::Outcome;
use placekit::experiment::{run, train_scan_set};
use placekit::summary;

use crate::args::EvalCmd;
use crate::config::apply_temporal;
use crate::inputs::{read_all, selected};
use crate::progress::Bars;
use crate::usage::usage;

use super::eval_frames::report_scan_run;
use super::{protocol_config, scan_counts};

pub(super) fn eval_single_shot(out: &mut Outcome, c: &EvalCmd, bars: &Bars) -> Result<()> {
    let all = read_all(&c.laser.laser_log, &c.laser.labels, &c.laser)?;
    let test = if !c.test_laser_log.is_empty() {
        read_all(&c.test_laser_log, &c.test_labels, &c.laser)?
    } else if let Some(s) = &c.laser.split {
        s.part(&all, c.laser.part.other())?
    } else {
        return Err(usage(
            "single-shot needs --test-laser-log, or --split to test on the other part",
        ));
    };
    let train = selected(all, &c.laser)?;
    let classes = train.classes(c.classes.classes.as_deref())?;
    let (config, params) = c.train.config()?.laser_params(&classes)?;
    out.set_model(protocol_config(&config)?);
    let mut model = train_scan_set(&params, &train, &classes, c.laser.scan_stride, bars)?;
    apply_temporal(&mut model, &c.train.settings.temporal)?;
    let run = run(&model, &test, c.classes.classes.as_deref(), bars)?;
    bars.finish();
    out.line(format!(
        "trained on {} scans (every {}th of the labelled {}), tested on {} scans; {}",
        train
            .labelled(&classes)
            .0
            .len()
            .div_ceil(c.laser.scan_stride.max(1)),
        c.laser.scan_stride.max(1),
        scan_counts(&train, &classes),
        test.len(),
        summary::classifier(&model)
    ));
    report_scan_run(out, &model, &test, &run, c)
}
