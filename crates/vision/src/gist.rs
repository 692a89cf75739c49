//! GIST (Oliva & Torralba 2001), as computed by the LEAR C implementation (Douze, Jégou,
//! Sandhawalia, Amsaleg & Schmid, CIVR 2009) that Temporal Bag-of-Words used (Guillaume et al.,
//! VISAPP 2011, Sec. 3.1).
//!
//! For each channel (R, G, B for colour; one for grey), values in 0..255:
//!
//! 1. **prefiltering**: `ln(1 + x)`; 5-pixel symmetric (mirror, edge repeated) padding;
//!    whitening, `x - lowpass(x)` with the Gaussian transfer function
//!    `exp(-(fx² + fy²) / s1²)`, `s1 = 4 / sqrt(ln 2)` (fc = 4); local contrast
//!    normalisation, `x / (0.2 + sqrt(|lowpass(m²)|))` with `m` the channel mean of the
//!    whitened channels (colour) or the whitened channel itself (grey); padding removed;
//! 2. **Gabor bank** in the frequency domain, per scale s = 0.. and orientation k of n_s:
//!    `exp(-10 a (fr/H/b - 1)(fr/W/b - 1) - 2 c π t²)` with `a = 0.35`, `b = 0.3 / 1.85^s`,
//!    `c = 16 n_s² / 32²`, `t` = the frequency angle plus `π k / n_s`, wrapped to [-π, π];
//! 3. the magnitude of each filtered image (inverse FFT, divided by the pixel count) averaged
//!    over an N x N grid of blocks with edges at `i * W / N`, `i * H / N`.
//!
//! Output order: `[channel][filter, scale-major][block]`, blocks column-major (block (bx, by)
//! at `bx * N + by`), exactly LEAR's layout. Defaults: orientations 8, 8, 4 (LEAR), 4 x 4
//! blocks; the Temporal Bag-of-Words paper used 4 scales of 6 orientations.
//!
//! **Non-square images**: LEAR hands FFTW its width and height swapped
//! (`fftwf_plan_dft_2d(width, height, ...)` on row-major data of `height` rows), which is the
//! transform of the transposed array with the wrong strides. placekit computes the correct
//! 2-D transform, so on non-square images its output differs from LEAR's (on square images,
//! where both are the same, it matches LEAR's to the printed precision). The filter bank and
//! the FFT plans are built once per image size and reused.
//!
//! **Speed, same results** (to float rounding): for even padded sides the prefilter's
//! Gaussian is applied as the equivalent separable circular convolution
//! ([`crate::circular_filter`]: direct sums over the taps up to 128x128 images, 1-D FFTs of a
//! power of two per line beyond) instead of two 2-D FFTs of the padded size; each Gabor
//! inverse skips the 1-D transforms of the spectrum lines its transfer function leaves below
//! 1e-8 ([`crate::fft2::LineTransfer`]), runs its second pass a few lines at a time and sums
//! their magnitudes while they are in cache.

use rustfft::num_complex::Complex32;
use serde::{Deserialize, Serialize};

use placekit_core::{Error, GrayImage, Result, RgbImage};

use crate::circular_filter::SeparableCircularFilter;
use crate::fft2::{Fft2, Layout, LineTransfer};
use crate::resize::resize_bilinear;

/// Padding of the prefilter (LEAR: 5 pixels).
const PAD: usize = 5;
/// Prefilter cut-off (LEAR: fc = 4 cycles per image).
const FC: f32 = 4.0;
/// Added to the local standard deviation before dividing (LEAR: 0.2).
const CONTRAST_EPS: f32 = 0.2;
/// Smallest side LEAR accepts.
const MIN_SIDE: usize = 8;
/// The largest side GIST resizes images to (8x LEAR's 256; a bank of 32 filters then holds
/// half a gigabyte): a size from a flag or a model file is bounded before allocation.
pub const MAX_SIZE: usize = 2048;

/// GIST settings.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct GistParams {
    /// Orientations per scale, finest scale first. By default, [8, 8, 4] (LEAR).
    pub orientations: Vec<usize>,
    /// Blocks per side. By default, 4.
    pub blocks: usize,
    /// One descriptor per colour channel (R, G, B) instead of grey. By default, enabled.
    pub color: bool,
    /// Images are first resized (bilinear) to `size x size`; `None` keeps their size.
    /// By default, 128.
    pub size: Option<usize>,
}

