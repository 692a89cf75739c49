//! Separable circular convolution with a real, even kernel given by its transfer function.
//!
//! Filtering a `w x h` plane in the frequency domain with a separable transfer function
//! `Kx(u) Ky(v)` that is real and even (`K[p] = K[n - p]`) is the circular convolution of the
//! plane with the real kernel `kx(x) ky(y)`, `k(x) = (1/n) Σ_p K[p] cos(2π p x / n)`. When that
//! kernel decays fast (LEAR GIST's prefilter Gaussian, whose spatial σ is about n / 21) it is
//! truncated where its taps fall below `1e-7` of the centre one (the level of the noise that
//! the `f32` rounding of the transfer function itself puts into the tail), and the separable
//! convolution replaces the 2-D FFTs of awkward sizes (GIST pads its images to sides such as
//! 138 = 2·3·23). Each 1-D pass is either
//!
//! - **direct** (kernel radius up to [`MAX_DIRECT_RADIUS`]): the sums over the taps, whole
//!   lines at a time; or
//! - **by FFTs** (wider kernels): the linear convolution of the cyclically extended line
//!   (`n + 2r` values) with the `2r + 1` taps through transforms of the next power of two, two
//!   real lines per complex transform, at a cost that does not grow with the radius.

use std::sync::Arc;

use rustfft::num_complex::Complex32;
use rustfft::{Fft, FftPlanner};

/// Relative size under which a tap is left out.
const TAP_TOLERANCE: f64 = 1e-7;

/// Widest kernel (taps on each side) filtered directly. Both ways agree to float rounding
/// (about 1e-6 relative); the FFTs are faster even at GIST's 128x128 size (radius 37: the
/// whole colour descriptor takes 4.72 instead of 5.42 ms, docs/benchmarks.md), but the
/// direct sums keep the GIST descriptors of 128x128 images, and so every documented
/// experiment, bit for bit: the Temporal Bag-of-Words tours move by several points under a
/// 1e-6 change of the descriptors (their self-organizing map is that sensitive), so that
/// switch waits for those experiments to be re-run (docs/benchmarks.md).
pub const MAX_DIRECT_RADIUS: usize = 48;

/// Pairs of lines transformed per call to the FFT.
const PAIRS_PER_BATCH: usize = 8;

/// The taps `k[0..=r]` of one axis (the kernel is even: `k[-t] = k[t]`).
#[derive(Clone, Debug)]
struct Taps {
    n: usize,
    /// `k[0]`, then the weights of the pairs at distance t = 1..=r (halved for the one
    /// element at distance n/2 that both sides reach).
    taps: Vec<f32>,
}

impl Taps {
    fn from_transfer(transfer: &[f32]) -> Option<Taps> {
        let n = transfer.len();
        if n == 0 || (1..n).any(|p| transfer[p] != transfer[n - p]) {
            return None;
        }
        let kernel: Vec<f64> = (0..=n / 2)
            .map(|x| {
                transfer
                    .iter()
                    .enumerate()
                    .map(|(p, &k)| {
                        f64::from(k)
                            * (2.0 * std::f64::consts::PI * ((p * x) % n) as f64 / n as f64).cos()
                    })
                    .sum::<f64>()
                    / n as f64
            })
            .collect();
        let centre = kernel[0].abs();
        let r = (0..kernel.len())
            .rev()
            .find(|&x| kernel[x].abs() > TAP_TOLERANCE * centre)
            .unwrap_or(0);
        let mut taps: Vec<f32> = kernel[..=r].iter().map(|&k| k as f32).collect();
        if n % 2 == 0 && r == n / 2 && r > 0 {
            taps[r] *= 0.5;
        }
        Some(Taps { n, taps })
    }

    fn radius(&self) -> usize {
        self.taps.len() - 1
    }
}

/// A line of `n` values cyclically extended by `r <= n` on each side (value j of the
/// extension is value (j - r) mod n), as three copies: (start in the extension, start in the
/// line, length).
fn cyclic_extension(n: usize, r: usize) -> [(usize, usize, usize); 3] {
    [(0, n - r, r), (r, 0, n), (r + n, 0, r)]
}

/// One axis of the filter for wide kernels: the truncated kernel's transfer function at an
/// FFT length.
#[derive(Clone)]
struct FftLine {
    n: usize,
    radius: usize,
    /// FFT length: the next power of two of `n + 2 radius`.
    m: usize,
    /// The truncated kernel's transfer function at length `m`, divided by `m` (the inverse
    /// transform is unnormalised), as pairs `(K, K)`.
    transfer: Vec<Complex32>,
    forward: Arc<dyn Fft<f32>>,
    inverse: Arc<dyn Fft<f32>>,
}

