//! The VPC recursive Bayesian filter over place categories (Wu et al. 2009, Sec. IV-B).
//!
//! - prior P(X_0): uniform (Sec. IV-B: "the robot knows nothing about the environment");
//! - transition P(X_t = X_{t-1}) = p_e, the rest 1 - p_e spread evenly over the other classes
//!   (p_e = 0.99 in the paper's experiments);
//! - observation model P(Z_t | X_t): any frame classifier's likelihood (naive Bayes, Eq. 3).
//!
//! Forward recursion (Eq. 6): P(X_t | Z_1:t) ∝ P(Z_t | X_t) Σ_x' P(X_t | x') P(x' | Z_1:t-1),
//! computed in log space and renormalised at every frame, so it never underflows however long
//! the sequence.

use placekit_core::logspace::{log_sum_exp, normalise_log};
use placekit_core::{Error, Result};
use serde::{Deserialize, Serialize};

use crate::integrator::TemporalIntegrator;

/// Settings of the Bayesian filter.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BayesFilterParams {
    /// P(X_t = X_{t-1}), in (0, 1]. By default, 0.99 (VPC, Sec. IV-B).
    pub p_stay: f64,
}

impl Default for BayesFilterParams {
    fn default() -> Self {
        BayesFilterParams { p_stay: 0.99 }
    }
}

impl BayesFilterParams {
    /// Checks the settings.
    pub fn check(&self) -> Result<()> {
        if !(self.p_stay > 0.0 && self.p_stay <= 1.0) {
            return Err(Error::param(
                "p-stay",
                format!("{} (must be in (0, 1])", self.p_stay),
            ));
        }
        Ok(())
    }
}

/// The forward filter's state.
#[derive(Clone, Debug)]
pub struct BayesFilter {
    ln_stay: f64,
    ln_move: f64,
    log_belief: Vec<f64>,
    scratch: Vec<f64>,
}

impl BayesFilter {
    /// A filter over `classes` classes, starting from the uniform prior.
    pub fn new(params: &BayesFilterParams, classes: usize) -> Result<Self> {
        params.check()?;
        if classes == 0 {
            return Err(Error::InvalidData(
                "a filter needs at least one class".into(),
            ));
        }
        let ln_move = if classes > 1 {
            ((1.0 - params.p_stay) / (classes - 1) as f64).ln()
        } else {
            f64::NEG_INFINITY
        };
        let mut f = BayesFilter {
            ln_stay: params.p_stay.ln(),
            ln_move,
            log_belief: vec![0.0; classes],
            scratch: vec![0.0; classes],
        };
        f.reset();
        Ok(f)
    }
}

/// P(X_t = X_{t-1}) over `dt` seconds for a robot that leaves its place `switch_rate` times a
/// second on average (a Poisson process of place changes): exp(-switch_rate * dt). A filter
/// fed at `hz` frames a second with a fixed p_e has switch_rate = -hz ln p_e (p_e = 0.99 at
/// the laser's 10 Hz: 0.1005 a second), so that sensors of any rate, or several of them, share
/// one transition model. `dt` of 0 (two messages of the same stamp) gives 1.
pub fn stay_probability(switch_rate: f64, dt: f64) -> Result<f64> {
    if !(switch_rate.is_finite() && switch_rate >= 0.0) {
        return Err(Error::param(
            "switch-rate",
            format!("{switch_rate} (place changes per second, finite and >= 0)"),
        ));
    }
    if !(dt.is_finite() && dt >= 0.0) {
        return Err(Error::InvalidData(format!(
            "{dt} s between messages: time must not go backwards"
        )));
    }
    // At least the smallest positive stay probability: a long gap forgets, it never
    // forbids staying.
    Ok((-switch_rate * dt).exp().max(f64::MIN_POSITIVE))
}

impl TemporalIntegrator for BayesFilter {
    fn update(&mut self, log_likelihood: &[f64]) -> Result<&[f64]> {
        let n = self.log_belief.len();
        if log_likelihood.len() != n {
            return Err(Error::InvalidData(format!(
                "filter over {n} classes fed {} likelihoods",
                log_likelihood.len()
            )));
        }
        if log_likelihood
            .iter()
            .any(|v| v.is_nan() || *v == f64::INFINITY)
        {
            return Err(Error::InvalidData(
                "a frame likelihood is NaN or +infinity".into(),
            ));
        }
        // Prediction: ln(p_e b(x) + q (1 - b(x))), with 1 - b(x) the mass of the other classes.
        for ((out, &lb), &ll) in self
            .scratch
            .iter_mut()
            .zip(&self.log_belief)
            .zip(log_likelihood)
        {
            let rest = (1.0 - lb.exp()).max(0.0);
            let stay = self.ln_stay + lb;
            let moved = if rest > 0.0 {
                self.ln_move + rest.ln()
            } else {
                f64::NEG_INFINITY
            };
            *out = log_sum_exp(&[stay, moved]) + ll;
        }
        if self.scratch.iter().all(|v| *v == f64::NEG_INFINITY) {
            // Evidence impossible under every class: keep the prediction alone rather than NaN.
            return Err(Error::InvalidData(
                "a frame has zero likelihood under every class".into(),
            ));
        }
        normalise_log(&mut self.scratch);
        std::mem::swap(&mut self.log_belief, &mut self.scratch);
        Ok(&self.log_belief)
    }

