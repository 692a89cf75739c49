//! Learned place transitions (issue 27, item 5): how long a robot stays in each kind of place
//! and where it goes next, estimated from training timelines, instead of one p_stay.
//!
//! A continuous-time Markov chain over the classes: the robot leaves class c at rate λ_c
//! (its mean dwell is 1 / λ_c seconds) and, when it leaves, goes to c' with probability
//! J(c, c') (the room-adjacency graph, weighted by use; J(c, c) = 0). Over dt seconds,
//! P(c -> c) = exp(-λ_c dt) and P(c -> c') = (1 - exp(-λ_c dt)) J(c, c') (one jump per
//! interval: exact for the 0.1-0.2 s between messages, where two jumps are negligible).
//! The VPC filter's sticky model is the special case of one rate for every class and jumps
//! spread evenly ([`Transitions::sticky`]).
//!
//! [`Transitions::estimate`] counts, along labelled timelines (time-stamped frames, each with
//! its class or none): the time spent in each class (between consecutive frames of that
//! class), and each change from one class to another (frames of no class in between, a door
//! or a room of another kind, are skipped: bedroom, door, corridor is one bedroom -> corridor
//! jump). Rates and jumps are smoothed towards the sticky model by pseudo-counts, so that a
//! class seen rarely, or a pair of rooms never seen adjacent, keeps a sensible prior.

use placekit_core::logspace::normalise_log;
use placekit_core::{Error, Result};
use serde::{Deserialize, Serialize};

/// A transition model over classes (see the module's documentation).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Transitions {
    /// λ_c: how often a robot in class c leaves it, per second.
    pub leave_rate: Vec<f64>,
    /// J(c, c'): where it goes when it leaves c (each row sums to 1, the diagonal is 0).
    pub jump: Vec<Vec<f64>>,
}

impl Transitions {
    /// One leave rate for every class, jumps spread evenly: the VPC filter's model.
    pub fn sticky(rate: f64, classes: usize) -> Result<Transitions> {
        let spread = if classes > 1 {
            1.0 / (classes - 1) as f64
        } else {
            0.0
        };
        let t = Transitions {
            leave_rate: vec![rate; classes],
            jump: (0..classes)
                .map(|c| {
                    (0..classes)
                        .map(|d| if c == d { 0.0 } else { spread })
                        .collect()
                })
                .collect(),
        };
        t.check()?;
        Ok(t)
    }

    /// The number of classes.
    pub fn classes(&self) -> usize {
        self.leave_rate.len()
    }

    /// Checks the shapes and the laws: finite rates >= 0, rows of J >= 0 summing to 1 (or all
    /// 0 with one class), a zero diagonal.
    pub fn check(&self) -> Result<()> {
        let k = self.leave_rate.len();
        if k == 0 {
            return Err(Error::param("transitions", "no classes"));
        }
        if let Some(r) = self
            .leave_rate
            .iter()
            .find(|r| !(r.is_finite() && **r >= 0.0))
        {
            return Err(Error::param(
                "transitions",
                format!("leave rate {r}: finite and >= 0 per second"),
            ));
        }
        if self.jump.len() != k || self.jump.iter().any(|row| row.len() != k) {
            return Err(Error::param(
                "transitions",
                format!("the jump table must be {k} x {k}"),
            ));
        }
        for (c, row) in self.jump.iter().enumerate() {
            if row.iter().any(|p| !(p.is_finite() && *p >= 0.0)) || row[c] != 0.0 {
                return Err(Error::param(
                    "transitions",
                    format!("jump row {c}: probabilities >= 0, 0 to itself"),
                ));
            }
            let sum: f64 = row.iter().sum();
            if k > 1 && (sum - 1.0).abs() > 1e-6 {
                return Err(Error::param(
                    "transitions",
                    format!("jump row {c} sums to {sum}, not 1"),
                ));
            }
        }
        Ok(())
    }

