//! One function per subcommand; each calls the library and prints.

use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use placekit::eval::dataset::tour::{build_tour, TourParams};
use placekit::eval::dataset::{ImageSet, Sequence};
use placekit::eval::plot::timeline;
use placekit::eval::protocol::aggregate_groups;
use placekit::eval::report::Section;
use placekit::experiment::{
    check_scored_frames, evaluate_images, leave_one_group_out, random_splits_report, run_sequence,
    sequence_pairs_report,
};
use placekit::vision::decode::ImageLoader;
use placekit::{model_file, summary, Describer, Description, Model, TemporalModel, TrainParams};

use crate::args::*;
use crate::config::apply_temporal;
use crate::inputs::frames_from_inputs;
use crate::output::{
    numbered, print_report, print_run_reports, sweep_sequences, tracks, write_json, FrameWriter,
};
use crate::progress::Bars;
use crate::usage::usage;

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

pub(crate) fn train(c: TrainCmd, bars: &Bars) -> Result<()> {
    if !c.laser.laser_log.is_empty() {
        return crate::laser::train(c, bars);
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
            let s = set.split(f, None, c.model.seed)?;
            (s.train, Some(s.test))
        }
        None => (set, None),
    };
    warn_matrix_budget(&params, set.items.len());
    let (mut model, skipped) = if c.laser.lenient {
        Model::train_set_skipping_unreadable(&params, &set, bars)?
    } else {
        (Model::train_set(&params, &set, bars)?, Vec::new())
    };
    model.record_config(&config)?;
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

/// `eval --protocol sequence-pairs`: the matrix of per-room averaged rates.
fn eval_sequence_pairs(c: &EvalCmd, bars: &Bars) -> Result<()> {
    if c.sequence.len() < 2 {
        return Err(usage(
            "--protocol sequence-pairs needs two --sequence or more",
        ));
    }
    let config = c.train.config()?;
    let params = config.to_params()?;
    c.record.protocol_config(&config)?;
    let sequences: Vec<(String, Sequence)> = c
        .sequence
        .iter()
        .map(|p| Ok((p.display().to_string(), Sequence::read(p)?)))
        .collect::<placekit::core::Result<_>>()?;
    let r = sequence_pairs_report(&params, &sequences, bars)?;
    bars.finish();
    outln!(
        "train on one sequence, test on another: per-room averaged rate, per frame (with temporal integration)"
    );
    for p in &r.pairs {
        outln!(
            "train {} -> test {}: {:.2}% ({:.2}%), {} frames",
            p.train,
            p.test,
            100.0 * p.unfiltered.mean_class_accuracy,
            100.0 * p.filtered.mean_class_accuracy,
            p.unfiltered.frames
        );
    }
    let (u, f) = (r.mean_unfiltered, r.mean_filtered);
    outln!(
        "mean over {} ordered pairs: {:.2}% ({:.2}%)",
        r.pairs.len(),
        100.0 * u,
        100.0 * f
    );
    c.record.section(|| {
        let pct = |a: f64| format!("{:.2}%", 100.0 * a);
        let mut rows: Vec<Vec<String>> = r
            .pairs
            .iter()
            .map(|p| {
                vec![
                    p.train.clone(),
                    p.test.clone(),
                    pct(p.unfiltered.mean_class_accuracy),
                    pct(p.filtered.mean_class_accuracy),
                    p.unfiltered.frames.to_string(),
                ]
            })
            .collect();
        rows.push(vec![
            format!("mean over {} ordered pairs", r.pairs.len()),
            String::new(),
            pct(u),
            pct(f),
            String::new(),
        ]);
        Section::Table {
            heading: "train on one sequence, test on another (per-room averaged rate)".into(),
            header: [
                "train",
                "test",
                "per frame",
                "with temporal integration",
                "frames",
            ]
            .map(String::from)
            .to_vec(),
            rows,
        }
    });
    if let Some(j) = &c.json {
        write_json(j, &r)?;
    }
    Ok(())
}

