//! Log-linear fusion weights learned on training tours (issue 27, item 3).
//!
//! The product of calibrated likelihoods assumes the sensors' errors independent given the
//! place, and each model's temperature was fitted on its own frames, one at a time. Along a
//! tour neither holds: a photograph held for a second and ten near-identical scans are not
//! eleven independent witnesses. The weights w_s (the fused evidence Σ_s w_s ln P(Z_s | c))
//! are fitted where that shows: they minimise the negative log-likelihood of the true place
//! under the *filtered* fused belief over the training tours' scored messages, by coordinate
//! descent (golden-section search on each weight in [`WEIGHT_RANGE`], three sweeps, from 1).
//! Deterministic: runs are fused in parallel and their sums added in order.

use placekit_core::{Error, Result};
use placekit_temporal::{FrameWeighting, FusionFilter, Transitions};
use rayon::prelude::*;

use super::{merge, Track};

/// The range each weight is searched in.
pub const WEIGHT_RANGE: (f64, f64) = (0.0, 4.0);

/// The mean negative log-likelihood (nats) of the true class under the filtered fused belief,
/// over the scored messages of `runs` (each run: one track per model, fused from a uniform
/// prior), and the number of those messages.
pub fn fused_nll(
    runs: &[Vec<Track>],
    weights: &[f64],
    transitions: &Transitions,
    weighting: &[FrameWeighting],
) -> Result<(f64, usize)> {
    let parts: Vec<Result<(f64, usize)>> = runs
        .par_iter()
        .map(|tracks| {
            let mut filter = FusionFilter::with_transitions(weights.to_vec(), transitions.clone())?
                .with_weighting(weighting);
            let (mut sum, mut n) = (0.0, 0);
            for (s, i) in merge(tracks) {
                let t = &tracks[s];
                filter.push(s, t.times[i], &t.lls[i])?;
                if let Some(c) = t.truth[i] {
                    sum -= filter.log_belief()[c];
                    n += 1;
                }
            }
            Ok((sum, n))
        })
        .collect();
    let (mut sum, mut n) = (0.0, 0);
    for p in parts {
        let (s, m) = p?;
        sum += s;
        n += m;
    }
    if n == 0 {
        return Err(Error::InvalidData(
            "no scored message to learn fusion weights on".into(),
        ));
    }
    Ok((sum / n as f64, n))
}

/// Weights for the models of `runs` (one track per model in each run) minimising
/// [`fused_nll`].
pub fn learn_weights(
    runs: &[Vec<Track>],
    transitions: &Transitions,
    weighting: &[FrameWeighting],
) -> Result<Vec<f64>> {
    let models = runs.first().map_or(0, Vec::len);
    if models == 0 || runs.iter().any(|r| r.len() != models) {
        return Err(Error::InvalidData(
            "every training run needs one track per model".into(),
        ));
    }
    let mut w = vec![1.0; models];
    let objective = |w: &[f64]| fused_nll(runs, w, transitions, weighting).map(|r| r.0);
    let mut best = objective(&w)?;
    for _sweep in 0..3 {
        for s in 0..models {
            let at = |x: f64, w: &[f64]| {
                let mut v = w.to_vec();
                v[s] = x;
                objective(&v)
            };
            let x = golden_section(|x| at(x, &w), WEIGHT_RANGE, 1e-3)?;
            let value = at(x, &w)?;
            // Keep the current weight unless the search found better (it searches a bracket).
            if value < best {
                best = value;
                w[s] = x;
            }
        }
    }
    Ok(w)
}

/// The minimum of `f` over `[lo, hi]` by golden-section search, to `tol`.
fn golden_section(f: impl Fn(f64) -> Result<f64>, (lo, hi): (f64, f64), tol: f64) -> Result<f64> {
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (lo, hi);
    let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
    let (mut fc, mut fd) = (f(c)?, f(d)?);
    while b - a > tol {
        if fc <= fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c)?;
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d)?;
        }
    }
    Ok((a + b) / 2.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use placekit_core::SplitMix64;

    /// A run of `n` frames at 10 Hz over 3 classes, the place changing every 40 frames; the
    /// evidence favours the truth by `margin` nats with noise, times `scale` (over-confidence).
    fn sensor(seed: u64, n: usize, margin: f64, scale: f64, period: f64) -> Track {
        let mut rng = SplitMix64::new(seed);
        let truth: Vec<usize> = (0..n).map(|i| (i / 40) % 3).collect();
        Track {
            times: (0..n).map(|i| i as f64 * period).collect(),
            lls: truth
                .iter()
                .map(|&t| {
                    (0..3)
                        .map(|c| scale * ((c == t) as u8 as f64 * margin + 1.5 * rng.gaussian()))
                        .collect()
                })
                .collect(),
            truth: truth.into_iter().map(Some).collect(),
        }
    }

    #[test]
    fn an_over_confident_sensor_gets_the_smaller_weight() {
        // Two equally informative sensors, the second's evidence 4x too sharp.
        let runs: Vec<Vec<Track>> = (0..4)
            .map(|r| {
                vec![
                    sensor(r, 400, 1.0, 1.0, 0.1),
                    sensor(100 + r, 400, 1.0, 4.0, 0.1),
                ]
            })
            .collect();
        let sticky = Transitions::sticky(0.1, 3).unwrap();
        let w = learn_weights(&runs, &sticky, &[]).unwrap();
        assert!(w[1] < w[0] / 2.0, "{w:?}");
        let ones = fused_nll(&runs, &[1.0, 1.0], &sticky, &[]).unwrap().0;
        let learned = fused_nll(&runs, &w, &sticky, &[]).unwrap().0;
        assert!(learned < ones, "{learned} !< {ones}");
        assert_eq!(
            learn_weights(&runs, &sticky, &[]).unwrap(),
            w,
            "deterministic"
        );
    }

    #[test]
    fn golden_section_finds_a_parabolas_minimum_and_errors_pass_through() {
        let x = golden_section(|x| Ok((x - 1.3) * (x - 1.3)), (0.0, 4.0), 1e-6).unwrap();
        assert!((x - 1.3).abs() < 1e-5);
        assert!(golden_section(|_| Err(Error::InvalidData("x".into())), (0.0, 1.0), 1e-3).is_err());
        assert!(learn_weights(&[], &Transitions::sticky(0.1, 2).unwrap(), &[]).is_err());
    }
}
