//! How far a classifier's posteriors can be believed (issue 27, item 2): the negative
//! log-likelihood of the true class and the expected calibration error of Guo et al. (ICML
//! 2017, "On calibration of modern neural networks", Eq. 3: confidences in 15 equal-width
//! bins, the gap between each bin's accuracy and its mean confidence weighted by its share of
//! the frames), and the temperature that would calibrate them best (their Sec. 4.2,
//! temperature scaling: every log-likelihood divided by one T > 0).

use serde::{Deserialize, Serialize};

/// The bins of the expected calibration error (Guo et al. use 15).
pub const ECE_BINS: usize = 15;

/// Calibration of one set of per-frame posteriors against the truth.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    /// Frames scored.
    pub frames: usize,
    /// Mean negative log-posterior of the true class, in nats (lower is better; the
    /// posteriors' floor of 1e-12 caps a frame's share at 27.6).
    pub nll: f64,
    /// Expected calibration error over [`ECE_BINS`] bins of confidence, a fraction in 0..1.
    pub ece: f64,
    /// Mean confidence (the arg max's posterior).
    pub confidence: f64,
    /// Accuracy of the arg max.
    pub accuracy: f64,
}

/// The smallest posterior a frame's NLL counts (ln 1e-12 = -27.6 nats).
const MIN_LOG_POSTERIOR: f64 = -27.631_021_115_928_547;

impl Calibration {
    /// Of `frames`: each frame's normalised log-posteriors and its true class.
    pub fn of<'a>(frames: impl IntoIterator<Item = (&'a [f64], usize)>) -> Calibration {
        let mut bins = [(0usize, 0.0f64, 0usize); ECE_BINS];
        let (mut n, mut nll, mut conf_sum, mut correct) = (0usize, 0.0, 0.0, 0usize);
        for (log_posterior, truth) in frames {
            let Some(&lp_true) = log_posterior.get(truth) else {
                continue;
            };
            let (best, lp_best) = log_posterior.iter().copied().enumerate().fold(
                (0, f64::NEG_INFINITY),
                |(b, v), (i, x)| if x > v { (i, x) } else { (b, v) },
            );
            let confidence = lp_best.exp().clamp(0.0, 1.0);
            let bin = ((confidence * ECE_BINS as f64).ceil() as usize).clamp(1, ECE_BINS) - 1;
            let hit = usize::from(best == truth);
            bins[bin].0 += 1;
            bins[bin].1 += confidence;
            bins[bin].2 += hit;
            n += 1;
            nll -= lp_true.max(MIN_LOG_POSTERIOR);
            conf_sum += confidence;
            correct += hit;
        }
        if n == 0 {
            return Calibration {
                frames: 0,
                nll: 0.0,
                ece: 0.0,
                confidence: 0.0,
                accuracy: 0.0,
            };
        }
        let ece = bins
            .iter()
            .filter(|b| b.0 > 0)
            .map(|&(_, conf, hits)| (hits as f64 - conf).abs())
            .sum::<f64>()
            / n as f64;
        Calibration {
            frames: n,
            nll: nll / n as f64,
            ece,
            confidence: conf_sum / n as f64,
            accuracy: correct as f64 / n as f64,
        }
    }

    /// One line: `NLL 0.82 nats, ECE 12.3 % (confidence 81.0 %, accuracy 68.7 %)`.
    pub fn summary(&self) -> String {
        format!(
            "NLL {:.3} nats, ECE {:.2} % (mean confidence {:.2} %, accuracy {:.2} %, {} frames)",
            self.nll,
            100.0 * self.ece,
            100.0 * self.confidence,
            100.0 * self.accuracy,
            self.frames
        )
    }
}

