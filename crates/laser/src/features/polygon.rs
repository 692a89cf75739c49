//! Set B of Mozos, Stachniss & Burgard (2005, Sec. IV-B): features of the polygon the beams
//! span.
//!
//! The polygon's vertices are the beams' end points `(l_i cos a_i, l_i sin a_i)` in beam
//! order; when the scan does not cover the full circle the robot's position (the origin) closes
//! it, so the polygon is the area the sensor saw. It is star-shaped around the robot, hence
//! simple, and its area and moments are exact (shoelace and Green's theorem; Steger 1996, "On
//! the calculation of arbitrary moments of polygons"). Each feature, in order:
//!
//! | name | formula |
//! | --- | --- |
//! | `area` | `A`, the polygon's area |
//! | `perimeter` | `P` |
//! | `area_per_perimeter` | `A / P` |
//! | `compactness` | `4 pi A / P^2` (1 for a disc) |
//! | `solidity` | `A / area of the convex hull` |
//! | `mean_centroid_distance` | mean distance of the vertices to the area centroid |
//! | `sd_centroid_distance` | its sample sd |
//! | `mean_norm_centroid_distance` | the same distances over their maximum, mean |
//! | `sd_norm_centroid_distance` | and sd |
//! | `major_axis` | semi-axis `a = 2 sqrt(lambda_1)` of the ellipse with the polygon's second moments (`lambda` the eigenvalues of the central second-moment matrix over `A`) |
//! | `minor_axis` | `b = 2 sqrt(lambda_2)` |
//! | `axis_ratio` | `a / b` (0 when `b = 0`) |
//! | `eccentricity` | `sqrt(1 - b^2 / a^2)` |
//! | `hu_1` .. `hu_7` | Hu's seven moment invariants of the polygon's region (normalised central moments `eta_pq = mu_pq / A^(1 + (p+q)/2)`) |
//! | `robot_offset` | distance from the robot to the centroid over `sqrt(A)` |
//!
//! Mozos et al. also use 200 Fourier descriptors of the polygon and the number of beams on
//! lines extracted from the scan; placekit computes those on request ([`super::fourier`],
//! [`super::lines`]; off by default: the moments and the axes already describe the shape).
//! A polygon of zero area is refused by the caller (a degenerate scan).

use super::beams::mean_sd;

/// The names of set B's features, in order.
pub(crate) const POLYGON_FEATURE_NAMES: &[&str] = &[
    "area",
    "perimeter",
    "area_per_perimeter",
    "compactness",
    "solidity",
    "mean_centroid_distance",
    "sd_centroid_distance",
    "mean_norm_centroid_distance",
    "sd_norm_centroid_distance",
    "major_axis",
    "minor_axis",
    "axis_ratio",
    "eccentricity",
    "hu_1",
    "hu_2",
    "hu_3",
    "hu_4",
    "hu_5",
    "hu_6",
    "hu_7",
    "robot_offset",
];

