//! Composed receptive-field histograms (CRFH; Linde & Lindeberg, ICPR 2004), as Pronobis et
//! al. (IROS 2006, Sec. III-A) computed them with libCRFH.
//!
//! - Channels of the image: luminance `L = (R + G + B) / 3`, chromatic `C1 = (R - G) / 2`,
//!   `C2 = (R + G) / 2 - B`.
//! - Gaussian scale space: separable convolution (vertical, then horizontal) with a kernel of
//!   radius `max(ceil(3 σ), 1)`, normalised to sum 1, values outside the image taken as zero;
//!   scale `t = σ²`.
//! - Derivatives by central differences (`[-1/2, 0, 1/2]`, `[1, -2, 1]`, applied as
//!   correlations, so `Lx` is positive where intensity grows to the right), scale-normalised:
//!   `Lx, Ly` times `sqrt(t)`, `Lxx, Lxy, Lyy` times `t`.
//! - Differential invariants (Linde & Lindeberg): the normalised gradient magnitude
//!   `Lw = sqrt(Lx² + Ly²)`, the Laplacian `Lap = Lxx + Lyy` and the determinant of the Hessian
//!   `Det = Lxx Lyy - Lxy²` (all from the normalised derivatives).
//! - A multi-dimensional histogram: each channel has a fixed value range (libCRFH: `L` in
//!   [0, 255], derivatives in [-128, 128]; placekit's: `C1` [-128, 128], `C2` [-255, 255],
//!   `Lw` [0, 182], `Lap` [-256, 256], `Det` [-16384, 16384]), its bin is
//!   `trunc((v - min) (bins - ε) / (max - min))`, and the cell index is
//!   `Σ_k bin_k Π_{j<k} bins_j` (the first channel varies fastest). Pixels within
//!   `skip_border` (default 15) of an edge are skipped, counts are divided by the number of
//!   pixels counted, and the histogram is kept sparse and sorted (28^6 = 481 million cells,
//!   only a few thousand occupied).
//! - Values outside a channel's range are **saturated** into its edge bins; libCRFH lets them
//!   produce negative or overflowing bins, which corrupts the cell index.
//!
//! Descriptor strings name the dimensions: `Lxx(8,28)+Lxy(8,28)+Lyy(8,28)` is channel(scale t,
//! bins), the paper's 6-D histogram adding the same at t = 2.

use serde::{Deserialize, Serialize};

use placekit_core::{Error, Result, RgbImage};

/// Gaussian kernel radius in standard deviations (libCRFH: 3).
const GAUSSIAN_SIGMAS: f64 = 3.0;

/// A filtered channel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum CrfhChannel {
    /// Smoothed luminance.
    L,
    /// First derivative along x.
    Lx,
    /// First derivative along y.
    Ly,
    /// Second derivative along x.
    Lxx,
    /// Mixed second derivative.
    Lxy,
    /// Second derivative along y.
    Lyy,
    /// Normalised gradient magnitude.
    Lw,
    /// Laplacian.
    Lap,
    /// Determinant of the Hessian.
    Det,
    /// Smoothed chromatic channel (R - G) / 2.
    C1,
    /// Smoothed chromatic channel (R + G) / 2 - B.
    C2,
}

impl CrfhChannel {
    fn parse(name: &str) -> Option<Self> {
        Some(match name {
            "L" => CrfhChannel::L,
            "Lx" => CrfhChannel::Lx,
            "Ly" => CrfhChannel::Ly,
            "Lxx" => CrfhChannel::Lxx,
            "Lxy" => CrfhChannel::Lxy,
            "Lyy" => CrfhChannel::Lyy,
            "Lw" => CrfhChannel::Lw,
            "Lap" => CrfhChannel::Lap,
            "Det" => CrfhChannel::Det,
            "C1" => CrfhChannel::C1,
            "C2" => CrfhChannel::C2,
            _ => return None,
        })
    }

    /// The fixed value range of the channel's histogram axis.
    pub fn range(self) -> (f64, f64) {
        match self {
            CrfhChannel::L => (0.0, 255.0),
            CrfhChannel::Lx
            | CrfhChannel::Ly
            | CrfhChannel::Lxx
            | CrfhChannel::Lxy
            | CrfhChannel::Lyy
            | CrfhChannel::C1 => (-128.0, 128.0),
            CrfhChannel::C2 => (-255.0, 255.0),
            CrfhChannel::Lw => (0.0, 182.0),
            CrfhChannel::Lap => (-256.0, 256.0),
            CrfhChannel::Det => (-16384.0, 16384.0),
        }
    }
}

