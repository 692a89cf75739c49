//! A trained model on labelled frames, the images of each `--sequence` or the scans of
//! `--laser-log`: one road for both senses (the frames described, then the model's temporal
//! integrator: [`crate::experiment::run`]), or a sweep of window lengths on one evidence pass
//! (Guillaume et al. 2011, Fig. 2 and 4). Only what is reported is the sense's: a scan set's
//! single-scan evaluation first and its pose map; a table per sequence.

use std::path::{Path, PathBuf};

use placekit_core::{Error, Result};
use placekit_eval::dataset::{ScanSet, Sequence};
use placekit_eval::plot::{pose_map, timeline, PoseMap};
use placekit_eval::protocol::aggregate_groups;
use placekit_eval::report::{Outcome, Section};
use placekit_laser::doorway::{door_crossings, DoorParams};
use placekit_temporal::ChangePointParams;

use super::exports::{export_json, numbered, run_reports};
use super::{EvalRequest, RunCalibration};
use crate::experiment::{
    check_scored_frames, integrate_sequence, smooth_sequence, smoothing_params, SequenceRun,
    SmoothedRun,
};
use crate::frames::LabelledFrames;
use crate::progress::Progress;
use crate::window_sweep::{window_sweep, SweepSettings};
use crate::{summary, timeline_tracks, FrameOutput, Model};

/// `eval --model M --sequence S...` or `eval --model M --laser-log L...`.
pub(super) fn evaluate(
    out: &mut Outcome,
    model: &Model,
    r: &EvalRequest,
    progress: &dyn Progress,
) -> Result<()> {
    let scored = r.classes.names();
    let (set, sequences);
    let frames: Vec<(&Path, LabelledFrames)> = if r.laser.is_given() {
        set = r.laser.read(progress)?;
        let origin = r.laser.laser_log[0].as_path();
        let frames = LabelledFrames::from(&set);
        check_scored_frames(model, &frames.timeline(), scored, origin)?;
        vec![(origin, frames)]
    } else {
        sequences = r
            .sequence
            .iter()
            .map(|p| -> Result<Sequence> {
                let s = Sequence::read(p)?;
                check_scored_frames(model, &s, scored, p)?;
                Ok(s)
            })
            .collect::<Result<Vec<_>>>()?;
        r.sequence
            .iter()
            .map(PathBuf::as_path)
            .zip(sequences.iter().map(LabelledFrames::from))
            .collect()
    };
    if !r.sweep_window.is_empty() {
        let mut evidence = Vec::with_capacity(frames.len());
        let mut doors = Vec::with_capacity(frames.len());
        for (_, f) in &frames {
            let lls = f.log_likelihoods(model, progress)?;
            progress.finish();
            evidence.push((f.timeline().into_owned(), lls));
            if let LabelledFrames::Scans(set) = f {
                let scans: Vec<&placekit_laser::Scan> = set.scans.iter().collect();
                doors.push(door_crossings(&scans, &DoorParams::default()));
            }
        }
        let doors = (doors.len() == evidence.len()).then_some(doors);
        return sweep(out, model, r, evidence, doors.as_deref());
    }
    let mut runs = Vec::with_capacity(frames.len());
    for (path, f) in &frames {
        runs.push((*path, run_frames(model, *f, r, progress)?));
    }
    match (frames.as_slice(), runs.as_slice()) {
        ([(_, LabelledFrames::Scans(set))], [(_, run)]) => scan_run(out, model, set, run, r),
        _ => sequence_runs(out, model, &runs, r),
    }
}

/// A model's run over labelled frames and, with `--smooth`, the same evidence smoothed
/// offline.
pub(super) struct FrameRun {
    /// Frame by frame, and with the model's integrator.
    pub run: SequenceRun,
    /// Forward-backward and Viterbi over the whole run.
    pub smoothed: Option<SmoothedRun>,
}

/// Runs `model` over `frames` (their evidence computed once), smoothed too with `--smooth`.
pub(super) fn run_frames(
    model: &Model,
    frames: LabelledFrames,
    r: &EvalRequest,
    progress: &dyn Progress,
) -> Result<FrameRun> {
    let scored = r.classes.names();
    let lls = frames.log_likelihoods(model, progress)?;
    progress.finish();
    let timeline = frames.timeline();
    let run = integrate_sequence(model, &timeline, &lls, scored)?;
    let smoothed = match r.smooth {
        true => Some(smooth_sequence(
            model,
            &timeline,
            &lls,
            &run,
            &smoothing_params(model),
        )?),
        false => None,
    };
    Ok(FrameRun { run, smoothed })
}

/// A scan set's two reports (single scans first: the single-shot evaluation) and its
/// timeline; its pose map and JSON written.
pub(super) fn scan_run(
    out: &mut Outcome,
    model: &Model,
    set: &ScanSet,
    frame_run: &FrameRun,
    r: &EvalRequest,
) -> Result<()> {
    let run = &frame_run.run;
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
        (
            frame_run.smoothed.as_ref(),
            &RunCalibration::of(&[&frame_run.run]),
        ),
        r.confusion.then_some(("confusion (single scans):\n", &u)),
        r,
    )?;
    const TITLE: &str = "laser scans: ground truth and predictions";
    let tracks = timeline_tracks(Some(&run.truth), &run.outputs);
    if let Some(p) = &r.plot {
        timeline(p, model.classes().names(), &tracks, TITLE)?;
    }
    out.figure(Section::Timeline {
        heading: TITLE.into(),
        classes: model.classes().names().to_vec(),
        tracks,
    });
    if let Some(p) = &r.map {
        draw_scan_map(p, model, set, &run.outputs, false)?;
    }
    Ok(())
}

