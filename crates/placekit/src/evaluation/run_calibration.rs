//! How far a run's posteriors can be believed (issue 27, item 2): the NLL and expected
//! calibration error of the per-frame posteriors and of the filtered beliefs, and, as a
//! diagnostic, the temperature that would calibrate the per-frame posteriors of this run
//! best (fitted on the test frames themselves: it says how over-confident the classifier is,
//! it is not a setting learned for the model).

use placekit_eval::calibration::{fit_temperature, Calibration};
use serde::Serialize;

use crate::experiment::SequenceRun;

/// The calibration of one or several runs' scored frames, pooled.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunCalibration {
    /// The frame classifier's posteriors.
    pub per_frame: Calibration,
    /// The integrator's beliefs.
    pub filtered: Calibration,
    /// The temperature that minimises the per-frame NLL on these frames.
    pub temperature: Option<f64>,
    /// The per-frame posteriors with that temperature.
    pub per_frame_at_temperature: Option<Calibration>,
}

impl RunCalibration {
    /// Of the scored frames of `runs`.
    pub fn of(runs: &[&SequenceRun]) -> RunCalibration {
        let scored = || {
            runs.iter().flat_map(|r| {
                r.outputs
                    .iter()
                    .zip(&r.truth)
                    .filter_map(|(o, t)| t.map(|t| (o, t)))
            })
        };
        let frames: Vec<(&[f64], usize)> = scored()
            .map(|(o, t)| (o.log_posterior.as_slice(), t))
            .collect();
        let temperature = fit_temperature(&frames);
        let per_frame_at_temperature = temperature.map(|t| {
            let tempered: Vec<Vec<f64>> = frames
                .iter()
                .map(|(lp, _)| {
                    let mut v: Vec<f64> = lp.iter().map(|x| x / t).collect();
                    placekit_core::logspace::normalise_log(&mut v);
                    v
                })
                .collect();
            Calibration::of(
                tempered
                    .iter()
                    .zip(&frames)
                    .map(|(v, f)| (v.as_slice(), f.1)),
            )
        });
        RunCalibration {
            per_frame: Calibration::of(frames.iter().copied()),
            filtered: Calibration::of(
                scored().map(|(o, t)| (o.filtered_log_posterior.as_slice(), t)),
            ),
            temperature,
            per_frame_at_temperature,
        }
    }

    /// The text `eval` prints.
    pub fn text(&self) -> String {
        let mut s = format!(
            "calibration (NLL of the true class; ECE over 15 bins of confidence):\n  per frame        {}\n  with the filter  {}\n",
            self.per_frame.summary(),
            self.filtered.summary()
        );
        if let (Some(t), Some(c)) = (self.temperature, &self.per_frame_at_temperature) {
            s.push_str(&format!(
                "  per frame / T    {} with T = {t:.3}, the temperature that fits these frames best (a diagnostic)\n",
                c.summary()
            ));
        }
        s
    }
}