/// One histogram dimension: a channel at a scale with a number of bins.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CrfhDimension {
    /// The channel.
    pub channel: CrfhChannel,
    /// Scale t = σ².
    pub scale: f64,
    /// Bins along this axis.
    pub bins: usize,
}

/// CRFH settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CrfhParams {
    /// The dimensions, first varying fastest in the cell index.
    pub dimensions: Vec<CrfhDimension>,
    /// Pixels skipped at each border. By default, 15 (libCRFH).
    pub skip_border: usize,
    /// Cells with a normalised value below this are dropped (minimum-value filtering).
    /// By default, none.
    pub min_value: Option<f64>,
}

impl CrfhParams {
    /// The number of histogram cells: the product of the bins.
    pub fn cells(&self) -> u64 {
        self.dimensions.iter().map(|d| d.bins as u64).product()
    }

    /// The descriptor string (`Lxx(8,28)+...`), which [`CrfhParams::parse`] reads back.
    pub fn spec(&self) -> String {
        self.dimensions
            .iter()
            .map(|d| format!("{:?}({},{})", d.channel, d.scale, d.bins))
            .collect::<Vec<_>>()
            .join("+")
    }

    /// Parses a descriptor string such as `Lxx(8,28)+Lxy(8,28)`.
    pub fn parse(spec: &str) -> Result<Self> {
        let bad = |m: String| Error::param("crfh", m);
        let mut dimensions = Vec::new();
        for part in spec.split('+').map(str::trim) {
            let (name, rest) = part.split_once('(').ok_or_else(|| {
                bad(format!(
                    "`{part}`: expected CHANNEL(SCALE,BINS), e.g. Lxx(8,28)"
                ))
            })?;
            let args = rest
                .strip_suffix(')')
                .ok_or_else(|| bad(format!("`{part}`: missing `)`")))?;
            let (s, b) = args
                .split_once(',')
                .ok_or_else(|| bad(format!("`{part}`: expected two numbers, scale and bins")))?;
            let channel = CrfhChannel::parse(name.trim()).ok_or_else(|| {
                bad(format!(
                    "`{name}`: channels are L, Lx, Ly, Lxx, Lxy, Lyy, Lw, Lap, Det, C1, C2"
                ))
            })?;
            let scale: f64 = s
                .trim()
                .parse()
                .map_err(|_| bad(format!("`{part}`: bad scale `{s}`")))?;
            let bins: usize = b
                .trim()
                .parse()
                .map_err(|_| bad(format!("`{part}`: bad bin count `{b}`")))?;
            if !(scale >= 0.0 && scale.is_finite()) || bins == 0 {
                return Err(bad(format!(
                    "`{part}`: the scale must be >= 0 and the bins >= 1"
                )));
            }
            dimensions.push(CrfhDimension {
                channel,
                scale,
                bins,
            });
        }
        let cells: f64 = dimensions.iter().map(|d| d.bins as f64).product();
        if dimensions.is_empty() || cells > 2f64.powi(62) {
            return Err(bad(format!("`{spec}`: between 1 dimension and 2^62 cells")));
        }
        Ok(CrfhParams {
            dimensions,
            skip_border: 15,
            min_value: None,
        })
    }
}

/// A sparse, sorted, normalised histogram: (cell index, value) pairs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
pub struct Crfh {
    /// Occupied cells in increasing index order.
    pub cells: Vec<(u64, f64)>,
}

/// The normalised Gaussian kernel of scale t (radius max(ceil(3σ), 1); a unit impulse at t = 0).
fn gaussian_kernel(t: f64) -> Vec<f64> {
    let radius = ((t.sqrt() * GAUSSIAN_SIGMAS).ceil() as usize).max(1);
    if t == 0.0 {
        return (0..=2 * radius)
            .map(|i| if i == radius { 1.0 } else { 0.0 })
            .collect();
    }
    let k: Vec<f64> = (0..=2 * radius)
        .map(|i| {
            let d = i as f64 - radius as f64;
            (-(d * d) / (2.0 * t)).exp()
        })
        .collect();
    let s: f64 = k.iter().sum();
    k.iter().map(|v| v / s).collect()
}

