//! `eval --model CAMERA --model LASER --sequence TOUR.csv --laser-log TOUR.txt` (or
//! `--fusion FILE`): several models fused into one belief along multi-modal tours
//! ([`crate::fusion`]), reported against each model alone, per frame, filtered and smoothed;
//! with `--save-fusion`, log-linear weights learned on the tours evaluated and written.
//!
//! The i-th `--sequence` (a camera track with time stamps) and the i-th log or DR file of
//! `--laser-log` are one tour: one run, fused from a uniform prior. Accuracies are mean class
//! accuracies over the fused classes, every run's messages pooled; a model alone is the same
//! filter fed its own frames (p_stay from the time between them: 0.99 at 10 Hz with the
//! default switch rate), so that a fused row and a single row differ only by the other sense.

use std::path::PathBuf;

use placekit_core::{Error, Result};
use placekit_eval::dataset::{ScanSet, Sequence};
use placekit_eval::metrics::Confusion;
use placekit_eval::plot::Track as PlotTrack;
use placekit_eval::report::{text_table, Outcome, Section};
use serde::Serialize;

use super::exports::{export_json, numbered};
use super::EvalRequest;
use crate::frames::LabelledFrames;
use crate::fusion::{self, FusedClasses, FusedRun, FusionConfig, Track};
use crate::progress::Progress;
use crate::{model_file, Model, Sense};
use placekit_temporal::{FrameWeighting, Transitions};

/// Every model's track of every tour: `runs[tour][model]`.
fn tracks(
    models: &[(PathBuf, Model)],
    fused: &FusedClasses,
    r: &EvalRequest,
    progress: &dyn Progress,
) -> Result<Vec<Vec<Track>>> {
    let wants = |sense| models.iter().any(|(_, m)| m.descriptor().sense() == sense);
    let sequences: Vec<Sequence> = if wants(Sense::Camera) {
        if r.sequence.is_empty() {
            return Err(Error::usage(
                "a camera model in the fusion needs --sequence (a camera track with times)",
            ));
        }
        r.sequence
            .iter()
            .map(|p| Sequence::read(p))
            .collect::<Result<_>>()?
    } else {
        Vec::new()
    };
    let scans: Option<ScanSet> = if wants(Sense::Laser) {
        if !r.laser.is_given() {
            return Err(Error::usage(
                "a laser model in the fusion needs --laser-log",
            ));
        }
        Some(r.laser.read(progress)?)
    } else {
        None
    };
    // The scans' timeline cut at its groups (one per log or DR file: one tour each).
    let scan_runs: Vec<(Sequence, std::ops::Range<usize>)> = scans
        .as_ref()
        .map(|set| {
            let all = Sequence::from(set);
            all.segments()
                .into_iter()
                .map(|range| {
                    let frames = all.frames[range.clone()].to_vec();
                    (Sequence { frames }, range)
                })
                .collect()
        })
        .unwrap_or_default();
    let tours = match (sequences.len(), scan_runs.len()) {
        (0, n) | (n, 0) => n,
        (a, b) if a == b => a,
        (a, b) => {
            return Err(Error::usage(format!(
                "{a} --sequence for {b} laser logs: the i-th sequence and the i-th log are one tour"
            )))
        }
    };
    let mut runs: Vec<Vec<Track>> = vec![Vec::with_capacity(models.len()); tours];
    for (k, (path, model)) in models.iter().enumerate() {
        let named = |e: Error| match e {
            Error::InvalidData(m) => Error::InvalidData(format!("{}: {m}", path.display())),
            e => e,
        };
        match model.descriptor().sense() {
            Sense::Camera => {
                for (t, (seq, p)) in sequences.iter().zip(&r.sequence).enumerate() {
                    let lls = LabelledFrames::Images(seq).log_likelihoods(model, progress)?;
                    progress.finish();
                    let track = Track::new(fused, k, seq, &lls).map_err(|e| match e {
                        Error::InvalidData(m) => Error::dataset(p, None, m),
                        e => e,
                    })?;
                    runs[t].push(track);
                }
            }
            Sense::Laser => {
                let set = scans
                    .as_ref()
                    .ok_or_else(|| Error::usage("a laser model in the fusion needs --laser-log"))?;
                let lls = LabelledFrames::Scans(set).log_likelihoods(model, progress)?;
                progress.finish();
                for (t, (timeline, range)) in scan_runs.iter().enumerate() {
                    runs[t]
                        .push(Track::new(fused, k, timeline, &lls[range.clone()]).map_err(named)?);
                }
            }
        }
    }
    Ok(runs)
}