impl Default for GistParams {
    fn default() -> Self {
        GistParams {
            orientations: vec![8, 8, 4],
            blocks: 4,
            color: true,
            size: Some(128),
        }
    }
}

/// The most blocks per side [`GistParams::check`] accepts (LEAR's GIST uses 4).
pub const MAX_BLOCKS: usize = 64;
/// The most scales (LEAR's GIST uses 4).
pub const MAX_SCALES: usize = 16;
/// The most orientations per scale (LEAR's GIST uses 8 at most).
pub const MAX_ORIENTATIONS: usize = 64;

impl GistParams {
    /// Checks the settings: at least one scale of at least one orientation, at most
    /// [`MAX_SCALES`] of [`MAX_ORIENTATIONS`]; 1 to [`MAX_BLOCKS`] blocks per side; images of
    /// at least 8 pixels.
    pub fn check(&self) -> Result<()> {
        if self.orientations.is_empty() || self.orientations.contains(&0) {
            return Err(Error::param(
                "gist-orientations",
                "give at least one scale, each with at least one orientation",
            ));
        }
        if self.blocks == 0 || self.blocks > MAX_BLOCKS {
            return Err(Error::param(
                "gist-blocks",
                format!("{} blocks per side; use 1..={MAX_BLOCKS}", self.blocks),
            ));
        }
        if self.orientations.len() > MAX_SCALES
            || self.orientations.iter().any(|&o| o > MAX_ORIENTATIONS)
        {
            return Err(Error::param(
                "gist-orientations",
                format!(
                    "{:?}: at most {MAX_SCALES} scales of at most {MAX_ORIENTATIONS} orientations",
                    self.orientations
                ),
            ));
        }
        if matches!(self.size, Some(s) if s < MIN_SIDE) {
            return Err(Error::param(
                "gist-size",
                format!("images must be at least {MIN_SIDE} pixels wide"),
            ));
        }
        if let Some(s) = self.size.filter(|&s| s > MAX_SIZE) {
            return Err(Error::param(
                "gist-size",
                format!(
                    "{s} pixels; at most {MAX_SIZE} (LEAR: 256): the filter bank of a {s}x{s} image would need {:.0} GB",
                    (s as f64).powi(2) * self.filters().max(1) as f64 * 4.0 / 1e9
                ),
            ));
        }
        Ok(())
    }

    /// Number of Gabor filters.
    pub fn filters(&self) -> usize {
        self.orientations.iter().sum()
    }

    /// Descriptor length: channels x filters x blocks².
    pub fn len(&self) -> usize {
        (if self.color { 3 } else { 1 }) * self.filters() * self.blocks * self.blocks
    }