/// Separable Gaussian smoothing with zero outside the image (libCRFH's scale space:
/// vertical pass, then horizontal). Both passes run along rows, so the inner loops are
/// contiguous and vectorise.
///
/// Only the rows `rows` are computed (the others stay zero): a row of the output depends on
/// `src` and on the vertical pass at that row only, so the result there is exact.
fn gaussian(src: &[f64], w: usize, h: usize, t: f64, rows: std::ops::Range<usize>) -> Vec<f64> {
    let kernel = gaussian_kernel(t);
    let r = kernel.len() / 2;
    // Vertical: out row y = Σ_k w_k src row (y + k - r); rows outside the image are zero.
    // The kernel is symmetric: rows y - d and y + d share w_{r+d}, one multiply for both.
    let mut tmp = vec![0f64; w * h];
    let row_of = |sy: isize| {
        (0..h as isize)
            .contains(&sy)
            .then(|| &src[sy as usize * w..][..w])
    };
    for y in rows.clone() {
        let out = &mut tmp[y * w..(y + 1) * w];
        if let Some(c) = row_of(y as isize) {
            out.iter_mut().zip(c).for_each(|(o, &v)| *o = kernel[r] * v);
        }
        for d in 1..=r {
            let wk = kernel[r + d];
            match (row_of(y as isize - d as isize), row_of((y + d) as isize)) {
                (Some(a), Some(b)) => {
                    for ((o, &u), &v) in out.iter_mut().zip(a).zip(b) {
                        *o += wk * (u + v);
                    }
                }
                (Some(a), None) | (None, Some(a)) => {
                    out.iter_mut().zip(a).for_each(|(o, &u)| *o += wk * u);
                }
                (None, None) => {}
            }
        }
    }
    // Horizontal: dst[x] = w_r row[x] + Σ_d w_{r+d} (row[x - d] + row[x + d]), a missing
    // column counting as zero.
    let mut out = vec![0f64; w * h];
    for y in rows {
        let row = &tmp[y * w..(y + 1) * w];
        let dst = &mut out[y * w..(y + 1) * w];
        dst.iter_mut()
            .zip(row)
            .for_each(|(o, &v)| *o = kernel[r] * v);
        for d in 1..=r.min(w.saturating_sub(1)) {
            let wk = kernel[r + d];
            // Both neighbours: x in [d, w - d).
            if 2 * d < w {
                for ((o, &a), &b) in dst[d..w - d]
                    .iter_mut()
                    .zip(&row[..w - 2 * d])
                    .zip(&row[2 * d..])
                {
                    *o += wk * (a + b);
                }
            }
            // Only the right one (x < d) or only the left one (x >= w - d).
            let left_only_from = (w - d).max(d.min(w));
            for x in 0..d.min(w - d) {
                dst[x] += wk * row[x + d];
            }
            for x in left_only_from..w {
                dst[x] += wk * row[x - d];
            }
            // Columns with neither neighbour (x < d and x >= w - d) get nothing.
        }
    }
    out
}

/// `factor` times the correlation with a 3-tap kernel along x or y, zero outside the image.
/// Only the rows `rows` are computed (reading `src` at rows y - 1 ..= y + 1 along y).
fn three_tap(
    src: &[f64],
    (w, h): (usize, usize),
    k: [f64; 3],
    along_x: bool,
    factor: f64,
    rows: std::ops::Range<usize>,
) -> Vec<f64> {
    let k = [k[0] * factor, k[1] * factor, k[2] * factor];
    let mut out = vec![0f64; w * h];
    for y in rows {
        let dst = &mut out[y * w..(y + 1) * w];
        if along_x {
            let row = &src[y * w..(y + 1) * w];
            for (x, d) in dst.iter_mut().enumerate() {
                let left = if x > 0 { row[x - 1] } else { 0.0 };
                let right = if x + 1 < w { row[x + 1] } else { 0.0 };
                *d = k[0] * left + k[1] * row[x] + k[2] * right;
            }
        } else {
            for (tap, dy) in [(0usize, -1isize), (1, 0), (2, 1)] {
                let sy = y as isize + dy;
                if sy < 0 || sy >= h as isize {
                    continue;
                }
                let row = &src[sy as usize * w..(sy as usize + 1) * w];
                for (d, &v) in dst.iter_mut().zip(row) {
                    *d += k[tap] * v;
                }
            }
        }
    }
    out
}

