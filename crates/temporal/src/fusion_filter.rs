//! One belief from several sensors, each message at its own time stamp (issue 27, item 3).
//!
//! The VPC filter (Wu et al. 2009, Sec. IV-B) over asynchronous messages: before a message
//! of sensor s at time t, the belief is predicted over the time since the last message
//! ([`Transitions`]: the sticky model, P(stay) = exp(-switch_rate * dt) as
//! [`stay_probability`], or transitions learned from training timelines; two sensors at 5 and
//! 10 Hz share one transition model), then updated with the message's weighted evidence
//! w_s ln P(Z_t | c). With every weight 1 this is the product of the sensors' likelihoods
//! (naive Bayes over sensors: their errors independent given the place); learned weights make
//! it a log-linear pool (Genest & Zidek 1986), which discounts a sensor whose evidence is
//! over-confident or correlated with another's.
//!
//! A frame's evidence may also count by how informative the frame is ([`FrameWeighting`],
//! issue 27, item 7): a blurred view or a close-up of a wall gives a flat posterior, and its
//! evidence is scaled by 1 - H(p) / ln K (p the frame's own posterior), so that it moves the
//! belief less than a sharp view of the room.
//!
//! The filter also keeps each sensor's latest evidence: their weighted sum is the fused
//! decision *per frame* (no memory beyond one message per sensor), the baseline the filter
//! is measured against.

use placekit_core::logspace::{arg_max, normalise_log};
use placekit_core::{Error, Result};

use serde::{Deserialize, Serialize};

use crate::transitions::Transitions;

/// How much of each frame's evidence counts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FrameWeighting {
    /// Every frame fully (its sensor's weight only).
    #[default]
    Uniform,
    /// Scaled by the frame's informativeness, 1 - H(p) / ln K ([`informativeness`]).
    Entropy,
}

impl FrameWeighting {
    /// True for [`FrameWeighting::Uniform`].
    pub fn is_uniform(&self) -> bool {
        *self == FrameWeighting::Uniform
    }
}

/// 1 - H(p) / ln K for the posterior p of log-likelihoods `ll` (uniform prior): 1 for a frame
/// sure of one class, 0 for a flat one (and for one class).
pub fn informativeness(ll: &[f64]) -> f64 {
    let k = ll.len();
    let top = ll.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if k < 2 || !top.is_finite() {
        return if k < 2 { 0.0 } else { 1.0 };
    }
    let e: Vec<f64> = ll.iter().map(|v| (v - top).exp()).collect();
    let z: f64 = e.iter().sum();
    let h: f64 = e
        .iter()
        .map(|x| x / z)
        .filter(|p| *p > 0.0)
        .map(|p| -p * p.ln())
        .sum();
    (1.0 - h / (k as f64).ln()).clamp(0.0, 1.0)
}

/// What one message did to the fused belief.
#[derive(Clone, Debug, PartialEq)]
pub struct FusedStep {
    /// The time since the previous message (0 for the first), seconds: the prediction's.
    pub dt: f64,
    /// The message's weighted evidence, w_s ln P(Z_t | c).
    pub evidence: Vec<f64>,
    /// Arg max of the sum of every sensor's latest weighted evidence (per frame, no filter).
    pub per_frame: usize,
    /// Arg max of the filtered belief.
    pub filtered: usize,
}

/// The fused filter's state.
#[derive(Clone, Debug)]
pub struct FusionFilter {
    weights: Vec<f64>,
    weighting: Vec<FrameWeighting>,
    transitions: Transitions,
    log_belief: Vec<f64>,
    latest: Vec<Option<Vec<f64>>>,
    last_time: Option<f64>,
}

impl FusionFilter {
    /// A filter over `classes` classes fed by `weights.len()` sensors, the sticky transitions
    /// of `switch_rate` place changes a second, starting from the uniform prior. Weights must
    /// be finite and >= 0.
    pub fn new(weights: Vec<f64>, switch_rate: f64, classes: usize) -> Result<Self> {
        stay_probability_check(switch_rate)?;
        FusionFilter::with_transitions(weights, Transitions::sticky(switch_rate, classes)?)
    }

    /// A filter over the classes of `transitions`, its prediction between messages.
    pub fn with_transitions(weights: Vec<f64>, transitions: Transitions) -> Result<Self> {
        if weights.is_empty() {
            return Err(Error::param("weights", "fusion needs at least one sensor"));
        }
        if let Some(w) = weights.iter().find(|w| !(w.is_finite() && **w >= 0.0)) {
            return Err(Error::param(
                "weights",
                format!("{w}: a sensor's weight is finite and >= 0"),
            ));
        }
        transitions.check()?;
        let k = transitions.classes();
        Ok(FusionFilter {
            latest: vec![None; weights.len()],
            weighting: vec![FrameWeighting::Uniform; weights.len()],
            weights,
            log_belief: vec![-(k as f64).ln(); k],
            transitions,
            last_time: None,
        })
    }