    /// Always false for valid settings.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// LEAR's fftshift: the value at (i, j) moves to ((i + w/2) mod w, (j + h/2) mod h).
fn shifted(w: usize, h: usize, f: impl Fn(f32, f32) -> f32) -> Vec<f32> {
    let mut out = vec![0f32; w * h];
    for j in 0..h {
        for i in 0..w {
            let fx = i as f32 - w as f32 / 2.0;
            let fy = j as f32 - h as f32 / 2.0;
            out[((j + h / 2) % h) * w + (i + w / 2) % w] = f(fx, fy);
        }
    }
    out
}

/// Row-major [v][u] -> the FFT's transposed spectrum layout [u][v].
fn to_spectrum_layout(g: &[f32], w: usize, h: usize) -> Vec<f32> {
    let mut t = vec![0f32; w * h];
    for v in 0..h {
        for u in 0..w {
            t[u * h + v] = g[v * w + u];
        }
    }
    t
}

/// The Gabor transfer functions for a `w x h` image, in the spectrum layout.
fn gabor_bank(orientations: &[usize], w: usize, h: usize) -> Vec<Vec<f32>> {
    let fr = shifted(w, h, |fx, fy| (fx * fx + fy * fy).sqrt());
    let angle = shifted(w, h, |fx, fy| fy.atan2(fx));
    let pi = std::f32::consts::PI;
    let mut bank = Vec::new();
    for (s, &n) in orientations.iter().enumerate() {
        let a = 0.35f32;
        let b = 0.3f32 / 1.85f32.powi(s as i32);
        let c = 16.0 * (n * n) as f32 / (32.0 * 32.0);
        for k in 0..n {
            let theta = pi / n as f32 * k as f32;
            let g: Vec<f32> = fr
                .iter()
                .zip(&angle)
                .map(|(&r, &f)| {
                    let mut t = f + theta;
                    if t < -pi {
                        t += 2.0 * pi;
                    } else if t > pi {
                        t -= 2.0 * pi;
                    }
                    (-10.0 * a * (r / h as f32 / b - 1.0) * (r / w as f32 / b - 1.0)
                        - 2.0 * c * pi * t * t)
                        .exp()
                })
                .collect();
            bank.push(to_spectrum_layout(&g, w, h));
        }
    }
    bank
}

/// Gabor transfer values at most this (the peak is 1) are left out with the whole spectrum
/// line they are on when the line has nothing larger ([`LineTransfer`]): their share of a
/// block's mean magnitude is far below `f32` resolution.
const GABOR_TOLERANCE: f32 = 1e-8;

/// The prefilter's Gaussian transfer function at radial frequency `f` (cycles per image).
fn lowpass_gain(f: f32) -> f32 {
    let s1 = FC / 2f32.ln().sqrt();
    (-(f * f) / (s1 * s1)).exp()
}

/// The prefilter's Gaussian low-pass on the padded plane.
enum Lowpass {
    /// Even padded sides: LEAR's frequency grid is symmetric, the transfer function is real,
    /// even and separable, and the filter is a separable circular convolution.
    Separable(SeparableCircularFilter),
    /// Odd sides (LEAR evaluates the Gaussian at half-integer frequencies there, which has
    /// no real kernel): 2-D FFTs, as LEAR does.
    Fft { fft: Fft2, transfer: Vec<f32> },
}

impl Lowpass {
    /// The separable filter when the sides are even, else FFTs.
    fn new(pw: usize, ph: usize) -> Lowpass {
        // One axis of the separable transfer function, in `shifted`'s frequency order.
        let axis = |n: usize| shifted(n, 1, |fx, _| lowpass_gain(fx));
        match SeparableCircularFilter::from_transfer(&axis(pw), &axis(ph)) {
            Some(filter) => Lowpass::Separable(filter),
            None => Lowpass::fft(pw, ph),
        }
    }

    /// LEAR's way: 2-D FFTs.
    fn fft(pw: usize, ph: usize) -> Lowpass {
        Lowpass::Fft {
            fft: Fft2::new(pw, ph),
            transfer: to_spectrum_layout(
                &shifted(pw, ph, |fx, fy| lowpass_gain((fx * fx + fy * fy).sqrt())),
                pw,
                ph,
            ),
        }
    }