impl std::fmt::Debug for FftLine {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "FftLine(n {}, radius {}, fft {})",
            self.n, self.radius, self.m
        )
    }
}

impl FftLine {
    fn new(taps: &Taps, planner: &mut FftPlanner<f32>) -> FftLine {
        let (n, radius) = (taps.n, taps.radius());
        let taps: Vec<f64> = taps.taps.iter().map(|&k| f64::from(k)).collect();
        let m = (n + 2 * radius).next_power_of_two();
        let transfer = (0..m)
            .map(|p| {
                let k = taps[0]
                    + 2.0
                        * taps
                            .iter()
                            .enumerate()
                            .skip(1)
                            .map(|(t, &k)| {
                                k * (2.0 * std::f64::consts::PI * ((p * t) % m) as f64 / m as f64)
                                    .cos()
                            })
                            .sum::<f64>();
                let k = (k / m as f64) as f32;
                Complex32::new(k, k)
            })
            .collect();
        FftLine {
            n,
            radius,
            m,
            transfer,
            forward: planner.plan_fft_forward(m),
            inverse: planner.plan_fft_inverse(m),
        }
    }

    /// Filters the `count` lines of `n` values that `line(i)` gives, two at a time: hands
    /// the outputs `lo..hi` of lines `i` (even) and `i + 1` to `emit(i, outputs)` as the
    /// real and imaginary parts of `outputs` (the imaginary parts are zero when `i + 1` is
    /// `count`).
    fn filter_line_pairs<'a>(
        &self,
        count: usize,
        line: impl Fn(usize) -> &'a [f32],
        (lo, hi): (usize, usize),
        buf: &mut Vec<Complex32>,
        scratch: &mut Vec<Complex32>,
        mut emit: impl FnMut(usize, &[Complex32]),
    ) {
        let (n, r, m) = (self.n, self.radius, self.m);
        let pairs = count.div_ceil(2);
        let len = self
            .forward
            .get_inplace_scratch_len()
            .max(self.inverse.get_inplace_scratch_len());
        scratch.resize(len, Complex32::new(0.0, 0.0));
        buf.resize(PAIRS_PER_BATCH * m, Complex32::new(0.0, 0.0));
        let runs = cyclic_extension(n, r);
        for p0 in (0..pairs).step_by(PAIRS_PER_BATCH) {
            let batch = PAIRS_PER_BATCH.min(pairs - p0);
            let buf = &mut buf[..batch * m];
            for (b, slot) in buf.chunks_exact_mut(m).enumerate() {
                let i = 2 * (p0 + b);
                let a = line(i);
                let c = (i + 1 < count).then(|| line(i + 1));
                for (d, s, l) in runs {
                    let dst = &mut slot[d..d + l];
                    match c {
                        Some(c) => {
                            for ((z, &x), &y) in dst.iter_mut().zip(&a[s..s + l]).zip(&c[s..s + l])
                            {
                                *z = Complex32::new(x, y);
                            }
                        }
                        None => {
                            for (z, &x) in dst.iter_mut().zip(&a[s..s + l]) {
                                *z = Complex32::new(x, 0.0);
                            }
                        }
                    }
                }
                slot[n + 2 * r..].fill(Complex32::new(0.0, 0.0));
            }
            self.forward.process_with_scratch(buf, scratch);
            for slot in buf.chunks_exact_mut(m) {
                for (z, k) in slot.iter_mut().zip(&self.transfer) {
                    *z = Complex32::new(z.re * k.re, z.im * k.im);
                }
            }
            self.inverse.process_with_scratch(buf, scratch);
            for (b, slot) in buf.chunks_exact(m).enumerate() {
                emit(2 * (p0 + b), &slot[lo + r..hi + r]);
            }
        }
    }
}

/// `plane[x * stride + i] = pairs[x].re` and, when `two`, `plane[x * stride + i + 1] =
/// pairs[x].im`: two filtered lines written back transposed.
fn write_transposed(pairs: &[Complex32], plane: &mut [f32], stride: usize, i: usize, two: bool) {
    for (dst, z) in plane.chunks_exact_mut(stride).zip(pairs) {
        if two {
            dst[i..i + 2].copy_from_slice(&[z.re, z.im]);
        } else {
            dst[i] = z.re;
        }
    }
}

