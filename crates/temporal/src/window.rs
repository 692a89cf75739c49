//! Windowed log-likelihood integration with reset: the decision rule of Temporal
//! Bag-of-Words (Guillaume et al. 2011, Eq. 4),
//!
//! ĉ(t) = arg max_c Σ_{t' = t-L+1..t} ln P(o(t') | c),
//!
//! over the last L observations (L = 1 is single-frame classification, `None` means L = ∞:
//! every frame since the last reset). It answers at every frame (any-time). Reset modes:
//!
//! - **none**: the window only slides;
//! - **oracle**: the caller resets it when the true place changes (the paper's evaluation
//!   setting; [`TemporalIntegrator::reset`]);
//! - **automatic** (new, beyond the paper): a one-sided CUSUM change-point test (Page 1954) on
//!   the per-frame evidence against the current decision. With ĉ the window's current
//!   decision, each frame contributes `r_t = max_c ln P(o_t | c) - ln P(o_t | ĉ) >= 0` (how
//!   many nats the frame prefers another place), and
//!   `S_t = max(0, S_{t-1} + r_t - drift)`. When `S_t > threshold` the window restarts with
//!   only the frames since S last left zero (the change-point estimate). `drift` is the
//!   evidence per frame tolerated as noise, `threshold` the accumulated evidence that calls a
//!   change; a switch with a mean advantage of δ nats per frame is detected after about
//!   `threshold / (δ - drift)` frames, and a run where the decision is right rarely lets S
//!   grow, since r_t is then mostly 0. The defaults (drift 0.5, threshold 10 nats) were chosen
//!   on the Temporal Bag-of-Words model, one SOM word per frame, whose per-frame evidence is a
//!   few nats (`docs/experiments.md`); naive Bayes over 16 sub-window codewords gives tens of
//!   nats per frame and wants both scaled up accordingly.

use std::collections::VecDeque;

use placekit_core::logspace::{arg_max, normalise_log};
use placekit_core::{Error, Result};
use serde::{Deserialize, Serialize};

use crate::integrator::TemporalIntegrator;

/// Settings of the CUSUM change-point test.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChangePointParams {
    /// Evidence per frame (nats) absorbed as noise. By default, 0.5.
    pub drift: f64,
    /// Accumulated evidence (nats) that triggers a restart. By default, 10.
    pub threshold: f64,
}

impl Default for ChangePointParams {
    fn default() -> Self {
        ChangePointParams {
            drift: 0.5,
            threshold: 10.0,
        }
    }
}

/// When the window forgets.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
pub enum ResetMode {
    /// Never (the window only slides). The default.
    #[default]
    None,
    /// When the evaluator says the true place changed.
    Oracle,
    /// When the CUSUM test detects a change.
    Automatic(ChangePointParams),
}

/// Window settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
pub struct WindowParams {
    /// Observations summed; `None` is L = ∞. By default, ∞.
    pub length: Option<usize>,
    /// Reset mode. By default, none.
    pub reset: ResetMode,
}

impl WindowParams {
    /// Checks the settings.
    pub fn check(&self) -> Result<()> {
        if self.length == Some(0) {
            return Err(Error::param(
                "integrate",
                "a window of 0 frames; use window:1 for single frames",
            ));
        }
        if let ResetMode::Automatic(c) = &self.reset {
            if !(c.drift >= 0.0
                && c.threshold > 0.0
                && c.drift.is_finite()
                && c.threshold.is_finite())
            {
                return Err(Error::param(
                    "reset",
                    "drift must be >= 0 and threshold > 0",
                ));
            }
        }
        Ok(())
    }
}

/// The window's state.
#[derive(Clone, Debug)]
pub struct WindowIntegrator {
    params: WindowParams,
    /// The last `length` observations (only when the length is finite).
    window: VecDeque<Vec<f64>>,
    /// Observations since the CUSUM statistic last left zero (automatic reset only).
    pending: Vec<Vec<f64>>,
    sum: Vec<f64>,
    cusum: f64,
    frames: usize,
    log_belief: Vec<f64>,
    /// Frames at which the automatic test fired (0-based, since creation).
    pub detections: Vec<usize>,
    seen: usize,
}

