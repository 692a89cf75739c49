//! Accuracy against the integration window L (Guillaume et al. 2011, Fig. 2 and 4): the
//! Temporal Bag-of-Words sum of log-likelihoods over the last L frames, for each window length
//! and reset mode, against the VPC Bayesian filter and single frames, on one pass of evidence
//! per sequence (the frames are described and classified once; only the integration is
//! repeated). The figure is the mean over sequences of each sequence's mean class accuracy of
//! the filtered decisions.

use placekit_core::{Error, Result};
use placekit_eval::dataset::Sequence;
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
    /// Single frames, no integration.
    pub single_frames: f64,
}

/// Runs the sweep of `settings` over `evidence` (each sequence with ln P(Z_t | c) per frame,
/// from [`crate::frames::LabelledFrames::log_likelihoods`]); `scored` as in
/// [`integrate_sequence`].
pub fn window_sweep(
    model: &Model,
    evidence: &[(Sequence, Vec<Vec<f64>>)],
    settings: &SweepSettings,
    scored: Option<&[String]>,
) -> Result<WindowSweep> {
    if evidence.is_empty() {
        return Err(Error::param("sequence", "the sweep needs a sequence"));
    }
    if settings.lengths.is_empty() {
        return Err(Error::param(
            "sweep-window",
            "give at least one window length",
        ));
    }
    let score = |tm: TemporalModel| -> Result<f64> {
        let mut m = model.clone();
        m.set_temporal(tm)?;
        let mut total = 0.0;
        for (seq, lls) in evidence {
            total += integrate_sequence(&m, seq, lls, scored)?
                .filtered
                .mean_class_accuracy();
        }
        Ok(total / evidence.len() as f64)
    };
    let window: Vec<String> = settings.lengths.iter().map(|l| l.to_string()).collect();
    let sweep = settings
        .resets
        .iter()
        .map(|&r| -> Result<SweepSeries> {
            let mean_class_accuracy = settings
                .lengths
                .iter()
                .map(|l| {
                    score(TemporalModel::Window(WindowParams {
                        length: l.0,
                        reset: r.mode(settings.cusum.clone()),
                    }))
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
        single_frames: score(TemporalModel::None)?,
    })
}