/// Pooled counts of one row of the table.
#[derive(Clone, Debug)]
struct Row {
    name: String,
    per_frame: Confusion,
    filtered: Confusion,
    smoothed: Confusion,
    viterbi: Confusion,
}

impl Row {
    fn new(name: String, fused: &FusedClasses) -> Row {
        let c = Confusion::new(fused.classes.clone());
        Row {
            name,
            per_frame: c.clone(),
            filtered: c.clone(),
            smoothed: c.clone(),
            viterbi: c,
        }
    }

    /// Adds `run`'s messages that `keep` accepts; `smoothed` is the run's (marginal, path),
    /// [`fusion::smooth`]'s, computed once for every row that scores the run.
    fn add(
        &mut self,
        run: &FusedRun,
        (marginal, path): &(Vec<usize>, Vec<usize>),
        keep: impl Fn(usize) -> bool + Copy,
    ) -> Result<()> {
        let classes = self.per_frame.classes().clone();
        self.per_frame
            .merge(&fusion::score(&classes, run, &run.per_frame, keep))?;
        self.filtered
            .merge(&fusion::score(&classes, run, &run.filtered, keep))?;
        self.smoothed
            .merge(&fusion::score(&classes, run, marginal, keep))?;
        self.viterbi
            .merge(&fusion::score(&classes, run, path, keep))?;
        Ok(())
    }

    fn cells(&self) -> Vec<String> {
        let pct = |c: &Confusion| format!("{:.2} %", 100.0 * c.mean_class_accuracy());
        vec![
            self.name.clone(),
            self.per_frame.total().to_string(),
            pct(&self.per_frame),
            pct(&self.filtered),
            pct(&self.smoothed),
            pct(&self.viterbi),
        ]
    }
}

#[derive(Serialize)]
struct RowJson {
    name: String,
    frames: u64,
    per_frame: f64,
    filtered: f64,
    smoothed: f64,
    viterbi: f64,
    per_frame_overall: f64,
    filtered_overall: f64,
}

impl From<&Row> for RowJson {
    fn from(r: &Row) -> RowJson {
        RowJson {
            name: r.name.clone(),
            frames: r.per_frame.total(),
            per_frame: r.per_frame.mean_class_accuracy(),
            filtered: r.filtered.mean_class_accuracy(),
            smoothed: r.smoothed.mean_class_accuracy(),
            viterbi: r.viterbi.mean_class_accuracy(),
            per_frame_overall: r.per_frame.overall_accuracy(),
            filtered_overall: r.filtered.overall_accuracy(),
        }
    }
}

#[derive(Serialize)]
struct FusionJson {
    classes: Vec<String>,
    models: Vec<String>,
    weights: Vec<f64>,
    learned_weights: Option<Vec<f64>>,
    switch_rate: f64,
    transitions: Option<Transitions>,
    frame_weighting: Vec<FrameWeighting>,
    tours: usize,
    rows: Vec<RowJson>,
}