/// Raw moments `m_pq` (p + q <= 3) of a simple polygon, by Green's theorem; positive for a
/// counter-clockwise polygon. Index: `[p][q]`.
pub fn raw_moments(v: &[(f64, f64)]) -> [[f64; 4]; 4] {
    let binom = |n: usize, k: usize| -> f64 {
        (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
    };
    let mut m = [[0.0; 4]; 4];
    let n = v.len();
    for (p, row) in m.iter_mut().enumerate() {
        for (q, slot) in row.iter_mut().enumerate().take(4 - p) {
            let mut s = 0.0;
            for i in 0..n {
                let (x0, y0) = v[i];
                let (x1, y1) = v[(i + 1) % n];
                let cross = x0 * y1 - x1 * y0;
                let mut inner = 0.0;
                for k in 0..=p {
                    for l in 0..=q {
                        inner += binom(k + l, l)
                            * binom(p + q - k - l, q - l)
                            * x1.powi(k as i32)
                            * x0.powi((p - k) as i32)
                            * y1.powi(l as i32)
                            * y0.powi((q - l) as i32);
                    }
                }
                s += cross * inner;
            }
            *slot = s / ((p + q + 2) as f64 * (p + q + 1) as f64 * binom(p + q, p));
        }
    }
    m
}

/// Raw moments `m_pq` (p + q <= 3) by the closed forms of Green's theorem for each order
/// (the same values as [`raw_moments`], a few times faster; `raw_moments` is the reference).
pub fn raw_moments_fast(v: &[(f64, f64)]) -> [[f64; 4]; 4] {
    let mut acc = [0f64; 10];
    for ((x0, y0), (x1, y1)) in edges(v) {
        let a = x0 * y1 - x1 * y0;
        let (xx0, xx1, yy0, yy1) = (x0 * x0, x1 * x1, y0 * y0, y1 * y1);
        acc[0] += a;
        acc[1] += a * (x0 + x1);
        acc[2] += a * (y0 + y1);
        acc[3] += a * (xx0 + x0 * x1 + xx1);
        acc[4] += a * (yy0 + y0 * y1 + yy1);
        acc[5] += a * (2.0 * x0 * y0 + x0 * y1 + x1 * y0 + 2.0 * x1 * y1);
        acc[6] += a * (xx0 * x0 + xx0 * x1 + x0 * xx1 + xx1 * x1);
        acc[7] += a * (yy0 * y0 + yy0 * y1 + y0 * yy1 + yy1 * y1);
        acc[8] += a * (xx0 * (3.0 * y0 + y1) + 2.0 * x0 * x1 * (y0 + y1) + xx1 * (y0 + 3.0 * y1));
        acc[9] += a * (yy0 * (3.0 * x0 + x1) + 2.0 * y0 * y1 * (x0 + x1) + yy1 * (x0 + 3.0 * x1));
    }
    let mut m = [[0.0; 4]; 4];
    m[0][0] = acc[0] / 2.0;
    m[1][0] = acc[1] / 6.0;
    m[0][1] = acc[2] / 6.0;
    m[2][0] = acc[3] / 12.0;
    m[0][2] = acc[4] / 12.0;
    m[1][1] = acc[5] / 24.0;
    m[3][0] = acc[6] / 20.0;
    m[0][3] = acc[7] / 20.0;
    m[2][1] = acc[8] / 60.0;
    m[1][2] = acc[9] / 60.0;
    m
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
    let mut d = Deque::with_capacity(n + 4);
    if cross(v[0], v[1], v[k]) > 0.0 {
        d.extend([v[k], v[0], v[1], v[k]]);
    } else {
        d.extend([v[k], v[1], v[0], v[k]]);
    }
    for &p in &v[k + 1..] {
        if cross(d.front(0), d.front(1), p) > 0.0 && cross(d.back(1), d.back(0), p) > 0.0 {
            continue;
        }
        while d.len() > 2 && cross(d.back(1), d.back(0), p) <= 0.0 {
            d.pop_back();
        }
        d.push_back(p);
        while d.len() > 2 && cross(p, d.front(0), d.front(1)) <= 0.0 {
            d.pop_front();
        }
        d.push_front(p);
    }
    shoelace(&d.as_slice()[1..]).abs()
}

/// The double-ended queue of Melkman's algorithm in one buffer: each point is pushed at most
/// once at each end, so `capacity` pushes per end never run out of room.
struct Deque {
    buf: Vec<(f64, f64)>,
    head: usize,
    tail: usize,
}

impl Deque {
    fn with_capacity(capacity: usize) -> Deque {
        Deque {
            buf: vec![(0.0, 0.0); 2 * capacity + 1],
            head: capacity,
            tail: capacity,
        }
    }
    fn len(&self) -> usize {
        self.tail - self.head
    }
    fn extend(&mut self, points: [(f64, f64); 4]) {
        points.into_iter().for_each(|p| self.push_back(p));
    }
    /// The `i`-th point from the front.
    fn front(&self, i: usize) -> (f64, f64) {
        self.buf[self.head + i]
    }
    /// The `i`-th point from the back.
    fn back(&self, i: usize) -> (f64, f64) {
        self.buf[self.tail - 1 - i]
    }
    fn push_back(&mut self, p: (f64, f64)) {
        self.buf[self.tail] = p;
        self.tail += 1;
    }
    fn pop_back(&mut self) {
        self.tail -= 1;
    }
    fn push_front(&mut self, p: (f64, f64)) {
        self.head -= 1;
        self.buf[self.head] = p;
    }
    fn pop_front(&mut self) {
        self.head += 1;
    }
    fn as_slice(&self) -> &[(f64, f64)] {
        &self.buf[self.head..self.tail]
    }
}

/// The edges of closed polygon `v`: `(v[i], v[i + 1])`, then `(v[n - 1], v[0])`.
fn edges(v: &[(f64, f64)]) -> impl Iterator<Item = ((f64, f64), (f64, f64))> + '_ {
    let close = v.last().map(|&last| (last, v[0]));
    v.windows(2).map(|w| (w[0], w[1])).chain(close)
}