pub(crate) fn eval(c: EvalCmd, bars: &Bars) -> Result<()> {
    if c.save_model.is_some() && c.protocol != Some(ProtocolArg::TrainTest) {
        return Err(usage(
            "--save-model saves the one model of --protocol train-test (other protocols train one per fold)",
        ));
    }
    if c.protocol == Some(ProtocolArg::SequencePairs) {
        return eval_sequence_pairs(&c, bars);
    }
    if matches!(
        c.protocol,
        Some(ProtocolArg::Exploratory | ProtocolArg::SingleShot)
    ) || !c.laser.laser_log.is_empty()
    {
        return crate::laser::eval(c, bars);
    }
    if let Some(protocol) = c.protocol {
        let data = c
            .data
            .as_ref()
            .ok_or_else(|| usage("--protocol needs --data"))?;
        let config = c.train.config()?;
        let params = config.to_params()?;
        c.record.protocol_config(&config)?;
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
                outln!(
                    "leave one group out over {} groups (accuracy in %, category x group):",
                    groups.len()
                );
                out!("{}", report.table());
                if let Some(j) = &c.json {
                    write_json(j, &report)?;
                }
                c.record.section(|| Section::Grouped {
                    heading: format!("leave one group out over {} groups", groups.len()),
                    report,
                });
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
                    c.train.seed,
                    bars,
                )?;
                bars.finish();
                outln!(
                    "{} random splits of {} images, {} training images per class ({} classes):",
                    c.splits,
                    all.items.len(),
                    c.train_per_class,
                    all.classes.len()
                );
                outln!("split   seed   mean class accuracy   overall accuracy");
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
                    outln!("{split:>5} {seed:>6} {m:>21} {o:>18}");
                }
                let (m, o) = (r.mean_class_accuracy, r.overall_accuracy);
                let (mm, om) = (
                    format!("{:.2} ± {:.2}%", m.mean, m.sd),
                    format!("{:.2} ± {:.2}%", o.mean, o.sd),
                );
                outln!(
                    "mean ± sd    {:>14.2} ± {:.2}% {:>11.2} ± {:.2}%",
                    m.mean,
                    m.sd,
                    o.mean,
                    o.sd
                );
                c.record.section(|| {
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
                c.record.section(|| Section::Accuracy {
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
                        ImageSet::from_class_folders(data)?.split(c.holdout, None, c.train.seed)?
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
                outln!(
                    "trained on {} images, tested on {} ({} classes){}:",
                    train.items.len(),
                    test.items.len(),
                    train.classes.len(),
                    c.save_model
                        .as_ref()
                        .map(|p| format!("; wrote {}", p.display()))
                        .unwrap_or_default()
                );
                print_report(&confusion.report(), &c, "held-out test images")
            }
        };
    }
    let model_path = c
        .model
        .as_ref()
        .ok_or_else(|| usage("eval needs --model (or --protocol to train per fold)"))?;
    let mut model = model_file::load(model_path)?;
    apply_temporal(&mut model, &c.train.temporal)?;
    c.record.model_file(model_path, &model)?;
    if !c.sequence.is_empty() && !c.sweep_window.is_empty() {
        let evidence = sequence_evidence(&model, &c, bars)?;
        return sweep_sequences(&model, &c, evidence, bars);
    }
    if !c.sequence.is_empty() {
        return eval_sequences(&model, &c, bars);
    }
    let data = c
        .data
        .as_ref()
        .ok_or_else(|| usage("eval needs --data or --sequence"))?;
    let test = restrict(ImageSet::test_folder(data)?, &c.classes)?;
    let confusion = evaluate_images(&model, &test, bars)?;
    bars.finish();
    outln!("{} test images:", test.items.len());
    print_report(&confusion.report(), &c, "test images")
}

