//! Set A of Mozos, Stachniss & Burgard (2005, Sec. IV-A): features of the raw beams.
//!
//! The beam lengths are `l_i = min(r_i, R)` for `i = 0..n-1`, a no-return beam taking the
//! sensor's maximum range `R` (as the sensor reports it). Neighbouring beams are the pairs
//! `(i, i+1)`, plus `(n-1, 0)` when the scan covers the full circle; `d_i = |l_{i+1} - l_i|`
//! over those pairs. `cut(x) = min(x, c)` is the max-range cut. Means are arithmetic,
//! standard deviations the sample ones (`n - 1` in the denominator; 0 for fewer than two
//! values). Each feature, in order:
//!
//! | # | name | formula |
//! | --- | --- | --- |
//! | 1 | `mean_diff` | mean of `d_i` |
//! | 2 | `sd_diff` | sd of `d_i` |
//! | 3 | `mean_diff_cut` | mean of `|cut(l_{i+1}) - cut(l_i)|` |
//! | 4 | `sd_diff_cut` | sd of the same |
//! | 5 | `mean_length` | mean of `l_i` |
//! | 6 | `sd_length` | sd of `l_i` |
//! | 7 | `mean_length_cut` | mean of `cut(l_i)` |
//! | 8 | `sd_length_cut` | sd of `cut(l_i)` |
//! | 9.. | `gaps_T` | number of pairs with `d_i > T`, for each gap threshold `T` |
//! | | `no_returns` | fraction of beams without a return |
//! | | `minima_distance` | distance between the end points of the shortest beam and of the shortest beam at least `s` away in angle (0 when none is) |
//! | | `minima_angle` | the angle between those two beams (radians) |
//! | | `mean_norm_length` | mean of `l_i / max_j l_j` |
//! | | `sd_norm_length` | sd of the same |
//! | | `mean_ratio` | mean of `min(l_i, l_{i+1}) / max(l_i, l_{i+1})` over pairs (1 when both are 0) |
//! | | `sd_ratio` | sd of the same |
//! | | `relative_gaps_Q` | number of pairs whose ratio is below `Q`, for each ratio threshold `Q` |
//! | | `kurtosis` | `sum (l_i - mean)^4 / (n sigma^4) - 3`, sigma the population sd (0 when sigma = 0) |
//!
//! Unlike ipa_room_segmentation's `features.cpp` (which this follows in spirit), every sum
//! starts at zero, the standard deviation of the differences is taken of the differences (not
//! of the beams), and deviations are squared before they are summed, so no feature can be NaN
//! for a valid scan.

/// Mean and sample standard deviation of `v` (0 and 0 for an empty slice, sd 0 for one value).
pub fn mean_sd(v: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
    let (n, sum) = v.clone().fold((0usize, 0.0), |(n, s), x| (n + 1, s + x));
    if n == 0 {
        return (0.0, 0.0);
    }
    let mean = sum / n as f64;
    if n < 2 {
        return (mean, 0.0);
    }
    let ss: f64 = v.map(|x| (x - mean) * (x - mean)).sum();
    (mean, (ss / (n - 1) as f64).sqrt())
}

/// The pairs of neighbouring beams.
pub(crate) fn pairs(n: usize, full_circle: bool) -> impl Iterator<Item = (usize, usize)> + Clone {
    let wrap = (full_circle && n > 2).then_some((n - 1, 0));
    (0..n.saturating_sub(1)).map(|i| (i, i + 1)).chain(wrap)
}

/// Set A settings.
pub(crate) struct BeamSettings<'a> {
    pub cut: f64,
    pub gaps: &'a [f32],
    pub ratios: &'a [f32],
    pub min_separation: f64,
    pub full_circle: bool,
}