/// The two passes of a filter.
#[derive(Clone, Debug)]
enum Passes {
    Direct {
        x: Taps,
        y: Taps,
        /// The horizontal pass's output.
        rows: Vec<f32>,
    },
    Fft {
        x: FftLine,
        y: FftLine,
        /// The horizontal pass's output, transposed (inner columns as lines of `height`).
        columns: Vec<f32>,
        buf: Vec<Complex32>,
        scratch: Vec<Complex32>,
    },
}

/// A separable circular filter with a real even kernel, built from its transfer functions.
#[derive(Clone, Debug)]
pub struct SeparableCircularFilter {
    passes: Passes,
}

impl SeparableCircularFilter {
    /// The filter whose transfer function is `kx[u] * ky[v]` (frequency indices as an FFT
    /// orders them: 0, 1, .., n-1). `None` when either is not even (`k[p] != k[n - p]`):
    /// then the kernel is not real and this shortcut does not apply.
    pub fn from_transfer(kx: &[f32], ky: &[f32]) -> Option<Self> {
        Self::with_max_direct_radius(kx, ky, MAX_DIRECT_RADIUS)
    }

    /// [`SeparableCircularFilter::from_transfer`], filtering directly up to radius
    /// `max_direct` and by FFTs beyond.
    pub fn with_max_direct_radius(kx: &[f32], ky: &[f32], max_direct: usize) -> Option<Self> {
        let (x, y) = (Taps::from_transfer(kx)?, Taps::from_transfer(ky)?);
        let passes = if x.radius().max(y.radius()) <= max_direct {
            Passes::Direct {
                x,
                y,
                rows: Vec::new(),
            }
        } else {
            let mut planner = FftPlanner::new();
            Passes::Fft {
                x: FftLine::new(&x, &mut planner),
                y: FftLine::new(&y, &mut planner),
                columns: Vec::new(),
                buf: Vec::new(),
                scratch: Vec::new(),
            }
        };
        Some(SeparableCircularFilter { passes })
    }

    /// Taps on each side of the centre, horizontally and vertically.
    pub fn radii(&self) -> (usize, usize) {
        match &self.passes {
            Passes::Direct { x, y, .. } => (x.radius(), y.radius()),
            Passes::Fft { x, y, .. } => (x.radius, y.radius),
        }
    }

    /// The plane's width and height.
    fn size(&self) -> (usize, usize) {
        match &self.passes {
            Passes::Direct { x, y, .. } => (x.n, y.n),
            Passes::Fft { x, y, .. } => (x.n, y.n),
        }
    }

    /// Whether the passes run by FFTs (wide kernels) rather than directly.
    pub fn uses_ffts(&self) -> bool {
        matches!(self.passes, Passes::Fft { .. })
    }

    /// Filters the row-major `width x height` plane `src` into `out` (same size).
    pub fn apply(&mut self, src: &[f32], out: &mut [f32]) {
        self.apply_inner(src, 0, out)
    }

    /// Like [`SeparableCircularFilter::apply`], but computes only the inner part of the
    /// output, `margin` pixels in from every side: `out` is `(width - 2 margin) x (height -
    /// 2 margin)`. The input is still the whole plane (the convolution is circular).
    pub fn apply_inner(&mut self, src: &[f32], margin: usize, out: &mut [f32]) {
        let (w, h) = self.size();
        let (iw, ih) = (w - 2 * margin, h - 2 * margin);
        debug_assert!(src.len() == w * h && out.len() == iw * ih);
        match &mut self.passes {
            Passes::Direct { x, y, rows } => direct_passes(x, y, src, margin, out, rows),
            Passes::Fft {
                x,
                y,
                columns,
                buf,
                scratch,
            } => {
                // Horizontal pass (all rows, inner columns), transposed into `columns`.
                columns.resize(iw * h, 0.0);
                x.filter_line_pairs(
                    h,
                    |r| &src[r * w..(r + 1) * w],
                    (margin, w - margin),
                    buf,
                    scratch,
                    |r, rows| write_transposed(rows, columns, h, r, r + 1 < h),
                );
                // Vertical pass (inner rows), transposed back into `out`.
                let columns: &[f32] = columns;
                y.filter_line_pairs(
                    iw,
                    |c| &columns[c * h..(c + 1) * h],
                    (margin, h - margin),
                    buf,
                    scratch,
                    |c, cols| write_transposed(cols, out, iw, c, c + 1 < iw),
                );
            }
        }
    }
}

