//! The protocols over labelled images: a model on a test folder, and those that train per
//! fold: leave one group out (Wu et al. 2009), train-test, random splits (the scene
//! benchmarks), sequence pairs (Pronobis et al. 2006).

use std::path::Path;

use placekit_core::{Error, Result};
use placekit_eval::dataset::{ImageSet, Sequence};
use placekit_eval::report::{Outcome, Section};

use super::exports::{export_json, test_report};
use super::{EvalRequest, Protocol};
use crate::experiment::{
    evaluate_images, leave_one_group_out, random_splits_report, sequence_pairs_report,
};
use crate::progress::Progress;
use crate::{model_file, summary, Model};

/// `--data`, or the usage error `missing`.
fn data<'a>(r: &'a EvalRequest, missing: &str) -> Result<&'a Path> {
    r.data.as_deref().ok_or_else(|| Error::usage(missing))
}

/// A trained model on the test folder `--data`.
pub(super) fn test_folder(
    out: &mut Outcome,
    model: &Model,
    r: &EvalRequest,
    progress: &dyn Progress,
) -> Result<()> {
    let data = data(r, "eval needs --data or --sequence")?;
    let test = r.classes.restrict(ImageSet::test_folder(data)?)?;
    let confusion = evaluate_images(model, &test, progress)?;
    progress.finish();
    out.line(format!("{} test images:", test.items.len()));
    test_report(out, &confusion.report(), r, "test images")
}

/// `--protocol sequence-pairs`: the matrix of per-room averaged rates.
pub(super) fn sequence_pairs(
    out: &mut Outcome,
    r: &EvalRequest,
    progress: &dyn Progress,
) -> Result<()> {
    if r.sequence.len() < 2 {
        return Err(Error::usage(
            "--protocol sequence-pairs needs two --sequence or more",
        ));
    }
    let config = r.train.config()?.with_sequence_defaults();
    let params = config.to_params()?;
    out.set_model(summary::protocol_config(&config)?);
    let sequences: Vec<(String, Sequence)> = r
        .sequence
        .iter()
        .map(|p| Ok((p.display().to_string(), Sequence::read(p)?)))
        .collect::<Result<_>>()?;
    let report = sequence_pairs_report(&params, &sequences, progress)?;
    progress.finish();
    out.section(report.table(), report.section());
    export_json(out, r, &report)?;
    Ok(())
}

/// Leave one group out, random splits or train-test over `--data`.
pub(super) fn run(
    protocol: Protocol,
    out: &mut Outcome,
    r: &EvalRequest,
    progress: &dyn Progress,
) -> Result<()> {
    let data = data(r, "--protocol needs --data")?;
    let config = r.train.config()?;
    let params = config.to_params()?;
    out.set_model(summary::protocol_config(&config)?);
    let budget = |images: usize| {
        if let Some(note) = summary::matrix_budget_note(&params, images) {
            progress.note(&note);
        }
    };
    match protocol {
        Protocol::LeaveOneGroupOut => {
            let groups = ImageSet::groups(data)?
                .into_iter()
                .map(|(name, set)| Ok((name, r.classes.restrict(set)?)))
                .collect::<Result<Vec<_>>>()?;
            let report = leave_one_group_out(&params, &groups, progress)?;
            progress.finish();
            export_json(out, r, &report)?;
            let heading = format!("leave one group out over {} groups", groups.len());
            out.section(
                format!(
                    "{heading} (accuracy in %, category x group):\n{}",
                    report.table()
                ),
                Section::Grouped { heading, report },
            );
            Ok(())
        }
        Protocol::RandomSplits => {
            let all = r.classes.restrict(ImageSet::pooled(data)?)?;
            budget(r.train_per_class * all.classes.len());
            let report = random_splits_report(
                &params,
                &all,
                r.splits,
                r.train_per_class,
                config.seed,
                progress,
            )?;
            progress.finish();
            out.section(
                report.table(all.items.len(), all.classes.len()),
                report.section(),
            );
            out.figure(Section::Accuracy {
                heading: "the test images of all splits together".into(),
                report: report.pooled.clone(),
            });
            export_json(out, r, &report)?;
            Ok(())
        }
        Protocol::TrainTest => {
            let split = match ImageSet::presplit(data)? {
                Some(s) => s,
                None => ImageSet::from_class_folders(data)?.split(r.holdout, None, config.seed)?,
            };
            let train = r.classes.restrict(split.train)?;
            let test = r.classes.restrict(split.test)?;
            budget(train.items.len());
            let mut model = Model::train_set(&params, &train, progress)?;
            if let Some(p) = &r.save_model {
                model.record_config(&config)?;
                model_file::save(&model, p)?;
            }
            let confusion = evaluate_images(&model, &test, progress)?;
            progress.finish();
            out.line(format!(
                "trained on {} images, tested on {} ({} classes){}:",
                train.items.len(),
                test.items.len(),
                train.classes.len(),
                r.save_model
                    .as_ref()
                    .map(|p| format!("; wrote {}", p.display()))
                    .unwrap_or_default()
            ));
            test_report(out, &confusion.report(), r, "held-out test images")
        }
        Protocol::SequencePairs | Protocol::Exploratory | Protocol::SingleShot => {
            unreachable!("evaluate hands these to their own functions")
        }
    }
}