fn eval_sequences(model: &Model, c: &EvalCmd, bars: &Bars) -> Result<()> {
    let scored = c.classes.classes.as_deref();
    let mut filtered = Vec::new();
    let mut unfiltered = Vec::new();
    for (i, seq_path) in c.sequence.iter().enumerate() {
        let seq = Sequence::read(seq_path)?;
        check_scored_frames(model, &seq, scored, seq_path)?;
        let run = run_sequence(model, &seq, scored, bars)?;
        bars.finish();
        c.record.section(|| Section::Timeline {
            heading: format!("{}: ground truth and predictions", seq_path.display()),
            classes: model.classes().names().to_vec(),
            tracks: tracks(Some(&run.truth), &run.outputs),
        });
        if let Some(p) = &c.plot {
            let p = if c.sequence.len() > 1 {
                numbered(p, i + 1)
            } else {
                p.clone()
            };
            let title = format!("{}: ground truth and predictions", seq_path.display());
            timeline(
                &p,
                model.classes().names(),
                &tracks(Some(&run.truth), &run.outputs),
                &title,
            )?;
        }
        let stem = seq_path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let name = if filtered.iter().any(|(n, _)| *n == stem) {
            format!("{stem}-{}", i + 1)
        } else {
            stem
        };
        filtered.push((name.clone(), run.filtered));
        unfiltered.push((name, run.unfiltered));
    }
    if let ([(name, f)], [(_, u)]) = (filtered.as_slice(), unfiltered.as_slice()) {
        let (f, u) = (f.report(), u.report());
        outln!("{name}: {} scored frames", f.frames);
        return print_run_reports(
            ("without the filter:", &u),
            ("with the filter:", &f),
            c.confusion.then_some(("", &f)),
            c,
        );
    }
    let (f, u) = (aggregate_groups(&filtered)?, aggregate_groups(&unfiltered)?);
    outln!(
        "{} sequences; accuracy in %, category x sequence",
        c.sequence.len()
    );
    outln!("without the filter:");
    out!("{}", u.table());
    outln!("with the filter:");
    out!("{}", f.table());
    if let Some(j) = &c.json {
        write_json(j, &serde_json::json!({ "filtered": f, "unfiltered": u }))?;
    }
    c.record.section(|| Section::Grouped {
        heading: "per frame, without the filter (category x sequence)".into(),
        report: u,
    });
    c.record.section(|| Section::Grouped {
        heading: "with the filter (category x sequence)".into(),
        report: f,
    });
    Ok(())
}

/// The evidence of every `--sequence`: the sequence and ln P(Z_t | c) per frame.
fn sequence_evidence(
    model: &Model,
    c: &EvalCmd,
    bars: &Bars,
) -> Result<Vec<(Sequence, Vec<Vec<f64>>)>> {
    let mut evidence = Vec::new();
    for p in &c.sequence {
        evidence.push(placekit::experiment::read_sequence_evidence(
            model,
            p,
            c.classes.classes.as_deref(),
            bars,
        )?);
        bars.finish();
    }
    Ok(evidence)
}

