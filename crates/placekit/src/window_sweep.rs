//! Accuracy against the integration window L (Guillaume et al. 2011, Fig. 2 and 4): the
//! Temporal Bag-of-Words sum of log-likelihoods over the last L frames, for each window length
//! and reset mode, against the VPC Bayesian filter and single frames, on one pass of evidence
//! per sequence (the frames are described and classified once; only the integration is
//! repeated). The figure is the mean over sequences of each sequence's mean class accuracy of
//! the filtered decisions.

use placekit_core::{Error, Result};
use placekit_eval::dataset::Sequence;
use placekit_eval::report::Section;
use placekit_temporal::{BayesFilterParams, ChangePointParams, WindowParams};
use serde::Serialize;

use crate::experiment::integrate_sequence;
use crate::pipeline::{Model, TemporalModel};
use crate::spec::{ResetChoice, WindowLength};

/// What a sweep compares.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepSettings {
    /// The window lengths, in order.
    pub lengths: Vec<WindowLength>,
    /// The reset modes: one curve each.
    pub resets: Vec<ResetChoice>,
    /// The CUSUM detector of the `auto` reset.
    pub cusum: ChangePointParams,
}

/// One curve: a reset mode's accuracy at each window length.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepSeries {
    /// `window, reset MODE`.
    pub integrator: String,
    /// The window lengths (`inf` for L = ∞).
    pub window: Vec<String>,
    /// Mean over sequences of the mean class accuracy (0..1), per window length.
    pub mean_class_accuracy: Vec<f64>,
}

/// The sweep's outcome (the keys of `eval --sweep-window --json`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WindowSweep {
    /// One curve per reset mode.
    pub sweep: Vec<SweepSeries>,
    /// The Bayesian filter (p_stay 0.99), for comparison.
    pub bayes_filter: f64,
    /// The same filter restarted where the robot comes out of a doorway (with `door` among
    /// the resets).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bayes_filter_door: Option<f64>,
    /// Single frames, no integration.
    pub single_frames: f64,
    /// The window lengths, in order (`inf` for L = ∞).
    #[serde(skip)]
    pub window: Vec<String>,
}

/// The title of the sweep's figure.
const SWEEP_TITLE: &str = "accuracy against the integration window L";
/// The x axis of the sweep's figure.
const SWEEP_X_LABEL: &str = "window length L (frames)";

impl WindowSweep {
    /// The table `eval --sweep-window` prints, over `sequences` sequences: a row per curve
    /// (accuracy in %), then the Bayes filter and single frames.
    pub fn table(&self, sequences: usize) -> String {
        use std::fmt::Write as _;
        let mut t = format!(
            "{sequences} sequence(s); mean over sequences of the mean class accuracy (%), filtered decisions\n"
        );
        let _ = write!(t, "{:<22}", "L");
        for w in &self.window {
            let _ = write!(t, " {w:>7}");
        }
        t.push('\n');
        for s in &self.sweep {
            let _ = write!(t, "{:<22}", s.integrator);
            for y in &s.mean_class_accuracy {
                let _ = write!(t, " {:>7.2}", 100.0 * y);
            }
            t.push('\n');
        }
        let _ = writeln!(
            t,
            "{:<22} {:>7.2}",
            "Bayes filter p=0.99",
            100.0 * self.bayes_filter
        );
        if let Some(d) = self.bayes_filter_door {
            let _ = writeln!(t, "{:<22} {:>7.2}", "Bayes filter at doors", 100.0 * d);
        }
        let _ = writeln!(
            t,
            "{:<22} {:>7.2}",
            "single frames",
            100.0 * self.single_frames
        );
        t
    }

    /// Every curve with the Bayes filter and single frames as flat lines: (name, one accuracy
    /// per window length), what the figure draws.
    fn curves(&self) -> Vec<(String, Vec<f64>)> {
        let flat = |y: f64| vec![y; self.window.len()];
        let mut all: Vec<(String, Vec<f64>)> = self
            .sweep
            .iter()
            .map(|s| (s.integrator.clone(), s.mean_class_accuracy.clone()))
            .collect();
        all.push(("Bayes filter (p_stay 0.99)".into(), flat(self.bayes_filter)));
        if let Some(d) = self.bayes_filter_door {
            all.push(("Bayes filter, restarted at doors".into(), flat(d)));
        }
        all.push(("single frames".into(), flat(self.single_frames)));
        all
    }

