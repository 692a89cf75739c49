//! Training as one value: what to train on ([`TrainRequest`]: labelled images, or laser
//! scans, with the run's settings) and what was trained: the model, written to its file, and
//! what `placekit train` prints ([`Outcome`]). Images and scans go one road from here:
//! [`train_configured`] takes either kind of frames; only the summary line is the sense's.
//!
//! [`TrainRequest`] is at the same time the CLI's `train` flags: with the `cli` feature it
//! derives `clap::Args`. Its doc comments are the flags' `--help` text, written for a
//! terminal (`DIR/<class>/*`), hence the lint allowed.
#![allow(rustdoc::invalid_html_tags)]

use std::path::PathBuf;

use placekit_core::{Error, Result};
use placekit_eval::dataset::ImageSet;
use placekit_eval::report::Outcome;

use crate::config::{ClassChoice, TrainSettings};
use crate::experiment::{evaluate_images, train_configured, TrainingFrames};
use crate::progress::{note_all, Progress};
use crate::scan_input::ScanInput;
use crate::{model_file, summary, Model};

/// What to train on, and how.
#[derive(Debug, Clone)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct TrainRequest {
    /// Labelled images: DIR/<class>/*, or DIR/train/<class>/* (then DIR/train is used).
    #[cfg_attr(feature = "cli", arg(long, required_unless_present = "laser_log"))]
    pub data: Option<PathBuf>,
    #[cfg_attr(feature = "cli", command(flatten))]
    #[allow(missing_docs)]
    pub laser: ScanInput,
    /// Where to write the model.
    #[cfg_attr(feature = "cli", arg(long))]
    pub out: PathBuf,
    #[cfg_attr(feature = "cli", command(flatten))]
    #[allow(missing_docs)]
    pub classes: ClassChoice,
    /// Train a whole-room model (laser): one sample per recording (room), the mean and
    /// standard deviation of its scans' descriptions (Uršič et al.'s room summary), e.g. with
    /// `--classifier svm:linear`; `placekit map` decides each room of a map from its scans.
    #[cfg_attr(feature = "cli", arg(long, requires = "laser_log"))]
    pub per_room: bool,
    /// With --per-room: the rooms are those `placekit map` cuts from each recording's map (a
    /// run through a building, e.g. a simulated cross-room tour), each labelled with the
    /// majority of its scans' labels, instead of the recordings themselves.
    #[cfg_attr(feature = "cli", arg(long, requires = "per_room"))]
    pub rooms_from_map: bool,
    /// Hold out this fraction of each class (seeded) instead of training on everything.
    #[cfg_attr(feature = "cli", arg(long))]
    pub holdout: Option<f64>,
    #[cfg_attr(feature = "cli", command(flatten))]
    #[allow(missing_docs)]
    pub model: TrainSettings,
}

/// Trains the model `r` asks for and writes it to `r.out`; returns it, and what was done
/// (and, with a holdout, the held-out images' table) in `out`.
pub fn train(r: &TrainRequest, out: &mut Outcome, progress: &dyn Progress) -> Result<Model> {
    let config = r.model.config()?;
    if r.laser.is_given() {
        let set = r.laser.read(progress)?;
        let classes = set.classes(r.classes.names())?;
        let frames = TrainingFrames::Scans {
            set: &set,
            classes: &classes,
            stride: r.laser.scan_stride,
        };
        let (model, what) = if r.per_room && r.rooms_from_map {
            let params = crate::room_labels::RoomLabelParams::default();
            let rooms = crate::room_labels::rooms_of_runs(
                &set,
                &placekit_map::SegmentParams::of(placekit_map::Method::Voronoi),
                None,
                params.reach,
            )?;
            // The classes the rooms carry (a doorway is no room's majority).
            let room_classes = rooms.classes(r.classes.names())?;
            let model =
                crate::exploratory::train_room_model(&config, &rooms, &room_classes, progress)?;
            let what = format!(
                "the {} rooms cut from the maps of {} recording(s) ({} scans in them)",
                rooms.groups.len(),
                set.groups.len(),
                summary::scan_counts(&rooms, &room_classes)
            );
            (model, what)
        } else {
            let model = if r.per_room {
                crate::exploratory::train_room_model(&config, &set, &classes, progress)?
            } else {
                train_configured(&config, frames, progress)?.0
            };
            let what = format!(
                "the scans of {} recording(s) ({}; {})",
                set.groups.len(),
                summary::scan_counts(&set, &classes),
                r.laser.stride_words()
            );
            (model, what)
        };
        model_file::save(&model, &r.out)?;
        progress.finish();
        out.line(format!(
            "trained on {what}; {}; wrote {}",
            summary::stages(&model),
            r.out.display()
        ));
        return Ok(model);
    }
    let params = config.to_params()?;
    let data = r
        .data
        .as_ref()
        .ok_or_else(|| Error::usage("train needs --data (images) or --laser-log (scans)"))?;
    let set = r.classes.restrict(ImageSet::training_folder(data)?)?;
    let (set, held_out) = match r.holdout {
        Some(f) => {
            let s = set.split(f, None, config.seed)?;
            (s.train, Some(s.test))
        }
        None => (set, None),
    };
    if let Some(note) = summary::matrix_budget_note(&params, set.items.len()) {
        progress.note(&note);
    }
    let frames = TrainingFrames::Images {
        set: &set,
        skip_unreadable: r.laser.lenient,
    };
    let (model, skipped) = train_configured(&config, frames, progress)?;
    model_file::save(&model, &r.out)?;
    progress.finish();
    note_all(progress, skipped.iter().map(|e| format!("skipped {e}")), "");
    out.line(format!(
        "trained on {} images ({}){}; {}; wrote {}",
        set.items.len() - skipped.len(),
        summary::image_counts(&set),
        if skipped.is_empty() {
            String::new()
        } else {
            format!(", {} unreadable image(s) skipped", skipped.len())
        },
        summary::stages(&model),
        r.out.display()
    ));
    if let Some(test) = held_out {
        let confusion = evaluate_images(&model, &test, progress)?;
        progress.finish();
        out.line(format!("held-out images ({}):", test.items.len()));
        out.text(confusion.report().table());
    }
    Ok(model)
}
