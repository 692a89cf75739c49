//! `eval --model` on labelled frames, the images of each `--sequence` or the scans of
//! `--laser-log`: one road for both senses (the library's [`run`]: the frames described, then
//! the model's temporal integrator), or a sweep of window lengths on one evidence pass. Only
//! what is printed is the sense's: a scan set's single-scan evaluation first and its pose map;
//! a table per sequence.

use std::path::{Path, PathBuf};

use anyhow::Result;
use placekit::eval::dataset::{ScanSet, Sequence};
use placekit::eval::plot::{pose_map, timeline, PoseMap};
use placekit::eval::protocol::aggregate_groups;
use placekit::eval::report::{Outcome, Section};
use placekit::experiment::{check_scored_frames, run, SequenceRun};
use placekit::frames::LabelledFrames;
use placekit::{summary, FrameOutput, Model};

use crate::args::EvalCmd;
use crate::inputs::read_scans;
use crate::output::{numbered, run_reports, sweep_sequences, write_json};
use crate::progress::Bars;
use crate::usage::usage;

/// `eval --model M --sequence S...` or `eval --model M --laser-log L...`.
pub(super) fn eval_frames(
    out: &mut Outcome,
    model: &Model,
    c: &EvalCmd,
    bars: &Bars,
) -> Result<()> {
    let scored = c.classes.classes.as_deref();
    let (set, sequences);
    let frames: Vec<(&Path, LabelledFrames)> = if c.laser.laser_log.is_empty() {
        sequences = c
            .sequence
            .iter()
            .map(|p| -> Result<Sequence> {
                let s = Sequence::read(p)?;
                check_scored_frames(model, &s, scored, p)?;
                Ok(s)
            })
            .collect::<Result<Vec<_>>>()?;
        c.sequence
            .iter()
            .map(PathBuf::as_path)
            .zip(sequences.iter().map(LabelledFrames::from))
            .collect()
    } else {
        set = read_scans(&c.laser.laser_log, &c.laser.labels, &c.laser)?;
        let origin = c.laser.laser_log[0].as_path();
        let frames = LabelledFrames::from(&set);
        check_scored_frames(model, &frames.timeline(), scored, origin)?;
        vec![(origin, frames)]
    };
    if !c.sweep_window.is_empty() {
        let mut evidence = Vec::with_capacity(frames.len());
        for (_, f) in &frames {
            let lls = f.log_likelihoods(model, bars)?;
            bars.finish();
            evidence.push((f.timeline().into_owned(), lls));
        }
        return sweep_sequences(out, model, c, evidence);
    }
    let mut runs = Vec::with_capacity(frames.len());
    for (path, f) in &frames {
        runs.push((*path, run(model, *f, scored, bars)?));
        bars.finish();
    }
    match (frames.as_slice(), runs.as_slice()) {
        ([(_, LabelledFrames::Scans(set))], [(_, run)]) => report_scan_run(out, model, set, run, c),
        _ => report_sequence_runs(out, model, &runs, c),
    }
}

/// A scan set's two reports (single scans first: the single-shot evaluation) and its
/// timeline; its pose map and JSON written.
pub(super) fn report_scan_run(
    out: &mut Outcome,
    model: &Model,
    set: &ScanSet,
    run: &SequenceRun,
    c: &EvalCmd,
) -> Result<()> {
    let (f, u) = (run.filtered.report(), run.unfiltered.report());
    out.line(format!("{} scored scans", u.frames));
    let integrated = format!(
        "with temporal integration ({})",
        summary::integrator(model, "scans")
    );
    run_reports(
        out,
        ("single scans (no temporal integration)", &u),
        (&integrated, &f),
        c.confusion.then_some(("confusion (single scans):\n", &u)),
        c,
    )?;
    const TITLE: &str = "laser scans: ground truth and predictions";
    if let Some(p) = &c.plot {
        timeline(
            p,
            model.classes().names(),
            &placekit::timeline_tracks(Some(&run.truth), &run.outputs),
            TITLE,
        )?;
    }
    out.figure(Section::Timeline {
        heading: TITLE.into(),
        classes: model.classes().names().to_vec(),
        tracks: placekit::timeline_tracks(Some(&run.truth), &run.outputs),
    });
    if let Some(p) = &c.map {
        draw_scan_map(p, model, set, &run.outputs, false)?;
    }
    Ok(())
}

/// The pose map of a run over scans: each pose coloured by its decision, filtered or not.
pub(crate) fn draw_scan_map(
    path: &Path,
    model: &Model,
    set: &ScanSet,
    outputs: &[FrameOutput],
    filtered: bool,
) -> Result<()> {
    let decisions = outputs
        .iter()
        .map(|o| if filtered { o.filtered } else { o.predicted });
    let map = PoseMap::of_scans(set, decisions)
        .ok_or_else(|| usage("--map needs a pose for every scan"))?;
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

/// The runs over image sequences (one: its two reports; several: category x sequence
/// tables), with a timeline per sequence (written with `--plot`).
fn report_sequence_runs(
    out: &mut Outcome,
    model: &Model,
    runs: &[(&Path, SequenceRun)],
    c: &EvalCmd,
) -> Result<()> {
    let mut filtered = Vec::new();
    let mut unfiltered = Vec::new();
    for (i, (seq_path, run)) in runs.iter().enumerate() {
        let title = format!("{}: ground truth and predictions", seq_path.display());
        out.figure(Section::Timeline {
            heading: title.clone(),
            classes: model.classes().names().to_vec(),
            tracks: placekit::timeline_tracks(Some(&run.truth), &run.outputs),
        });
        if let Some(p) = &c.plot {
            let p = if runs.len() > 1 {
                numbered(p, i + 1)
            } else {
                p.clone()
            };
            timeline(
                &p,
                model.classes().names(),
                &placekit::timeline_tracks(Some(&run.truth), &run.outputs),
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
        filtered.push((name.clone(), run.filtered.clone()));
        unfiltered.push((name, run.unfiltered.clone()));
    }
    if let ([(name, f)], [(_, u)]) = (filtered.as_slice(), unfiltered.as_slice()) {
        let (f, u) = (f.report(), u.report());
        out.line(format!("{name}: {} scored frames", f.frames));
        return run_reports(
            out,
            ("without the filter", &u),
            ("with the filter", &f),
            c.confusion.then_some(("", &f)),
            c,
        );
    }
    let (f, u) = (aggregate_groups(&filtered)?, aggregate_groups(&unfiltered)?);
    out.line(format!(
        "{} sequences; accuracy in %, category x sequence",
        runs.len()
    ));
    if let Some(j) = &c.json {
        write_json(j, &serde_json::json!({ "filtered": f, "unfiltered": u }))?;
    }
    out.section(
        format!("without the filter:\n{}", u.table()),
        Section::Grouped {
            heading: "per frame, without the filter (category x sequence)".into(),
            report: u,
        },
    );
    out.section(
        format!("with the filter:\n{}", f.table()),
        Section::Grouped {
            heading: "with the filter (category x sequence)".into(),
            report: f,
        },
    );
    Ok(())
}