/// Area of the convex hull of `v` (Andrew's monotone chain): the reference of
/// [`hull_area_simple`], for tests.
#[cfg(test)]
fn hull_area(v: &[(f64, f64)]) -> f64 {
    let mut pts: Vec<(f64, f64)> = v.to_vec();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    pts.dedup();
    if pts.len() < 3 {
        return 0.0;
    }
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut hull: Vec<(f64, f64)> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &(f64, f64)>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    shoelace(&hull).abs()
}

/// Signed area (positive counter-clockwise).
pub fn shoelace(v: &[(f64, f64)]) -> f64 {
    let n = v.len();
    (0..n)
        .map(|i| {
            let (a, b) = (v[i], v[(i + 1) % n]);
            a.0 * b.1 - b.0 * a.1
        })
        .sum::<f64>()
        / 2.0
}

/// Appends set B of polygon `v` (counter-clockwise or not) to `out`; returns its area. `dist`
/// is scratch space (each vertex's distance to the centroid, computed once).
pub(crate) fn polygon_features(v: &[(f64, f64)], dist: &mut Vec<f64>, out: &mut Vec<f64>) -> f64 {
    let mut m = raw_moments_fast(v);
    if m[0][0] < 0.0 {
        m.iter_mut().flatten().for_each(|x| *x = -*x);
    }
    let area = m[0][0];
    let perimeter: f64 = edges(v)
        .map(|(a, b)| ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt())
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
    dist.clear();
    dist.extend(
        v.iter()
            .map(|&(x, y)| ((x - cx).powi(2) + (y - cy).powi(2)).sqrt()),
    );
    let (md, sd) = mean_sd(dist.iter().copied());
    let max = dist.iter().copied().fold(0.0f64, f64::max);
    let (mn, sn) = if max > 0.0 {
        mean_sd(dist.iter().map(|d| d / max))
    } else {
        (0.0, 0.0)
    };
    out.extend([md, sd, mn, sn]);
    moment_features(&m, area, (cx, cy), out);
    area
}

