//! The temporal integrator's settings: the part of a [`super::TrainConfig`] that says how
//! frames are integrated over time (the Bayes filter of Wu et al. 2009, the window of
//! Guillaume et al. 2011 and its resets), which `eval` and `classify` may also set over a
//! loaded model's own.
//!
//! Each field is declared once, as in [`super::DescriptorConfig`].

use placekit_core::{Error, Result};
use placekit_temporal::{BayesFilterParams, ChangePointParams, WindowParams};
use serde::{Deserialize, Serialize};

use crate::spec::{Integration, ResetChoice};
use crate::TemporalModel;

/// The defaults the flags show (`--help`) and start from.
#[cfg(feature = "cli")]
fn d() -> TemporalConfig {
    TemporalConfig::default()
}

/// How frames are integrated over time (also overrides a loaded model's setting in `eval`
/// and `classify`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
#[serde(default, rename_all = "kebab-case")]
pub struct TemporalConfig {
    /// bayes (VPC filter), window:L or window:inf (TBoW sum over the last L frames), none.
    /// [default: bayes]
    #[cfg_attr(feature = "cli", arg(long))]
    pub integrate: Option<Integration>,
    /// Bayesian filter: probability of staying in the same class between frames [default: 0.99].
    #[cfg_attr(feature = "cli", arg(long))]
    pub p_stay: Option<f64>,
    /// Window reset: none, oracle (at true place changes; evaluation only) or auto (CUSUM).
    /// [default: none]
    #[cfg_attr(feature = "cli", arg(long))]
    pub reset: Option<ResetChoice>,
    /// Automatic reset: evidence per frame (nats) absorbed as noise.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().cusum_drift))]
    pub cusum_drift: f64,
    /// Automatic reset: accumulated evidence (nats) that calls a change.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = d().cusum_threshold))]
    pub cusum_threshold: f64,
    /// No temporal integration (same as --integrate none).
    #[cfg_attr(feature = "cli", arg(long))]
    pub no_filter: bool,
}

impl Default for TemporalConfig {
    fn default() -> Self {
        TemporalConfig {
            integrate: None,
            p_stay: None,
            reset: None,
            cusum_drift: 0.5,
            cusum_threshold: 10.0,
            no_filter: false,
        }
    }
}

impl TemporalConfig {
    /// Sets `model`'s integrator to the one these settings choose, when they choose one (a
    /// loaded model's own is kept otherwise).
    pub fn apply_to(&self, model: &mut crate::Model) -> Result<()> {
        if let Some(t) = self.temporal()? {
            model.set_temporal(t)?;
        }
        Ok(())
    }

    /// Checks the change detector's numbers (used or not: a NaN is never a setting; they
    /// were taken as given, `--cusum-threshold nan` exit 0; issue 29).
    pub fn check(&self) -> Result<()> {
        if !(self.cusum_drift.is_finite() && self.cusum_drift >= 0.0) {
            return Err(Error::param(
                "cusum-drift",
                format!("{}: nats per frame, finite and >= 0", self.cusum_drift),
            ));
        }
        if !(self.cusum_threshold.is_finite() && self.cusum_threshold > 0.0) {
            return Err(Error::param(
                "cusum-threshold",
                format!("{}: nats, finite and > 0", self.cusum_threshold),
            ));
        }
        Ok(())
    }

    /// The temporal integrator the settings choose (`None`: none chosen, the model's own or
    /// the default).
    pub fn temporal(&self) -> Result<Option<TemporalModel>> {
        self.check()?;
        if self.no_filter {
            return Ok(Some(TemporalModel::None));
        }
        if self.reset == Some(ResetChoice::Door) {
            return Err(Error::param(
                "reset",
                "door resets are found in a run's laser scans: compare them with eval --sweep-reset door (a model's window resets none, oracle or auto)",
            ));
        }
        let reset = self
            .reset
            .unwrap_or(ResetChoice::None)
            .mode(ChangePointParams {
                drift: self.cusum_drift,
                threshold: self.cusum_threshold,
            });
        let bayes = || {
            TemporalModel::BayesFilter(BayesFilterParams {
                p_stay: self.p_stay.unwrap_or(BayesFilterParams::default().p_stay),
            })
        };
        Ok(match self.integrate {
            None if self.p_stay.is_some() => Some(bayes()),
            None if self.reset.is_some() => {
                return Err(Error::param(
                    "reset",
                    "--reset applies to a window: add --integrate window:L or window:inf",
                ))
            }
            None => None,
            Some(Integration::Bayes) => Some(bayes()),
            Some(Integration::None) => Some(TemporalModel::None),
            Some(Integration::Window(length)) => {
                Some(TemporalModel::Window(WindowParams { length, reset }))
            }
        })
    }
}
