//! Two-dimensional complex FFTs on row-major `f32` buffers, planned once per size.
//!
//! Rows are transformed, the buffer is transposed, the columns (now rows) are transformed.
//! The spectrum is left in that transposed layout, `spec[u * height + v]` for horizontal
//! frequency `u` and vertical frequency `v`, because every consumer here multiplies it by a
//! fixed transfer function (stored in the same layout) and transforms it back: the second
//! transpose of a forward transform and the first of the inverse would cancel. The inverse
//! is unnormalised, like FFTW's.

use std::sync::Arc;

use rustfft::num_complex::Complex32;
use rustfft::{Fft, FftPlanner};

/// Plans and scratch for `width x height` transforms.
pub struct Fft2 {
    width: usize,
    height: usize,
    row_fwd: Arc<dyn Fft<f32>>,
    row_inv: Arc<dyn Fft<f32>>,
    col_fwd: Arc<dyn Fft<f32>>,
    col_inv: Arc<dyn Fft<f32>>,
    scratch: Vec<Complex32>,
    tmp: Vec<Complex32>,
}

impl std::fmt::Debug for Fft2 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Fft2({}x{})", self.width, self.height)
    }
}

fn transpose(src: &[Complex32], dst: &mut [Complex32], rows: usize, cols: usize) {
    // Blocked, so both sides stay in cache for large images.
    const B: usize = 16;
    for r0 in (0..rows).step_by(B) {
        for c0 in (0..cols).step_by(B) {
            for r in r0..(r0 + B).min(rows) {
                for c in c0..(c0 + B).min(cols) {
                    dst[c * rows + r] = src[r * cols + c];
                }
            }
        }
    }
}

impl Fft2 {
    /// Plans transforms of `width x height` images.
    pub fn new(width: usize, height: usize) -> Self {
        let mut p = FftPlanner::<f32>::new();
        let row_fwd = p.plan_fft_forward(width);
        let row_inv = p.plan_fft_inverse(width);
        let col_fwd = p.plan_fft_forward(height);
        let col_inv = p.plan_fft_inverse(height);
        let scratch_len = [&row_fwd, &row_inv, &col_fwd, &col_inv]
            .iter()
            .map(|f| f.get_inplace_scratch_len())
            .max()
            .unwrap_or(0);
        Fft2 {
            width,
            height,
            row_fwd,
            row_inv,
            col_fwd,
            col_inv,
            scratch: vec![Complex32::new(0.0, 0.0); scratch_len],
            tmp: vec![Complex32::new(0.0, 0.0); width * height],
        }
    }

    /// Image width.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Image height.
    pub fn height(&self) -> usize {
        self.height
    }

    /// Forward transform of the row-major image in `data`, left in the transposed spectrum
    /// layout (`spec[u * height + v]`).
    pub fn forward(&mut self, data: &mut [Complex32]) {
        self.row_fwd.process_with_scratch(data, &mut self.scratch);
        transpose(data, &mut self.tmp, self.height, self.width);
        self.col_fwd
            .process_with_scratch(&mut self.tmp, &mut self.scratch);
        data.copy_from_slice(&self.tmp);
    }

    /// Unnormalised inverse of a transposed spectrum, back to a row-major image.
    pub fn inverse(&mut self, spec: &mut [Complex32]) {
        self.col_inv.process_with_scratch(spec, &mut self.scratch);
        transpose(spec, &mut self.tmp, self.width, self.height);
        self.row_inv
            .process_with_scratch(&mut self.tmp, &mut self.scratch);
        spec.copy_from_slice(&self.tmp);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_a_direct_dft_on_a_non_square_image() {
        let (w, h) = (6usize, 4usize);
        let img: Vec<f32> = (0..w * h).map(|i| ((i * 7) % 11) as f32 - 3.0).collect();
        let mut data: Vec<Complex32> = img.iter().map(|&v| Complex32::new(v, 0.0)).collect();
        let mut f = Fft2::new(w, h);
        f.forward(&mut data);
        for u in 0..w {
            for v in 0..h {
                let mut acc = rustfft::num_complex::Complex64::new(0.0, 0.0);
                for y in 0..h {
                    for x in 0..w {
                        let ang = -2.0
                            * std::f64::consts::PI
                            * ((u * x) as f64 / w as f64 + (v * y) as f64 / h as f64);
                        acc +=
                            rustfft::num_complex::Complex64::from_polar(img[y * w + x] as f64, ang);
                    }
                }
                let got = data[u * h + v];
                assert!(
                    (got.re as f64 - acc.re).abs() < 1e-3 && (got.im as f64 - acc.im).abs() < 1e-3
                );
            }
        }
        f.inverse(&mut data);
        for (a, &b) in data.iter().zip(&img) {
            assert!((a.re / (w * h) as f32 - b).abs() < 1e-4 && a.im.abs() < 1e-3);
        }
    }
}
