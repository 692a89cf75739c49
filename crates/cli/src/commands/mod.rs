//! One file per subcommand; each calls the library and prints. The helpers here are shared by
//! `train` and `eval`.

use anyhow::Result;
use placekit::eval::dataset::ImageSet;
use placekit::TrainParams;

use crate::args::ClassArgs;

mod classify;
mod compare;
mod demo;
mod describe;
mod describe_model;
mod eval;
mod learn_parts;
mod make_tour;
mod simulate;
mod train;

pub(crate) use classify::classify;
pub(crate) use compare::compare;
pub(crate) use demo::demo;
pub(crate) use describe::describe;
pub(crate) use describe_model::describe_model;
pub(crate) use eval::eval;
pub(crate) use learn_parts::learn_parts;
pub(crate) use make_tour::make_tour;
pub(crate) use simulate::simulate;
pub(crate) use train::train;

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
            eprintln!(
                "placekit: note: the kernel matrices of {images} training images need {need:.0} MB, over --svm-cache-mb {budget}: the kernel parts left without a matrix (the cheapest to evaluate; all of them when not one matrix fits) will be evaluated on the fly (slower); raise --svm-cache-mb to {:.0} or more",
                need.ceil() + 1.0
            );
        }
    }
}
