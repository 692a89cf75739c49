//! The scan side of `train`, `eval`, `classify` and `describe` (`--laser-log`: CARMEN logs, DR
//! files and folders), with the exploratory and single-shot protocols. Everything after
//! reading the scans is the library's and the same as for images.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use placekit::eval::dataset::{ScanSet, Sequence};
use placekit::eval::plot::{pose_map, timeline, PoseMap};
use placekit::eval::report::Section;
use placekit::experiment::{run_scans, train_scan_set, train_scans_configured, SequenceRun};
use placekit::exploratory::{exploratory, scored_classes, ExploratoryParams, RoomDecision};
use placekit::{model_file, summary, Model, TrainParams};

use crate::args::*;
use crate::config::apply_temporal;
use crate::inputs::{read_all, read_scans, selected};
use crate::output::tracks;
use crate::output::{print_run_reports, write_json, FrameWriter};
use crate::progress::Bars;
use crate::usage::usage;

/// The configuration with the laser defaults, and its parameters with the decision list's
/// class order resolved.
fn laser_params(
    m: &ModelArgs,
    classes: &placekit::core::ClassSet,
) -> Result<(placekit::config::TrainConfig, TrainParams)> {
    Ok(m.config()?.laser_params(classes)?)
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

/// `train --laser-log ...`.
pub fn train(c: TrainCmd, bars: &Bars) -> Result<()> {
    let set = read_scans(&c.laser.laser_log, &c.laser.labels, &c.laser)?;
    let classes = set.classes(c.classes.classes.as_deref())?;
    let model = train_scans_configured(
        &c.model.config()?,
        &set,
        &classes,
        c.laser.scan_stride,
        bars,
    )?;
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

/// The pose map of a run: the scans' end points in grey, each pose coloured by its decision.
fn draw_map(
    path: &Path,
    model: &Model,
    set: &ScanSet,
    run: &SequenceRun,
    filtered: bool,
) -> Result<()> {
    let mut map = PoseMap::default();
    for (s, o) in set.scans.iter().zip(&run.outputs) {
        let Some(p) = s.pose else {
            return Err(usage("--map needs a pose for every scan"));
        };
        map.poses.push((
            p.x,
            p.y,
            Some(if filtered { o.filtered } else { o.predicted }),
        ));
    }
    // Every 10th scan's end points are enough to draw the walls.
    for s in set.scans.iter().step_by(10) {
        let p = s.pose.unwrap_or_default();
        let (c, si) = (p.theta.cos(), p.theta.sin());
        for (x, y) in s.points() {
            let (x, y) = (x as f64, y as f64);
            if x * x + y * y < 30.0 * 30.0 {
                map.background
                    .push((p.x + c * x - si * y, p.y + si * x + c * y));
            }
        }
    }
    let title = format!(
        "predicted category at every scan pose ({})",
        if filtered {
            "with temporal integration"
        } else {
            "single scans"
        }
    );
    pose_map(path, model.classes().names(), &map, &title)?;
    Ok(())
}

/// Prints a run's two reports and writes its plots and JSON.
fn report_run(model: &Model, set: &ScanSet, run: &SequenceRun, c: &EvalCmd) -> Result<()> {
    let (f, u) = (run.filtered.report(), run.unfiltered.report());
    outln!("{} scored scans", u.frames);
    let integrated = format!("with temporal integration ({}):", temporal_name(model));
    print_run_reports(
        ("single scans (no temporal integration):", &u),
        (&integrated, &f),
        c.confusion.then_some(("confusion (single scans):\n", &u)),
        c,
    )?;
    const TITLE: &str = "laser scans: ground truth and predictions";
    if let Some(p) = &c.plot {
        timeline(
            p,
            model.classes().names(),
            &tracks(Some(&run.truth), &run.outputs),
            TITLE,
        )?;
    }
    c.record.section(|| Section::Timeline {
        heading: TITLE.into(),
        classes: model.classes().names().to_vec(),
        tracks: tracks(Some(&run.truth), &run.outputs),
    });
    if let Some(p) = &c.map {
        draw_map(p, model, set, run, false)?;
    }
    Ok(())
}

fn temporal_name(model: &Model) -> String {
    match model.temporal() {
        placekit::TemporalModel::None => "none".into(),
        placekit::TemporalModel::BayesFilter(b) => {
            format!("Bayesian filter, p_stay = {}", b.p_stay)
        }
        placekit::TemporalModel::Window(w) => format!(
            "window of {} scans",
            w.length
                .map(|l| l.to_string())
                .unwrap_or_else(|| "all".into())
        ),
    }
}

/// `eval` with laser data: a model on scans, or the exploratory and single-shot protocols.
pub fn eval(c: EvalCmd, bars: &Bars) -> Result<()> {
    if c.laser.laser_log.is_empty() {
        return Err(usage("this protocol reads laser scans: give --laser-log"));
    }
    let scored = c.classes.classes.as_deref();
    match c.protocol {
        Some(ProtocolArg::Exploratory) => {
            let set = read_scans(&c.laser.laser_log, &c.laser.labels, &c.laser)?;
            let classes = scored_classes(&set, c.classes.classes.as_deref())?;
            let (config, params) = laser_params(&c.train, &classes)?;
            c.record.protocol_config(&config)?;
            let decision = c.room_decision;
            let ep = ExploratoryParams {
                trials: c.trials,
                train_fraction: c.train_fraction,
                decision,
                train_stride: c.laser.scan_stride,
                seed: c.train.seed,
            };
            let report = exploratory(&params, &set, &classes, &ep, bars)?;
            bars.finish();
            outln!(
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
            );
            outln!("classifier: {}", summary::training_params(&params));
            out!("{}", report.table());
            if let Some(j) = &c.json {
                write_json(j, &report)?;
            }
            c.record.section(|| Section::Text {
                heading: format!("exploratory room categorization over {} trials", c.trials),
                text: report.table(),
            });
            Ok(())
        }
        Some(ProtocolArg::SingleShot) => {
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
            let (config, params) = laser_params(&c.train, &classes)?;
            c.record.protocol_config(&config)?;
            let mut model = train_scan_set(&params, &train, &classes, c.laser.scan_stride, bars)?;
            apply_temporal(&mut model, &c.train.temporal)?;
            let run = run_scans(&model, &test, scored, bars)?;
            bars.finish();
            outln!(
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
            );
            report_run(&model, &test, &run, &c)
        }
        _ => {
            let model_path = c.model.as_ref().ok_or_else(|| {
                usage("eval --laser-log needs --model (or --protocol single-shot / exploratory)")
            })?;
            let mut model = model_file::load(model_path)?;
            apply_temporal(&mut model, &c.train.temporal)?;
            c.record.model_file(model_path, &model)?;
            let set = read_scans(&c.laser.laser_log, &c.laser.labels, &c.laser)?;
            if !c.sweep_window.is_empty() {
                let scans: Vec<&placekit::laser::Scan> = set.scans.iter().collect();
                let lls = placekit::experiment::scan_log_likelihoods(&model, &scans, bars)?;
                bars.finish();
                return crate::output::sweep_sequences(
                    &model,
                    &c,
                    vec![(Sequence::from(&set), lls)],
                    bars,
                );
            }
            let run = run_scans(&model, &set, scored, bars)?;
            bars.finish();
            report_run(&model, &set, &run, &c)
        }
    }
}

/// `classify --laser-log`: one line per scan, frame by frame through the stream.
pub fn classify(model: &Model, c: &ClassifyCmd, bars: &Bars) -> Result<()> {
    let set = read_scans(&c.laser.laser_log, &c.laser.labels, &c.laser)?;
    let run = run_scans(model, &set, None, bars)?;
    bars.finish();
    let stdout = std::io::stdout();
    let mut writer = FrameWriter::new(
        std::io::BufWriter::new(stdout.lock()),
        c.format,
        model.classes().clone(),
    )?;
    for (i, (s, o)) in set.scans.iter().zip(&run.outputs).enumerate() {
        let name = PathBuf::from(format!("{}#t={}", set.groups[set.group[i]], s.timestamp));
        writer.write(i, &name, set.labels[i].as_deref(), o)?;
    }
    writer.flush()?;
    if let Some(p) = &c.plot {
        let labelled = set.labels.iter().any(Option::is_some);
        timeline(
            p,
            model.classes().names(),
            &tracks(labelled.then_some(run.truth.as_slice()), &run.outputs),
            "placekit classify (laser)",
        )?;
    }
    if let Some(p) = &c.map {
        draw_map(p, model, &set, &run, true)?;
    }
    Ok(())
}

/// `describe --laser-log`: the features of every scan, CSV with a header.
pub fn describe(c: &DescribeCmd) -> Result<()> {
    let set = read_scans(&c.laser.laser_log, &c.laser.labels, &c.laser)?;
    let mut d = c.descriptor.clone();
    d.descriptor
        .get_or_insert(placekit::spec::DescriptorChoice::Mozos);
    let descriptor = match &c.model {
        Some(m) => model_file::load(m)?.descriptor().clone(),
        None => d.descriptor()?,
    };
    if let placekit::Descriptor::Hoc {
        params, library, ..
    } = &descriptor
    {
        let Some(path) = &c.picture else {
            let names: Vec<String> = (0..params.len(library))
                .map(|k| format!("hoc{k}"))
                .collect();
            return write_feature_rows(&set, &names, |s| {
                placekit::laser::hoc::describe(library, params, s)
            });
        };
        let scan = set
            .scans
            .get(c.scan)
            .ok_or_else(|| usage(format!("--scan {}: there are {} scans", c.scan, set.len())))?;
        let layer = params.layer.max(1);
        let parts = library.infer(scan, layer)?;
        let extent = if params.long_range { 10.0 } else { 5.6 };
        let title = format!("layer {layer}: {} parts in scan {}", parts.len(), c.scan);
        placekit::eval::parts_figure::scan_parts_figure(
            path, library, scan, &parts, extent, &title,
        )?;
        outln!("{title}; drew {}", path.display());
        return Ok(());
    }
    let placekit::Descriptor::Mozos { features, .. } = &descriptor else {
        return Err(usage(
            "describe --laser-log prints laser features: use --descriptor mozos or hoc",
        ));
    };
    write_feature_rows(&set, &features.names(), |s| features.describe(s))
}

/// One CSV row per scan, `scan,time,label,` then its features, under a header.
fn write_feature_rows<N: AsRef<str>, V: IntoIterator<Item = f32>>(
    set: &ScanSet,
    names: &[N],
    describe: impl Fn(&placekit::laser::scan::Scan) -> placekit::core::Result<V>,
) -> Result<()> {
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let names: Vec<&str> = names.iter().map(|n| n.as_ref()).collect();
    writeln!(out, "scan,time,label,{}", names.join(","))?;
    for (i, s) in set.scans.iter().enumerate() {
        let v = describe(s).with_context(|| format!("scan {i} of {}", set.groups[set.group[i]]))?;
        write!(
            out,
            "{i},{},{}",
            s.timestamp,
            set.labels[i].as_deref().unwrap_or("")
        )?;
        for x in v {
            write!(out, ",{x}")?;
        }
        writeln!(out)?;
    }
    out.flush()?;
    Ok(())
}