    /// The filter with each sensor's frames counted as its `weighting` says (one per sensor;
    /// missing ones uniform).
    pub fn with_weighting(mut self, weighting: &[FrameWeighting]) -> Self {
        for (w, &v) in self.weighting.iter_mut().zip(weighting) {
            *w = v;
        }
        self
    }

    /// The sensors' weights.
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// Forgets everything: uniform belief, no latest evidence, no last time.
    pub fn reset(&mut self) {
        let u = -(self.log_belief.len() as f64).ln();
        self.log_belief.iter_mut().for_each(|b| *b = u);
        self.latest.iter_mut().for_each(|l| *l = None);
        self.last_time = None;
    }

    /// The filtered log-belief after the last message.
    pub fn log_belief(&self) -> &[f64] {
        &self.log_belief
    }

    /// Feeds sensor `sensor`'s log-likelihoods `ll` stamped `time` (seconds). A message
    /// stamped before the last one (topics recorded a few milliseconds out of order) is
    /// applied now, with no transition.
    pub fn push(&mut self, sensor: usize, time: f64, ll: &[f64]) -> Result<FusedStep> {
        let w = *self.weights.get(sensor).ok_or_else(|| {
            Error::InvalidData(format!(
                "sensor {sensor} of a fusion of {} sensors",
                self.weights.len()
            ))
        })?;
        if !time.is_finite() {
            return Err(Error::InvalidData(format!(
                "a message stamped {time}: time must be finite"
            )));
        }
        let dt = self.last_time.map_or(0.0, |last| (time - last).max(0.0));
        if ll.len() != self.log_belief.len() {
            return Err(Error::InvalidData(format!(
                "a fusion over {} classes fed {} likelihoods",
                self.log_belief.len(),
                ll.len()
            )));
        }
        if ll.iter().any(|v| v.is_nan() || *v == f64::INFINITY) {
            return Err(Error::InvalidData(
                "a frame likelihood is NaN or +infinity".into(),
            ));
        }
        let w = match self.weighting[sensor] {
            FrameWeighting::Uniform => w,
            FrameWeighting::Entropy => w * informativeness(ll),
        };
        // A weight of 0 ignores the sensor (or the frame); 0 * -inf would be NaN.
        let evidence: Vec<f64> = ll
            .iter()
            .map(|&v| if w == 0.0 { 0.0 } else { w * v })
            .collect();
        let mut belief = if dt > 0.0 {
            self.transitions.predict(&self.log_belief, dt)?
        } else {
            self.log_belief.clone()
        };
        belief.iter_mut().zip(&evidence).for_each(|(b, e)| *b += e);
        if belief.iter().all(|v| *v == f64::NEG_INFINITY) {
            return Err(Error::InvalidData(
                "a frame has zero likelihood under every class".into(),
            ));
        }
        normalise_log(&mut belief);
        self.log_belief = belief;
        let filtered = arg_max(&self.log_belief);
        self.last_time = Some(time.max(self.last_time.unwrap_or(f64::NEG_INFINITY)));
        self.latest[sensor] = Some(evidence.clone());
        Ok(FusedStep {
            dt,
            evidence,
            per_frame: arg_max(&self.latest_sum()),
            filtered,
        })
    }

    /// The sum of every sensor's latest weighted evidence (zeros before any message): the
    /// fused log-posterior per frame, unnormalised.
    pub fn latest_sum(&self) -> Vec<f64> {
        let mut sum = vec![0.0; self.log_belief().len()];
        for l in self.latest.iter().flatten() {
            sum.iter_mut().zip(l).for_each(|(s, v)| *s += v);
        }
        sum
    }
}