const D1: [f64; 3] = [-0.5, 0.0, 0.5];
const D2: [f64; 3] = [1.0, -2.0, 1.0];

/// libCRFH's quantization, `trunc((v - min) (bins - ε) / (max - min))`, saturated into
/// `0..bins` (libCRFH lets an out-of-range value give a negative or too large bin).
#[inline]
pub fn bin_of(v: f64, (lo, hi): (f64, f64), bins: usize) -> u64 {
    Quantizer::new((lo, hi), bins).bin(v)
}

/// [`bin_of`] with its factor computed once per channel.
#[derive(Clone, Copy)]
struct Quantizer {
    lo: f64,
    factor: f64,
    top: f64,
}

impl Quantizer {
    fn new((lo, hi): (f64, f64), bins: usize) -> Self {
        Quantizer {
            lo,
            factor: (bins as f64 - f64::EPSILON) / (hi - lo),
            top: (bins - 1) as f64,
        }
    }

    /// The bin of v: clamping before the truncating cast gives trunc-then-clamp's result, and
    /// `max` maps NaN to bin 0.
    #[inline(always)]
    fn bin(&self, v: f64) -> u64 {
        ((v - self.lo) * self.factor).max(0.0).min(self.top) as u64
    }
}

/// Computes CRFH descriptors.
#[derive(Clone, Debug)]
pub struct CrfhExtractor {
    params: CrfhParams,
}

impl CrfhExtractor {
    /// An extractor with the given settings.
    pub fn new(params: CrfhParams) -> Result<Self> {
        if params.dimensions.is_empty() {
            return Err(Error::param("crfh", "at least one dimension"));
        }
        Ok(CrfhExtractor { params })
    }

    /// The settings.
    pub fn params(&self) -> &CrfhParams {
        &self.params
    }

    /// The filter response of one dimension over the whole image; `cache` keeps the smoothed
    /// channels already computed, by (base channel, scale), as libCRFH's scale-space cache.
    fn response(
        &self,
        img: &RgbImage,
        d: &CrfhDimension,
        cache: &mut Vec<(u8, f64, Vec<f64>)>,
    ) -> Vec<f64> {
        let (w, h) = (img.width(), img.height());
        // Only the interior is binned; the y-derivatives read one row more on each side.
        let skip = self.params.skip_border.min(h / 2);
        let inner = skip..h - skip;
        let outer = skip.saturating_sub(1)..(h - skip + 1).min(h);
        let which: u8 = match d.channel {
            CrfhChannel::C1 => 1,
            CrfhChannel::C2 => 2,
            _ => 0,
        };
        let pos = match cache
            .iter()
            .position(|(c, t, _)| *c == which && *t == d.scale)
        {
            Some(p) => p,
            None => {
                let px = img.as_slice().chunks_exact(3);
                let base: Vec<f64> = match which {
                    1 => px.map(|p| (p[0] as f64 - p[1] as f64) / 2.0).collect(),
                    2 => px
                        .map(|p| (p[0] as f64 + p[1] as f64) / 2.0 - p[2] as f64)
                        .collect(),
                    _ => px
                        .map(|p| (p[0] as f64 + p[1] as f64 + p[2] as f64) / 3.0)
                        .collect(),
                };
                cache.push((
                    which,
                    d.scale,
                    gaussian(&base, w, h, d.scale, outer.clone()),
                ));
                cache.len() - 1
            }
        };
        let s = &cache[pos].2;
        let t = d.scale;
        let lx = || three_tap(s, (w, h), D1, true, t.sqrt(), inner.clone());
        let ly = || three_tap(s, (w, h), D1, false, t.sqrt(), inner.clone());
        let lxx = || three_tap(s, (w, h), D2, true, t, inner.clone());
        let lyy = || three_tap(s, (w, h), D2, false, t, inner.clone());
        let lxy = || {
            let dx = three_tap(s, (w, h), D1, true, 1.0, outer.clone());
            three_tap(&dx, (w, h), D1, false, t, inner.clone())
        };
        match d.channel {
            CrfhChannel::L | CrfhChannel::C1 | CrfhChannel::C2 => s.clone(),
            CrfhChannel::Lx => lx(),
            CrfhChannel::Ly => ly(),
            CrfhChannel::Lxx => lxx(),
            CrfhChannel::Lyy => lyy(),
            CrfhChannel::Lxy => lxy(),
            CrfhChannel::Lw => lx()
                .iter()
                .zip(ly())
                .map(|(a, b)| (a * a + b * b).sqrt())
                .collect(),
            CrfhChannel::Lap => lxx().iter().zip(lyy()).map(|(a, b)| a + b).collect(),
            CrfhChannel::Det => {
                let (a, b, c) = (lxx(), lyy(), lxy());
                a.iter()
                    .zip(&b)
                    .zip(&c)
                    .map(|((a, b), c)| a * b - c * c)
                    .collect()
            }
        }
    }