/// The direct passes: the horizontal one into `rows` (all rows, inner columns), on a
/// cyclically extended copy of each row; the vertical one (inner rows) whole rows at a time
/// (vectorises across x).
fn direct_passes(
    x: &Taps,
    y: &Taps,
    src: &[f32],
    margin: usize,
    out: &mut [f32],
    rows: &mut Vec<f32>,
) {
    let (w, h) = (x.n, y.n);
    let iw = w - 2 * margin;
    rows.resize(iw * h, 0.0);
    let r = x.radius();
    let mut ext = vec![0f32; w + 2 * r];
    let c = r + margin;
    for (row, dst) in src.chunks_exact(w).zip(rows.chunks_exact_mut(iw)) {
        for (d, s, l) in cyclic_extension(w, r) {
            ext[d..d + l].copy_from_slice(&row[s..s + l]);
        }
        let ext = &ext[..];
        symmetric_taps(dst, &x.taps, &ext[c..c + iw], |t| {
            (&ext[c - t..c - t + iw], &ext[c + t..c + t + iw])
        });
    }
    let rows: &[f32] = rows;
    let line = |l: usize| &rows[l * iw..(l + 1) * iw];
    for (dst, l) in out.chunks_exact_mut(iw).zip(margin..h - margin) {
        // Neighbours at distance t, wrapped (t <= h / 2, so one wrap at most).
        symmetric_taps(dst, &y.taps, line(l), |t| {
            (
                line(if l >= t { l - t } else { l + h - t }),
                line(if l + t < h { l + t } else { l + t - h }),
            )
        });
    }
}

/// The float types the tap kernel runs on (`f32` here, `f64` for CRFH's scale space).
pub trait Sample:
    Copy + std::ops::Add<Output = Self> + std::ops::Mul<Output = Self> + std::ops::AddAssign + 'static
{
}
impl Sample for f32 {}
impl Sample for f64 {}

/// `dst[x] = taps[0] centre[x] + Σ_t taps[t] (a_t[x] + b_t[x])` with `(a_t, b_t) = pair(t)`,
/// in that order for every x, in its AVX2 build when the CPU has it (see [`crate::census`]).
#[multiversion::multiversion(targets("x86_64+avx2+avx"))]
pub fn symmetric_taps<'a, T: Sample>(
    dst: &mut [T],
    taps: &[T],
    centre: &[T],
    pair: impl Fn(usize) -> (&'a [T], &'a [T]),
) {
    symmetric_taps_scalar(dst, taps, centre, pair)
}

