//! Offline smoothing of a whole run over the VPC filter's transition model (Wu et al. 2009,
//! Sec. IV-B: uniform prior, P(X_t = X_{t-1}) = p_e, the rest spread evenly): what the filter
//! would have believed had it seen the frames after each one too (issue 27, item 4).
//!
//! - [`forward_backward`]: the marginals P(X_t | Z_1:T) (Rabiner 1989, Sec. III-A: the forward
//!   pass is the filter itself, the backward pass its mirror);
//! - [`viterbi`]: the single most probable sequence of places, arg max P(X_1:T | Z_1:T)
//!   (Rabiner 1989, Sec. III-B).
//!
//! The transition matrix is never built: with one stay probability and the rest spread evenly,
//! a step of either pass costs O(K) for K classes (Σ_x' P(x | x') a(x') = p_e a(x) +
//! q (Σ a - a(x)), and the best predecessor other than x is the best or the second best). Both
//! run in log space, renormalised at every frame, so no length of run underflows.

use placekit_core::logspace::normalise_log;
use placekit_core::{Error, Result};

use crate::bayes_filter::{BayesFilter, BayesFilterParams};
use crate::integrator::TemporalIntegrator;
use crate::transitions::Transitions;

/// ln p_e and ln q of `params` over `classes` classes (q = -inf with one class).
fn log_transitions(params: &BayesFilterParams, classes: usize) -> Result<(f64, f64)> {
    params.check()?;
    let ln_move = if classes > 1 {
        ((1.0 - params.p_stay) / (classes - 1) as f64).ln()
    } else {
        f64::NEG_INFINITY
    };
    Ok((params.p_stay.ln(), ln_move))
}

/// The number of classes of `lls`, every row checked: as long as the first, no NaN, no +inf.
fn classes_of(lls: &[Vec<f64>]) -> Result<usize> {
    let k = lls.first().map_or(0, Vec::len);
    for (t, row) in lls.iter().enumerate() {
        if row.len() != k || k == 0 {
            return Err(Error::InvalidData(format!(
                "frame {t} has {} likelihoods, frame 0 has {k}",
                row.len()
            )));
        }
        if row.iter().any(|v| v.is_nan() || *v == f64::INFINITY) {
            return Err(Error::InvalidData(format!(
                "frame {t}: a likelihood is NaN or +infinity"
            )));
        }
    }
    Ok(k)
}

/// The smoothed log-posteriors ln P(X_t | Z_1:T) of one run (one segment: the prior is uniform
/// at its first frame), each row normalised. `lls` holds each frame's log-likelihoods
/// ln P(Z_t | X_t), one per class. The last row is the filter's own belief.
pub fn forward_backward(params: &BayesFilterParams, lls: &[Vec<f64>]) -> Result<Vec<Vec<f64>>> {
    let k = classes_of(lls)?;
    if lls.is_empty() {
        return Ok(Vec::new());
    }
    let (ln_stay, ln_move) = log_transitions(params, k)?;
    // Forward: the filter, frame by frame.
    let mut filter = BayesFilter::new(params, k)?;
    let mut marginals = Vec::with_capacity(lls.len());
    for row in lls {
        marginals.push(filter.update(row)?.to_vec());
    }
    // Backward: ln β_t(x') = ln Σ_x P(x | x') P(Z_t+1 | x) β_t+1(x), renormalised (a constant
    // per frame cancels in the marginal).
    let mut beta = vec![0.0; k];
    let mut weights = vec![0.0; k];
    for t in (0..lls.len() - 1).rev() {
        for ((w, &ll), &b) in weights.iter_mut().zip(&lls[t + 1]).zip(&beta) {
            *w = ll + b;
        }
        let top = weights.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if top == f64::NEG_INFINITY {
            return Err(Error::InvalidData(format!(
                "frame {} has zero likelihood under every class",
                t + 1
            )));
        }
        let total: f64 = weights.iter().map(|w| (w - top).exp()).sum();
        for (b, &w) in beta.iter_mut().zip(&weights) {
            let own = (w - top).exp();
            let others = (total - own).max(0.0);
            let stay = ln_stay + own.ln();
            let moved = if others > 0.0 {
                ln_move + others.ln()
            } else {
                f64::NEG_INFINITY
            };
            let m = stay.max(moved);
            *b = top + m + ((stay - m).exp() + (moved - m).exp()).ln();
        }
        normalise_log(&mut beta);
        for (a, &b) in marginals[t].iter_mut().zip(&beta) {
            *a += b;
        }
        normalise_log(&mut marginals[t]);
    }
    Ok(marginals)
}