    /// The CRFH of an RGB image.
    pub fn describe(&self, img: &RgbImage) -> Result<Crfh> {
        let (w, h) = (img.width(), img.height());
        let skip = self.params.skip_border;
        if w <= 2 * skip || h <= 2 * skip {
            return Err(Error::InvalidData(format!(
                "image of {w}x{h} pixels has no pixel left after skipping {skip} at each border"
            )));
        }
        let mut cache = Vec::new();
        let responses: Vec<Vec<f64>> = self
            .params
            .dimensions
            .iter()
            .map(|d| self.response(img, d, &mut cache))
            .collect();
        // Cell index Σ_k bin_k Π_{j<k} bins_j, one channel at a time over the interior.
        let mut indices = vec![0u64; (w - 2 * skip) * (h - 2 * skip)];
        let mut stride = 1u64;
        for (d, r) in self.params.dimensions.iter().zip(&responses) {
            let q = Quantizer::new(d.channel.range(), d.bins);
            for (y, out) in (skip..h - skip).zip(indices.chunks_exact_mut(w - 2 * skip)) {
                for (index, &v) in out.iter_mut().zip(&r[y * w + skip..y * w + w - skip]) {
                    *index += q.bin(v) * stride;
                }
            }
            stride *= d.bins as u64;
        }
        let total = indices.len() as f64;
        let mut cells = count_cells(indices, self.params.cells());
        for c in &mut cells {
            c.1 /= total;
        }
        if let Some(m) = self.params.min_value {
            cells.retain(|c| c.1 >= m);
        }
        Ok(Crfh { cells })
    }
}

/// Occupied cells and their counts, in increasing cell order: a dense count when the
/// histogram is small, a hash count when the cell index fits 32 bits, else a sort.
fn count_cells(indices: Vec<u64>, cells: u64) -> Vec<(u64, f64)> {
    if cells <= 1 << 16 {
        let mut counts = vec![0u32; cells as usize];
        for &i in &indices {
            counts[i as usize] += 1;
        }
        return counts
            .iter()
            .enumerate()
            .filter(|(_, &c)| c > 0)
            .map(|(i, &c)| (i as u64, c as f64))
            .collect();
    }
    let runs = |sorted: &mut dyn Iterator<Item = u64>| {
        let mut out: Vec<(u64, f64)> = Vec::new();
        for i in sorted {
            match out.last_mut() {
                Some((last, count)) if *last == i => *count += 1.0,
                _ => out.push((i, 1.0)),
            }
        }
        out
    };
    if cells <= 1 << 32 {
        hashed_counts(&indices)
    } else {
        let mut wide = indices;
        wide.sort_unstable();
        runs(&mut wide.into_iter())
    }
}