/// The pose map of a run over scans (.png or .svg): each pose coloured by its decision,
/// filtered or not.
pub fn draw_scan_map(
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
        .ok_or_else(|| Error::usage("--map needs a pose for every scan"))?;
    let title = format!(
        "predicted category at every scan pose ({})",
        if filtered {
            "with temporal integration"
        } else {
            "single scans"
        }
    );
    pose_map(path, model.classes().names(), &map, &title)
}

/// The runs over image sequences (one: its two reports; several: category x sequence
/// tables), with a timeline per sequence (written with `--plot`).
fn sequence_runs(
    out: &mut Outcome,
    model: &Model,
    runs: &[(&Path, FrameRun)],
    r: &EvalRequest,
) -> Result<()> {
    let mut filtered = Vec::new();
    let mut unfiltered = Vec::new();
    let (mut smoothed, mut viterbi) = (Vec::new(), Vec::new());
    for (i, (seq_path, frame_run)) in runs.iter().enumerate() {
        let run = &frame_run.run;
        let title = format!("{}: ground truth and predictions", seq_path.display());
        let tracks = timeline_tracks(Some(&run.truth), &run.outputs);
        if let Some(p) = &r.plot {
            let p = if runs.len() > 1 {
                numbered(p, i + 1)
            } else {
                p.clone()
            };
            timeline(&p, model.classes().names(), &tracks, &title)?;
        }
        out.figure(Section::Timeline {
            heading: title,
            classes: model.classes().names().to_vec(),
            tracks,
        });
        let stem = seq_path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let name = if filtered.iter().any(|(n, _)| *n == stem) {
            format!("{stem}-{}", i + 1)
        } else {
            stem
        };
        if let Some(s) = &frame_run.smoothed {
            smoothed.push((name.clone(), s.smoothed.clone()));
            viterbi.push((name.clone(), s.viterbi.clone()));
        }
        filtered.push((name.clone(), run.filtered.clone()));
        unfiltered.push((name, run.unfiltered.clone()));
    }
    if let ([(name, f)], [(_, u)], [(_, one)]) = (filtered.as_slice(), unfiltered.as_slice(), runs)
    {
        let (f, u) = (f.report(), u.report());
        out.line(format!("{name}: {} scored frames", f.frames));
        return run_reports(
            out,
            ("without the filter", &u),
            ("with the filter", &f),
            (one.smoothed.as_ref(), &RunCalibration::of(&[&one.run])),
            r.confusion.then_some(("", &f)),
            r,
        );
    }
    let (f, u) = (aggregate_groups(&filtered)?, aggregate_groups(&unfiltered)?);
    out.line(format!(
        "{} sequences; accuracy in %, category x sequence",
        runs.len()
    ));
    let all: Vec<&SequenceRun> = runs.iter().map(|(_, fr)| &fr.run).collect();
    let calibration = RunCalibration::of(&all);
    let mut json =
        serde_json::json!({ "filtered": f, "unfiltered": u, "calibration": calibration });
    let offline = match smoothed.is_empty() {
        true => None,
        false => Some((aggregate_groups(&smoothed)?, aggregate_groups(&viterbi)?)),
    };
    if let Some((s, v)) = &offline {
        json["smoothed"] = serde_json::json!(s);
        json["viterbi"] = serde_json::json!(v);
    }
    export_json(out, r, &json)?;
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
    out.text(calibration.text());
    if let Some((s, v)) = offline {
        for (what, report) in [
            ("smoothed offline (forward-backward)", s),
            ("Viterbi path (offline)", v),
        ] {
            out.section(
                format!("{what}:\n{}", report.table()),
                Section::Grouped {
                    heading: format!("{what} (category x sequence)"),
                    report,
                },
            );
        }
    }
    Ok(())
}

/// Accuracy against the window length for each reset mode, on one evidence pass per sequence.
fn sweep(
    out: &mut Outcome,
    model: &Model,
    r: &EvalRequest,
    evidence: Vec<(Sequence, Vec<Vec<f64>>)>,
    doors: Option<&[Vec<bool>]>,
) -> Result<()> {
    let settings = SweepSettings {
        lengths: r.sweep_window.clone(),
        resets: r.sweep_reset.clone(),
        cusum: ChangePointParams {
            drift: r.train.settings.temporal.cusum_drift,
            threshold: r.train.settings.temporal.cusum_threshold,
        },
    };
    let report = window_sweep(model, &evidence, &settings, r.classes.names(), doors)?;
    let section = report.section();
    if let (
        Some(p),
        Section::Sweep {
            heading,
            x_label,
            ticks,
            series,
        },
    ) = (&r.plot, &section)
    {
        placekit_eval::plot::lines(p, heading, x_label, ticks, series)?;
    }
    out.section(report.table(evidence.len()), section);
    let mut v = serde_json::to_value(&report)
        .map_err(|e| Error::InvalidData(format!("cannot write JSON: {e}")))?;
    v["sequences"] = serde_json::json!(r.sequence);
    export_json(out, r, &v)
}
