//! The first implementation of the Mozos et al. (2005) features, kept as the oracle: one
//! iterator pass per statistic, each beam's sine and cosine computed for every scan, Melkman's
//! hull on a `VecDeque`. (The polygon's moments have their own oracle, the general formula
//! `polygon::raw_moments`.) [`describe_reference`] gives
//! every feature in `f64` before it is rounded to `f32`; the tests compare the fast path of
//! [`MozosParams::describe`](super::MozosParams::describe) with it to 1e-9 relative, and
//! `cargo bench -p placekit --bench laser` times both in one run.

use placekit_core::{Error, Result};

use super::beams::{angular_distance, mean_sd, pairs, point, BeamSettings};
use super::polygon::{moment_features, raw_moments_fast, shoelace};
use super::{fourier, lines, MozosParams, MIN_AREA};
use crate::scan::Scan;

/// Every feature of `scan` under `params`, in `f64`, by the first implementation.
pub fn describe_reference(params: &MozosParams, scan: &Scan) -> Result<Vec<f64>> {
    let this = params;
    let n = scan.len();
    super::check_beams(scan)?;
    let g = scan.geometry();
    let r_max = g.max_range as f64;
    let l: Vec<f64> = scan
        .ranges()
        .iter()
        .map(|&r| {
            if r.is_finite() {
                (r as f64).min(r_max)
            } else {
                r_max
            }
        })
        .collect();
    // Each beam's direction once (the polygon needs its cosine and sine too).
    let dirs: Vec<(f64, f64, f64)> = (0..n)
        .map(|i| {
            let a = scan.angle(i) as f64;
            let (s, c) = a.sin_cos();
            (a, c, s)
        })
        .collect();
    let angle = |i: usize| dirs[i].0;
    let mut out = Vec::with_capacity(this.len());
    let settings = BeamSettings {
        cut: this.cut as f64,
        gaps: &this.gaps,
        ratios: &this.ratios,
        min_separation: (this.min_separation_deg as f64).to_radians(),
        full_circle: g.is_full_circle(),
    };
    beam_features(&l, angle, n - scan.returns(), &settings, &mut out);
    if this.polygon {
        let mut v: Vec<(f64, f64)> = Vec::with_capacity(n + 1);
        if !g.is_full_circle() {
            v.push((0.0, 0.0));
        }
        v.extend(l.iter().zip(&dirs).map(|(&d, &(_, c, s))| (d * c, d * s)));
        let area = polygon_features(&v, &mut out);
        if area < MIN_AREA {
            return Err(Error::InvalidData(format!(
                "degenerate scan at t = {}: its polygon has zero area (every beam at zero range)",
                scan.timestamp
            )));
        }
        if this.fourier > 0 {
            fourier::fourier_features(&v, this.fourier, &mut out);
        }
    }
    if let Some(p) = &this.lines {
        let ranges = scan.ranges();
        let returns: Vec<(f64, f64)> = (0..n)
            .filter(|&i| ranges[i].is_finite() && (ranges[i] as f64) < r_max)
            .map(|i| (l[i] * dirs[i].1, l[i] * dirs[i].2))
            .collect();
        lines::line_features(&returns, p, &mut out);
    }
    debug_assert_eq!(out.len(), this.len());
    debug_assert_eq!(this.len(), this.names().len());
    this.refuse_non_finite(scan, out.iter().map(|v| v.is_finite()))?;
    Ok(out)
}

