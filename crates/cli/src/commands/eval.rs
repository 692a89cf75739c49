//! `placekit eval`: a model on a test folder, on sequences or on scans (`eval_frames`), or a
//! protocol that trains per fold (leave one group out, random splits, sequence pairs; on
//! scans, exploratory and single-shot).

use anyhow::Result;
use placekit::eval::dataset::{ImageSet, Sequence};
use placekit::eval::report::{Outcome, Section};
use placekit::experiment::{
    evaluate_images, leave_one_group_out, random_splits_report, sequence_pairs_report,
};
use placekit::{model_file, summary, Model};

use crate::args::{EvalCmd, ProtocolArg};
use crate::config::apply_temporal;
use crate::output::{test_report, write_json};
use crate::progress::Bars;
use crate::usage::usage;

use super::eval_frames::eval_frames;
use super::exploratory::eval_exploratory;
use super::single_shot::eval_single_shot;
use super::{protocol_config, restrict, warn_matrix_budget};

/// `eval --protocol sequence-pairs`: the matrix of per-room averaged rates.
fn eval_sequence_pairs(out: &mut Outcome, c: &EvalCmd, bars: &Bars) -> Result<()> {
    if c.sequence.len() < 2 {
        return Err(usage(
            "--protocol sequence-pairs needs two --sequence or more",
        ));
    }
    let config = c.train.config()?.with_sequence_defaults();
    let params = config.to_params()?;
    out.set_model(protocol_config(&config)?);
    let sequences: Vec<(String, Sequence)> = c
        .sequence
        .iter()
        .map(|p| Ok((p.display().to_string(), Sequence::read(p)?)))
        .collect::<placekit::core::Result<_>>()?;
    let r = sequence_pairs_report(&params, &sequences, bars)?;
    bars.finish();
    out.section(r.table(), r.section());
    if let Some(j) = &c.json {
        write_json(j, &r)?;
    }
    Ok(())
}

/// `placekit eval`: the evaluation, then what it found printed: also when a later step fails
/// (a figure, a map, a JSON file that cannot be written), what was computed before it is
/// printed, then the error.
pub(crate) fn eval(c: EvalCmd, bars: &Bars) -> Result<()> {
    let mut outcome = Outcome::new();
    let result = evaluate_into(&mut outcome, &c, bars);
    out!("{}", outcome.printed());
    result
}

/// What `eval` finds with `c` (what it prints and what `placekit report` draws), its files
/// (`--json`, `--plot`, `--map`, `--save-model`) written.
pub(crate) fn evaluate(c: &EvalCmd, bars: &Bars) -> Result<Outcome> {
    let mut out = Outcome::new();
    evaluate_into(&mut out, c, bars)?;
    Ok(out)
}

