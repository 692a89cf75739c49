//! Separable circular convolution with a real, even kernel given by its transfer function.
//!
//! Filtering a `w x h` plane in the frequency domain with a separable transfer function
//! `Kx(u) Ky(v)` that is real and even (`K[p] = K[n - p]`) is the circular convolution of the
//! plane with the real kernel `kx(x) ky(y)`, `k(x) = (1/n) Σ_p K[p] cos(2π p x / n)`. When that
//! kernel decays fast (LEAR GIST's prefilter Gaussian, whose spatial σ is about n / 21) the
//! direct convolution over the taps that matter is several times cheaper than the two 2-D
//! FFTs (GIST pads its images to awkward sizes such as 138 = 2·3·23), and exact to float
//! rounding: taps below `1e-7` of the centre one are left out.

/// Relative size under which a tap is left out: the level of the noise that the `f32`
/// rounding of the transfer function itself puts into the kernel's tail.
const TAP_TOLERANCE: f64 = 1e-7;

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

/// A separable circular filter with a real even kernel, built from its transfer functions.
#[derive(Clone, Debug)]
pub struct SeparableCircularFilter {
    x: Taps,
    y: Taps,
}

impl SeparableCircularFilter {
    /// The filter whose transfer function is `kx[u] * ky[v]` (frequency indices as an FFT
    /// orders them: 0, 1, .., n-1). `None` when either is not even (`k[p] != k[n - p]`):
    /// then the kernel is not real and this shortcut does not apply.
    pub fn from_transfer(kx: &[f32], ky: &[f32]) -> Option<Self> {
        Some(SeparableCircularFilter {
            x: Taps::from_transfer(kx)?,
            y: Taps::from_transfer(ky)?,
        })
    }

    /// Taps on each side of the centre, horizontally and vertically.
    pub fn radii(&self) -> (usize, usize) {
        (self.x.radius(), self.y.radius())
    }

    /// Filters the row-major `width x height` plane `src` into `out` (same size);
    /// `rows` is scratch, resized as needed.
    pub fn apply(&self, src: &[f32], out: &mut [f32], rows: &mut Vec<f32>) {
        self.apply_inner(src, 0, out, rows)
    }

    /// Like [`SeparableCircularFilter::apply`], but computes only the inner part of the
    /// output, `margin` pixels in from every side: `out` is `(width - 2 margin) x (height -
    /// 2 margin)`. The input is still the whole plane (the convolution is circular).
    pub fn apply_inner(&self, src: &[f32], margin: usize, out: &mut [f32], rows: &mut Vec<f32>) {
        let (w, h) = (self.x.n, self.y.n);
        let (iw, ih) = (w - 2 * margin, h - 2 * margin);
        debug_assert!(src.len() == w * h && out.len() == iw * ih);
        // Horizontal pass into `rows` (all rows, inner columns), on a cyclically extended
        // copy of each row.
        rows.resize(iw * h, 0.0);
        let r = self.x.radius();
        let mut ext = vec![0f32; w + 2 * r];
        let c = r + margin;
        for (row, dst) in src.chunks_exact(w).zip(rows.chunks_exact_mut(iw)) {
            ext[..r].copy_from_slice(&row[w - r..]);
            ext[r..r + w].copy_from_slice(row);
            ext[r + w..].copy_from_slice(&row[..r]);
            let ext = &ext[..];
            crate::dispatch::symmetric_taps(dst, &self.x.taps, &ext[c..c + iw], |t| {
                (&ext[c - t..c - t + iw], &ext[c + t..c + t + iw])
            });
        }
        // Vertical pass (inner rows): whole rows at a time (vectorises across x).
        let rows: &[f32] = rows;
        let line = |y: usize| &rows[y * iw..(y + 1) * iw];
        for (dst, y) in out.chunks_exact_mut(iw).zip(margin..h - margin) {
            // Neighbours at distance t, wrapped (t <= h / 2, so one wrap at most).
            crate::dispatch::symmetric_taps(dst, &self.y.taps, line(y), |t| {
                (
                    line(if y >= t { y - t } else { y + h - t }),
                    line(if y + t < h { y + t } else { y + t - h }),
                )
            });
        }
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
/// in that order for every x: the scalar reference of the kernel [`crate::dispatch`] builds
/// for AVX2.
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

    fn check_against_fft(w: usize, h: usize, s: f32) {
        let (kx, ky) = (gaussian_transfer(w, s), gaussian_transfer(h, s));
        let f = SeparableCircularFilter::from_transfer(&kx, &ky).unwrap();
        let src: Vec<f32> = (0..w * h)
            .map(|i| ((i * 37) % 101) as f32 / 17.0 + (i % w) as f32 * 0.01)
            .collect();
        let mut out = vec![0f32; w * h];
        f.apply(&src, &mut out, &mut Vec::new());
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
            assert!((a - b).abs() < 2e-5, "{w}x{h} s={s}: pixel {i}: {a} vs {b}");
        }
    }

    #[test]
    fn equals_the_frequency_domain_filter() {
        // LEAR's prefilter at 128x128 (padded 138), a non-square plane, and a kernel so wide
        // that every tap is kept (including the middle one of an even size).
        let s1 = 4.0 / 2f32.ln().sqrt();
        check_against_fft(138, 138, s1);
        check_against_fft(40, 26, s1);
        check_against_fft(18, 18, 60.0);
        let f = SeparableCircularFilter::from_transfer(
            &gaussian_transfer(138, s1),
            &gaussian_transfer(138, s1),
        )
        .unwrap();
        let (rx, ry) = f.radii();
        assert!(rx == ry && (30..50).contains(&rx), "radius {rx}");
    }

    #[test]
    fn the_inner_part_is_the_inner_part_of_the_whole() {
        let s1 = 4.0 / 2f32.ln().sqrt();
        let (w, h) = (46usize, 30usize);
        let f = SeparableCircularFilter::from_transfer(
            &gaussian_transfer(w, s1),
            &gaussian_transfer(h, s1),
        )
        .unwrap();
        let src: Vec<f32> = (0..w * h).map(|i| ((i * 13) % 29) as f32).collect();
        let mut whole = vec![0f32; w * h];
        f.apply(&src, &mut whole, &mut Vec::new());
        let m = 5;
        let mut inner = vec![0f32; (w - 2 * m) * (h - 2 * m)];
        f.apply_inner(&src, m, &mut inner, &mut Vec::new());
        for y in 0..h - 2 * m {
            for x in 0..w - 2 * m {
                assert_eq!(inner[y * (w - 2 * m) + x], whole[(y + m) * w + x + m]);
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
