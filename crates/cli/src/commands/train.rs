//! `placekit train`: a model from labelled images (or, with `--laser-log`, scans), written to a model file.

use anyhow::Result;
use placekit::eval::dataset::ImageSet;
use placekit::experiment::{evaluate_images, train_configured, TrainingFrames};
use placekit::{model_file, summary};

use crate::args::TrainCmd;
use crate::inputs::read_scans;
use crate::progress::Bars;
use crate::usage::usage;

use super::{class_summary, restrict, scan_counts, warn_matrix_budget};

pub(crate) fn train(c: TrainCmd, bars: &Bars) -> Result<()> {
    if !c.laser.laser_log.is_empty() {
        return train_scans(c, bars);
    }
    let config = c.model.config()?;
    let params = config.to_params()?;
    let data = c
        .data
        .as_ref()
        .ok_or_else(|| usage("train needs --data (images) or --laser-log (scans)"))?;
    let set = restrict(ImageSet::training_folder(data)?, &c.classes)?;
    let (set, held_out) = match c.holdout {
        Some(f) => {
            let s = set.split(f, None, config.seed)?;
            (s.train, Some(s.test))
        }
        None => (set, None),
    };
    warn_matrix_budget(&params, set.items.len());
    let frames = TrainingFrames::Images {
        set: &set,
        skip_unreadable: c.laser.lenient,
    };
    let (model, skipped) = train_configured(&config, frames, bars)?;
    model_file::save(&model, &c.out)?;
    bars.finish();
    crate::output::print_notes(skipped.iter().map(|e| format!("skipped {e}")), "");
    outln!(
        "trained on {} images ({}){}; {}; {}; {}; wrote {}",
        set.items.len() - skipped.len(),
        class_summary(&set),
        if skipped.is_empty() {
            String::new()
        } else {
            format!(", {} unreadable image(s) skipped", skipped.len())
        },
        model.descriptor().summary(),
        summary::codebook(&model),
        summary::classifier(&model),
        c.out.display()
    );
    if let Some(test) = held_out {
        let confusion = evaluate_images(&model, &test, bars)?;
        bars.finish();
        outln!("held-out images ({}):", test.items.len());
        out!("{}", confusion.report().table());
    }
    Ok(())
}

/// `train --laser-log ...`: every `--scan-stride`-th labelled scan, with the laser defaults.
fn train_scans(c: TrainCmd, bars: &Bars) -> Result<()> {
    let set = read_scans(&c.laser.laser_log, &c.laser.labels, &c.laser)?;
    let classes = set.classes(c.classes.classes.as_deref())?;
    let frames = TrainingFrames::Scans {
        set: &set,
        classes: &classes,
        stride: c.laser.scan_stride,
    };
    let (model, _) = train_configured(&c.model.config()?, frames, bars)?;
    model_file::save(&model, &c.out)?;
    bars.finish();
    outln!(
        "trained on the scans of {} recording(s) ({}; every {}th); {}; {}; {}; wrote {}",
        set.groups.len(),
        scan_counts(&set, &classes),
        c.laser.scan_stride.max(1),
        model.descriptor().summary(),
        summary::codebook(&model),
        summary::classifier(&model),
        c.out.display()
    );
    Ok(())
}