/// The scalar body of [`symmetric_taps`] (its oracle in the tests).
#[inline(always)]
pub fn symmetric_taps_scalar<'a, T: Sample>(
    dst: &mut [T],
    taps: &[T],
    centre: &[T],
    pair: impl Fn(usize) -> (&'a [T], &'a [T]),
) {
    let w = dst.len();
    for (d, &c) in dst.iter_mut().zip(&centre[..w]) {
        *d = taps[0] * c;
    }
    for (t, &k) in taps.iter().enumerate().skip(1) {
        let (a, b) = pair(t);
        for ((d, &a), &b) in dst.iter_mut().zip(&a[..w]).zip(&b[..w]) {
            *d += k * (a + b);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fft2::Fft2;
    use rustfft::num_complex::Complex32;

    /// The dispatched taps against their scalar body on `lines` (centre, then the pairs).
    fn taps_match<T: Sample + PartialEq + std::fmt::Debug>(lines: &[Vec<T>], taps: &[T]) {
        let refs: Vec<&[T]> = lines.iter().map(|l| l.as_slice()).collect();
        let n = refs[0].len();
        let (mut a, mut b) = (vec![taps[0]; n], vec![taps[0]; n]);
        let pair = |t: usize| (refs[2 * t - 1], refs[2 * t]);
        symmetric_taps(&mut a, taps, refs[0], pair);
        symmetric_taps_scalar(&mut b, taps, refs[0], pair);
        assert_eq!(a, b, "taps, n = {n}");
    }

    #[test]
    fn dispatched_taps_match_their_scalar_body_bit_for_bit() {
        let mut g = placekit_core::SplitMix64::new(7);
        let mut f = || (g.next_f64() * 4.0 - 2.0) as f32;
        for n in [1usize, 7, 16, 17, 138, 266] {
            let lines: Vec<Vec<f32>> = (0..9).map(|_| (0..n).map(|_| f()).collect()).collect();
            taps_match(&lines, &[0.4f32, 0.2, 0.07, 0.01, 0.001]);
            let wide: Vec<Vec<f64>> = lines
                .iter()
                .map(|l| l.iter().map(|&v| v as f64).collect())
                .collect();
            taps_match(&wide, &[0.4f64, 0.2, 0.07, 0.01, 0.001]);
        }
    }

    fn gaussian_transfer(n: usize, s: f32) -> Vec<f32> {
        (0..n)
            .map(|p| {
                let f = if p <= n / 2 {
                    p as f32
                } else {
                    p as f32 - n as f32
                };
                (-(f * f) / (s * s)).exp()
            })
            .collect()
    }

    /// Both ways of filtering: directly and by FFTs.
    const WAYS: [usize; 2] = [usize::MAX, 0];

    fn check_against_fft(w: usize, h: usize, s: f32, max_direct: usize) {
        let (kx, ky) = (gaussian_transfer(w, s), gaussian_transfer(h, s));
        let mut f = SeparableCircularFilter::with_max_direct_radius(&kx, &ky, max_direct).unwrap();
        assert_eq!(f.uses_ffts(), max_direct == 0);
        let src: Vec<f32> = (0..w * h)
            .map(|i| ((i * 37) % 101) as f32 / 17.0 + (i % w) as f32 * 0.01)
            .collect();
        let mut out = vec![0f32; w * h];
        f.apply(&src, &mut out);
        let mut fft = Fft2::new(w, h);
        let mut z: Vec<Complex32> = src.iter().map(|&v| Complex32::new(v, 0.0)).collect();
        fft.forward(&mut z);
        for u in 0..w {
            for v in 0..h {
                z[u * h + v] *= kx[u] * ky[v];
            }
        }
        fft.inverse(&mut z);
        for (i, (a, b)) in out.iter().zip(&z).enumerate() {
            let b = b.re / (w * h) as f32;
            assert!(
                (a - b).abs() < 2e-5,
                "{w}x{h} s={s} max_direct={max_direct}: pixel {i}: {a} vs {b}"
            );
        }
    }

    #[test]
    fn equals_the_frequency_domain_filter() {
        // LEAR's prefilter at 128x128 (padded 138), a non-square plane, and a kernel so wide
        // that every tap is kept (including the middle one of an even size).
        let s1 = 4.0 / 2f32.ln().sqrt();
        for max_direct in WAYS {
            check_against_fft(138, 138, s1, max_direct);
            check_against_fft(40, 26, s1, max_direct);
            check_against_fft(18, 18, 60.0, max_direct);
            // 256x256 images (padded 266): radius 73, by FFTs by default.
            check_against_fft(266, 266, s1, max_direct);
        }
        let f = SeparableCircularFilter::from_transfer(
            &gaussian_transfer(138, s1),
            &gaussian_transfer(138, s1),
        )
        .unwrap();
        let (rx, ry) = f.radii();
        assert!(rx == ry && (30..50).contains(&rx), "radius {rx}");
        assert!(!f.uses_ffts());
        let wide = SeparableCircularFilter::from_transfer(
            &gaussian_transfer(266, s1),
            &gaussian_transfer(266, s1),
        )
        .unwrap();
        assert!(wide.uses_ffts() && wide.radii().0 > MAX_DIRECT_RADIUS);
    }

    #[test]
    fn the_inner_part_is_the_inner_part_of_the_whole() {
        let s1 = 4.0 / 2f32.ln().sqrt();
        let (w, h) = (46usize, 30usize);
        let src: Vec<f32> = (0..w * h).map(|i| ((i * 13) % 29) as f32).collect();
        for max_direct in WAYS {
            let mut f = SeparableCircularFilter::with_max_direct_radius(
                &gaussian_transfer(w, s1),
                &gaussian_transfer(h, s1),
                max_direct,
            )
            .unwrap();
            let mut whole = vec![0f32; w * h];
            f.apply(&src, &mut whole);
            let m = 5;
            let mut inner = vec![0f32; (w - 2 * m) * (h - 2 * m)];
            f.apply_inner(&src, m, &mut inner);
            for y in 0..h - 2 * m {
                for x in 0..w - 2 * m {
                    let (a, b) = (inner[y * (w - 2 * m) + x], whole[(y + m) * w + x + m]);
                    if f.uses_ffts() {
                        // The same to float rounding (the lines pair up differently in the
                        // complex transforms).
                        assert!(
                            (a - b).abs() <= 1e-5 * b.abs().max(1.0),
                            "({x},{y}): {a} vs {b}"
                        );
                    } else {
                        assert_eq!(a, b);
                    }
                }
            }
        }
    }

    #[test]
    fn odd_transfer_functions_are_refused() {
        let mut k = gaussian_transfer(10, 3.0);
        k[1] += 0.1;
        assert!(SeparableCircularFilter::from_transfer(&k, &k).is_none());
    }
}
