//! Helpers shared by the SVM benches (`svm`, `kernel_svm`).

use placekit::learn::svm::{Kernel, Vectors};

/// The median of three timings.
pub fn median3(mut f: impl FnMut() -> f64) -> f64 {
    let mut t = [f(), f(), f()];
    t.sort_by(f64::total_cmp);
    t[1]
}

/// The mean kernel distance of 500 fixed pairs of rows (γ = its inverse is a grid's centre).
pub fn mean_distance(k: Kernel, x: &Vectors) -> f64 {
    let n = x.len();
    let s: f64 = (0..500)
        .map(|i| {
            k.distance(x.row(i * 7 % n), x.row((i * 13 + 1) % n))
                .unwrap()
        })
        .sum();
    s / 500.0
}