    /// P(from -> to) over `dt` seconds, as `[from][to]` (rows sum to 1).
    pub fn matrix(&self, dt: f64) -> Result<Vec<Vec<f64>>> {
        if !(dt.is_finite() && dt >= 0.0) {
            return Err(Error::InvalidData(format!(
                "{dt} s between messages: time must not go backwards"
            )));
        }
        Ok(self
            .leave_rate
            .iter()
            .zip(&self.jump)
            .enumerate()
            .map(|(c, (&rate, row))| {
                let stay = (-rate * dt).exp();
                let mut p: Vec<f64> = row.iter().map(|j| (1.0 - stay) * j).collect();
                // With one class (no row to jump along) staying is certain.
                p[c] = if row.iter().all(|j| *j == 0.0) {
                    1.0
                } else {
                    stay
                };
                p
            })
            .collect())
    }

    /// The transitions of labelled `timelines` (each a run of (seconds, class) in time order,
    /// `None` for a frame of no class), over `classes` classes, smoothed towards
    /// `Transitions::sticky(prior_rate)` by one pseudo-jump per class at that rate and one
    /// pseudo-count per pair of classes.
    pub fn estimate(
        timelines: &[Vec<(f64, Option<usize>)>],
        classes: usize,
        prior_rate: f64,
    ) -> Result<Transitions> {
        let prior = Transitions::sticky(prior_rate, classes)?;
        if prior_rate <= 0.0 {
            return Err(Error::param(
                "transitions",
                "the prior's leave rate must be > 0 (a pseudo-dwell of 1 / rate seconds)",
            ));
        }
        let mut time = vec![0.0; classes];
        let mut counts = vec![vec![0.0; classes]; classes];
        for run in timelines {
            let mut last: Option<usize> = None;
            for pair in run.windows(2) {
                let ((t0, a), (t1, b)) = (pair[0], pair[1]);
                let dt = t1 - t0;
                if !(dt.is_finite() && dt >= 0.0) {
                    return Err(Error::InvalidData(format!(
                        "a timeline goes from {t0} s to {t1} s: time must rise"
                    )));
                }
                if let Some(c) = a.filter(|&a| a >= classes).or(b.filter(|&b| b >= classes)) {
                    return Err(Error::InvalidData(format!(
                        "class {c} of a timeline over {classes} classes"
                    )));
                }
                if let (Some(a), Some(b)) = (a, b) {
                    if a == b {
                        time[a] += dt;
                    }
                }
                last = a.or(last);
                if let (Some(from), Some(to)) = (last, b) {
                    if from != to {
                        counts[from][to] += 1.0;
                    }
                }
            }
        }
        let leave_rate = (0..classes)
            .map(|c| {
                let left: f64 = counts[c].iter().sum();
                (left + 1.0) / (time[c] + 1.0 / prior_rate)
            })
            .collect();
        let jump = (0..classes)
            .map(|c| {
                let row: Vec<f64> = (0..classes)
                    .map(|d| {
                        if c == d {
                            0.0
                        } else {
                            counts[c][d] + prior.jump[c][d] * (classes - 1) as f64
                        }
                    })
                    .collect();
                let sum: f64 = row.iter().sum();
                row.iter()
                    .map(|v| if sum > 0.0 { v / sum } else { 0.0 })
                    .collect()
            })
            .collect();
        let t = Transitions { leave_rate, jump };
        t.check()?;
        Ok(t)
    }

