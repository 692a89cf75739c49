//! `placekit train`: a model from labelled images (or, with `--laser-log`, scans), written to a model file.

use anyhow::Result;
use placekit::eval::dataset::ImageSet;
use placekit::experiment::{evaluate_images, train_configured, TrainingFrames};
use placekit::{model_file, summary, Progress};

use crate::args::TrainCmd;
use crate::progress::Bars;
use crate::usage::usage;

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
    let set = c.classes.restrict(ImageSet::training_folder(data)?)?;
    let (set, held_out) = match c.holdout {
        Some(f) => {
            let s = set.split(f, None, config.seed)?;
            (s.train, Some(s.test))
        }
        None => (set, None),
    };
    if let Some(note) = summary::matrix_budget_note(&params, set.items.len()) {
        bars.note(&note);
    }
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
        summary::image_counts(&set),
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
    let set = c.laser.read(bars)?;
    let classes = set.classes(c.classes.names())?;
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
        summary::scan_counts(&set, &classes),
        c.laser.scan_stride.max(1),
        model.descriptor().summary(),
        summary::codebook(&model),
        summary::classifier(&model),
        c.out.display()
    );
    Ok(())
}
