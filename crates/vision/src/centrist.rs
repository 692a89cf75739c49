//! CENTRIST: census-transform histograms (Wu & Rehg, ICCV 2009; Wu, Christensen & Rehg,
//! IROS 2009, Sec. IV-A).
//!
//! The VPC system's "spatial CENTRIST": the image is divided evenly into a grid x grid array of
//! sub-windows (4 x 4 = 16 by default, Sec. IV-A; window edges at i*W/4 and i*H/4) and a
//! 256-bin histogram of census codes is taken in each, L1-normalised. The census transform is
//! applied to the Sobel gradient image by default (Sec. V-C); [`CentristParams::sobel`] turns
//! that off. [`CentristParams::drop_extremes`] removes bins 0 and 255 (254 bins remain), as the
//! CENTRIST journal paper (Wu & Rehg, PAMI 2011) does, since flat regions pile up there.
//!
//! Only pixels whose codes are fully defined are counted: with the Sobel step, a W x H image
//! has codes for x in 2..W-2, y in 2..H-2 (the gradient image loses one pixel on each side, the
//! census another); without it, for x in 1..W-1, y in 1..H-1. Each code is counted in the
//! window containing its pixel.
//!
//! [`CentristExtractor`] is the fast path: Sobel and census fused over a rolling three-row
//! buffer, scratch reused between frames. [`describe_reference`] composes the whole-image
//! [`sobel_magnitude_sq`] and [`census_transform`] and is the oracle the fast path is tested
//! against.

use placekit_core::{Error, GrayImage, Result};
use serde::{Deserialize, Serialize};

use crate::census::{census_row, census_row_i32, census_transform};
use crate::sobel::{sobel_magnitude_sq, sobel_row};

/// Number of census codes.
pub const CENSUS_CODES: usize = 256;

/// CENTRIST settings.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct CentristParams {
    /// Census of the Sobel gradient image (VPC, Sec. V-C). By default, enabled.
    pub sobel: bool,
    /// Sub-windows per side. By default, 4 (VPC, Sec. IV-A: 4 x 4 = 16 sub-windows).
    pub grid: usize,
    /// Drop bins 0 and 255 (CENTRIST journal paper). By default, disabled.
    pub drop_extremes: bool,
}

impl Default for CentristParams {
    fn default() -> Self {
        CentristParams {
            sobel: true,
            grid: 4,
            drop_extremes: false,
        }
    }
}

/// Checks a number of sub-windows per side (1..=64), shared by the grid descriptors.
pub fn check_grid(grid: usize) -> Result<()> {
    if grid == 0 || grid > 64 {
        return Err(Error::param(
            "grid",
            format!("{grid} sub-windows per side; use 1..=64"),
        ));
    }
    Ok(())
}

/// Census histogram length: 256, or 254 when bins 0 and 255 are dropped.
pub fn census_bins(drop_extremes: bool) -> usize {
    if drop_extremes {
        CENSUS_CODES - 2
    } else {
        CENSUS_CODES
    }
}

impl CentristParams {
    /// Checks the settings.
    pub fn check(&self) -> Result<()> {
        check_grid(self.grid)
    }

    /// Histogram length: 256, or 254 with `drop_extremes`.
    pub fn bins(&self) -> usize {
        census_bins(self.drop_extremes)
    }

    /// Number of sub-windows (grid^2).
    pub fn windows(&self) -> usize {
        self.grid * self.grid
    }
}

/// A spatial CENTRIST descriptor: one normalised histogram per sub-window, plus the global one.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpatialCentrist {
    grid: usize,
    bins: usize,
    /// windows x bins, row-major by window (window index = row * grid + column).
    values: Vec<f32>,
    /// The whole image's histogram, normalised.
    global: Vec<f32>,
}

impl SpatialCentrist {
    /// Per-window vectors built elsewhere (e.g. SIFT per sub-window): `grid² x bins` values
    /// row-major by window, and a whole-image vector of `bins`.
    pub fn from_parts(
        grid: usize,
        bins: usize,
        values: Vec<f32>,
        global: Vec<f32>,
    ) -> Result<Self> {
        if grid == 0 || bins == 0 || values.len() != grid * grid * bins || global.len() != bins {
            return Err(Error::InvalidData(format!(
                "{} window values and {} global values for a {grid}x{grid} grid of {bins}",
                values.len(),
                global.len()
            )));
        }
        Ok(SpatialCentrist {
            grid,
            bins,
            values,
            global,
        })
    }

    /// Number of sub-windows.
    pub fn windows(&self) -> usize {
        self.grid * self.grid
    }

