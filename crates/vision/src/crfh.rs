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
        // Saturating: settings read from a file may hold any bin counts until checked.
        self.dimensions
            .iter()
            .fold(1u64, |n, d| n.saturating_mul(d.bins as u64))
    }

    /// Checks settings that did not come through [`CrfhParams::parse`] (a model file): what
    /// `parse` ensures (1 or more dimensions, scales finite and >= 0, bins >= 1), at most 2^32
    /// cells, and a finite minimum value.
    pub fn check(&self) -> Result<()> {
        let bad = |m: String| Err(Error::param("crfh", m));
        if self.dimensions.is_empty() {
            return bad("a CRFH needs at least one dimension".into());
        }
        if let Some(d) = self
            .dimensions
            .iter()
            .find(|d| !(d.scale >= 0.0 && d.scale.is_finite()) || d.bins == 0)
        {
            return bad(format!(
                "scale {} with {} bins: the scale must be >= 0 and the bins >= 1",
                d.scale, d.bins
            ));
        }
        if self.cells() > u32::MAX as u64 {
            return bad(format!(
                "{} cells; at most 2^32 are supported",
                self.cells()
            ));
        }
        if self.min_value.is_some_and(|v| !v.is_finite()) {
            return bad("the minimum cell value must be a finite number".into());
        }
        Ok(())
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
/// vertical pass, then horizontal), one row at a time: output row y needs the vertical pass
/// at row y only, so the intermediate is a single row.
///
/// Only the rows `rows` are computed (the others stay zero): the result there is exact.
fn gaussian(src: &[f64], w: usize, h: usize, t: f64, rows: std::ops::Range<usize>) -> Vec<f64> {
    let kernel = gaussian_kernel(t);
    let r = kernel.len() / 2;
    // The taps from the centre out: rows (columns) y - d and y + d share w_{r+d}.
    let taps = &kernel[r..];
    let zero = vec![0f64; w];
    // Rows outside the image read as zero.
    let row_of = |sy: isize| {
        if (0..h as isize).contains(&sy) {
            &src[sy as usize * w..][..w]
        } else {
            &zero[..]
        }
    };
    // The vertical pass's row, with r zero columns on each side for the horizontal one.
    let mut ext = vec![0f64; w + 2 * r];
    let mut out = vec![0f64; w * h];
    for y in rows {
        let yi = y as isize;
        crate::circular_filter::symmetric_taps(&mut ext[r..r + w], taps, row_of(yi), |d| {
            (row_of(yi - d as isize), row_of(yi + d as isize))
        });
        let ext = &ext[..];
        crate::circular_filter::symmetric_taps(
            &mut out[y * w..(y + 1) * w],
            taps,
            &ext[r..],
            |d| (&ext[r - d..], &ext[r + d..]),
        );
    }
    out
}

/// `k[0] a + k[1] b + k[2] c` for every x of `out`: the correlation with a 3-tap kernel of
/// three rows (a row and its neighbours along y), or of a row and itself shifted.
#[inline(always)]
fn three_taps(out: &mut [f64], k: [f64; 3], a: &[f64], b: &[f64], c: &[f64]) {
    for (((o, &a), &b), &c) in out.iter_mut().zip(a).zip(b).zip(c) {
        *o = k[0] * a + k[1] * b + k[2] * c;
    }
}

/// The 3-tap correlation along x of row `row` (zero outside), over the columns `cols`.
fn along_x(out: &mut [f64], k: [f64; 3], row: &[f64], cols: &std::ops::Range<usize>) {
    let (x0, x1) = (cols.start, cols.end);
    // Interior columns with both neighbours, then the image edges.
    let (lo, hi) = (
        x0.max(1),
        x1.min(row.len().saturating_sub(1)).max(x0.max(1)),
    );
    if lo < hi {
        three_taps(
            &mut out[lo - x0..hi - x0],
            k,
            &row[lo - 1..hi - 1],
            &row[lo..hi],
            &row[lo + 1..hi + 1],
        );
    }
    for x in (x0..lo).chain(hi.max(lo)..x1) {
        let left = if x > 0 { row[x - 1] } else { 0.0 };
        let right = if x + 1 < row.len() { row[x + 1] } else { 0.0 };
        out[x - x0] = k[0] * left + k[1] * row[x] + k[2] * right;
    }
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
    /// `max` maps NaN to bin 0. The clamped value is below 2^62 (the cell count's limit), so
    /// the cast through `i64` is exact, and a single instruction where `as u64` is five.
    #[inline(always)]
    fn bin(&self, v: f64) -> u64 {
        ((v - self.lo) * self.factor).max(0.0).min(self.top) as i64 as u64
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

    /// The CRFH of an RGB image.
    ///
    /// The smoothed channels (one per base channel and scale, as libCRFH's scale-space cache)
    /// are computed once; the derivatives are then computed row by row over the interior and
    /// binned straight into the row's cell indices, so no derivative image is stored.
    pub fn describe(&self, img: &RgbImage) -> Result<Crfh> {
        let (w, h) = (img.width(), img.height());
        let skip = self.params.skip_border;
        if w <= 2 * skip || h <= 2 * skip {
            return Err(Error::InvalidData(format!(
                "image of {w}x{h} pixels has no pixel left after skipping {skip} at each border"
            )));
        }
        // The y-derivatives read one row more on each side of the interior.
        let outer = skip.saturating_sub(1)..(h - skip + 1).min(h);
        let mut bases: Vec<(u8, Vec<f64>)> = Vec::new();
        let mut smoothed: Vec<(u8, f64, Vec<f64>)> = Vec::new();
        let mut plan = Vec::with_capacity(self.params.dimensions.len());
        let mut stride = 1u64;
        for d in &self.params.dimensions {
            let which: u8 = match d.channel {
                CrfhChannel::C1 => 1,
                CrfhChannel::C2 => 2,
                _ => 0,
            };
            let pos = match smoothed
                .iter()
                .position(|(c, t, _)| *c == which && *t == d.scale)
            {
                Some(p) => p,
                None => {
                    if !bases.iter().any(|(c, _)| *c == which) {
                        bases.push((which, base_channel(img, which)));
                    }
                    let base = bases
                        .iter()
                        .find(|(c, _)| *c == which)
                        .map(|(_, b)| b)
                        .ok_or_else(|| Error::InvalidData("no base channel".into()))?;
                    smoothed.push((which, d.scale, gaussian(base, w, h, d.scale, outer.clone())));
                    smoothed.len() - 1
                }
            };
            plan.push((pos, d, Quantizer::new(d.channel.range(), d.bins), stride));
            stride *= d.bins as u64;
        }
        let cols = skip..w - skip;
        let iw = cols.len();
        let mut indices = vec![0u64; iw * (h - 2 * skip)];
        let mut rows = ResponseRows::new(iw);
        for (y, out) in (skip..h - skip).zip(indices.chunks_exact_mut(iw)) {
            for &(pos, d, q, stride) in &plan {
                let v = rows.response(&smoothed[pos].2, (w, h), y, &cols, d);
                for (index, &v) in out.iter_mut().zip(v) {
                    *index += q.bin(v) * stride;
                }
            }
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

/// The base channel `which` (0: L = (R+G+B)/3, 1: C1 = (R-G)/2, 2: C2 = (R+G)/2 - B).
fn base_channel(img: &RgbImage, which: u8) -> Vec<f64> {
    let px = img.as_slice().chunks_exact(3);
    match which {
        1 => px.map(|p| (p[0] as f64 - p[1] as f64) / 2.0).collect(),
        2 => px
            .map(|p| (p[0] as f64 + p[1] as f64) / 2.0 - p[2] as f64)
            .collect(),
        _ => px
            .map(|p| (p[0] as f64 + p[1] as f64 + p[2] as f64) / 3.0)
            .collect(),
    }
}

/// Row buffers for the filter responses of one interior row.
struct ResponseRows {
    out: Vec<f64>,
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
}

impl ResponseRows {
    fn new(len: usize) -> Self {
        let v = || vec![0f64; len];
        ResponseRows {
            out: v(),
            a: v(),
            b: v(),
            c: v(),
        }
    }

    /// The response of dimension `d` at row `y` over the columns `cols`, from the smoothed
    /// channel `s` (correlations with zero outside the image, scale-normalised).
    fn response(
        &mut self,
        s: &[f64],
        (w, h): (usize, usize),
        y: usize,
        cols: &std::ops::Range<usize>,
        d: &CrfhDimension,
    ) -> &[f64] {
        let t = d.scale;
        let scaled = |k: [f64; 3], f: f64| [k[0] * f, k[1] * f, k[2] * f];
        // Row r of the smoothed channel, `None` outside the image.
        let row = |r: usize| (r < h).then(|| &s[r * w..(r + 1) * w]);
        let neighbours = [y.checked_sub(1).and_then(row), row(y), row(y + 1)];
        let centre = &s[y * w..(y + 1) * w];
        let window = neighbours.map(|r| r.map(|r| &r[cols.start..cols.end]));
        let ResponseRows { out, a, b, c } = self;
        match d.channel {
            CrfhChannel::L | CrfhChannel::C1 | CrfhChannel::C2 => {
                out.copy_from_slice(&centre[cols.start..cols.end]);
            }
            CrfhChannel::Lx => along_x(out, scaled(D1, t.sqrt()), centre, cols),
            CrfhChannel::Lxx => along_x(out, scaled(D2, t), centre, cols),
            CrfhChannel::Ly => along_y(out, scaled(D1, t.sqrt()), window),
            CrfhChannel::Lyy => along_y(out, scaled(D2, t), window),
            CrfhChannel::Lxy => lxy(out, [a, b, c], neighbours, cols, t),
            CrfhChannel::Lw => {
                along_x(a, scaled(D1, t.sqrt()), centre, cols);
                along_y(b, scaled(D1, t.sqrt()), window);
                for ((o, &a), &b) in out.iter_mut().zip(a.iter()).zip(b.iter()) {
                    *o = (a * a + b * b).sqrt();
                }
            }
            CrfhChannel::Lap => {
                along_x(a, scaled(D2, t), centre, cols);
                along_y(b, scaled(D2, t), window);
                for ((o, &a), &b) in out.iter_mut().zip(a.iter()).zip(b.iter()) {
                    *o = a + b;
                }
            }
            CrfhChannel::Det => {
                // Lxy first (it uses all three buffers), kept in `out`.
                lxy(out, [&mut *a, &mut *b, &mut *c], neighbours, cols, t);
                along_x(a, scaled(D2, t), centre, cols);
                along_y(b, scaled(D2, t), window);
                for ((o, &a), &b) in out.iter_mut().zip(a.iter()).zip(b.iter()) {
                    let c = *o;
                    *o = a * b - c * c;
                }
            }
        }
        out
    }
}

/// The 3-tap correlation along y of the rows above, at and below (`None` outside the image):
/// the sum starts from zero and skips the missing rows, as zero padding would add nothing.
fn along_y(out: &mut [f64], k: [f64; 3], rows: [Option<&[f64]>; 3]) {
    out.fill(0.0);
    for (&k, r) in k.iter().zip(rows) {
        if let Some(r) = r {
            for (o, &v) in out.iter_mut().zip(r) {
                *o += k * v;
            }
        }
    }
}

/// `Lxy` at a row: the x-derivative (unscaled) of the rows above, at and below
/// (`neighbours`, `None` outside the image), then their y-derivative scaled by t.
fn lxy(
    out: &mut [f64],
    mut dx: [&mut Vec<f64>; 3],
    neighbours: [Option<&[f64]>; 3],
    cols: &std::ops::Range<usize>,
    t: f64,
) {
    for (buf, r) in dx.iter_mut().zip(neighbours) {
        if let Some(r) = r {
            along_x(buf, D1, r, cols);
        }
    }
    let rows = [0, 1, 2].map(|i| neighbours[i].map(|_| &dx[i][..]));
    along_y(out, [D1[0] * t, D1[1] * t, D1[2] * t], rows);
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
/// thousands of pixels, so this sorts far fewer keys than the pixels. The table starts small
/// (it stays in cache) and doubles when half full; keys and counts sit side by side, one
/// cache line per probe.
fn hashed_counts(indices: &[u64]) -> Vec<(u64, f64)> {
    const EMPTY: u64 = u64::MAX;
    const FIRST_CAPACITY: usize = 4096;
    let hash = |key: u64, shift: u32| (key.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> shift) as usize;
    let mut capacity = FIRST_CAPACITY;
    let mut table = vec![(EMPTY, 0u32); capacity];
    let mut used = 0usize;
    for &i in indices {
        if 2 * (used + 1) > capacity {
            capacity *= 2;
            let shift = 64 - capacity.trailing_zeros();
            let old = std::mem::replace(&mut table, vec![(EMPTY, 0u32); capacity]);
            for (key, count) in old.into_iter().filter(|e| e.0 != EMPTY) {
                let mut slot = hash(key, shift);
                while table[slot].0 != EMPTY {
                    slot = (slot + 1) & (capacity - 1);
                }
                table[slot] = (key, count);
            }
        }
        let shift = 64 - capacity.trailing_zeros();
        let mut slot = hash(i, shift);
        loop {
            let entry = &mut table[slot];
            if entry.0 == i {
                entry.1 += 1;
                break;
            }
            if entry.0 == EMPTY {
                *entry = (i, 1);
                used += 1;
                break;
            }
            slot = (slot + 1) & (capacity - 1);
        }
    }
    let mut out: Vec<(u64, f64)> = table
        .into_iter()
        .filter(|e| e.0 != EMPTY)
        .map(|(k, c)| (k, c as f64))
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
        // Enough distinct cells to make the hash table grow several times.
        let many: Vec<u64> = (0..60_000).map(|_| g.below(20_000) as u64 * 7919).collect();
        let hashed = count_cells(many.clone(), 1 << 30);
        let mut sorted = many.clone();
        sorted.sort_unstable();
        assert!(hashed.len() > 10_000);
        assert_eq!(hashed, count_cells(sorted, 1 << 40));
        assert_eq!(hashed.iter().map(|c| c.1).sum::<f64>(), 60_000.0);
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

    #[test]
    fn check_refuses_what_parse_would_have_refused() {
        let p = CrfhParams::parse("Lxx(8,28)+Lyy(2,28)").unwrap();
        p.check().unwrap();
        let mut empty = p.clone();
        empty.dimensions.clear();
        let mut no_bins = p.clone();
        no_bins.dimensions[0].bins = 0;
        let mut nan = p.clone();
        nan.dimensions[1].scale = f64::NAN;
        let mut huge = p.clone();
        huge.dimensions[0].bins = usize::MAX;
        huge.dimensions[1].bins = usize::MAX;
        let mut inf_min = p.clone();
        inf_min.min_value = Some(f64::INFINITY);
        for bad in [empty, no_bins, nan, huge.clone(), inf_min] {
            assert!(bad.check().is_err(), "{bad:?}");
        }
        assert_eq!(huge.cells(), u64::MAX);
    }
}