/// Appends the features of the polygon's moments `m` (area `area`, centroid `c`): the
/// ellipse's axes, its eccentricity, Hu's seven invariants and the robot's offset.
pub(crate) fn moment_features(m: &[[f64; 4]; 4], area: f64, c: (f64, f64), out: &mut Vec<f64>) {
    let (cx, cy) = c;
    let div = |a: f64, b: f64| if b > 0.0 { a / b } else { 0.0 };
    // Central moments.
    let mu20 = m[2][0] - cx * m[1][0];
    let mu02 = m[0][2] - cy * m[0][1];
    let mu11 = m[1][1] - cx * m[0][1];
    let mu30 = m[3][0] - 3.0 * cx * m[2][0] + 2.0 * cx * cx * m[1][0];
    let mu03 = m[0][3] - 3.0 * cy * m[0][2] + 2.0 * cy * cy * m[0][1];
    let mu21 = m[2][1] - 2.0 * cx * m[1][1] - cy * m[2][0] + 2.0 * cx * cx * m[0][1];
    let mu12 = m[1][2] - 2.0 * cy * m[1][1] - cx * m[0][2] + 2.0 * cy * cy * m[1][0];
    let (a20, a02, a11) = (div(mu20, area), div(mu02, area), div(mu11, area));
    let half_tr = (a20 + a02) / 2.0;
    let disc = (((a20 - a02) / 2.0).powi(2) + a11 * a11).sqrt();
    let (l1, l2) = ((half_tr + disc).max(0.0), (half_tr - disc).max(0.0));
    let (major, minor) = (2.0 * l1.sqrt(), 2.0 * l2.sqrt());
    out.extend([
        major,
        minor,
        div(major, minor),
        if major > 0.0 {
            (1.0 - (minor / major).powi(2)).max(0.0).sqrt()
        } else {
            0.0
        },
    ]);
    let eta = |mu: f64, order: i32| div(mu, area.powf(1.0 + order as f64 / 2.0));
    let (n20, n02, n11) = (eta(mu20, 2), eta(mu02, 2), eta(mu11, 2));
    let (n30, n03, n21, n12) = (eta(mu30, 3), eta(mu03, 3), eta(mu21, 3), eta(mu12, 3));
    let h1 = n20 + n02;
    let h2 = (n20 - n02).powi(2) + 4.0 * n11 * n11;
    let h3 = (n30 - 3.0 * n12).powi(2) + (3.0 * n21 - n03).powi(2);
    let h4 = (n30 + n12).powi(2) + (n21 + n03).powi(2);
    let h5 = (n30 - 3.0 * n12) * (n30 + n12) * ((n30 + n12).powi(2) - 3.0 * (n21 + n03).powi(2))
        + (3.0 * n21 - n03) * (n21 + n03) * (3.0 * (n30 + n12).powi(2) - (n21 + n03).powi(2));
    let h6 = (n20 - n02) * ((n30 + n12).powi(2) - (n21 + n03).powi(2))
        + 4.0 * n11 * (n30 + n12) * (n21 + n03);
    let h7 = (3.0 * n21 - n03) * (n30 + n12) * ((n30 + n12).powi(2) - 3.0 * (n21 + n03).powi(2))
        - (n30 - 3.0 * n12) * (n21 + n03) * (3.0 * (n30 + n12).powi(2) - (n21 + n03).powi(2));
    out.extend([h1, h2, h3, h4, h5, h6, h7]);
    out.push(div((cx * cx + cy * cy).sqrt(), area.sqrt()));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moments_of_a_rectangle_are_exact() {
        // [0, 4] x [0, 2], counter-clockwise.
        let r = [(0.0, 0.0), (4.0, 0.0), (4.0, 2.0), (0.0, 2.0)];
        let m = raw_moments(&r);
        assert!((m[0][0] - 8.0).abs() < 1e-12);
        assert!((m[1][0] - 16.0).abs() < 1e-12); // x̄ = 2
        assert!((m[0][1] - 8.0).abs() < 1e-12); // ȳ = 1
        assert!((m[2][0] - 4f64.powi(3) / 3.0 * 2.0).abs() < 1e-9);
        assert!((m[1][1] - 16.0).abs() < 1e-12);
        assert!((m[3][0] - 4f64.powi(4) / 4.0 * 2.0).abs() < 1e-9);
        let rev: Vec<(f64, f64)> = r.iter().rev().copied().collect();
        assert!((raw_moments(&rev)[0][0] + 8.0).abs() < 1e-12);
        assert!((hull_area(&r) - 8.0).abs() < 1e-12);
    }

    #[test]
    fn melkman_hull_matches_the_sorting_hull() {
        let mut g = placekit_core::SplitMix64::new(9);
        for trial in 0..50 {
            let n = 3 + trial * 7;
            let v: Vec<(f64, f64)> = (0..n)
                .map(|i| {
                    let a = i as f64 * std::f64::consts::TAU / n as f64;
                    let r = 0.5 + 3.0 * g.next_f64();
                    (r * a.cos(), r * a.sin())
                })
                .collect();
            let (a, b) = (hull_area(&v), hull_area_simple(&v));
            assert!(
                (a - b).abs() < 1e-9 * a.max(1.0),
                "trial {trial}: {a} vs {b}"
            );
            // With the robot as a vertex (a scan of less than the full circle).
            let mut fan = vec![(0.0, 0.0)];
            fan.extend(v.iter().take(n / 2 + 2));
            let (a, b) = (hull_area(&fan), hull_area_simple(&fan));
            assert!((a - b).abs() < 1e-9 * a.max(1.0), "fan {trial}: {a} vs {b}");
        }
    }

    #[test]
    fn closed_forms_match_the_general_formula() {
        let mut g = placekit_core::SplitMix64::new(4);
        // A star-shaped polygon of 50 vertices around the origin.
        let v: Vec<(f64, f64)> = (0..50)
            .map(|i| {
                let a = i as f64 * std::f64::consts::TAU / 50.0;
                let r = 1.0 + 2.0 * g.next_f64();
                (0.3 + r * a.cos(), -0.2 + r * a.sin())
            })
            .collect();
        let (a, b) = (raw_moments(&v), raw_moments_fast(&v));
        for p in 0..4 {
            for q in 0..4 - p {
                assert!(
                    (a[p][q] - b[p][q]).abs() < 1e-9 * a[p][q].abs().max(1.0),
                    "m{p}{q}"
                );
            }
        }
    }
}