    /// Bins per histogram.
    pub fn bins(&self) -> usize {
        self.bins
    }

    /// The histogram of sub-window `i` (row-major: `i = row * grid + column`).
    pub fn window(&self, i: usize) -> &[f32] {
        &self.values[i * self.bins..(i + 1) * self.bins]
    }

    /// All sub-window histograms concatenated (windows x bins).
    pub fn as_slice(&self) -> &[f32] {
        &self.values
    }

    /// The global CENTRIST: the histogram of the whole image.
    pub fn global(&self) -> &[f32] {
        &self.global
    }
}

/// Computes spatial CENTRIST descriptors, reusing its scratch buffers between images.
#[derive(Clone, Debug)]
pub struct CentristExtractor {
    params: CentristParams,
    grad: [Vec<i32>; 3],
    codes: Vec<u8>,
    /// PARTIALS interleaved histograms per window (windows x PARTIALS x 256).
    partial: Vec<u32>,
    /// Their sum (windows x 256).
    counts: Vec<u32>,
}

/// Interleaved partial histograms: consecutive equal codes (flat regions) then update
/// different counters instead of waiting on the previous increment of the same one.
const PARTIALS: usize = 4;

impl CentristExtractor {
    /// An extractor with the given settings.
    pub fn new(params: CentristParams) -> Result<Self> {
        params.check()?;
        let counts = vec![0; params.windows() * CENSUS_CODES];
        let partial = vec![0; params.windows() * PARTIALS * CENSUS_CODES];
        Ok(CentristExtractor {
            params,
            grad: [Vec::new(), Vec::new(), Vec::new()],
            codes: Vec::new(),
            partial,
            counts,
        })
    }

    /// The settings.
    pub fn params(&self) -> &CentristParams {
        &self.params
    }

    /// The descriptor of `img`.
    pub fn describe(&mut self, img: &GrayImage) -> Result<SpatialCentrist> {
        self.count(img)?;
        normalise(&self.params, &self.counts, img)
    }

    /// Raw census code counts per sub-window (windows x 256), for callers that normalise
    /// differently. Valid until the next call.
    pub fn count(&mut self, img: &GrayImage) -> Result<&[u32]> {
        let (w, h) = (img.width(), img.height());
        self.partial.iter_mut().for_each(|c| *c = 0);
        let margin = if self.params.sobel { 2 } else { 1 };
        if w < 2 * margin + 1 || h < 2 * margin + 1 {
            return Err(too_small(&self.params, img));
        }
        let grid = self.params.grid;
        let spans = column_spans(w, grid, margin);
        self.codes.resize(w - 2 * margin, 0);
        if self.params.sobel {
            for g in &mut self.grad {
                g.resize(w - 2, 0);
            }
            // Gradient rows 1 and 2 (input rows) prime the buffer; row y lives in grad[y % 3].
            for y in 1..3 {
                sobel_row(
                    img.row(y - 1),
                    img.row(y),
                    img.row(y + 1),
                    &mut self.grad[y % 3],
                );
            }
            for y in 2..h - 2 {
                let next = y + 1;
                sobel_row(
                    img.row(next - 1),
                    img.row(next),
                    img.row(next + 1),
                    &mut self.grad[next % 3],
                );
                census_row_i32(
                    &self.grad[(y - 1) % 3],
                    &self.grad[y % 3],
                    &self.grad[next % 3],
                    &mut self.codes,
                );
                accumulate_row(
                    &mut self.partial,
                    &self.codes,
                    &spans,
                    window_row(y, h, grid),
                    grid,
                );
            }
        } else {
            for y in 1..h - 1 {
                census_row(img.row(y - 1), img.row(y), img.row(y + 1), &mut self.codes);
                accumulate_row(
                    &mut self.partial,
                    &self.codes,
                    &spans,
                    window_row(y, h, grid),
                    grid,
                );
            }
        }
        for (win, out) in self.counts.chunks_exact_mut(CENSUS_CODES).enumerate() {
            let p =
                &self.partial[win * PARTIALS * CENSUS_CODES..(win + 1) * PARTIALS * CENSUS_CODES];
            for (code, o) in out.iter_mut().enumerate() {
                *o = (0..PARTIALS).map(|k| p[k * CENSUS_CODES + code]).sum();
            }
        }
        Ok(&self.counts)
    }
}