pub(crate) fn classify(c: ClassifyCmd, bars: &Bars) -> Result<()> {
    let mut model = model_file::load(&c.model)?;
    let explicit_temporal = c.temporal.temporal()?.is_some();
    apply_temporal(&mut model, &c.temporal)?;
    let sources = [
        !c.inputs.is_empty(),
        c.sequence.is_some(),
        c.list.is_some(),
        c.bag.is_some(),
        !c.laser.laser_log.is_empty(),
    ];
    if sources.iter().filter(|&&s| s).count() != 1 {
        return Err(usage("give exactly one of: image files/folders, --sequence FILE, --list FILE (or `-` for stdin), --bag FILE --topic T, --laser-log FILE"));
    }
    if !c.laser.laser_log.is_empty() {
        return crate::laser::classify(&model, &c, bars);
    }
    if let Some(bag) = &c.bag {
        return crate::bag::classify(&model, &c, bag);
    }
    let stdout = std::io::stdout();
    let mut writer = FrameWriter::new(
        std::io::BufWriter::new(stdout.lock()),
        c.format,
        model.classes().clone(),
    )?;
    if c.list.as_deref() == Some(Path::new("-")) {
        return classify_stdin(&model, &mut writer, c.plot.as_deref(), c.strict);
    }
    let seq = if let Some(s) = &c.sequence {
        Sequence::read(s)?
    } else if let Some(l) = &c.list {
        let text = std::fs::read_to_string(l)
            .with_context(|| format!("{}: cannot read the list", l.display()))?;
        let base = l.parent().unwrap_or(Path::new("."));
        let paths: Vec<PathBuf> = text
            .lines()
            .map(str::trim)
            .filter(|s| !s.is_empty())
            .map(|s| base.join(s))
            .collect();
        frames_from_inputs(&paths)?
    } else {
        frames_from_inputs(&c.inputs)?
    };
    if seq.is_empty() {
        return Err(usage("no images to classify"));
    }
    if !c.inputs.is_empty() && !explicit_temporal {
        model.set_temporal(TemporalModel::None)?;
        eprintln!(
            "placekit: {} image(s) classified one by one: files and folders are not a sequence (--integrate bayes runs the filter over them in this order; --sequence and --list are sequences)",
            seq.len()
        );
    }
    let evidence = placekit::experiment::sequence_evidence(&model, &seq, bars)?;
    bars.finish();
    let oracle = model.temporal().wants_oracle_reset();
    let mut stream = model.stream()?;
    let frame_truth = placekit::experiment::truth(&model, &seq, None);
    let (mut outputs, mut truth) = (Vec::new(), Vec::new());
    for (i, f) in seq.frames.iter().enumerate() {
        if seq.restarts_at(i, oracle) {
            stream.reset();
        }
        let path = f.path.as_deref().unwrap_or(Path::new(""));
        match evidence.frame(i) {
            Ok(ll) => {
                let o = stream.push_log_likelihood(ll)?;
                writer.write(i, path, f.label.as_deref(), &o)?;
                truth.push(frame_truth[i]);
                outputs.push(o);
            }
            Err(e) if c.strict => return Err(anyhow::anyhow!("frame {i}: {e}")),
            Err(e) => writer.write_error(i, &path.to_string_lossy(), &e.to_string())?,
        }
    }
    writer.flush()?;
    if let Some(p) = &c.plot {
        let labelled = seq.frames.iter().any(|f| f.label.is_some());
        let t = tracks(labelled.then_some(truth.as_slice()), &outputs);
        timeline(p, model.classes().names(), &t, "placekit classify")?;
    }
    Ok(())
}

/// Frame by frame from stdin, printing each answer as soon as it is known. Blank lines are
/// skipped (they use no frame number); a line whose image cannot be read or classified, or
/// that is not UTF-8, gets an error line and the stream goes on (with `strict`, it ends the
/// command).
fn classify_stdin<W: Write>(
    model: &Model,
    writer: &mut FrameWriter<W>,
    plot: Option<&Path>,
    strict: bool,
) -> Result<()> {
    let mut stream = model.stream()?;
    let mut outputs = Vec::new();
    let mut frame = 0;
    for line in std::io::stdin().lock().split(b'\n') {
        let line = line.context("reading stdin")?;
        let text = std::str::from_utf8(&line).map(str::trim);
        if text.is_ok_and(str::is_empty) {
            continue;
        }
        let i = frame;
        frame += 1;
        let result = match text {
            Ok(p) => model
                .image_loader()
                .load_gray(Path::new(p))
                .and_then(|img| stream.push(&img))
                .map_err(|e| e.to_string()),
            Err(_) => Err(format!(
                "the path is not UTF-8 text (bytes {:02x?}); rename the file or list it in UTF-8",
                line.trim_ascii()
            )),
        };
        let shown = text.unwrap_or("");
        match result {
            Ok(o) => {
                writer.write(i, Path::new(shown), None, &o)?;
                if plot.is_some() {
                    outputs.push(o);
                }
            }
            Err(e) if strict => {
                writer.flush()?;
                return Err(anyhow::anyhow!("frame {i}: {e}"));
            }
            Err(e) => writer.write_error(i, shown, &e)?,
        }
        writer.flush()?;
    }
    if let Some(p) = plot {
        timeline(
            p,
            model.classes().names(),
            &tracks(None, &outputs),
            "placekit classify",
        )?;
    }
    Ok(())
}

