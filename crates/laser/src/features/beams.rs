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

/// Appends set A of beam lengths `l` (at angles `angle[i]`) to `out`; `no_returns` is the
/// number of beams without a return; `ratio` is scratch space.
///
/// Three passes over the beams and two over the pairs, every statistic of a pass summed in
/// one loop. Each sum still adds the same terms in the same order as one iterator per
/// statistic (the reference, `super::reference`), so every feature is the same number.
pub(crate) fn beam_features(
    l: &[f64],
    angle: &[f64],
    no_returns: usize,
    s: &BeamSettings,
    ratio: &mut Vec<f64>,
    out: &mut Vec<f64>,
) {
    let n = l.len();
    let wrap = s.full_circle && n > 2;
    let cut = |x: f64| x.min(s.cut);
    let mean_of = |sum: f64, count: usize| if count == 0 { 0.0 } else { sum / count as f64 };
    let sd_of = |ss: f64, count: usize| {
        if count < 2 {
            0.0
        } else {
            (ss / (count - 1) as f64).sqrt()
        }
    };
    // Pass 1 over the pairs: the sums, the gap counts and the ratios.
    let mut gap_counts = vec![0usize; s.gaps.len()];
    let mut ratio_counts = vec![0usize; s.ratios.len()];
    let (mut sum_d, mut sum_dc, mut sum_r) = (0.0, 0.0, 0.0);
    ratio.clear();
    let mut first_pass = |a: f64, b: f64| {
        let d = (b - a).abs();
        sum_d += d;
        sum_dc += (cut(b) - cut(a)).abs();
        let (lo, hi) = (a.min(b), a.max(b));
        let r = if hi > 0.0 { lo / hi } else { 1.0 };
        sum_r += r;
        ratio.push(r);
        for (c, &t) in gap_counts.iter_mut().zip(s.gaps) {
            *c += usize::from(d > t as f64);
        }
        for (c, &q) in ratio_counts.iter_mut().zip(s.ratios) {
            *c += usize::from(r < q as f64);
        }
    };
    for w in l.windows(2) {
        first_pass(w[0], w[1]);
    }
    if wrap {
        first_pass(l[n - 1], l[0]);
    }
    let pairs = ratio.len();
    let (md, mdc, mr) = (
        mean_of(sum_d, pairs),
        mean_of(sum_dc, pairs),
        mean_of(sum_r, pairs),
    );
    // Pass 2 over the pairs: the squared deviations.
    let (mut ss_d, mut ss_dc) = (0.0, 0.0);
    let mut second_pass = |a: f64, b: f64| {
        let d = (b - a).abs() - md;
        ss_d += d * d;
        let dc = (cut(b) - cut(a)).abs() - mdc;
        ss_dc += dc * dc;
    };
    for w in l.windows(2) {
        second_pass(w[0], w[1]);
    }
    if wrap {
        second_pass(l[n - 1], l[0]);
    }
    let ss_r: f64 = ratio.iter().map(|&r| (r - mr) * (r - mr)).sum();
    // Pass 1 over the beams: sums, the maximum and the shortest beam.
    let (mut sum_l, mut sum_lc, mut max) = (0.0, 0.0, 0.0f64);
    let mut first: Option<usize> = None;
    for (k, &x) in l.iter().enumerate() {
        sum_l += x;
        sum_lc += cut(x);
        max = max.max(x);
        if first.is_none_or(|m| x.total_cmp(&l[m]).is_lt()) {
            first = Some(k);
        }
    }
    let (ml, mlc) = (mean_of(sum_l, n), mean_of(sum_lc, n));
    // Pass 2: squared deviations, fourth powers, the normalised sum, the second minimum.
    let (mut ss_l, mut ss_lc, mut quartic, mut sum_norm) = (0.0, 0.0, 0.0, 0.0);
    for &x in l {
        let e = x - ml;
        ss_l += e * e;
        quartic += e.powi(4);
        let ec = cut(x) - mlc;
        ss_lc += ec * ec;
        sum_norm += x / max;
    }
    let second = first.and_then(|m1| {
        let a1 = angle[m1];
        let mut best: Option<usize> = None;
        for (k, (&x, &a)) in l.iter().zip(angle).enumerate() {
            if angular_distance_of_scan(a, a1) >= s.min_separation
                && best.is_none_or(|m| x.total_cmp(&l[m]).is_lt())
            {
                best = Some(k);
            }
        }
        best.map(|m2| (m1, m2))
    });
    out.extend([md, sd_of(ss_d, pairs), mdc, sd_of(ss_dc, pairs)]);
    out.extend([ml, sd_of(ss_l, n), mlc, sd_of(ss_lc, n)]);
    out.extend(gap_counts.iter().map(|&c| c as f64));
    // An f32 quotient, as the features have always had it.
    out.push((no_returns as f32 / n as f32) as f64);
    let (dist, ang) = match second {
        Some((a, b)) => {
            let (pa, pb) = (point(l[a], angle[a]), point(l[b], angle[b]));
            (
                ((pa.0 - pb.0).powi(2) + (pa.1 - pb.1).powi(2)).sqrt(),
                angular_distance(angle[a], angle[b]),
            )
        }
        None => (0.0, 0.0),
    };
    out.extend([dist, ang]);
    if max > 0.0 {
        let mn = mean_of(sum_norm, n);
        let ss_n: f64 = l.iter().map(|&x| (x / max - mn) * (x / max - mn)).sum();
        out.extend([mn, sd_of(ss_n, n)]);
    } else {
        out.extend([0.0, 0.0]);
    }
    out.extend([mr, sd_of(ss_r, pairs)]);
    out.extend(ratio_counts.iter().map(|&c| c as f64));
    let var_pop = ss_l / n as f64;
    let kurtosis = if var_pop > 0.0 {
        quartic / (n as f64 * var_pop * var_pop) - 3.0
    } else {
        0.0
    };
    out.push(kurtosis);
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

pub(crate) fn point(l: f64, a: f64) -> (f64, f64) {
    (l * a.cos(), l * a.sin())
}

/// The absolute angle between two directions, in [0, pi].
pub(crate) fn angular_distance(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(std::f64::consts::TAU);
    d.min(std::f64::consts::TAU - d)
}

/// [`angular_distance`] without the division of `rem_euclid` when `|a - b| < 2 pi`, as the
/// angles of one scan are: there `(a - b) % 2 pi` is `a - b` itself (the remainder is exact),
/// so the result is the same number.
fn angular_distance_of_scan(a: f64, b: f64) -> f64 {
    use std::f64::consts::TAU;
    let d = a - b;
    let d = if d.abs() < TAU {
        if d < 0.0 {
            d + TAU
        } else {
            d
        }
    } else {
        d.rem_euclid(TAU)
    };
    d.min(TAU - d)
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

    #[test]
    fn the_scan_angular_distance_is_the_same_number() {
        use std::f64::consts::{PI, TAU};
        let mut g = placekit_core::SplitMix64::new(5);
        let mut cases = vec![
            (0.0, 0.0),
            (-0.0, 0.0),
            (PI, -PI),
            (-PI, PI),
            (TAU, 0.0),
            (0.0, TAU),
            (TAU + 1e-12, 0.0),
            (3.0 * TAU, -TAU),
        ];
        cases.extend((0..100_000).map(|_| {
            (
                (g.next_f64() * 2.0 - 1.0) * 7.0,
                (g.next_f64() * 2.0 - 1.0) * 7.0,
            )
        }));
        for (a, b) in cases {
            assert_eq!(
                angular_distance_of_scan(a, b).to_bits(),
                angular_distance(a, b).to_bits(),
                "{a} {b}"
            );
        }
    }
}