/// `eval` with several models or a fusion file.
pub(super) fn evaluate(out: &mut Outcome, r: &EvalRequest, progress: &dyn Progress) -> Result<()> {
    let mut config = FusionConfig::of_flags(r.fusion.as_deref(), &r.model, &r.class_map)?;
    if !r.sequence.is_empty() && !r.laser.is_given() && config.models.len() < 2 {
        return Err(Error::usage("fusion needs two or more models"));
    }
    let models = config
        .models
        .iter()
        .map(|p| Ok((p.clone(), model_file::load_for_inference(p)?)))
        .collect::<Result<Vec<_>>>()?;
    let refs: Vec<&Model> = models.iter().map(|(_, m)| m).collect();
    let fused = FusedClasses::new(&refs, &config.class_map())?;
    let runs = tracks(&models, &fused, r, progress)?;
    let scored: usize = runs
        .iter()
        .flatten()
        .map(|t| t.truth.iter().flatten().count())
        .sum();
    if scored == 0 {
        return Err(Error::usage(format!(
            "no frame to score: no label is one of the fused classes ({})",
            fused.classes.names().join(", ")
        )));
    }
    let senses: Vec<&str> = models
        .iter()
        .map(|(_, m)| match m.descriptor().sense() {
            Sense::Camera => "camera",
            Sense::Laser => "laser",
        })
        .collect();
    // The sense names a model, numbered when two models share one.
    let names: Vec<String> = senses
        .iter()
        .enumerate()
        .map(|(k, s)| match senses.iter().filter(|t| t == &s).count() {
            1 => s.to_string(),
            _ => format!("{s} {}", k + 1),
        })
        .collect();
    for (n, (p, _)) in names.iter().zip(&models) {
        out.line(format!("{n}: {}", p.display()));
    }
    if let Some(rate) = r.switch_rate {
        config.switch_rate = rate;
        config.transitions = None;
    }
    let k = fused.classes.len();
    if r.learn_transitions {
        config.transitions = Some(fusion::estimate_transitions(&runs, k, config.switch_rate)?);
    }
    let transitions = config.transitions(k)?;
    if !r.entropy_weighting.is_empty() {
        config.frame_weighting = models
            .iter()
            .map(|(_, m)| {
                let sense = match m.descriptor().sense() {
                    Sense::Camera => "camera",
                    Sense::Laser => "laser",
                };
                if r.entropy_weighting.iter().any(|s| s == sense) {
                    FrameWeighting::Entropy
                } else {
                    FrameWeighting::Uniform
                }
            })
            .collect();
    }
    let weighting = config.frame_weighting.clone();
    let learned = match &r.save_fusion {
        Some(_) => Some(fusion::learn_weights(&runs, &transitions, &weighting)?),
        None => None,
    };
    let weights = config.weights();
    out.line(format!(
        "fusion of {} models over {} tour(s), classes {}; {}",
        models.len(),
        runs.len(),
        fused.classes.names().join(", "),
        match &config.transitions {
            Some(t) => format!(
                "transitions learned from the tours' labels (mean dwell {} s)",
                t.leave_rate
                    .iter()
                    .map(|l| format!("{:.1}", 1.0 / l))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            None => format!(
                "switch rate {:.4} a second (p_stay {:.4} over 0.1 s)",
                config.switch_rate,
                (-config.switch_rate * 0.1).exp()
            ),
        }
    ));
    // Rows: each model alone, the product, the configured or learned weights, and the fused
    // belief scored at each sensor's own frames.
    let mut rows: Vec<Row> = names
        .iter()
        .map(|n| Row::new(format!("{n} alone"), &fused))
        .collect();
    let mut weighted: Vec<(String, Vec<f64>)> =
        vec![("fused: product (weights 1)".into(), vec![1.0; models.len()])];
    if weights.iter().any(|w| *w != 1.0) {
        weighted.push((
            format!("fused: weights {}", list(&weights)),
            weights.clone(),
        ));
    }
    if let Some(w) = &learned {
        weighted.push((format!("fused: learned weights {}", list(w)), w.clone()));
    }
    let best = weighted.len() - 1;
    for (name, _) in &weighted {
        rows.push(Row::new(name.clone(), &fused));
    }
    let at_sensor_start = rows.len();
    for n in &names {
        rows.push(Row::new(
            format!("  {} at {n}'s frames", weighted[best].0),
            &fused,
        ));
    }
    let mut first_run_plot = None;
    for (t, tracks) in runs.iter().enumerate() {
        for (k, track) in tracks.iter().enumerate() {
            let alone = fusion::fuse(
                std::slice::from_ref(track),
                &[1.0],
                &transitions,
                &weighting[k.min(weighting.len())..],
            )?;
            rows[k].add(&alone, &fusion::smooth(&alone, &transitions)?, |_| true)?;
        }
        for (j, (_, w)) in weighted.iter().enumerate() {
            let run = fusion::fuse(tracks, w, &transitions, &weighting)?;
            let smoothed = fusion::smooth(&run, &transitions)?;
            rows[models.len() + j].add(&run, &smoothed, |_| true)?;
            if j == best {
                for k in 0..models.len() {
                    rows[at_sensor_start + k].add(&run, &smoothed, |s| s == k)?;
                }
                if t == 0 || r.plot.is_some() {
                    let plot = fused_timeline_bars(&run, tracks, &names);
                    if t == 0 {
                        first_run_plot = Some(plot.clone());
                    }
                    if let Some(p) = &r.plot {
                        let path = if runs.len() > 1 {
                            numbered(p, t + 1)
                        } else {
                            p.clone()
                        };
                        placekit_eval::plot::timeline(
                            &path,
                            fused.classes.names(),
                            &plot,
                            "placekit eval (fusion)",
                        )?;
                    }
                }
            }
        }
    }
    let header: Vec<String> = ["", "frames", "per frame", "filtered", "smoothed", "Viterbi"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let cells: Vec<Vec<String>> = rows.iter().map(Row::cells).collect();
    out.section(
        text_table(&header, &cells),
        Section::Table {
            heading: "Fusion: mean class accuracy".into(),
            header,
            rows: cells,
        },
    );
    if let Some(plot) = first_run_plot {
        out.figure(Section::Timeline {
            heading: "The first tour: each sense per frame and the fused belief".into(),
            classes: fused.classes.names().to_vec(),
            tracks: plot,
        });
    }
    if let (Some(path), Some(w)) = (&r.save_fusion, &learned) {
        config.weights = w.clone();
        config.write(path)?;
        out.line(format!("wrote {} (weights {})", path.display(), list(w)));
    }
    export_json(
        out,
        r,
        &FusionJson {
            classes: fused.classes.names().to_vec(),
            models: config
                .models
                .iter()
                .map(|p| p.display().to_string())
                .collect(),
            weights,
            learned_weights: learned,
            switch_rate: config.switch_rate,
            transitions: config.transitions.clone(),
            frame_weighting: config.frame_weighting.clone(),
            tours: runs.len(),
            rows: rows.iter().map(RowJson::from).collect(),
        },
    )
}

/// `0.62, 1.1`.
fn list(w: &[f64]) -> String {
    w.iter()
        .map(|x| format!("{x:.3}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The bars of a fused run's timeline: the truth, each sense's latest per-frame decision
/// (held until its next frame), the fused per-frame decision and the fused filter.
fn fused_timeline_bars(run: &FusedRun, tracks: &[Track], names: &[String]) -> Vec<PlotTrack> {
    let mut bars = vec![PlotTrack {
        name: "ground truth".into(),
        labels: run.truth.clone(),
    }];
    for (k, name) in names.iter().enumerate() {
        let mut held = None;
        let labels = run
            .events
            .iter()
            .map(|&(s, i)| {
                if s == k {
                    held = Some(placekit_core::logspace::arg_max(&tracks[s].lls[i]));
                }
                held
            })
            .collect();
        bars.push(PlotTrack {
            name: format!("{name}, per frame"),
            labels,
        });
    }
    bars.push(PlotTrack {
        name: "fused, per frame".into(),
        labels: run.per_frame.iter().map(|&c| Some(c)).collect(),
    });
    bars.push(PlotTrack {
        name: "fused, filtered".into(),
        labels: run.filtered.iter().map(|&c| Some(c)).collect(),
    });
    bars
}