impl WindowIntegrator {
    /// A window over `classes` classes.
    pub fn new(params: &WindowParams, classes: usize) -> Result<Self> {
        params.check()?;
        if classes == 0 {
            return Err(Error::InvalidData(
                "a window needs at least one class".into(),
            ));
        }
        Ok(WindowIntegrator {
            params: params.clone(),
            window: VecDeque::new(),
            pending: Vec::new(),
            sum: vec![0.0; classes],
            cusum: 0.0,
            frames: 0,
            log_belief: vec![-(classes as f64).ln(); classes],
            detections: Vec::new(),
            seen: 0,
        })
    }

    /// Frames currently summed.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// The current sum of log-likelihoods per class.
    pub fn sum(&self) -> &[f64] {
        &self.sum
    }

    fn add(&mut self, ll: &[f64]) {
        for (s, &v) in self.sum.iter_mut().zip(ll) {
            *s += v;
        }
        self.frames += 1;
        if let Some(l) = self.params.length {
            self.window.push_back(ll.to_vec());
            if self.window.len() > l {
                self.window.pop_front();
                self.frames -= 1;
                // Re-sum rather than subtract: a running add/subtract drifts by rounding over
                // long sequences (and breaks near-ties differently from a fresh sum).
                self.sum.iter_mut().for_each(|s| *s = 0.0);
                for f in &self.window {
                    for (s, &v) in self.sum.iter_mut().zip(f) {
                        *s += v;
                    }
                }
            }
        }
    }

    fn clear(&mut self) {
        self.window.clear();
        self.sum.iter_mut().for_each(|s| *s = 0.0);
        self.frames = 0;
        self.cusum = 0.0;
        self.pending.clear();
    }
}

impl TemporalIntegrator for WindowIntegrator {
    fn update(&mut self, ll: &[f64]) -> Result<&[f64]> {
        if ll.len() != self.sum.len() {
            return Err(Error::InvalidData(format!(
                "window over {} classes fed {} likelihoods",
                self.sum.len(),
                ll.len()
            )));
        }
        if ll.iter().any(|v| !v.is_finite()) {
            return Err(Error::InvalidData(
                "a frame log-likelihood is not finite".into(),
            ));
        }
        if let ResetMode::Automatic(cp) = &self.params.reset {
            if self.frames > 0 {
                let current = arg_max(&self.sum);
                let best = ll.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                let r = best - ll[current];
                let next = (self.cusum + r - cp.drift).max(0.0);
                if next > 0.0 {
                    if self.cusum == 0.0 {
                        self.pending.clear();
                    }
                    self.pending.push(ll.to_vec());
                } else {
                    self.pending.clear();
                }
                self.cusum = next;
                if self.cusum > cp.threshold {
                    // Restart from the change-point estimate: the frames since S left zero.
                    let keep = std::mem::take(&mut self.pending);
                    self.clear();
                    for f in &keep {
                        self.add(f);
                    }
                    self.detections.push(self.seen);
                    self.seen += 1;
                    self.log_belief.copy_from_slice(&self.sum);
                    normalise_log(&mut self.log_belief);
                    return Ok(&self.log_belief);
                }
            }
        }
        self.add(ll);
        self.seen += 1;
        self.log_belief.copy_from_slice(&self.sum);
        normalise_log(&mut self.log_belief);
        Ok(&self.log_belief)
    }

    fn reset(&mut self) {
        self.clear();
        let u = -(self.sum.len() as f64).ln();
        self.log_belief.iter_mut().for_each(|b| *b = u);
    }