    /// The low-passed `pw x ph` plane `src` (normalised like LEAR's `ifft / n`) into `out`,
    /// `margin` pixels in from every side: its real part, or its modulus when `modulus` is
    /// set (what LEAR takes of each of its two uses).
    fn apply(
        &mut self,
        src: &[f32],
        (pw, ph): (usize, usize),
        margin: usize,
        out: &mut Vec<f32>,
        buf: &mut Vec<Complex32>,
        modulus: bool,
    ) {
        let iw = pw - 2 * margin;
        out.resize(iw * (ph - 2 * margin), 0.0);
        match self {
            Lowpass::Separable(filter) => {
                filter.apply_inner(src, margin, out);
                if modulus {
                    out.iter_mut().for_each(|v| *v = v.abs());
                }
            }
            Lowpass::Fft { fft, transfer } => {
                let np = src.len() as f32;
                buf.clear();
                buf.extend(src.iter().map(|&v| Complex32::new(v, 0.0)));
                fft.forward(buf);
                for (z, &g) in buf.iter_mut().zip(transfer.iter()) {
                    *z *= g;
                }
                fft.inverse(buf);
                for (dst, row) in out
                    .chunks_exact_mut(iw)
                    .zip(buf.chunks_exact(pw).skip(margin))
                {
                    for (o, z) in dst.iter_mut().zip(&row[margin..]) {
                        *o = if modulus { z.norm() } else { z.re } / np;
                    }
                }
            }
        }
    }
}

/// Everything that depends only on the image size.
struct Bank {
    width: usize,
    height: usize,
    gabor: Vec<LineTransfer>,
    /// Whether some filter reads the row-major spectrum.
    needs_row_major: bool,
    lowpass: Lowpass,
    fft: Fft2,
}

impl Bank {
    fn new(orientations: &[usize], width: usize, height: usize) -> Bank {
        let gabor: Vec<LineTransfer> = gabor_bank(orientations, width, height)
            .iter()
            .map(|g| LineTransfer::new(g, width, height, GABOR_TOLERANCE))
            .collect();
        Bank {
            width,
            height,
            needs_row_major: gabor.iter().any(LineTransfer::needs_row_major_spectrum),
            gabor,
            lowpass: Lowpass::new(width + 2 * PAD, height + 2 * PAD),
            fft: Fft2::new(width, height),
        }
    }
}

/// Computes GIST descriptors, keeping the filter bank and FFT plans of the last image size.
pub struct GistExtractor {
    params: GistParams,
    bank: Option<Bank>,
    buf: Vec<Complex32>,
    /// `ln(1 + v)` of the 8-bit values (the prefilter's log, the same values as computing it).
    log_table: [f32; 256],
}

impl std::fmt::Debug for GistExtractor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GistExtractor")
            .field("params", &self.params)
            .finish()
    }
}

/// Symmetric padding of a `w x h` plane by `PAD` (MATLAB's 'symmetric': the edge repeats).
fn pad_symmetric(src: &[f32], w: usize, h: usize) -> Vec<f32> {
    let (pw, ph) = (w + 2 * PAD, h + 2 * PAD);
    let mirror = |i: isize, n: usize| -> usize {
        let n = n as isize;
        let i = if i < 0 {
            -i - 1
        } else if i >= n {
            2 * n - i - 1
        } else {
            i
        };
        i.clamp(0, n - 1) as usize
    };
    let mut out = vec![0f32; pw * ph];
    for y in 0..ph {
        let sy = mirror(y as isize - PAD as isize, h);
        for x in 0..pw {
            out[y * pw + x] = src[sy * w + mirror(x as isize - PAD as isize, w)];
        }
    }
    out
}

impl GistExtractor {
    /// An extractor with the given settings.
    pub fn new(params: GistParams) -> Result<Self> {
        params.check()?;
        Ok(GistExtractor {
            params,
            bank: None,
            buf: Vec::new(),
            log_table: std::array::from_fn(|v| (v as f32 + 1.0).ln()),
        })
    }

    /// The settings.
    pub fn params(&self) -> &GistParams {
        &self.params
    }

    /// GIST of a colour image (grey settings use its BT.601 grey), resized as configured.
    pub fn describe_rgb(&mut self, img: &RgbImage) -> Result<Vec<f32>> {
        let planes: Vec<GrayImage> = if self.params.color {
            (0..3)
                .map(|c| GrayImage::new(img.width(), img.height(), img.channel(c)))
                .collect::<Result<_>>()?
        } else {
            vec![crate::decode::gray_from_rgb(
                img.width(),
                img.height(),
                img.as_slice(),
            )?]
        };
        self.describe_planes(&planes)
    }

    /// GIST of a grey image (colour settings see it as R = G = B), resized as configured.
    pub fn describe_gray(&mut self, img: &GrayImage) -> Result<Vec<f32>> {
        let n = if self.params.color { 3 } else { 1 };
        self.describe_planes(&vec![img.clone(); n])
    }

    fn describe_planes(&mut self, planes: &[GrayImage]) -> Result<Vec<f32>> {
        let resized: Vec<GrayImage>;
        let planes = match self.params.size {
            Some(s) if planes[0].width() != s || planes[0].height() != s => {
                resized = planes
                    .iter()
                    .map(|p| resize_bilinear(p, s, s))
                    .collect::<Result<_>>()?;
                &resized
            }
            _ => planes,
        };
        let (w, h) = (planes[0].width(), planes[0].height());
        let logged: Vec<Vec<f32>> = planes
            .iter()
            .map(|p| {
                p.as_slice()
                    .iter()
                    .map(|&v| self.log_table[v as usize])
                    .collect()
            })
            .collect();
        self.describe_logged(&logged, w, h)
    }