/// The most probable sequence of classes of one run (one segment, uniform prior at its first
/// frame) given each frame's log-likelihoods: Viterbi's path. Ties go to the lower class index
/// (and, between staying and moving, to staying), so the path is deterministic.
pub fn viterbi(params: &BayesFilterParams, lls: &[Vec<f64>]) -> Result<Vec<usize>> {
    let k = classes_of(lls)?;
    if lls.is_empty() {
        return Ok(Vec::new());
    }
    let (ln_stay, ln_move) = log_transitions(params, k)?;
    let mut delta: Vec<f64> = lls[0].clone();
    let mut next = vec![0.0; k];
    // back[t * k + x]: the class at t - 1 on the best path into x at t.
    let mut back = vec![0u32; lls.len() * k];
    for (t, row) in lls.iter().enumerate().skip(1) {
        // The best and second-best predecessors: the best other than x is one of them.
        let (mut best, mut second) = (0usize, usize::MAX);
        for x in 1..k {
            if delta[x] > delta[best] {
                second = best;
                best = x;
            } else if second == usize::MAX || delta[x] > delta[second] {
                second = x;
            }
        }
        for x in 0..k {
            let other = if x == best { second } else { best };
            let stay = ln_stay + delta[x];
            let (score, from) = if other != usize::MAX && ln_move + delta[other] > stay {
                (ln_move + delta[other], other)
            } else {
                (stay, x)
            };
            next[x] = score + row[x];
            back[t * k + x] = from as u32;
        }
        if next.iter().all(|v| *v == f64::NEG_INFINITY) {
            return Err(Error::InvalidData(format!(
                "frame {t} has zero likelihood under every class"
            )));
        }
        // Shift by the maximum: the path is unchanged and the scores stay bounded.
        let top = next.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        next.iter_mut().for_each(|v| *v -= top);
        std::mem::swap(&mut delta, &mut next);
    }
    Ok(backtrack(&delta, &back, lls.len()))
}

/// [`forward_backward`] over learned transitions between time-stamped frames: `dts[t]` is the
/// time from frame t - 1 to frame t (`dts[0]` is not used). O(K²) a frame.
pub fn forward_backward_timed(
    transitions: &Transitions,
    dts: &[f64],
    lls: &[Vec<f64>],
) -> Result<Vec<Vec<f64>>> {
    let k = classes_of(lls)?;
    if lls.is_empty() {
        return Ok(Vec::new());
    }
    let steps = timed_matrices(transitions, dts, lls.len(), k)?;
    let mut marginals: Vec<Vec<f64>> = Vec::with_capacity(lls.len());
    let mut belief = vec![-(k as f64).ln(); k];
    for (t, row) in lls.iter().enumerate() {
        if t > 0 {
            belief = propagate(&steps[t], &belief, false);
        }
        belief.iter_mut().zip(row).for_each(|(b, l)| *b += l);
        if belief.iter().all(|v| *v == f64::NEG_INFINITY) {
            return Err(Error::InvalidData(format!(
                "frame {t} has zero likelihood under every class"
            )));
        }
        normalise_log(&mut belief);
        marginals.push(belief.clone());
    }
    let mut beta = vec![0.0; k];
    for t in (0..lls.len() - 1).rev() {
        let weighted: Vec<f64> = lls[t + 1].iter().zip(&beta).map(|(l, b)| l + b).collect();
        beta = propagate(&steps[t + 1], &weighted, true);
        normalise_log(&mut beta);
        for (a, &b) in marginals[t].iter_mut().zip(&beta) {
            *a += b;
        }
        normalise_log(&mut marginals[t]);
    }
    Ok(marginals)
}

