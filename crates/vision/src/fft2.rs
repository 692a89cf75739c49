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
    work: Vec<Complex32>,
}

/// How a filtered image comes out of [`Fft2::filter_inverse`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// `out[y * width + x]`.
    RowMajor,
    /// `out[x * height + y]`.
    ColumnMajor,
}

/// A real transfer function (in the spectrum layout, `g[u * height + v]`) kept only on the
/// lines where it is not negligible, along the axis that has fewer of them.
///
/// Band-pass filters (GIST's Gabor bank) vanish on a large part of the spectrum: a line of
/// the spectrum on which the transfer function is zero gives a zero line after the first
/// pass of the inverse transform, so that 1-D transform is skipped. Lines where every value
/// is at most `tolerance` are dropped; the others keep all their values.
#[derive(Clone, Debug)]
pub struct LineTransfer {
    /// Lines are fixed horizontal frequencies u (length height) when true, fixed vertical
    /// frequencies v (length width) when false.
    along_u: bool,
    lines: Vec<usize>,
    /// The ranges of the other axis between the kept lines.
    gaps: Vec<(usize, usize)>,
    /// The kept values, each as `(g, g)`: the product with a spectrum value is then an
    /// element-wise product of two `f32` pairs (no shuffles).
    gains: Vec<Complex32>,
}

fn pair(g: f32) -> Complex32 {
    Complex32::new(g, g)
}

/// The ranges of `0..n` not in the sorted `lines`.
fn gaps(lines: &[usize], n: usize) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut next = 0;
    for &l in lines.iter().chain(std::iter::once(&n)) {
        if l > next {
            out.push((next, l));
        }
        next = l + 1;
    }
    out
}

impl LineTransfer {
    /// Keeps the lines of the `width x height` transfer function `g` (spectrum layout) that
    /// have a value above `tolerance` in magnitude.
    pub fn new(g: &[f32], width: usize, height: usize, tolerance: f32) -> Self {
        let big = |u: usize, v: usize| g[u * height + v].abs() > tolerance;
        let u_lines: Vec<usize> = (0..width)
            .filter(|&u| (0..height).any(|v| big(u, v)))
            .collect();
        let v_lines: Vec<usize> = (0..height)
            .filter(|&v| (0..width).any(|u| big(u, v)))
            .collect();
        // Cost of the first pass: lines x length.
        if u_lines.len() * height <= v_lines.len() * width {
            let gains = u_lines
                .iter()
                .flat_map(|&u| g[u * height..(u + 1) * height].iter().map(|&g| pair(g)))
                .collect();
            LineTransfer {
                along_u: true,
                gaps: gaps(&u_lines, width),
                lines: u_lines,
                gains,
            }
        } else {
            let gains = v_lines
                .iter()
                .flat_map(|&v| (0..width).map(move |u| pair(g[u * height + v])))
                .collect();
            LineTransfer {
                along_u: false,
                gaps: gaps(&v_lines, height),
                lines: v_lines,
                gains,
            }
        }
    }

    /// Whether [`Fft2::filter_inverse`] reads the row-major spectrum (`spec[v * width + u]`).
    pub fn needs_row_major_spectrum(&self) -> bool {
        !self.along_u
    }

    /// How [`Fft2::filter_inverse`] hands over the filtered image: as rows when the kept
    /// lines run along u, as columns otherwise.
    pub fn layout(&self) -> Layout {
        if self.along_u {
            Layout::RowMajor
        } else {
            Layout::ColumnMajor
        }
    }