fn stay_probability_check(switch_rate: f64) -> Result<()> {
    crate::bayes_filter::stay_probability(switch_rate, 0.0).map(|_| ())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bayes_filter::{BayesFilter, BayesFilterParams};
    use crate::integrator::TemporalIntegrator;

    #[test]
    fn one_sensor_at_a_fixed_rate_is_the_vpc_filter() {
        let rate = -10.0 * 0.95f64.ln();
        let mut fused = FusionFilter::new(vec![1.0], rate, 3).unwrap();
        let mut vpc = BayesFilter::new(&BayesFilterParams { p_stay: 0.95 }, 3).unwrap();
        let mut rng = placekit_core::SplitMix64::new(3);
        for t in 0..50 {
            let ll: Vec<f64> = (0..3).map(|_| -5.0 * rng.next_f64()).collect();
            fused.push(0, t as f64 * 0.1, &ll).unwrap();
            let want = vpc.update(&ll).unwrap();
            for (a, b) in fused.log_belief().iter().zip(want) {
                assert!((a - b).abs() < 1e-9, "frame {t}");
            }
        }
    }

    #[test]
    fn the_product_of_two_sensors_and_their_latest_evidence() {
        let mut f = FusionFilter::new(vec![1.0, 0.5], 0.1, 2).unwrap();
        let a = f.push(0, 0.0, &[-1.0, -3.0]).unwrap();
        assert_eq!((a.per_frame, a.filtered, a.dt), (0, 0, 0.0));
        // Sensor 1 (weight 0.5) says class 1 by 6 nats: 3 once weighted, against sensor 0's 2.
        let b = f.push(1, 0.2, &[-7.0, -1.0]).unwrap();
        assert_eq!(b.evidence, vec![-3.5, -0.5]);
        assert_eq!(b.per_frame, 1);
        assert!((b.dt - 0.2).abs() < 1e-15);
        // A message out of order by 0.05 s: applied with no transition.
        let c = f.push(0, 0.15, &[-2.0, -2.0]).unwrap();
        assert_eq!(c.dt, 0.0);
        f.reset();
        assert!(f
            .log_belief()
            .iter()
            .all(|v| (v - 0.5f64.ln()).abs() < 1e-12));
        assert!(f.push(2, 0.0, &[0.0, 0.0]).is_err());
        assert!(f.push(0, f64::NAN, &[0.0, 0.0]).is_err());
        assert!(FusionFilter::new(vec![1.0, f64::NAN], 0.1, 2).is_err());
        assert!(FusionFilter::new(vec![], 0.1, 2).is_err());
        assert!(FusionFilter::new(vec![1.0], -1.0, 2).is_err());
    }

    #[test]
    fn learned_transitions_carry_belief_along_the_likely_jumps() {
        // Leaving class 0 always leads to class 2: after a long gap, 2 has gained, 1 not.
        let t = Transitions {
            leave_rate: vec![1.0, 0.01, 0.01],
            jump: vec![
                vec![0.0, 0.0, 1.0],
                vec![0.5, 0.0, 0.5],
                vec![0.5, 0.5, 0.0],
            ],
        };
        let mut f = FusionFilter::with_transitions(vec![1.0], t).unwrap();
        f.push(0, 0.0, &[0.0, -20.0, -20.0]).unwrap();
        f.push(0, 3.0, &[0.0, 0.0, 0.0]).unwrap();
        let b = f.log_belief();
        assert!(b[2] > b[0] && b[0] > b[1], "{b:?}");
        assert!(f.push(0, 4.0, &[0.0, 0.0]).is_err());
        assert!(f.push(0, 4.0, &[f64::NAN, 0.0, 0.0]).is_err());
    }

    #[test]
    fn flat_frames_count_less_under_entropy_weighting() {
        assert!(informativeness(&[-1.0, -1.0, -1.0]).abs() < 1e-12);
        assert!((informativeness(&[0.0, f64::NEG_INFINITY]) - 1.0).abs() < 1e-12);
        let mid = informativeness(&[0.0, -1.0, -2.0]);
        assert!(mid > 0.0 && mid < 1.0, "{mid}");
        let mut f = FusionFilter::new(vec![1.0], 0.0, 3)
            .unwrap()
            .with_weighting(&[FrameWeighting::Entropy]);
        let flat = f.push(0, 0.0, &[-1.0, -1.0, -1.0]).unwrap();
        assert!(
            flat.evidence.iter().all(|e| e.abs() < 1e-12),
            "{:?}",
            flat.evidence
        );
        let sharp = f.push(0, 0.1, &[0.0, -9.0, -9.0]).unwrap();
        assert!(sharp.evidence[1] < -8.0, "{:?}", sharp.evidence);
    }

    #[test]
    fn a_weight_of_zero_ignores_a_sensor_even_when_it_rules_a_class_out() {
        let mut f = FusionFilter::new(vec![1.0, 0.0], 0.1, 2).unwrap();
        f.push(1, 0.0, &[f64::NEG_INFINITY, 0.0]).unwrap();
        let s = f.push(0, 0.1, &[-1.0, -2.0]).unwrap();
        assert_eq!((s.per_frame, s.filtered), (0, 0));
    }
}
