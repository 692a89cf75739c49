//! The Fourier descriptors of Mozos, Stachniss & Burgard (2005, Sec. IV-B: "200 similarity
//! invariant descriptors based on the Fourier transformation") of the polygon a scan spans.
//!
//! The closed boundary is resampled at [`SAMPLES`] points evenly spaced along its length and
//! read as complex numbers `z_j = x_j + i y_j`; its discrete Fourier transform `Z_k` (k from
//! -N/2 to N/2 - 1) is made invariant to a similarity: `Z_0` (the position) is dropped, the
//! magnitudes `|Z_k|` drop the rotation and the starting point, and dividing by `|Z_1|`
//! drops the scale (Zahn & Roskies 1972; Granlund 1972). The descriptors are
//! `|Z_1|, |Z_-1|, |Z_2|, |Z_-2|, ...` over `|Z_1|`, the first `count` after `|Z_1|` itself
//! (which is always 1). The paper does not say how it samples the boundary or orders the
//! coefficients; placekit's choice keeps the low frequencies (the room's shape) first.

use std::cell::RefCell;
use std::sync::Arc;

use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlanner};

/// Points the boundary is resampled at (a power of two: a fast transform; it bounds the
/// descriptors to `SAMPLES - 2`).
pub const SAMPLES: usize = 512;

/// The signed frequency of descriptor `j`: -1, 2, -2, 3, -3, ...
fn frequency(j: usize) -> i64 {
    if j % 2 == 0 {
        -(j as i64 / 2 + 1)
    } else {
        (j as i64 + 3) / 2
    }
}

/// The names of `count` Fourier descriptors.
pub(crate) fn fourier_feature_names(count: usize) -> Vec<String> {
    (0..count)
        .map(|j| format!("fourier_{}", frequency(j)))
        .collect()
}

/// The index of descriptor `j`'s coefficient in a transform of `n` points.
fn coefficient(j: usize, n: usize) -> usize {
    frequency(j).rem_euclid(n as i64) as usize
}

thread_local! {
    static PLAN: RefCell<Option<Arc<dyn Fft<f64>>>> = const { RefCell::new(None) };
}

/// The boundary of polygon `v` (closed: its last vertex joins its first) resampled at `n`
/// points evenly spaced along its length, starting at its first vertex.
fn resample(v: &[(f64, f64)], n: usize) -> Vec<Complex<f64>> {
    let m = v.len();
    let seg = |i: usize| {
        let (a, b) = (v[i], v[(i + 1) % m]);
        ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt()
    };
    let perimeter: f64 = (0..m).map(seg).sum();
    let mut out = Vec::with_capacity(n);
    let (mut i, mut walked) = (0, 0.0);
    let mut len = seg(0);
    for j in 0..n {
        let target = perimeter * j as f64 / n as f64;
        while walked + len < target && i + 1 < m {
            walked += len;
            i += 1;
            len = seg(i);
        }
        let t = if len > 0.0 {
            ((target - walked) / len).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (a, b) = (v[i], v[(i + 1) % m]);
        out.push(Complex::new(a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)));
    }
    out
}

/// Appends the first `count` Fourier descriptors of polygon `v` to `out` (zeros when the
/// boundary has no length or `|Z_1|` is 0).
pub(crate) fn fourier_features(v: &[(f64, f64)], count: usize, out: &mut Vec<f64>) {
    let mut z = resample(v, SAMPLES);
    PLAN.with(|p| {
        p.borrow_mut()
            .get_or_insert_with(|| FftPlanner::new().plan_fft_forward(SAMPLES))
            .process(&mut z)
    });
    let one = z[1].norm();
    out.extend((0..count).map(|j| {
        if one > 0.0 {
            z[coefficient(j, SAMPLES)].norm() / one
        } else {
            0.0
        }
    }));
}

#[cfg(test)]
mod tests {
    use super::*;

    fn descriptors(v: &[(f64, f64)]) -> Vec<f32> {
        let mut out = Vec::new();
        fourier_features(v, 200, &mut out);
        out.into_iter().map(|x| x as f32).collect()
    }

    fn l_shape() -> Vec<(f64, f64)> {
        vec![
            (0.0, 0.0),
            (4.0, 0.0),
            (4.0, 1.0),
            (1.0, 1.0),
            (1.0, 3.0),
            (0.0, 3.0),
        ]
    }

    #[test]
    fn descriptors_are_similarity_invariant() {
        let a = descriptors(&l_shape());
        assert_eq!(a.len(), 200);
        assert!(a.iter().all(|x| x.is_finite() && *x >= 0.0));
        // Turned, scaled, moved, and started at another vertex.
        let (c, s) = (0.7f64.cos(), 0.7f64.sin());
        let mut moved: Vec<(f64, f64)> = l_shape()
            .iter()
            .map(|&(x, y)| (2.5 * (c * x - s * y) + 7.0, 2.5 * (s * x + c * y) - 3.0))
            .collect();
        moved.rotate_left(2);
        let b = descriptors(&moved);
        for (k, (x, y)) in a.iter().zip(&b).enumerate().take(40) {
            assert!((x - y).abs() < 2e-3, "descriptor {k}: {x} against {y}");
        }
    }

    #[test]
    fn shapes_differ_and_a_square_has_only_its_fourfold_harmonics() {
        let square = descriptors(&[(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]);
        // A square's boundary is symmetric under a quarter turn: only k = 1 (mod 4) remain.
        // Descriptors 0 to 4 are k = -1, 2, -2, 3, -3.
        assert!(square[..4].iter().all(|x| *x < 1e-6), "{:?}", &square[..5]);
        assert!(square[4] > 0.01, "{:?}", &square[..5]);
        let l = descriptors(&l_shape());
        let diff: f32 = square.iter().zip(&l).map(|(a, b)| (a - b).abs()).sum();
        assert!(diff > 0.1, "{diff}");
    }

    #[test]
    fn names_follow_the_coefficients() {
        assert_eq!(
            fourier_feature_names(4),
            ["fourier_-1", "fourier_2", "fourier_-2", "fourier_3"]
        );
        assert_eq!(coefficient(0, 8), 7);
        assert_eq!(coefficient(1, 8), 2);
        assert_eq!(coefficient(2, 8), 6);
    }
}