    /// Fraction of the first-pass 1-D transforms that are kept.
    pub fn kept_fraction(&self, width: usize, height: usize) -> f64 {
        self.lines.len() as f64 / if self.along_u { width } else { height } as f64
    }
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

/// Lines of the second pass of [`Fft2::filter_inverse`] transformed and visited at a time:
/// few enough that they stay in the L1 cache between their transform and their visit.
const CHUNK: usize = 8;

/// `chunk[r * across + lines[i]] = work[i * len + y0 + r]` for each row r of `chunk`: the
/// kept lines of a first pass, transposed into the rows `y0..` of the second. Runs of four
/// consecutive lines are moved as 4 x 4 blocks. In its AVX2 build when the CPU has it (see
/// [`crate::census`]).
#[multiversion::multiversion(targets("x86_64+avx2+avx"))]
pub fn place_lines(
    work: &[Complex32],
    len: usize,
    lines: &[usize],
    y0: usize,
    chunk: &mut [Complex32],
    across: usize,
) {
    place_lines_scalar(work, len, lines, y0, chunk, across)
}

/// The scalar body of [`place_lines`] (its oracle in the tests).
#[inline(always)]
pub fn place_lines_scalar(
    work: &[Complex32],
    len: usize,
    lines: &[usize],
    y0: usize,
    chunk: &mut [Complex32],
    across: usize,
) {
    let k = chunk.len() / across;
    let column = |i: usize| &work[i * len + y0..i * len + y0 + k];
    let mut i = 0;
    while i < lines.len() {
        let base = lines[i];
        if i + 4 <= lines.len() && lines[i + 3] == base + 3 {
            let c: [&[Complex32]; 4] = std::array::from_fn(|q| column(i + q));
            for ((((row, &a), &b), &c2), &d) in chunk
                .chunks_exact_mut(across)
                .zip(c[0])
                .zip(c[1])
                .zip(c[2])
                .zip(c[3])
            {
                if let Some(dst) = row[base..].first_chunk_mut::<4>() {
                    *dst = [a, b, c2, d];
                }
            }
            i += 4;
        } else {
            for (row, &v) in chunk.chunks_exact_mut(across).zip(column(i)) {
                row[base] = v;
            }
            i += 1;
        }
    }
}

/// `dst[i] = src[i] * g[i]` with each real gain stored as the pair `(g, g)`, in its AVX2 build
/// when the CPU has it (see [`crate::census`]).
#[multiversion::multiversion(targets("x86_64+avx2+avx"))]
pub fn multiply_gains(dst: &mut [Complex32], src: &[Complex32], g: &[Complex32]) {
    multiply_gains_scalar(dst, src, g)
}

/// The scalar body of [`multiply_gains`] (its oracle in the tests).
#[inline(always)]
pub fn multiply_gains_scalar(dst: &mut [Complex32], src: &[Complex32], g: &[Complex32]) {
    for ((d, s), g) in dst.iter_mut().zip(src).zip(g) {
        *d = Complex32::new(s.re * g.re, s.im * g.im);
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
            work: vec![Complex32::new(0.0, 0.0); width * height],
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

    /// The transposed spectrum layout to row-major (`out[v * width + u]`), the second input
    /// of [`Fft2::filter_inverse`] for transfer functions kept along v.
    pub fn row_major_spectrum(&self, spec: &[Complex32], out: &mut Vec<Complex32>) {
        out.resize(self.width * self.height, Complex32::new(0.0, 0.0));
        transpose(spec, out, self.width, self.height);
    }

    /// Unnormalised inverse transform of `spec * t`, handed to `visit` a few lines at a
    /// time: `visit(first, lines)` gets lines `first..` of the filtered image, one after
    /// the other in `lines`, each a whole image row ([`Layout::RowMajor`]) or column
    /// ([`Layout::ColumnMajor`]), as [`LineTransfer::layout`] says. The first-pass transforms of the
    /// lines `t` dropped are skipped. `spec` is the transposed spectrum ([`Fft2::forward`]'s
    /// output); `spec_rows` the same in row-major layout ([`Fft2::row_major_spectrum`]),
    /// read only when [`LineTransfer::needs_row_major_spectrum`].
    pub fn filter_inverse(
        &mut self,
        spec: &[Complex32],
        spec_rows: &[Complex32],
        t: &LineTransfer,
        mut visit: impl FnMut(usize, &[Complex32]),
    ) {
        let (w, h) = (self.width, self.height);
        // Line length, number of lines of the full second pass, and the source layout.
        let (len, across, src, first, second) = if t.along_u {
            (h, w, spec, &self.col_inv, &self.row_inv)
        } else {
            (w, h, spec_rows, &self.row_inv, &self.col_inv)
        };
        let m = t.lines.len();
        let work = &mut self.work[..m * len];
        for ((dst, &line), g) in work
            .chunks_exact_mut(len)
            .zip(&t.lines)
            .zip(t.gains.chunks_exact(len))
        {
            multiply_gains(dst, &src[line * len..(line + 1) * len], g);
        }
        if m > 0 {
            first.process_with_scratch(work, &mut self.scratch);
        }
        // Second pass, a chunk of lines at a time: the kept lines' values transposed into
        // place, zeros between them.
        let work = &self.work[..m * len];
        let zero = Complex32::new(0.0, 0.0);
        for y0 in (0..len).step_by(CHUNK) {
            let k = CHUNK.min(len - y0);
            let chunk = &mut self.tmp[..k * across];
            for row in chunk.chunks_exact_mut(across) {
                for &(a, b) in &t.gaps {
                    row[a..b].fill(zero);
                }
            }
            place_lines(work, len, &t.lines, y0, chunk, across);
            second.process_with_scratch(chunk, &mut self.scratch);
            visit(y0, chunk);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dispatched_gains_match_their_scalar_body_bit_for_bit() {
        let mut g = placekit_core::SplitMix64::new(7);
        let mut f = || (g.next_f64() * 4.0 - 2.0) as f32;
        for n in [1usize, 7, 16, 17, 138, 266] {
            let z: Vec<Complex32> = (0..n).map(|_| Complex32::new(f(), f())).collect();
            let gains: Vec<Complex32> = (0..n)
                .map(|_| {
                    let g = f();
                    Complex32::new(g, g)
                })
                .collect();
            let (mut za, mut zb) = (z.clone(), z.clone());
            multiply_gains(&mut za, &z, &gains);
            multiply_gains_scalar(&mut zb, &z, &gains);
            assert_eq!(za, zb, "multiply, n = {n}");
        }
    }

    #[test]
    fn placing_lines_matches_its_scalar_body() {
        // Kept lines with runs of four and single ones; chunks of 8 and of 3 rows.
        let (len, across) = (11usize, 19usize);
        let lines = [0usize, 1, 2, 3, 5, 8, 9, 10, 11, 15, 18];
        let work: Vec<Complex32> = (0..lines.len() * len)
            .map(|i| Complex32::new(i as f32, -(i as f32)))
            .collect();
        for (y0, rows) in [(0usize, 8usize), (8, 3)] {
            let mut a = vec![Complex32::new(0.5, 0.5); rows * across];
            let mut b = a.clone();
            place_lines(&work, len, &lines, y0, &mut a, across);
            place_lines_scalar(&work, len, &lines, y0, &mut b, across);
            assert_eq!(a, b);
            for (r, row) in a.chunks_exact(across).enumerate() {
                for (i, &l) in lines.iter().enumerate() {
                    assert_eq!(row[l], work[i * len + y0 + r]);
                }
                assert_eq!(row[4], Complex32::new(0.5, 0.5), "other columns untouched");
            }
        }
    }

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

    #[test]
    fn filter_inverse_equals_the_full_inverse_of_the_product() {
        // Sides that are not multiples of the chunk of second-pass lines.
        let (w, h) = (20usize, 13usize);
        let img: Vec<f32> = (0..w * h).map(|i| ((i * 5) % 13) as f32 - 6.0).collect();
        let mut f = Fft2::new(w, h);
        let mut spec: Vec<Complex32> = img.iter().map(|&v| Complex32::new(v, 0.0)).collect();
        f.forward(&mut spec);
        let mut rows = Vec::new();
        f.row_major_spectrum(&spec, &mut rows);
        // A transfer function that vanishes on most u lines, one on most v lines, and a
        // dense one.
        let bands: [Box<dyn Fn(usize, usize) -> f32>; 3] = [
            Box::new(|u, v| {
                if (2..5).contains(&u) {
                    1.0 + v as f32
                } else {
                    0.0
                }
            }),
            Box::new(|u, v| {
                if v == 3 || v == 6 {
                    0.5 + u as f32
                } else {
                    0.0
                }
            }),
            Box::new(|u, v| (u * 3 + v) as f32 * 0.1 - 0.7),
        ];
        for (b, band) in bands.iter().enumerate() {
            let g: Vec<f32> = (0..w * h).map(|i| band(i / h, i % h)).collect();
            let t = LineTransfer::new(&g, w, h, 0.0);
            let mut out = vec![Complex32::new(0.0, 0.0); w * h];
            let layout = t.layout();
            let line_len = if layout == Layout::RowMajor { w } else { h };
            let mut next = 0;
            f.filter_inverse(&spec, &rows, &t, |first, lines| {
                assert_eq!(first, next, "lines come in order");
                next += lines.len() / line_len;
                out[first * line_len..][..lines.len()].copy_from_slice(lines);
            });
            assert_eq!(next, if t.along_u { h } else { w }, "every line visited");
            let mut full: Vec<Complex32> = spec.iter().zip(&g).map(|(s, &g)| s * g).collect();
            f.inverse(&mut full);
            for y in 0..h {
                for x in 0..w {
                    let got = match layout {
                        Layout::RowMajor => out[y * w + x],
                        Layout::ColumnMajor => out[x * h + y],
                    };
                    let want = full[y * w + x];
                    assert!((got - want).norm() < 1e-3, "transfer {b} at ({x},{y})");
                }
            }
            let expected_layout = [Layout::RowMajor, Layout::ColumnMajor, Layout::RowMajor][b];
            assert_eq!(layout, expected_layout, "transfer {b}");
        }
    }
}