/// Appends set A of beam lengths `l` (at angles `angle(i)`) to `out`; `no_returns` is the
/// number of beams without a return.
pub(crate) fn beam_features(
    l: &[f64],
    angle: impl Fn(usize) -> f64,
    no_returns: usize,
    s: &BeamSettings,
    out: &mut Vec<f32>,
) {
    let n = l.len();
    let p = pairs(n, s.full_circle);
    let cut = |x: f64| x.min(s.cut);
    let diff = p.clone().map(|(a, b)| (l[b] - l[a]).abs());
    let (m, sd) = mean_sd(diff.clone());
    out.extend([m as f32, sd as f32]);
    let (m, sd) = mean_sd(p.clone().map(|(a, b)| (cut(l[b]) - cut(l[a])).abs()));
    out.extend([m as f32, sd as f32]);
    let (m, sd) = mean_sd(l.iter().copied());
    let (mean_l, _) = (m, sd);
    out.extend([m as f32, sd as f32]);
    let (m, sd) = mean_sd(l.iter().map(|&x| cut(x)));
    out.extend([m as f32, sd as f32]);
    for &t in s.gaps {
        out.push(diff.clone().filter(|&d| d > t as f64).count() as f32);
    }
    out.push(no_returns as f32 / n as f32);
    // The shortest beam, and the shortest beam at least `min_separation` away in angle.
    let first = (0..n).min_by(|&a, &b| l[a].total_cmp(&l[b]).then(a.cmp(&b)));
    let second = first.and_then(|m1| {
        (0..n)
            .filter(|&k| angular_distance(angle(k), angle(m1)) >= s.min_separation)
            .min_by(|&a, &b| l[a].total_cmp(&l[b]).then(a.cmp(&b)))
            .map(|m2| (m1, m2))
    });
    let (dist, ang) = match second {
        Some((a, b)) => {
            let (pa, pb) = (point(l[a], angle(a)), point(l[b], angle(b)));
            (
                ((pa.0 - pb.0).powi(2) + (pa.1 - pb.1).powi(2)).sqrt(),
                angular_distance(angle(a), angle(b)),
            )
        }
        None => (0.0, 0.0),
    };
    out.extend([dist as f32, ang as f32]);
    let max = l.iter().copied().fold(0.0f64, f64::max);
    let (m, sd) = if max > 0.0 {
        mean_sd(l.iter().map(|&x| x / max))
    } else {
        (0.0, 0.0)
    };
    out.extend([m as f32, sd as f32]);
    let ratio = p.map(|(a, b)| {
        let (lo, hi) = (l[a].min(l[b]), l[a].max(l[b]));
        if hi > 0.0 {
            lo / hi
        } else {
            1.0
        }
    });
    let (m, sd) = mean_sd(ratio.clone());
    out.extend([m as f32, sd as f32]);
    for &q in s.ratios {
        out.push(ratio.clone().filter(|&r| r < q as f64).count() as f32);
    }
    let var_pop = l.iter().map(|&x| (x - mean_l).powi(2)).sum::<f64>() / n as f64;
    let kurtosis = if var_pop > 0.0 {
        l.iter().map(|&x| (x - mean_l).powi(4)).sum::<f64>() / (n as f64 * var_pop * var_pop) - 3.0
    } else {
        0.0
    };
    out.push(kurtosis as f32);
}

/// Number of set A's features with `gaps` gap and `ratios` relative-gap thresholds (8 + gaps
/// + 7 + ratios + the kurtosis; [`beam_feature_names`] lists them).
pub(crate) fn beam_feature_count(gaps: usize, ratios: usize) -> usize {
    8 + gaps + 7 + ratios + 1
}

/// The names of set A's features, in order.
pub(crate) fn beam_feature_names(gaps: &[f32], ratios: &[f32]) -> Vec<String> {
    let mut n: Vec<String> = [
        "mean_diff",
        "sd_diff",
        "mean_diff_cut",
        "sd_diff_cut",
        "mean_length",
        "sd_length",
        "mean_length_cut",
        "sd_length_cut",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    n.extend(gaps.iter().map(|t| format!("gaps_{t}")));
    n.extend(
        [
            "no_returns",
            "minima_distance",
            "minima_angle",
            "mean_norm_length",
            "sd_norm_length",
            "mean_ratio",
            "sd_ratio",
        ]
        .iter()
        .map(|s| s.to_string()),
    );
    n.extend(ratios.iter().map(|q| format!("relative_gaps_{q}")));
    n.push("kurtosis".into());
    n
}

fn point(l: f64, a: f64) -> (f64, f64) {
    (l * a.cos(), l * a.sin())
}

/// The absolute angle between two directions, in [0, pi].
pub(crate) fn angular_distance(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(std::f64::consts::TAU);
    d.min(std::f64::consts::TAU - d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_and_sd_are_the_sample_ones() {
        let (m, s) = mean_sd([1.0, 2.0, 3.0, 4.0].into_iter());
        assert!((m - 2.5).abs() < 1e-12);
        assert!((s - (5.0f64 / 3.0).sqrt()).abs() < 1e-12);
        assert_eq!(mean_sd([7.0].into_iter()), (7.0, 0.0));
        assert_eq!(mean_sd(std::iter::empty()), (0.0, 0.0));
    }

    #[test]
    fn pairs_wrap_only_on_a_full_circle() {
        assert_eq!(pairs(3, false).collect::<Vec<_>>(), [(0, 1), (1, 2)]);
        assert_eq!(pairs(3, true).collect::<Vec<_>>(), [(0, 1), (1, 2), (2, 0)]);
        assert!((angular_distance(0.1, std::f64::consts::TAU - 0.1) - 0.2).abs() < 1e-12);
    }
}