    /// GIST of float planes (one for grey, three for colour) of `w x h` values in 0..255, at
    /// their own size (no resizing): the function the LEAR reference vectors test.
    pub fn describe_float(&mut self, planes: &[Vec<f32>], w: usize, h: usize) -> Result<Vec<f32>> {
        let logged: Vec<Vec<f32>> = planes
            .iter()
            .map(|p| p.iter().map(|&v| (v + 1.0).ln()).collect())
            .collect();
        self.describe_logged(&logged, w, h)
    }

    /// GIST of planes already through the prefilter's `ln(1 + x)`.
    fn describe_logged(&mut self, planes: &[Vec<f32>], w: usize, h: usize) -> Result<Vec<f32>> {
        let channels = if self.params.color { 3 } else { 1 };
        if planes.len() != channels || planes.iter().any(|p| p.len() != w * h) {
            return Err(Error::InvalidData(format!(
                "GIST expects {channels} planes of {w}x{h} values"
            )));
        }
        if w < MIN_SIDE || h < MIN_SIDE {
            return Err(Error::InvalidData(format!(
                "image of {w}x{h} pixels is too small for GIST (at least {MIN_SIDE}x{MIN_SIDE})"
            )));
        }
        if self
            .bank
            .as_ref()
            .is_none_or(|b| b.width != w || b.height != h)
        {
            self.bank = Some(Bank::new(&self.params.orientations, w, h));
        }
        let bank = self
            .bank
            .as_mut()
            .ok_or_else(|| Error::InvalidData("no filter bank".into()))?;
        let pre = prefilter(bank, &mut self.buf, planes, w, h);
        let n = self.params.blocks;
        let filters = bank.gabor.len();
        let mut out = vec![0f32; channels * filters * n * n];
        let mut sums = Vec::new();
        let mut spec = vec![Complex32::new(0.0, 0.0); w * h];
        let mut spec_rows = Vec::new();
        for (c, plane) in pre.iter().enumerate() {
            for (s, &v) in spec.iter_mut().zip(plane) {
                *s = Complex32::new(v, 0.0);
            }
            bank.fft.forward(&mut spec);
            if bank.needs_row_major {
                bank.fft.row_major_spectrum(&spec, &mut spec_rows);
            }
            for (k, g) in bank.gabor.iter().enumerate() {
                let o = (c * filters + k) * n * n;
                block_magnitude_means(
                    &mut bank.fft,
                    &spec,
                    &spec_rows,
                    g,
                    n,
                    &mut sums,
                    &mut out[o..o + n * n],
                );
            }
        }
        Ok(out)
    }
}

/// The means of `|z| / (w h)` over an n x n grid of blocks of the image `z` filtered by `g`
/// (the inverse transform of `spec * g`), written column-major: block (bx, by) at
/// `bx * n + by`. The magnitudes are summed along each line of a block row of lines (in
/// `f32`, at most `1 / n` of the lines), as [`Fft2::filter_inverse`] hands them over, then
/// across each block (in `f64`). `sums` is scratch.
fn block_magnitude_means(
    fft: &mut Fft2,
    spec: &[Complex32],
    spec_rows: &[Complex32],
    g: &LineTransfer,
    n: usize,
    sums: &mut Vec<f32>,
    out: &mut [f32],
) {
    let (w, h) = (fft.width(), fft.height());
    // Lines and positions along them: (rows, columns) or, column-major, the reverse.
    let layout = g.layout();
    let (lines, along) = match layout {
        Layout::RowMajor => (h, w),
        Layout::ColumnMajor => (w, h),
    };
    let block = |i: usize, len: usize| (i * len / n, (i + 1) * len / n);
    sums.clear();
    sums.resize(n * along, 0.0);
    let mut line_block = 0;
    fft.filter_inverse(spec, spec_rows, g, |first, chunk| {
        for (l, line) in (first..).zip(chunk.chunks_exact(along)) {
            while l >= block(line_block, lines).1 {
                line_block += 1;
            }
            let acc = &mut sums[line_block * along..(line_block + 1) * along];
            add_magnitudes(line, acc);
        }
    });
    let norm = 1.0 / (w * h) as f32;
    for bl in 0..n {
        let (l0, l1) = block(bl, lines);
        for bp in 0..n {
            let (p0, p1) = block(bp, along);
            let sum: f64 = sums[bl * along + p0..bl * along + p1]
                .iter()
                .map(|&v| f64::from(v))
                .sum();
            let count = ((l1 - l0) * (p1 - p0)).max(1);
            let mean = (sum / count as f64) as f32 * norm;
            match layout {
                Layout::RowMajor => out[bp * n + bl] = mean,
                Layout::ColumnMajor => out[bl * n + bp] = mean,
            }
        }
    }
}