/// [`viterbi`] over learned transitions, as [`forward_backward_timed`].
pub fn viterbi_timed(
    transitions: &Transitions,
    dts: &[f64],
    lls: &[Vec<f64>],
) -> Result<Vec<usize>> {
    let k = classes_of(lls)?;
    if lls.is_empty() {
        return Ok(Vec::new());
    }
    let steps = timed_matrices(transitions, dts, lls.len(), k)?;
    let mut delta: Vec<f64> = lls[0].clone();
    let mut back = vec![0u32; lls.len() * k];
    for (t, row) in lls.iter().enumerate().skip(1) {
        let ln_p = &steps[t];
        let mut next = vec![f64::NEG_INFINITY; k];
        for to in 0..k {
            // Ties to the lower predecessor; staying wins a tie with moving.
            let mut best = (delta[to] + ln_p[to][to], to);
            for from in 0..k {
                let v = delta[from] + ln_p[from][to];
                if v > best.0 {
                    best = (v, from);
                }
            }
            next[to] = best.0 + row[to];
            back[t * k + to] = best.1 as u32;
        }
        if next.iter().all(|v| *v == f64::NEG_INFINITY) {
            return Err(Error::InvalidData(format!(
                "frame {t} has zero likelihood under every class"
            )));
        }
        let top = next.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        next.iter_mut().for_each(|v| *v -= top);
        delta = next;
    }
    Ok(backtrack(&delta, &back, lls.len()))
}

/// Viterbi's path back from the best last score of `delta`, through `back[t * k + x]` (the
/// class at t - 1 on the best path into x at t).
fn backtrack(delta: &[f64], back: &[u32], frames: usize) -> Vec<usize> {
    let k = delta.len();
    let mut x = (0..k).fold(0, |b, x| if delta[x] > delta[b] { x } else { b });
    let mut path = vec![0; frames];
    for t in (0..frames).rev() {
        path[t] = x;
        x = back[t * k + x] as usize;
    }
    path
}

/// ln P(from -> to) into each frame, `dts` checked to have one value per frame.
fn timed_matrices(
    transitions: &Transitions,
    dts: &[f64],
    frames: usize,
    classes: usize,
) -> Result<Vec<Vec<Vec<f64>>>> {
    transitions.check()?;
    if dts.len() != frames || transitions.classes() != classes {
        return Err(Error::InvalidData(format!(
            "{} time steps and {} transition classes for {frames} frames of {classes} classes",
            dts.len(),
            transitions.classes()
        )));
    }
    dts.iter()
        .map(|&dt| {
            Ok(transitions
                .matrix(dt)?
                .into_iter()
                .map(|row| row.into_iter().map(f64::ln).collect())
                .collect())
        })
        .collect()
}