fn evaluate_into(out: &mut Outcome, c: &EvalCmd, bars: &Bars) -> Result<()> {
    if c.save_model.is_some() && c.protocol != Some(ProtocolArg::TrainTest) {
        return Err(usage(
            "--save-model saves the one model of --protocol train-test (other protocols train one per fold)",
        ));
    }
    if c.protocol == Some(ProtocolArg::SequencePairs) {
        return eval_sequence_pairs(out, c, bars);
    }
    let laser = !c.laser.laser_log.is_empty();
    match c.protocol {
        Some(ProtocolArg::Exploratory | ProtocolArg::SingleShot) if !laser => {
            return Err(usage("this protocol reads laser scans: give --laser-log"));
        }
        Some(ProtocolArg::Exploratory) => return eval_exploratory(out, c, bars),
        Some(ProtocolArg::SingleShot) => return eval_single_shot(out, c, bars),
        Some(_) if laser => {
            return Err(usage(
                "eval --laser-log needs --model (or --protocol single-shot / exploratory)",
            ))
        }
        _ => {}
    }
    if let Some(protocol) = c.protocol {
        let data = c
            .data
            .as_ref()
            .ok_or_else(|| usage("--protocol needs --data"))?;
        let config = c.train.config()?;
        let params = config.to_params()?;
        out.set_model(protocol_config(&config)?);
        return match protocol {
            ProtocolArg::SequencePairs | ProtocolArg::Exploratory | ProtocolArg::SingleShot => {
                unreachable!("handled above")
            }
            ProtocolArg::LeaveOneGroupOut => {
                let mut groups = ImageSet::groups(data)?;
                if let Some(names) = &c.classes.classes {
                    for g in &mut groups {
                        g.1 = g.1.restrict(names)?;
                    }
                }
                let report = leave_one_group_out(&params, &groups, bars)?;
                bars.finish();
                if let Some(j) = &c.json {
                    write_json(j, &report)?;
                }
                out.section(
                    format!(
                        "leave one group out over {} groups (accuracy in %, category x group):\n{}",
                        groups.len(),
                        report.table()
                    ),
                    Section::Grouped {
                        heading: format!("leave one group out over {} groups", groups.len()),
                        report,
                    },
                );
                Ok(())
            }
            ProtocolArg::RandomSplits => {
                let all = restrict(ImageSet::pooled(data)?, &c.classes)?;
                warn_matrix_budget(&params, c.train_per_class * all.classes.len());
                let r = random_splits_report(
                    &params,
                    &all,
                    c.splits,
                    c.train_per_class,
                    config.seed,
                    bars,
                )?;
                bars.finish();
                let mut text = format!(
                    "{} random splits of {} images, {} training images per class ({} classes):\n",
                    c.splits,
                    all.items.len(),
                    c.train_per_class,
                    all.classes.len()
                );
                text.push_str("split   seed   mean class accuracy   overall accuracy\n");
                let percent = |x: f64| format!("{:.2}%", 100.0 * x);
                let rows: Vec<[String; 4]> = r
                    .splits
                    .iter()
                    .zip(&r.seeds)
                    .enumerate()
                    .map(|(s, (report, seed))| {
                        [
                            (s + 1).to_string(),
                            seed.to_string(),
                            percent(report.mean_class_accuracy),
                            percent(report.overall_accuracy),
                        ]
                    })
                    .collect();
                for [split, seed, m, o] in &rows {
                    text.push_str(&format!("{split:>5} {seed:>6} {m:>21} {o:>18}\n"));
                }
                let (m, o) = (r.mean_class_accuracy, r.overall_accuracy);
                let (mm, om) = (
                    format!("{:.2} ± {:.2}%", m.mean, m.sd),
                    format!("{:.2} ± {:.2}%", o.mean, o.sd),
                );
                text.push_str(&format!(
                    "mean ± sd    {:>14.2} ± {:.2}% {:>11.2} ± {:.2}%\n",
                    m.mean, m.sd, o.mean, o.sd
                ));
                out.section(text, {
                    let mut rows: Vec<Vec<String>> = rows.iter().map(|r| r.to_vec()).collect();
                    rows.push(vec!["mean ± sd".into(), String::new(), mm, om]);
                    Section::Table {
                        heading: format!(
                            "{} random splits, {} training images per class",
                            c.splits, c.train_per_class
                        ),
                        header: ["split", "seed", "mean class accuracy", "overall accuracy"]
                            .map(String::from)
                            .to_vec(),
                        rows,
                    }
                });
                out.figure(Section::Accuracy {
                    heading: "the test images of all splits together".into(),
                    report: r.pooled.clone(),
                });
                if let Some(j) = &c.json {
                    write_json(j, &r)?;
                }
                Ok(())
            }
            ProtocolArg::TrainTest => {
                let split = match ImageSet::presplit(data)? {
                    Some(s) => s,
                    None => {
                        ImageSet::from_class_folders(data)?.split(c.holdout, None, config.seed)?
                    }
                };
                let train = restrict(split.train, &c.classes)?;
                let test = restrict(split.test, &c.classes)?;
                warn_matrix_budget(&params, train.items.len());
                let mut model = Model::train_set(&params, &train, bars)?;
                if let Some(p) = &c.save_model {
                    model.record_config(&config)?;
                    model_file::save(&model, p)?;
                }
                let confusion = evaluate_images(&model, &test, bars)?;
                bars.finish();
                out.line(format!(
                    "trained on {} images, tested on {} ({} classes){}:",
                    train.items.len(),
                    test.items.len(),
                    train.classes.len(),
                    c.save_model
                        .as_ref()
                        .map(|p| format!("; wrote {}", p.display()))
                        .unwrap_or_default()
                ));
                test_report(out, &confusion.report(), c, "held-out test images")
            }
        };
    }
    let model_path = c.model.as_ref().ok_or_else(|| {
        usage(if laser {
            "eval --laser-log needs --model (or --protocol single-shot / exploratory)"
        } else {
            "eval needs --model (or --protocol to train per fold)"
        })
    })?;
    let bytes = std::fs::read(model_path).map_err(|e| placekit::core::Error::io(model_path, e))?;
    let mut model = model_file::from_bytes(&bytes, model_path)?;
    apply_temporal(&mut model, &c.train.settings.temporal)?;
    out.set_model(summary::model_file(&model, model_path, &bytes));
    if !c.sequence.is_empty() || laser {
        return eval_frames(out, &model, c, bars);
    }
    let data = c
        .data
        .as_ref()
        .ok_or_else(|| usage("eval needs --data or --sequence"))?;
    let test = restrict(ImageSet::test_folder(data)?, &c.classes)?;
    let confusion = evaluate_images(&model, &test, bars)?;
    bars.finish();
    out.line(format!("{} test images:", test.items.len()));
    test_report(out, &confusion.report(), c, "test images")
}