    /// The log-belief predicted `dt` seconds after `log_belief` (normalised).
    pub fn predict(&self, log_belief: &[f64], dt: f64) -> Result<Vec<f64>> {
        let p = self.matrix(dt)?;
        let top = log_belief.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let b: Vec<f64> = log_belief.iter().map(|l| (l - top).exp()).collect();
        let mut out: Vec<f64> = (0..b.len())
            .map(|to| {
                (0..b.len())
                    .map(|from| b[from] * p[from][to])
                    .sum::<f64>()
                    .ln()
                    + top
            })
            .collect();
        normalise_log(&mut out);
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sticky_is_the_vpc_filters_transition() {
        let rate = -10.0 * 0.99f64.ln();
        let t = Transitions::sticky(rate, 4).unwrap();
        let p = t.matrix(0.1).unwrap();
        assert!((p[2][2] - 0.99).abs() < 1e-12);
        assert!((p[2][0] - 0.01 / 3.0).abs() < 1e-12);
        for row in &p {
            assert!((row.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }
        assert_eq!(t.matrix(0.0).unwrap()[1], vec![0.0, 1.0, 0.0, 0.0]);
        assert!(t.matrix(-1.0).is_err());
        assert_eq!(
            Transitions::sticky(1.0, 1).unwrap().matrix(5.0).unwrap(),
            vec![vec![1.0]]
        );
    }

    #[test]
    fn estimates_count_dwell_time_and_jumps_skipping_unlabelled_frames() {
        // Class 0 for 10 s, a 1 s door (no class), class 1 for 5 s, back to 0 for 4 s.
        let mut run = Vec::new();
        let mut t = 0.0;
        for (class, secs) in [(Some(0), 10.0), (None, 1.0), (Some(1), 5.0), (Some(0), 4.0)] {
            for _ in 0..(secs * 10.0) as usize {
                run.push((t, class));
                t += 0.1;
            }
        }
        let est = Transitions::estimate(&[run], 3, 0.01).unwrap();
        est.check().unwrap();
        // Class 0: ~14 s in it (less the steps that leave it), one jump out, plus one
        // pseudo-jump over a 100 s pseudo-dwell.
        assert!(
            (est.leave_rate[0] - 2.0 / (13.9 + 100.0)).abs() < 1e-3,
            "{est:?}"
        );
        assert!(
            (est.leave_rate[1] - 2.0 / (4.9 + 100.0)).abs() < 1e-3,
            "{est:?}"
        );
        // Class 2 was never seen: the prior.
        assert!((est.leave_rate[2] - 0.01).abs() < 1e-12);
        // 0 went to 1 once (through the door), 1 to 0 once; pseudo-counts 1 each.
        assert!((est.jump[0][1] - 2.0 / 3.0).abs() < 1e-12);
        assert!((est.jump[1][0] - 2.0 / 3.0).abs() < 1e-12);
        assert!((est.jump[2][0] - 0.5).abs() < 1e-12);
        assert!(Transitions::estimate(&[vec![(1.0, Some(0)), (0.5, Some(0))]], 2, 0.1).is_err());
        assert!(Transitions::estimate(&[vec![(0.0, Some(5)), (0.5, Some(0))]], 2, 0.1).is_err());
        assert!(Transitions::estimate(&[vec![(0.0, Some(5)), (0.5, Some(5))]], 2, 0.1).is_err());
        assert!(Transitions::estimate(&[], 2, 0.0).is_err());
    }

    #[test]
    fn prediction_moves_mass_along_the_jumps() {
        let t = Transitions {
            leave_rate: vec![1.0, 0.0, 0.0],
            jump: vec![
                vec![0.0, 1.0, 0.0],
                vec![0.5, 0.0, 0.5],
                vec![0.5, 0.5, 0.0],
            ],
        };
        let b = t
            .predict(&[0.0, f64::NEG_INFINITY, f64::NEG_INFINITY], 1.0)
            .unwrap();
        assert!((b[0].exp() - (-1.0f64).exp()).abs() < 1e-12);
        assert!((b[1].exp() - (1.0 - (-1.0f64).exp())).abs() < 1e-12);
        assert_eq!(b[2], f64::NEG_INFINITY);
        let bad = Transitions {
            leave_rate: vec![1.0, 1.0],
            jump: vec![vec![0.0, 0.5], vec![1.0, 0.0]],
        };
        assert!(bad.check().is_err());
    }
}