/// Counts by an open-addressing hash table (multiplicative hashing, linear probing), then
/// sorts only the distinct cells: natural images fill a few thousand cells with tens of
/// thousands of pixels, so this sorts far fewer keys than the pixels.
fn hashed_counts(indices: &[u64]) -> Vec<(u64, f64)> {
    const EMPTY: u64 = u64::MAX;
    let capacity = (2 * indices.len()).next_power_of_two().max(16);
    let shift = 64 - capacity.trailing_zeros();
    let mut keys = vec![EMPTY; capacity];
    let mut counts = vec![0u32; capacity];
    for &i in indices {
        let mut slot = (i.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> shift) as usize;
        loop {
            if keys[slot] == i {
                counts[slot] += 1;
                break;
            }
            if keys[slot] == EMPTY {
                keys[slot] = i;
                counts[slot] = 1;
                break;
            }
            slot = (slot + 1) & (capacity - 1);
        }
    }
    let mut out: Vec<(u64, f64)> = keys
        .iter()
        .zip(&counts)
        .filter(|(&k, _)| k != EMPTY)
        .map(|(&k, &c)| (k, c as f64))
        .collect();
    out.sort_unstable_by_key(|c| c.0);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn separable_smoothing_equals_the_direct_sum_with_zero_outside() {
        let mut g = placekit_core::SplitMix64::new(8);
        for (w, h, t) in [
            (9usize, 7usize, 2.0),
            (4, 13, 8.0),
            (3, 3, 8.0),
            (1, 5, 2.0),
        ] {
            let src: Vec<f64> = (0..w * h).map(|_| g.next_f64() * 255.0).collect();
            let k = gaussian_kernel(t);
            let r = (k.len() / 2) as isize;
            let got = gaussian(&src, w, h, t, 0..h);
            for y in 0..h as isize {
                for x in 0..w as isize {
                    let mut want = 0.0;
                    for dy in -r..=r {
                        for dx in -r..=r {
                            let (sx, sy) = (x + dx, y + dy);
                            if (0..w as isize).contains(&sx) && (0..h as isize).contains(&sy) {
                                want += k[(dy + r) as usize]
                                    * k[(dx + r) as usize]
                                    * src[sy as usize * w + sx as usize];
                            }
                        }
                    }
                    let v = got[y as usize * w + x as usize];
                    assert!(
                        (v - want).abs() < 1e-9,
                        "{w}x{h} t={t} at ({x},{y}): {v} vs {want}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_three_ways_of_counting_cells_agree() {
        let mut g = placekit_core::SplitMix64::new(3);
        let idx: Vec<u64> = (0..5000).map(|_| g.below(300) as u64).collect();
        let dense = count_cells(idx.clone(), 300);
        let narrow = count_cells(idx.clone(), 1 << 20);
        let wide = count_cells(idx.clone(), 1 << 40);
        assert_eq!(hashed_counts(&idx), dense);
        assert_eq!(dense, narrow);
        assert_eq!(dense, wide);
        assert!(dense.windows(2).all(|w| w[0].0 < w[1].0));
        assert_eq!(dense.iter().map(|c| c.1).sum::<f64>(), 5000.0);
    }

    #[test]
    fn parses_the_papers_descriptor() {
        let p = CrfhParams::parse("Lxx(8,28)+Lxy(8,28)+Lyy(8,28)+Lxx(2,28)+Lxy(2,28)+Lyy(2,28)")
            .unwrap();
        assert_eq!(p.dimensions.len(), 6);
        assert_eq!(p.dimensions[3].scale, 2.0);
        assert_eq!(p.cells(), 28u64.pow(6));
        assert_eq!(CrfhParams::parse(&p.spec()).unwrap(), p);
        assert!(CrfhParams::parse("Lzz(8,28)").is_err());
        assert!(CrfhParams::parse("Lxx(8)").is_err());
        assert!(CrfhParams::parse("Lxx(8,0)").is_err());
    }

    #[test]
    fn histogram_is_normalised_and_sorted() {
        let img = RgbImage::from_gray(&placekit_core::GrayImage::test_pattern(64, 48, 2).unwrap());
        let e = CrfhExtractor::new(CrfhParams::parse("Lx(2,10)+Ly(2,10)").unwrap()).unwrap();
        let h = e.describe(&img).unwrap();
        let s: f64 = h.cells.iter().map(|c| c.1).sum();
        assert!((s - 1.0).abs() < 1e-12);
        assert!(h.cells.windows(2).all(|w| w[0].0 < w[1].0));
        assert!(h.cells.iter().all(|c| c.0 < 100));
    }

    #[test]
    fn out_of_range_values_saturate_into_the_edge_bins() {
        let r = (-128.0, 128.0);
        assert_eq!(bin_of(-128.0, r, 28), 0);
        assert_eq!(bin_of(127.99, r, 28), 27);
        assert_eq!(bin_of(128.0, r, 28), 27);
        assert_eq!(bin_of(0.0, r, 28), 14);
        // libCRFH would give bin -1 and bin 29 here, and corrupt the cell index.
        assert_eq!(bin_of(-140.0, r, 28), 0);
        assert_eq!(bin_of(1e6, r, 28), 27);
        assert_eq!(bin_of(f64::NAN, r, 28), 0);
    }

    #[test]
    fn gaussian_keeps_a_constant_interior_and_zero_pads() {
        let img = vec![10.0; 30 * 30];
        let g = gaussian(&img, 30, 30, 4.0, 0..30);
        assert!((g[15 * 30 + 15] - 10.0).abs() < 1e-9);
        assert!(g[0] < 10.0);
    }
}