    /// The report's section: the figure of its curves and their numbers.
    pub fn section(&self) -> Section {
        Section::Sweep {
            heading: SWEEP_TITLE.into(),
            x_label: SWEEP_X_LABEL.into(),
            ticks: self.window.clone(),
            series: self.curves(),
        }
    }
}

/// Runs the sweep of `settings` over `evidence` (each sequence with ln P(Z_t | c) per frame,
/// from [`crate::frames::LabelledFrames::log_likelihoods`]); `scored` as in
/// [`integrate_sequence`]. The `door` reset needs `doors`: per sequence, per frame, whether
/// the robot has just come out of a doorway ([`placekit_laser::doorway::door_crossings`]).
pub fn window_sweep(
    model: &Model,
    evidence: &[(Sequence, Vec<Vec<f64>>)],
    settings: &SweepSettings,
    scored: Option<&[String]>,
    doors: Option<&[Vec<bool>]>,
) -> Result<WindowSweep> {
    let wants_doors = settings.resets.contains(&ResetChoice::Door);
    // The timelines cut at the doors (the evidence is the same: only the restarts differ).
    let cut: Option<Vec<Sequence>> = match (wants_doors, doors) {
        (false, _) => None,
        (true, None) => {
            return Err(Error::usage(
                "--sweep-reset door finds doorways in laser scans: give --laser-log",
            ))
        }
        (true, Some(d)) if d.len() != evidence.len() => {
            return Err(Error::InvalidData(format!(
                "door crossings of {} runs for {} runs",
                d.len(),
                evidence.len()
            )))
        }
        (true, Some(d)) => Some(
            evidence
                .iter()
                .zip(d)
                .map(|((seq, _), cuts)| seq.cut_at(cuts))
                .collect(),
        ),
    };
    if evidence.is_empty() {
        return Err(Error::param("sequence", "the sweep needs a sequence"));
    }
    if settings.lengths.is_empty() {
        return Err(Error::param(
            "sweep-window",
            "give at least one window length",
        ));
    }
    // `timelines[i]` is the i-th sequence's timeline: its own, or cut at the doors.
    let score_on = |timelines: &[&Sequence], tm: TemporalModel| -> Result<f64> {
        let mut m = model.clone();
        m.set_temporal(tm)?;
        let mut total = 0.0;
        for (i, (_, lls)) in evidence.iter().enumerate() {
            total += integrate_sequence(&m, timelines[i], lls, scored)?
                .filtered
                .mean_class_accuracy();
        }
        Ok(total / evidence.len() as f64)
    };
    let own: Vec<&Sequence> = evidence.iter().map(|(seq, _)| seq).collect();
    let cut: Option<Vec<&Sequence>> = cut.as_ref().map(|c| c.iter().collect());
    let score = |tm: TemporalModel| score_on(&own, tm);
    let window: Vec<String> = settings.lengths.iter().map(|l| l.to_string()).collect();
    let sweep = settings
        .resets
        .iter()
        .map(|&r| -> Result<SweepSeries> {
            let mean_class_accuracy = settings
                .lengths
                .iter()
                .map(|l| {
                    let tm = TemporalModel::Window(WindowParams {
                        length: l.0,
                        reset: r.mode(settings.cusum.clone()),
                    });
                    match (&cut, r) {
                        (Some(cut), ResetChoice::Door) => score_on(cut, tm),
                        _ => score(tm),
                    }
                })
                .collect::<Result<Vec<f64>>>()?;
            Ok(SweepSeries {
                integrator: format!("window, reset {r}"),
                window: window.clone(),
                mean_class_accuracy,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(WindowSweep {
        sweep,
        bayes_filter: score(TemporalModel::BayesFilter(BayesFilterParams::default()))?,
        bayes_filter_door: cut
            .as_ref()
            .map(|cut| {
                score_on(
                    cut,
                    TemporalModel::BayesFilter(BayesFilterParams::default()),
                )
            })
            .transpose()?,
        single_frames: score(TemporalModel::None)?,
        window,
    })
}