/// The temperature T that minimises the mean NLL of softmax(ll / T) over `frames` (each
/// frame's log-likelihoods and true class): Guo et al.'s temperature scaling, searched by
/// golden section over ln T in [ln 0.01, ln 1000] (the NLL is convex in 1/T). `None` without
/// frames.
pub fn fit_temperature(frames: &[(&[f64], usize)]) -> Option<f64> {
    if frames.is_empty() {
        return None;
    }
    let nll = |ln_t: f64| -> f64 {
        let inv = (-ln_t).exp();
        frames
            .iter()
            .map(|(ll, truth)| {
                let top = ll.iter().copied().fold(f64::NEG_INFINITY, f64::max) * inv;
                let lse = top + ll.iter().map(|v| (v * inv - top).exp()).sum::<f64>().ln();
                (lse - ll[*truth] * inv).min(-MIN_LOG_POSTERIOR)
            })
            .sum::<f64>()
    };
    let (mut a, mut b) = (0.01f64.ln(), 1000f64.ln());
    let phi = (5f64.sqrt() - 1.0) / 2.0;
    let (mut c, mut d) = (b - phi * (b - a), a + phi * (b - a));
    let (mut fc, mut fd) = (nll(c), nll(d));
    for _ in 0..80 {
        if fc <= fd {
            b = d;
            d = c;
            fd = fc;
            c = b - phi * (b - a);
            fc = nll(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + phi * (b - a);
            fd = nll(d);
        }
    }
    Some(((a + b) / 2.0).exp())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn log_softmax(v: &[f64]) -> Vec<f64> {
        let top = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let lse = top + v.iter().map(|x| (x - top).exp()).sum::<f64>().ln();
        v.iter().map(|x| x - lse).collect()
    }

    #[test]
    fn perfectly_calibrated_and_overconfident_posteriors() {
        // Confidence 0.8 and right 4 times in 5: calibrated (ECE 0).
        let p = [0.8f64.ln(), 0.2f64.ln()];
        let frames: Vec<(&[f64], usize)> =
            (0..10).map(|i| (&p[..], usize::from(i % 5 == 4))).collect();
        let c = Calibration::of(frames.iter().copied());
        assert!(c.ece.abs() < 1e-12, "{c:?}");
        assert!((c.accuracy - 0.8).abs() < 1e-12 && (c.confidence - 0.8).abs() < 1e-12);
        let want = -(0.8 * 0.8f64.ln() + 0.2 * 0.2f64.ln());
        assert!((c.nll - want).abs() < 1e-12);
        // Confidence 0.99 but right half the time: ECE 0.49.
        let q = [0.99f64.ln(), 0.01f64.ln()];
        let frames: Vec<(&[f64], usize)> = (0..10).map(|i| (&q[..], i % 2)).collect();
        let c = Calibration::of(frames.iter().copied());
        assert!((c.ece - 0.49).abs() < 1e-12, "{c:?}");
        assert_eq!(Calibration::of(std::iter::empty()).frames, 0);
    }

    #[test]
    fn temperature_scaling_recovers_the_temperature_that_made_the_evidence() {
        // Evidence 5x overconfident: true log-likelihoods scaled by 5, labels drawn from the
        // true posterior. The fit finds T near 5 and calibrates.
        let mut rng = placekit_core::SplitMix64::new(3);
        let mut rows = Vec::new();
        for _ in 0..4000 {
            let ll: Vec<f64> = (0..4).map(|_| 2.0 * rng.gaussian()).collect();
            let p: Vec<f64> = log_softmax(&ll).iter().map(|v| v.exp()).collect();
            let u = rng.next_f64();
            let mut acc = 0.0;
            let truth = p
                .iter()
                .position(|&pi| {
                    acc += pi;
                    u < acc
                })
                .unwrap_or(3);
            rows.push((ll.iter().map(|v| v * 5.0).collect::<Vec<f64>>(), truth));
        }
        let frames: Vec<(&[f64], usize)> = rows.iter().map(|(l, t)| (l.as_slice(), *t)).collect();
        let t = fit_temperature(&frames).unwrap();
        assert!((t - 5.0).abs() < 0.5, "T = {t}");
        let before: Vec<Vec<f64>> = rows.iter().map(|(l, _)| log_softmax(l)).collect();
        let after: Vec<Vec<f64>> = rows
            .iter()
            .map(|(l, _)| log_softmax(&l.iter().map(|v| v / t).collect::<Vec<_>>()))
            .collect();
        let cal = |ps: &[Vec<f64>]| {
            Calibration::of(ps.iter().zip(&rows).map(|(p, (_, t))| (p.as_slice(), *t)))
        };
        let (b, a) = (cal(&before), cal(&after));
        assert!(
            a.nll < b.nll && a.ece < b.ece && a.ece < 0.03,
            "{b:?} -> {a:?}"
        );
        assert_eq!(fit_temperature(&[]), None);
    }
}