/// The descriptor computed the slow, obvious way: whole-image Sobel, whole-image census,
/// then per-pixel window lookup. The oracle for [`CentristExtractor`].
pub fn describe_reference(params: &CentristParams, img: &GrayImage) -> Result<SpatialCentrist> {
    params.check()?;
    let (w, h) = (img.width(), img.height());
    let (cw, ch, codes, offset) = if params.sobel {
        let (gw, gh, g) = sobel_magnitude_sq(img);
        let (cw, ch, c) = census_transform(gw, gh, &g);
        (cw, ch, c, 2)
    } else {
        let (cw, ch, c) = census_transform(w, h, img.as_slice());
        (cw, ch, c, 1)
    };
    let grid = params.grid;
    let mut counts = vec![0u32; params.windows() * CENSUS_CODES];
    for j in 0..ch {
        for i in 0..cw {
            let (x, y) = (i + offset, j + offset);
            let win = window_row(y, h, grid) * grid + window_col(x, w, grid);
            counts[win * CENSUS_CODES + codes[j * cw + i] as usize] += 1;
        }
    }
    normalise(params, &counts, img)
}

/// The sub-window row containing image row `y`: the largest r with r*H/grid <= y.
fn window_row(y: usize, h: usize, grid: usize) -> usize {
    window_col(y, h, grid)
}

fn window_col(x: usize, w: usize, grid: usize) -> usize {
    // Edges at floor(i * w / grid); find the last edge <= x.
    let mut c = (x * grid / w).min(grid - 1);
    while c + 1 < grid && (c + 1) * w / grid <= x {
        c += 1;
    }
    while c > 0 && c * w / grid > x {
        c -= 1;
    }
    c
}

/// For each window column, the range of code indices (`x - margin`) it covers.
fn column_spans(w: usize, grid: usize, margin: usize) -> Vec<(usize, usize)> {
    (0..grid)
        .map(|c| {
            let x0 = (c * w / grid).max(margin);
            let x1 = ((c + 1) * w / grid).min(w - margin);
            if x1 > x0 {
                (x0 - margin, x1 - margin)
            } else {
                (0, 0)
            }
        })
        .collect()
}

#[inline]
fn accumulate_row(
    partial: &mut [u32],
    codes: &[u8],
    spans: &[(usize, usize)],
    row: usize,
    grid: usize,
) {
    for (c, &(a, b)) in spans.iter().enumerate() {
        let base = (row * grid + c) * PARTIALS * CENSUS_CODES;
        let (h0, rest) = partial[base..base + PARTIALS * CENSUS_CODES].split_at_mut(CENSUS_CODES);
        let (h1, rest) = rest.split_at_mut(CENSUS_CODES);
        let (h2, h3) = rest.split_at_mut(CENSUS_CODES);
        let chunks = codes[a..b].chunks_exact(PARTIALS);
        let tail = chunks.remainder();
        for q in chunks {
            h0[q[0] as usize] += 1;
            h1[q[1] as usize] += 1;
            h2[q[2] as usize] += 1;
            h3[q[3] as usize] += 1;
        }
        for &code in tail {
            h0[code as usize] += 1;
        }
    }
}

fn too_small(params: &CentristParams, img: &GrayImage) -> Error {
    Error::InvalidData(format!(
        "image of {}x{} pixels is too small for CENTRIST on a {g}x{g} grid{}",
        img.width(),
        img.height(),
        if params.sobel {
            " of the Sobel image"
        } else {
            ""
        },
        g = params.grid
    ))
}

