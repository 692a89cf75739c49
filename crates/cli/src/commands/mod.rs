//! One file per subcommand (`eval`'s protocols on scans and its runs over labelled frames in
//! files of their own); each calls the library and prints, images and scans alike. The helpers
//! here are shared by `train` and `eval`.

use anyhow::Result;
use placekit::eval::dataset::{ImageSet, ScanSet};
use placekit::TrainParams;

use crate::args::ClassArgs;

mod classify;
mod compare;
mod demo;
mod describe;
mod describe_model;
mod eval;
mod eval_frames;
mod exploratory;
mod learn_parts;
mod make_tour;
mod simulate;
mod single_shot;
mod train;

pub(crate) use classify::classify;
pub(crate) use compare::compare;
pub(crate) use demo::demo;
pub(crate) use describe::describe;
pub(crate) use describe_model::describe_model;
pub(crate) use eval::{eval, evaluate};
pub(crate) use learn_parts::learn_parts;
pub(crate) use make_tour::make_tour;
pub(crate) use simulate::simulate;
pub(crate) use train::train;

/// The description of a protocol that trains one model per fold, for a report's page.
fn protocol_config(config: &placekit::config::TrainConfig) -> Result<String> {
    Ok(format!(
        "each fold trains its own model with this configuration (train --config accepts it):\n\n{}",
        config.to_toml()?
    ))
}

fn restrict(set: ImageSet, classes: &ClassArgs) -> Result<ImageSet> {
    Ok(match &classes.classes {
        Some(names) => set.restrict(names)?,
        None => set,
    })
}

fn class_summary(set: &ImageSet) -> String {
    set.classes
        .names()
        .iter()
        .zip(set.class_counts())
        .map(|(n, c)| format!("{n} {c}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Says on stderr when an SVM's kernel matrices will not fit the memory budget.
fn warn_matrix_budget(params: &TrainParams, images: usize) {
    if let Some((need, budget)) = params.svm_matrix_budget(images) {
        if need > budget {
            errln!(
                "placekit: note: the kernel matrices of {images} training images need {need:.0} MB, over --svm-cache-mb {budget}: the kernel parts left without a matrix (the cheapest to evaluate; all of them when not one matrix fits) will be evaluated on the fly (slower); raise --svm-cache-mb to {:.0} or more",
                need.ceil() + 1.0
            );
        }
    }
}

/// Scans per class, as `name count` pairs.
fn scan_counts(set: &ScanSet, classes: &placekit::core::ClassSet) -> String {
    let (_, labels) = set.labelled(classes);
    classes
        .names()
        .iter()
        .enumerate()
        .map(|(c, n)| format!("{n} {}", labels.iter().filter(|&&l| l == c).count()))
        .collect::<Vec<_>>()
        .join(", ")
}