/// `acc[i] += |z[i]|`. `|z|` is `sqrt(re² + im²)`, not `hypot` (several times slower, and
/// the values here are far from overflow). In its AVX2 build when the CPU has it (see
/// [`crate::census`]).
#[multiversion::multiversion(targets("x86_64+avx2+avx"))]
pub fn add_magnitudes(z: &[Complex32], acc: &mut [f32]) {
    add_magnitudes_scalar(z, acc)
}

/// The scalar body of [`add_magnitudes`] (its oracle in the tests).
#[inline(always)]
pub fn add_magnitudes_scalar(z: &[Complex32], acc: &mut [f32]) {
    for (a, c) in acc.iter_mut().zip(z) {
        *a += (c.re * c.re + c.im * c.im).sqrt();
    }
}

/// LEAR's prefilter after the log: pad, whiten, normalise local contrast, crop. Returns the
/// planes.
fn prefilter(
    bank: &mut Bank,
    buf: &mut Vec<Complex32>,
    planes: &[Vec<f32>],
    w: usize,
    h: usize,
) -> Vec<Vec<f32>> {
    let (pw, ph) = (w + 2 * PAD, h + 2 * PAD);
    let mut low = Vec::new();
    let mut whitened: Vec<Vec<f32>> = Vec::with_capacity(planes.len());
    for p in planes {
        let mut padded = pad_symmetric(p, w, h);
        bank.lowpass
            .apply(&padded, (pw, ph), 0, &mut low, buf, false);
        for (x, &l) in padded.iter_mut().zip(&low) {
            *x -= l;
        }
        whitened.push(padded);
    }
    // Local contrast from the channel mean (colour) or the channel (grey), needed only
    // inside the padding.
    let k = whitened.len() as f32;
    let squared: Vec<f32> = (0..whitened[0].len())
        .map(|i| {
            let m = whitened.iter().map(|c| c[i]).sum::<f32>() / k;
            m * m
        })
        .collect();
    bank.lowpass
        .apply(&squared, (pw, ph), PAD, &mut low, buf, true);
    whitened
        .iter()
        .map(|c| {
            let mut out = Vec::with_capacity(w * h);
            for (y, contrast) in low.chunks_exact(w).enumerate() {
                let row = &c[(y + PAD) * pw + PAD..(y + PAD) * pw + PAD + w];
                out.extend(
                    row.iter()
                        .zip(contrast)
                        .map(|(&v, &l)| v / (CONTRAST_EPS + l.sqrt())),
                );
            }
            out
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_out_of_bounds_are_refused_before_any_length_is_computed() {
        let ok = GistParams::default();
        assert!(ok.check().is_ok());
        for bad in [
            GistParams {
                orientations: vec![usize::MAX, 2],
                ..ok.clone()
            },
            GistParams {
                orientations: vec![8; 17],
                ..ok.clone()
            },
            GistParams {
                blocks: 1 << 40,
                ..ok.clone()
            },
            GistParams {
                blocks: 0,
                ..ok.clone()
            },
            GistParams {
                orientations: vec![],
                ..ok.clone()
            },
        ] {
            assert!(bad.check().is_err(), "{bad:?}");
        }
    }

    #[test]
    fn dispatched_magnitude_sums_match_their_scalar_body_bit_for_bit() {
        let mut g = placekit_core::SplitMix64::new(7);
        let mut f = || (g.next_f64() * 4.0 - 2.0) as f32;
        for n in [1usize, 7, 16, 17, 138, 266] {
            let z: Vec<Complex32> = (0..n).map(|_| Complex32::new(f(), f())).collect();
            let start: Vec<f32> = (0..n).map(|_| f()).collect();
            let (mut ma, mut mb) = (start.clone(), start);
            add_magnitudes(&z, &mut ma);
            add_magnitudes_scalar(&z, &mut mb);
            assert_eq!(ma, mb, "magnitudes, n = {n}");
        }
    }

    #[test]
    fn symmetric_padding_repeats_the_edge() {
        let src: Vec<f32> = (0..8 * 8).map(|i| i as f32).collect();
        let p = pad_symmetric(&src, 8, 8);
        let pw = 8 + 2 * PAD;
        // Row 0 of the padded image is source row 4 (mirror with the edge repeated).
        assert_eq!(p[PAD], src[4 * 8]);
        assert_eq!(p[(PAD - 1) * pw + PAD], src[0]);
        assert_eq!(p[(PAD + 8) * pw + PAD], src[7 * 8]);
        assert_eq!(p[PAD * pw], src[4]);
    }

    #[test]
    fn gabor_inverses_skip_about_a_third_of_their_first_pass() {
        // The 8,8,4 bank at 128x128 (the figure docs/benchmarks.md quotes: 64 % kept).
        let bank = Bank::new(&[8, 8, 4], 128, 128);
        let kept: Vec<f64> = bank
            .gabor
            .iter()
            .map(|g| g.kept_fraction(128, 128))
            .collect();
        let mean = kept.iter().sum::<f64>() / kept.len() as f64;
        assert!((0.62..0.66).contains(&mean), "mean kept fraction {mean}");
        assert!(kept.iter().all(|&k| k > 0.4 && k <= 1.0), "{kept:?}");
    }

    #[test]
    fn the_separable_low_pass_equals_the_fft_one() {
        let (pw, ph) = (74usize, 60usize);
        let mut g = placekit_core::SplitMix64::new(11);
        let src: Vec<f32> = (0..pw * ph).map(|_| (g.next_f64() * 5.5) as f32).collect();
        let mut separable = Lowpass::new(pw, ph);
        let mut fft = Lowpass::fft(pw, ph);
        assert!(matches!(separable, Lowpass::Separable(_)));
        let mut buf = Vec::new();
        for (margin, modulus) in [(0, false), (PAD, true)] {
            let (mut a, mut b) = (Vec::new(), Vec::new());
            separable.apply(&src, (pw, ph), margin, &mut a, &mut buf, modulus);
            fft.apply(&src, (pw, ph), margin, &mut b, &mut buf, modulus);
            assert_eq!(a.len(), (pw - 2 * margin) * (ph - 2 * margin));
            for (x, y) in a.iter().zip(&b) {
                assert!((x - y).abs() < 1e-5, "{x} vs {y}");
            }
        }
        // Odd sides have no real kernel: FFTs.
        assert!(matches!(Lowpass::new(75, 61), Lowpass::Fft { .. }));
    }

    #[test]
    fn shape_and_settings() {
        let p = GistParams::default();
        assert_eq!(p.len(), 3 * 20 * 16);
        let mut g = GistExtractor::new(GistParams {
            size: Some(64),
            ..GistParams::default()
        })
        .unwrap();
        let img = GrayImage::test_pattern(100, 80, 1).unwrap();
        let d = g.describe_gray(&img).unwrap();
        assert_eq!(d.len(), 960);
        assert!(d.iter().all(|v| v.is_finite() && *v >= 0.0));
        assert!(GistExtractor::new(GistParams {
            orientations: vec![],
            ..GistParams::default()
        })
        .is_err());
        let mut tiny = GistExtractor::new(GistParams {
            size: None,
            ..GistParams::default()
        })
        .unwrap();
        assert!(tiny
            .describe_gray(&GrayImage::test_pattern(5, 5, 1).unwrap())
            .is_err());
    }

    #[test]
    fn repeated_calls_on_one_extractor_give_identical_descriptors() {
        let mut g = GistExtractor::new(GistParams {
            size: Some(32),
            color: false,
            ..GistParams::default()
        })
        .unwrap();
        let img = GrayImage::test_pattern(40, 40, 3).unwrap();
        let a = g.describe_gray(&img).unwrap();
        let b = g.describe_gray(&img).unwrap();
        assert_eq!(a, b);
    }
}