fn normalise(params: &CentristParams, counts: &[u32], img: &GrayImage) -> Result<SpatialCentrist> {
    let bins = params.bins();
    let (lo, hi) = if params.drop_extremes {
        (1, CENSUS_CODES - 1)
    } else {
        (0, CENSUS_CODES)
    };
    let windows = params.windows();
    let mut values = Vec::with_capacity(windows * bins);
    let mut global_counts = vec![0u64; bins];
    for win in 0..windows {
        let hist = &counts[win * CENSUS_CODES..(win + 1) * CENSUS_CODES];
        if hist.iter().all(|&c| c == 0) {
            return Err(too_small(params, img));
        }
        let kept = &hist[lo..hi];
        let total: u64 = kept.iter().map(|&c| c as u64).sum();
        // A window whose codes all fell in the dropped bins (a flat region) keeps a zero histogram.
        let scale = if total > 0 { 1.0 / total as f64 } else { 0.0 };
        values.extend(kept.iter().map(|&c| (c as f64 * scale) as f32));
        for (g, &c) in global_counts.iter_mut().zip(kept) {
            *g += c as u64;
        }
    }
    let total: u64 = global_counts.iter().sum();
    let scale = if total > 0 { 1.0 / total as f64 } else { 0.0 };
    let global = global_counts
        .iter()
        .map(|&c| (c as f64 * scale) as f32)
        .collect();
    Ok(SpatialCentrist {
        grid: params.grid,
        bins,
        values,
        global,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use placekit_core::SplitMix64;

    fn noise(w: usize, h: usize, seed: u64) -> GrayImage {
        let mut g = SplitMix64::new(seed);
        GrayImage::from_fn(w, h, |x, y| {
            // Smooth structure plus noise, with plenty of ties.
            (((x / 5 + y / 7) * 17) as u64 + g.below(40) as u64) as u8
        })
        .unwrap()
    }

    #[test]
    fn fused_path_matches_reference_on_many_sizes() {
        for &(w, h) in &[(12, 12), (13, 17), (64, 48), (101, 37), (320, 240)] {
            for sobel in [true, false] {
                for drop_extremes in [false, true] {
                    let p = CentristParams {
                        sobel,
                        grid: 4,
                        drop_extremes,
                    };
                    let img = noise(w, h, (w * h) as u64);
                    let fast = CentristExtractor::new(p.clone())
                        .unwrap()
                        .describe(&img)
                        .unwrap();
                    let slow = describe_reference(&p, &img).unwrap();
                    assert_eq!(fast, slow, "{w}x{h} sobel={sobel} drop={drop_extremes}");
                }
            }
        }
    }

    #[test]
    fn histograms_are_normalised_with_the_right_shape() {
        let img = noise(80, 60, 1);
        let d = CentristExtractor::new(CentristParams::default())
            .unwrap()
            .describe(&img)
            .unwrap();
        assert_eq!(d.windows(), 16);
        assert_eq!(d.bins(), 256);
        assert_eq!(d.as_slice().len(), 16 * 256);
        for i in 0..16 {
            let s: f32 = d.window(i).iter().sum();
            assert!((s - 1.0).abs() < 1e-5);
        }
        let s: f32 = d.global().iter().sum();
        assert!((s - 1.0).abs() < 1e-5);
    }

    #[test]
    fn counts_cover_exactly_the_defined_pixels() {
        let (w, h) = (50, 30);
        let img = noise(w, h, 2);
        let mut e = CentristExtractor::new(CentristParams::default()).unwrap();
        let total: u32 = e.count(&img).unwrap().iter().sum();
        assert_eq!(total as usize, (w - 4) * (h - 4));
        let mut e = CentristExtractor::new(CentristParams {
            sobel: false,
            ..CentristParams::default()
        })
        .unwrap();
        let total: u32 = e.count(&img).unwrap().iter().sum();
        assert_eq!(total as usize, (w - 2) * (h - 2));
    }

    #[test]
    fn window_edges_follow_integer_division() {
        // W = 10, grid 4: edges at 0, 2, 5, 7.
        let cols: Vec<usize> = (0..10).map(|x| window_col(x, 10, 4)).collect();
        assert_eq!(cols, vec![0, 0, 1, 1, 1, 2, 2, 3, 3, 3]);
    }

    #[test]
    fn flat_image_codes_are_all_255_and_drop_extremes_zeroes_them() {
        let img = GrayImage::from_fn(40, 40, |_, _| 9).unwrap();
        let d = CentristExtractor::new(CentristParams::default())
            .unwrap()
            .describe(&img)
            .unwrap();
        assert_eq!(d.window(5)[255], 1.0);
        let p = CentristParams {
            drop_extremes: true,
            ..CentristParams::default()
        };
        let d = CentristExtractor::new(p).unwrap().describe(&img).unwrap();
        assert_eq!(d.bins(), 254);
        assert!(d.as_slice().iter().all(|&v| v == 0.0));
    }

    #[test]
    fn too_small_images_and_bad_grids_are_errors() {
        let img = GrayImage::from_fn(6, 6, |x, _| x as u8).unwrap();
        assert!(CentristExtractor::new(CentristParams::default())
            .unwrap()
            .describe(&img)
            .is_err());
        assert!(CentristExtractor::new(CentristParams {
            grid: 0,
            ..CentristParams::default()
        })
        .is_err());
    }

    #[test]
    fn census_is_invariant_to_strictly_monotone_intensity_changes_without_sobel() {
        let img = GrayImage::from_fn(40, 30, |x, y| noise(40, 30, 3).get(x, y) / 2).unwrap();
        // v -> 2v + 1 is strictly increasing on 0..=127: every comparison keeps its outcome.
        let mapped = GrayImage::from_fn(40, 30, |x, y| 2 * img.get(x, y) + 1).unwrap();
        let p = CentristParams {
            sobel: false,
            ..CentristParams::default()
        };
        assert_eq!(
            describe_reference(&p, &img).unwrap(),
            describe_reference(&p, &mapped).unwrap()
        );
    }
}