    fn reset(&mut self) {
        let u = -(self.log_belief.len() as f64).ln();
        self.log_belief.iter_mut().for_each(|b| *b = u);
    }

    fn log_belief(&self) -> &[f64] {
        &self.log_belief
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute-force forward algorithm in probability space with the explicit transition matrix
    /// (index loops on purpose: it reads like the equation).
    #[allow(clippy::needless_range_loop)]
    fn brute(p_stay: f64, lls: &[Vec<f64>]) -> Vec<f64> {
        let n = lls[0].len();
        let mut b = vec![1.0 / n as f64; n];
        for ll in lls {
            let mut nb = vec![0.0; n];
            for x in 0..n {
                let mut pred = 0.0;
                for xp in 0..n {
                    let t = if x == xp {
                        p_stay
                    } else {
                        (1.0 - p_stay) / (n - 1) as f64
                    };
                    pred += t * b[xp];
                }
                nb[x] = pred * ll[x].exp();
            }
            let s: f64 = nb.iter().sum();
            b = nb.iter().map(|v| v / s).collect();
        }
        b
    }

    #[test]
    fn matches_brute_force_forward_algorithm() {
        let lls: Vec<Vec<f64>> = (0..30)
            .map(|t| {
                (0..4)
                    .map(|c| -((t * 7 + c * 3) % 5) as f64 * 0.7)
                    .collect()
            })
            .collect();
        let mut f = BayesFilter::new(&BayesFilterParams { p_stay: 0.9 }, 4).unwrap();
        for ll in &lls {
            f.update(ll).unwrap();
        }
        let b = brute(0.9, &lls);
        for (x, y) in f.log_belief().iter().zip(&b) {
            assert!((x.exp() - y).abs() < 1e-12);
        }
    }

    #[test]
    fn no_underflow_over_100k_frames_and_reset() {
        let mut f = BayesFilter::new(&BayesFilterParams::default(), 5).unwrap();
        for t in 0..100_000 {
            // Very peaked evidence for class t % 5 every 1000 frames, else class 2.
            let good = if t % 1000 < 500 { 2 } else { (t / 1000) % 5 };
            let ll: Vec<f64> = (0..5)
                .map(|c| if c == good { -100.0 } else { -400.0 })
                .collect();
            let b = f.update(&ll).unwrap();
            assert!(b.iter().all(|v| v.is_finite()));
        }
        let s: f64 = f.log_belief().iter().map(|v| v.exp()).sum();
        assert!((s - 1.0).abs() < 1e-9);
        f.reset();
        assert!(f
            .log_belief()
            .iter()
            .all(|&v| (v.exp() - 0.2).abs() < 1e-12));
    }

    #[test]
    fn filter_smooths_a_single_outlier() {
        let mut f = BayesFilter::new(&BayesFilterParams::default(), 3).unwrap();
        let favour =
            |c: usize| -> Vec<f64> { (0..3).map(|x| if x == c { -1.0 } else { -3.0 }).collect() };
        for _ in 0..20 {
            f.update(&favour(0)).unwrap();
        }
        let b = f.update(&favour(1)).unwrap();
        assert_eq!(placekit_core::logspace::arg_max(b), 0);
    }

    #[test]
    fn bad_settings_and_inputs_are_errors() {
        assert!(BayesFilter::new(&BayesFilterParams { p_stay: 0.0 }, 3).is_err());
        assert!(BayesFilter::new(&BayesFilterParams { p_stay: f64::NAN }, 3).is_err());
        let mut f = BayesFilter::new(&BayesFilterParams::default(), 2).unwrap();
        assert!(f.update(&[0.0]).is_err());
        assert!(f.update(&[f64::NAN, 0.0]).is_err());
        let mut one = BayesFilter::new(&BayesFilterParams::default(), 1).unwrap();
        assert_eq!(one.update(&[-5.0]).unwrap(), &[0.0]);
    }
}