pub(crate) fn describe(c: DescribeCmd) -> Result<()> {
    if !c.laser.laser_log.is_empty() {
        return crate::laser::describe(&c);
    }
    let model = c.model.as_deref().map(model_file::load).transpose()?;
    let (loader, mut describer) = match &model {
        Some(m) => (m.image_loader().clone(), m.describer()?),
        None => (
            ImageLoader::default(),
            Describer::new(&c.descriptor.descriptor()?)?,
        ),
    };
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let mut header_written = false;
    for path in &c.images {
        let d = describer.describe_file(&loader, path)?;
        let codewords = match &model {
            Some(m) if !matches!(m.quantizer(), placekit::Quantizer::Features(_)) => {
                Some(m.encode(&d)?)
            }
            _ => None,
        };
        let sparse_values: Vec<f32>;
        let (windows, bins, values): (usize, usize, &[f32]) = match &d {
            Description::Spatial(s) => (s.windows(), s.bins(), s.as_slice()),
            Description::Global(v) => (1, v.len(), v.as_slice()),
            Description::Sparse(cells) => {
                sparse_values = cells.iter().map(|&(_, v)| v).collect();
                (1, cells.len(), &sparse_values)
            }
            Description::Parts(_) => {
                return Err(usage(
                    "describe prints one descriptor: describe each part of the combination",
                ))
            }
        };
        let cells: Option<Vec<u32>> = match &d {
            Description::Sparse(c) => Some(c.iter().map(|&(i, _)| i).collect()),
            _ => None,
        };
        match c.format {
            VectorFormat::Json => {
                let v = serde_json::json!({
                    "path": path.to_string_lossy(),
                    "windows": windows,
                    "bins": bins,
                    "values": values,
                    "cells": cells,
                    "codewords": codewords,
                });
                serde_json::to_writer(&mut out, &v)?;
                writeln!(out)?;
            }
            VectorFormat::Csv => {
                if !header_written {
                    header_written = true;
                    write!(out, "path")?;
                    match &cells {
                        Some(_) => write!(out, ",cell:value...")?,
                        None => (0..values.len()).try_for_each(|i| write!(out, ",value_{i}"))?,
                    }
                    for i in 0..codewords.as_ref().map_or(0, Vec::len) {
                        write!(out, ",codeword_{i}")?;
                    }
                    writeln!(out)?;
                }
                write!(out, "{}", crate::output::csv_field(&path.to_string_lossy()))?;
                match &cells {
                    Some(cells) => {
                        for (c, v) in cells.iter().zip(values) {
                            write!(out, ",{c}:{v}")?;
                        }
                    }
                    None => {
                        for v in values {
                            write!(out, ",{v}")?;
                        }
                    }
                }
                for w in codewords.iter().flatten() {
                    write!(out, ",{w}")?;
                }
                writeln!(out)?;
            }
        }
    }
    out.flush()?;
    Ok(())
}

pub(crate) fn describe_model(c: DescribeModelCmd) -> Result<()> {
    let bytes = std::fs::read(&c.model).map_err(|e| placekit::core::Error::io(&c.model, e))?;
    let m = model_file::from_bytes(&bytes, &c.model)?;
    if let Some(out) = &c.upgrade {
        model_file::save(&m, out)?;
        outln!(
            "wrote {} (format version {}) from {} (format version {})",
            out.display(),
            model_file::FORMAT_VERSION,
            c.model.display(),
            model_file::format_version(&bytes).unwrap_or(model_file::FORMAT_VERSION)
        );
        return Ok(());
    }
    if c.config {
        let text = m.provenance().config.as_deref().ok_or_else(|| {
            anyhow::anyhow!(
                "{}: no training configuration recorded (models of format 4 and older, or trained through the library without one)",
                c.model.display()
            )
        })?;
        out!("{text}");
        return Ok(());
    }
    out!("{}", summary::model_file(&m, &c.model, &bytes));
    if let Some(path) = &c.umatrix {
        let placekit::Quantizer::Som { som, .. } = m.quantizer() else {
            return Err(usage("--umatrix needs a model with a SOM codebook"));
        };
        placekit::eval::plot::heatmap(path, som.side(), som.side(), &som.u_matrix())?;
        outln!("U-matrix        written to {}", path.display());
    }
    Ok(())
}