/// Appends set A of beam lengths `l` (at angles `angle(i)`) to `out`; `no_returns` is the
/// number of beams without a return.
fn beam_features(
    l: &[f64],
    angle: impl Fn(usize) -> f64,
    no_returns: usize,
    s: &BeamSettings,
    out: &mut Vec<f64>,
) {
    let n = l.len();
    let p = pairs(n, s.full_circle);
    let cut = |x: f64| x.min(s.cut);
    let diff = p.clone().map(|(a, b)| (l[b] - l[a]).abs());
    let (m, sd) = mean_sd(diff.clone());
    out.extend([m, sd]);
    let (m, sd) = mean_sd(p.clone().map(|(a, b)| (cut(l[b]) - cut(l[a])).abs()));
    out.extend([m, sd]);
    let (m, sd) = mean_sd(l.iter().copied());
    let (mean_l, _) = (m, sd);
    out.extend([m, sd]);
    let (m, sd) = mean_sd(l.iter().map(|&x| cut(x)));
    out.extend([m, sd]);
    for &t in s.gaps {
        out.push(diff.clone().filter(|&d| d > t as f64).count() as f64);
    }
    // An f32 quotient, as the features have always had it.
    out.push((no_returns as f32 / n as f32) as f64);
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
    out.extend([dist, ang]);
    let max = l.iter().copied().fold(0.0f64, f64::max);
    let (m, sd) = if max > 0.0 {
        mean_sd(l.iter().map(|&x| x / max))
    } else {
        (0.0, 0.0)
    };
    out.extend([m, sd]);
    let ratio = p.map(|(a, b)| {
        let (lo, hi) = (l[a].min(l[b]), l[a].max(l[b]));
        if hi > 0.0 {
            lo / hi
        } else {
            1.0
        }
    });
    let (m, sd) = mean_sd(ratio.clone());
    out.extend([m, sd]);
    for &q in s.ratios {
        out.push(ratio.clone().filter(|&r| r < q as f64).count() as f64);
    }
    let var_pop = l.iter().map(|&x| (x - mean_l).powi(2)).sum::<f64>() / n as f64;
    let kurtosis = if var_pop > 0.0 {
        l.iter().map(|&x| (x - mean_l).powi(4)).sum::<f64>() / (n as f64 * var_pop * var_pop) - 3.0
    } else {
        0.0
    };
    out.push(kurtosis);
}

/// Appends set B of polygon `v` (counter-clockwise or not) to `out`; returns its area.
fn polygon_features(v: &[(f64, f64)], out: &mut Vec<f64>) -> f64 {
    let mut m = raw_moments_fast(v);
    if m[0][0] < 0.0 {
        m.iter_mut().flatten().for_each(|x| *x = -*x);
    }
    let area = m[0][0];
    let n = v.len();
    let perimeter: f64 = (0..n)
        .map(|i| {
            let (a, b) = (v[i], v[(i + 1) % n]);
            ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt()
        })
        .sum();
    let div = |a: f64, b: f64| if b > 0.0 { a / b } else { 0.0 };
    out.extend([
        area,
        perimeter,
        div(area, perimeter),
        div(4.0 * std::f64::consts::PI * area, perimeter * perimeter),
        div(area, hull_area_simple(v)),
    ]);
    let (cx, cy) = (div(m[1][0], area), div(m[0][1], area));
    let dist = v
        .iter()
        .map(|&(x, y)| ((x - cx).powi(2) + (y - cy).powi(2)).sqrt());
    let (md, sd) = mean_sd(dist.clone());
    let max = dist.clone().fold(0.0f64, f64::max);
    let (mn, sn) = if max > 0.0 {
        mean_sd(dist.map(|d| d / max))
    } else {
        (0.0, 0.0)
    };
    out.extend([md, sd, mn, sn]);
    moment_features(&m, area, (cx, cy), out);
    area
}

/// Area of the convex hull of a simple polygon `v` in O(n), by Melkman's algorithm (1987);
/// a scan's polygon is star-shaped around the robot, hence simple. [`hull_area`] (sorting
/// the points) is the reference.
fn hull_area_simple(v: &[(f64, f64)]) -> f64 {
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    // Skip leading collinear points: the algorithm starts from a proper triangle.
    let n = v.len();
    let Some(k) = (2..n).find(|&k| cross(v[0], v[1], v[k]) != 0.0) else {
        return 0.0;
    };
    let mut d: std::collections::VecDeque<(f64, f64)> =
        std::collections::VecDeque::with_capacity(2 * n);
    if cross(v[0], v[1], v[k]) > 0.0 {
        d.extend([v[k], v[0], v[1], v[k]]);
    } else {
        d.extend([v[k], v[1], v[0], v[k]]);
    }
    for &p in &v[k + 1..] {
        let (b0, b1) = (d[0], d[1]);
        let (t0, t1) = (d[d.len() - 1], d[d.len() - 2]);
        if cross(b0, b1, p) > 0.0 && cross(t1, t0, p) > 0.0 {
            continue;
        }
        while d.len() > 2 && cross(d[d.len() - 2], d[d.len() - 1], p) <= 0.0 {
            d.pop_back();
        }
        d.push_back(p);
        while d.len() > 2 && cross(p, d[0], d[1]) <= 0.0 {
            d.pop_front();
        }
        d.push_front(p);
    }
    let hull: Vec<(f64, f64)> = d.iter().skip(1).copied().collect();
    shoelace(&hull).abs()
}