/// One step of a log-space recursion through ln P: forward, out(to) = ln Σ_from
/// exp(v(from) + ln P(from, to)); backward (`backward`), out(from) = ln Σ_to
/// exp(ln P(from, to) + v(to)).
fn propagate(ln_p: &[Vec<f64>], v: &[f64], backward: bool) -> Vec<f64> {
    let k = v.len();
    (0..k)
        .map(|a| {
            let terms: Vec<f64> = (0..k)
                .map(|b| {
                    if backward {
                        ln_p[a][b] + v[b]
                    } else {
                        v[b] + ln_p[b][a]
                    }
                })
                .collect();
            placekit_core::logspace::log_sum_exp(&terms)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every path of `lls` (K^T of them) with its log joint probability, uniform prior.
    fn all_paths(p_stay: f64, lls: &[Vec<f64>]) -> Vec<(Vec<usize>, f64)> {
        all_paths_steps(&vec![p_stay; lls.len()], lls)
    }

    /// [`all_paths`] with a stay probability per step.
    fn all_paths_steps(p_stay: &[f64], lls: &[Vec<f64>]) -> Vec<(Vec<usize>, f64)> {
        let (k, n) = (lls[0].len(), lls.len());
        let ln_t = |t: usize, a: usize, b: usize| {
            if a == b {
                p_stay[t].ln()
            } else {
                ((1.0 - p_stay[t]) / (k - 1) as f64).ln()
            }
        };
        (0..k.pow(n as u32))
            .map(|code| {
                let path: Vec<usize> = (0..n).map(|t| code / k.pow(t as u32) % k).collect();
                let mut score = -(k as f64).ln() + lls[0][path[0]];
                for t in 1..n {
                    score += ln_t(t, path[t - 1], path[t]) + lls[t][path[t]];
                }
                (path, score)
            })
            .collect()
    }

    /// Each marginal of `fb` is the mass of the paths through it.
    fn assert_marginals_of(paths: &[(Vec<usize>, f64)], fb: &[Vec<f64>]) {
        let total: f64 = paths.iter().map(|(_, s)| s.exp()).sum();
        for (t, row) in fb.iter().enumerate() {
            for (x, lp) in row.iter().enumerate() {
                let mass: f64 = paths
                    .iter()
                    .filter(|(p, _)| p[t] == x)
                    .map(|(_, s)| s.exp())
                    .sum();
                assert!((lp.exp() - mass / total).abs() < 1e-12, "t {t} x {x}");
            }
        }
    }

    fn sample(seed: u64, n: usize, k: usize, scale: f64) -> Vec<Vec<f64>> {
        let mut rng = placekit_core::SplitMix64::new(seed);
        (0..n)
            .map(|_| (0..k).map(|_| -scale * rng.next_f64()).collect())
            .collect()
    }

    #[test]
    fn marginals_and_path_are_those_of_brute_force_enumeration() {
        for (seed, p_stay) in [(1, 0.9), (2, 0.6), (3, 0.99), (4, 0.2)] {
            let lls = sample(seed, 6, 3, 4.0);
            let paths = all_paths(p_stay, &lls);
            let params = BayesFilterParams { p_stay };
            assert_marginals_of(&paths, &forward_backward(&params, &lls).unwrap());
            let best = paths
                .iter()
                .max_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap()
                .0
                .clone();
            assert_eq!(viterbi(&params, &lls).unwrap(), best, "seed {seed}");
        }
    }

    #[test]
    fn timed_sticky_smoothing_is_brute_force_enumeration_with_a_stay_per_step() {
        let lls = sample(9, 6, 3, 4.0);
        let rate = 1.2;
        let dts = [0.0, 0.01, 1.0, 0.0, 0.2, 0.4];
        let stays: Vec<f64> = dts.iter().map(|dt: &f64| (-rate * dt).exp()).collect();
        let paths = all_paths_steps(&stays, &lls);
        let sticky = Transitions::sticky(rate, 3).unwrap();
        assert_marginals_of(
            &paths,
            &forward_backward_timed(&sticky, &dts, &lls).unwrap(),
        );
        let best = paths.iter().max_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
        assert_eq!(viterbi_timed(&sticky, &dts, &lls).unwrap(), best.0);
    }

    #[test]
    fn timed_smoothing_at_a_constant_step_is_the_vpc_smoother() {
        let lls = sample(11, 30, 4, 5.0);
        let (rate, dt): (f64, f64) = (0.7, 0.1);
        let dts = vec![dt; 30];
        let params = BayesFilterParams {
            p_stay: (-rate * dt).exp(),
        };
        let sticky = Transitions::sticky(rate, 4).unwrap();
        let a = forward_backward_timed(&sticky, &dts, &lls).unwrap();
        let b = forward_backward(&params, &lls).unwrap();
        for (ra, rb) in a.iter().zip(&b) {
            for (x, y) in ra.iter().zip(rb) {
                assert!((x - y).abs() < 1e-9);
            }
        }
        assert_eq!(
            viterbi_timed(&sticky, &dts, &lls).unwrap(),
            viterbi(&params, &lls).unwrap()
        );
        assert!(forward_backward_timed(&sticky, &dts[..3], &lls).is_err());
        assert!(viterbi_timed(&Transitions::sticky(rate, 3).unwrap(), &dts, &lls).is_err());
    }

    #[test]
    fn timed_smoothing_of_learned_transitions_is_brute_force_enumeration() {
        let t = Transitions {
            leave_rate: vec![0.5, 2.0, 1.0],
            jump: vec![
                vec![0.0, 0.9, 0.1],
                vec![0.3, 0.0, 0.7],
                vec![0.5, 0.5, 0.0],
            ],
        };
        let lls = sample(13, 5, 3, 4.0);
        let dts = [0.0, 0.3, 0.1, 0.5, 0.2];
        let m: Vec<Vec<Vec<f64>>> = dts.iter().map(|&dt| t.matrix(dt).unwrap()).collect();
        let paths: Vec<(Vec<usize>, f64)> = (0..3usize.pow(5))
            .map(|code| {
                let p: Vec<usize> = (0..5).map(|i| code / 3usize.pow(i as u32) % 3).collect();
                let mut s = -(3f64).ln() + lls[0][p[0]];
                for i in 1..5 {
                    s += m[i][p[i - 1]][p[i]].ln() + lls[i][p[i]];
                }
                (p, s)
            })
            .collect();
        assert_marginals_of(&paths, &forward_backward_timed(&t, &dts, &lls).unwrap());
        let best = paths.iter().max_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
        assert_eq!(viterbi_timed(&t, &dts, &lls).unwrap(), best.0);
    }

    #[test]
    fn stay_probabilities_follow_the_time_between_messages() {
        let rate = -10.0 * 0.99f64.ln();
        assert!((crate::stay_probability(rate, 0.1).unwrap() - 0.99).abs() < 1e-12);
        assert!((crate::stay_probability(rate, 0.2).unwrap() - 0.99f64.powi(2)).abs() < 1e-12);
        assert_eq!(crate::stay_probability(rate, 0.0).unwrap(), 1.0);
        assert!(crate::stay_probability(rate, 1e12).unwrap() > 0.0);
        assert!(crate::stay_probability(rate, -0.1).is_err());
        assert!(crate::stay_probability(f64::NAN, 0.1).is_err());
        assert!(crate::stay_probability(rate, f64::NAN).is_err());
    }

    #[test]
    fn the_last_marginal_is_the_filters_belief() {
        let lls = sample(5, 40, 4, 6.0);
        let params = BayesFilterParams { p_stay: 0.95 };
        let fb = forward_backward(&params, &lls).unwrap();
        let mut filter = BayesFilter::new(&params, 4).unwrap();
        let mut last = Vec::new();
        for row in &lls {
            last = filter.update(row).unwrap().to_vec();
        }
        for (a, b) in fb[39].iter().zip(&last) {
            assert!((a - b).abs() < 1e-12);
        }
    }

    #[test]
    fn without_memory_smoothing_is_the_per_frame_posterior() {
        // p_stay = 1/K: every transition equally likely, so no frame says anything of another.
        let lls = sample(6, 30, 4, 5.0);
        let params = BayesFilterParams { p_stay: 0.25 };
        let fb = forward_backward(&params, &lls).unwrap();
        let path = viterbi(&params, &lls).unwrap();
        for (t, row) in lls.iter().enumerate() {
            let mut own = row.clone();
            normalise_log(&mut own);
            for (a, b) in fb[t].iter().zip(&own) {
                assert!((a - b).abs() < 1e-9, "t {t}");
            }
            let arg = (0..4).fold(0, |b, x| if row[x] > row[b] { x } else { b });
            assert_eq!(path[t], arg);
        }
    }

    #[test]
    fn long_confident_runs_stay_finite_and_one_class_is_trivial() {
        let lls: Vec<Vec<f64>> = (0..20_000)
            .map(|t| {
                if t < 10_000 {
                    vec![0.0, -80.0, -80.0]
                } else {
                    vec![-80.0, 0.0, -80.0]
                }
            })
            .collect();
        let params = BayesFilterParams { p_stay: 0.999 };
        let fb = forward_backward(&params, &lls).unwrap();
        assert!(fb
            .iter()
            .flatten()
            .all(|v| v.is_finite() || *v == f64::NEG_INFINITY));
        let path = viterbi(&params, &lls).unwrap();
        assert!(path[..10_000].iter().all(|&c| c == 0));
        assert!(path[10_000..].iter().all(|&c| c == 1));
        let one = vec![vec![-3.0]; 5];
        assert_eq!(viterbi(&params, &one).unwrap(), vec![0; 5]);
        assert!(forward_backward(&params, &one)
            .unwrap()
            .iter()
            .all(|r| r[0].abs() < 1e-12));
    }

    #[test]
    fn bad_rows_are_named_errors_and_no_frames_give_nothing() {
        let params = BayesFilterParams::default();
        assert!(forward_backward(&params, &[]).unwrap().is_empty());
        assert!(viterbi(&params, &[]).unwrap().is_empty());
        let nan = vec![vec![0.0, -1.0], vec![f64::NAN, 0.0]];
        assert!(forward_backward(&params, &nan).is_err());
        assert!(viterbi(&params, &nan).is_err());
        let ragged = vec![vec![0.0, -1.0], vec![0.0]];
        let e = viterbi(&params, &ragged).unwrap_err();
        assert!(e.to_string().contains("frame 1"), "{e}");
        let impossible = vec![vec![0.0, -1.0], vec![f64::NEG_INFINITY; 2]];
        assert!(forward_backward(&params, &impossible).is_err());
        assert!(viterbi(&params, &impossible).is_err());
    }
}