pub(crate) fn make_tour(c: MakeTourCmd) -> Result<()> {
    let timeline = Sequence::read(&c.labels)?;
    let dir =
        std::fs::canonicalize(&c.images).with_context(|| format!("{}", c.images.display()))?;
    let images = ImageSet::from_class_folders(&dir)?;
    let map = c
        .map
        .iter()
        .map(|m| {
            m.split_once('=')
                .map(|(a, b)| (a.to_string(), b.to_string()))
                .ok_or_else(|| usage(format!("--map `{m}`: expected LABEL=CLASS")))
        })
        .collect::<Result<Vec<_>>>()?;
    let params = TourParams {
        seed: c.seed,
        dwell: c.dwell,
        map,
        filler: c.filler.clone(),
    };
    // Image paths relative to the tour file, which then moves with the data.
    let out_dir = match c.out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let out_dir =
        std::fs::canonicalize(out_dir).with_context(|| format!("{}", out_dir.display()))?;
    let tour = build_tour(&timeline, &images, &params)?.relative_to(&out_dir);
    placekit::core::fsio::write_atomic(&c.out, tour.to_csv()?.as_bytes())?;
    let scored = tour
        .frames
        .iter()
        .filter(|f| {
            f.label
                .as_deref()
                .is_some_and(|l| images.classes.index_of(l).is_some())
        })
        .count();
    outln!(
        "wrote {} ({} frames, {} with an image class label)",
        c.out.display(),
        tour.len(),
        scored
    );
    Ok(())
}

pub(crate) fn demo(c: DemoCmd, bars: &Bars) -> Result<()> {
    let params = placekit::demo::DemoParams {
        seed: c.seed.unwrap_or(placekit::demo::DemoParams::default().seed),
        ..Default::default()
    };
    if let Some(out) = &c.out {
        std::fs::create_dir_all(out).with_context(|| format!("{}", out.display()))?;
    }
    let r = placekit::demo::run(&params, c.out.as_deref(), bars)?;
    bars.finish();
    outln!(
        "placekit demo: a SYNTHETIC world of {} procedurally drawn room types.",
        r.model.classes().len()
    );
    outln!(
        "Trained the VPC pipeline (spatial CENTRIST, k-means++ K = {} per sub-window, naive Bayes) on {} images,",
        params.k,
        params.train_per_class * r.model.classes().len()
    );
    outln!(
        "then toured {} frames ({}% non-characteristic wall views, unlabelled transitions).\n",
        r.tour_frames,
        (params.uninformative * 100.0).round()
    );
    outln!("per frame, without the Bayesian filter:");
    out!("{}", r.unfiltered.table());
    outln!("\nwith the Bayesian filter (p_stay = 0.99):");
    out!("{}", r.filtered.table());
    let laser = placekit::demo::run_laser(
        &placekit::demo::LaserDemoParams {
            seed: c
                .seed
                .unwrap_or(placekit::demo::LaserDemoParams::default().seed),
            ..Default::default()
        },
        c.out.as_deref(),
        bars,
    )?;
    bars.finish();
    outln!(
        "\nLaser: Mozos et al.'s scan features and boosted stumps, trained on room tours of {} generated",
        placekit::demo::LaserDemoParams::default().train_apartments
    );
    outln!(
        "apartments (simulated Hokuyo URG-04LX), then a walk of {} scans through another apartment.\n",
        laser.tour_frames
    );
    outln!("per scan, without the Bayesian filter:");
    out!("{}", laser.unfiltered.table());
    outln!("\nwith the Bayesian filter (p_stay = 0.99):");
    out!("{}", laser.filtered.table());
    outln!("\nThese images and apartments are drawings, not real data; accuracy on real data is in docs/experiments.md.");
    match &c.out {
        Some(out) => {
            outln!("Files written to {}. Try:", out.display());
            outln!("  placekit eval --model {0}/model.placekit --sequence {0}/tour.csv --plot {0}/tour.png", out.display());
            outln!(
                "  placekit train --data {0}/train --out {0}/again.placekit --k 16",
                out.display()
            );
            outln!(
                "  placekit eval --model {0}/laser.placekit --laser-log {0}/laser-tour.txt --plot {0}/laser-tour.png",
                out.display()
            );
        }
        None => outln!(
            "Run `placekit demo --out DIR` to write the images, tour, model and timeline plot."
        ),
    }
    Ok(())
}