    fn log_belief(&self) -> &[f64] {
        &self.log_belief
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use placekit_core::SplitMix64;

    fn noisy_frame(
        g: &mut SplitMix64,
        true_class: usize,
        classes: usize,
        advantage: f64,
    ) -> Vec<f64> {
        (0..classes)
            .map(|c| {
                -10.0 + (g.next_f64() - 0.5) * 4.0 + if c == true_class { advantage } else { 0.0 }
            })
            .collect()
    }

    #[test]
    fn window_equals_the_brute_force_sum() {
        let mut g = SplitMix64::new(1);
        let frames: Vec<Vec<f64>> = (0..200)
            .map(|t| noisy_frame(&mut g, (t / 37) % 3, 3, 1.0))
            .collect();
        for length in [Some(1), Some(5), Some(50), None] {
            let mut w = WindowIntegrator::new(
                &WindowParams {
                    length,
                    reset: ResetMode::None,
                },
                3,
            )
            .unwrap();
            for t in 0..frames.len() {
                let b = w.update(&frames[t]).unwrap().to_vec();
                let from = length.map(|l| (t + 1).saturating_sub(l)).unwrap_or(0);
                let brute: Vec<f64> = (0..3)
                    .map(|c| frames[from..=t].iter().map(|f| f[c]).sum())
                    .collect();
                for (got, want) in w.sum().iter().zip(&brute) {
                    assert!((got - want).abs() < 1e-9, "L={length:?} t={t}");
                }
                assert_eq!(arg_max(&b), arg_max(&brute));
            }
        }
    }

    #[test]
    fn oracle_reset_forgets_everything() {
        let mut w = WindowIntegrator::new(&WindowParams::default(), 2).unwrap();
        for _ in 0..10 {
            w.update(&[0.0, -5.0]).unwrap();
        }
        w.reset();
        assert_eq!(w.frames(), 0);
        let b = w.update(&[-1.0, 0.0]).unwrap();
        assert_eq!(arg_max(b), 1);
    }

    #[test]
    fn automatic_reset_detects_a_switch_quickly_and_stays_quiet_on_a_constant_run() {
        let params = WindowParams {
            length: None,
            reset: ResetMode::Automatic(ChangePointParams::default()),
        };
        let mut g = SplitMix64::new(5);
        // 2 000 frames of class 0: no detection.
        let mut w = WindowIntegrator::new(&params, 2).unwrap();
        for _ in 0..2000 {
            w.update(&noisy_frame(&mut g, 0, 2, 3.0)).unwrap();
        }
        assert!(
            w.detections.is_empty(),
            "fired on a constant run at {:?}",
            w.detections
        );
        // Then class 1, ahead by δ = 3 nats a frame: the documented delay is about
        // threshold / (δ - drift) = 4 frames; allow twice that plus noise. The decision follows.
        let mut switched_at = None;
        for t in 0..200 {
            let b = w.update(&noisy_frame(&mut g, 1, 2, 3.0)).unwrap();
            if switched_at.is_none() && arg_max(b) == 1 {
                switched_at = Some(t);
            }
        }
        assert_eq!(w.detections.len(), 1, "{:?}", w.detections);
        assert!(
            w.detections[0] - 2000 < 60,
            "detected at frame {}",
            w.detections[0]
        );
        assert!(switched_at.unwrap() <= w.detections[0] - 2000);
        // Without a reset, an infinite window would still say class 0 after 200 frames.
        let mut plain = WindowIntegrator::new(&WindowParams::default(), 2).unwrap();
        for _ in 0..2000 {
            plain.update(&noisy_frame(&mut g, 0, 2, 3.0)).unwrap();
        }
        for _ in 0..200 {
            plain.update(&noisy_frame(&mut g, 1, 2, 3.0)).unwrap();
        }
        assert_eq!(arg_max(plain.log_belief()), 0);
    }

    #[test]
    fn bad_settings_are_errors() {
        assert!(WindowIntegrator::new(
            &WindowParams {
                length: Some(0),
                reset: ResetMode::None
            },
            2
        )
        .is_err());
        let bad = WindowParams {
            length: None,
            reset: ResetMode::Automatic(ChangePointParams {
                drift: -1.0,
                threshold: 1.0,
            }),
        };
        assert!(WindowIntegrator::new(&bad, 2).is_err());
        let mut w = WindowIntegrator::new(&WindowParams::default(), 2).unwrap();
        assert!(w.update(&[0.0]).is_err());
        assert!(w.update(&[f64::NAN, 0.0]).is_err());
    }
}
