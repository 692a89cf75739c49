//! Spatial-pyramid CENTRIST (Wu & Rehg, "CENTRIST: A Visual Descriptor for Scene
//! Categorization", PAMI 2011, Sec. 4.3): census-transform histograms over the blocks of a
//! spatial pyramid, with the shifted blocks of that paper.
//!
//! Level l splits the image into 2^l x 2^l blocks, and adds the (2^l - 1)² blocks of the same
//! size shifted by half a block (they straddle the block corners). With three levels:
//! 1 + (4 + 1) + (16 + 9) = 31 blocks. The census codes are counted once, on a grid of
//! 2^L x 2^L cells (half the finest block), and every block sums its cells, so the cost is one
//! CENTRIST pass whatever the number of blocks. Each block's histogram is normalised to sum 1
//! (after dropping the bins 0 and 255 when asked: the journal paper drops them, they mostly
//! count flat regions). The census runs on the intensity image by default (the journal
//! paper's CENTRIST; the VPC paper's Sobel variant is an option).
//!
//! Blocks are ordered by level, then the regular blocks row-major, then the shifted ones
//! row-major.

use placekit_core::{Error, GrayImage, Result};
use serde::{Deserialize, Serialize};

use crate::centrist::{census_bins, CentristExtractor, CentristParams, CENSUS_CODES};

/// Spatial-pyramid CENTRIST settings.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct PyramidParams {
    /// Pyramid levels (1..=4). By default, 3 (levels 0, 1, 2: 31 blocks).
    pub levels: usize,
    /// Census of the Sobel gradient image instead of the intensity. By default, off.
    pub sobel: bool,
    /// Drop bins 0 and 255. By default, on (the journal paper).
    pub drop_extremes: bool,
}

impl Default for PyramidParams {
    fn default() -> Self {
        PyramidParams {
            levels: 3,
            sobel: false,
            drop_extremes: true,
        }
    }
}

impl PyramidParams {
    /// Checks the settings.
    pub fn check(&self) -> Result<()> {
        if !(1..=4).contains(&self.levels) {
            return Err(Error::param(
                "levels",
                format!("{} pyramid levels; use 1..=4", self.levels),
            ));
        }
        Ok(())
    }

    /// Bins per block: 256, or 254 without the extremes.
    pub fn bins(&self) -> usize {
        census_bins(self.drop_extremes)
    }

    /// The number of blocks: Σ_l 4^l + (2^l - 1)².
    pub fn blocks(&self) -> usize {
        (0..self.levels)
            .map(|l| {
                let s = 1usize << l;
                s * s + (s - 1) * (s - 1)
            })
            .sum()
    }

    /// Descriptor length: blocks x bins.
    pub fn len(&self) -> usize {
        self.blocks() * self.bins()
    }

    /// Always false (there is at least one block of at least 254 bins).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Each block as (first cell column, first cell row, side in cells) on the 2^L grid.
    fn layout(&self) -> Vec<(usize, usize, usize)> {
        let cells = 1usize << self.levels;
        let mut out = Vec::new();
        for l in 0..self.levels {
            let per_side = 1usize << l;
            let side = cells / per_side;
            for r in 0..per_side {
                for c in 0..per_side {
                    out.push((c * side, r * side, side));
                }
            }
            for r in 0..per_side - 1 {
                for c in 0..per_side - 1 {
                    out.push((c * side + side / 2, r * side + side / 2, side));
                }
            }
        }
        out
    }
}

/// Computes spatial-pyramid CENTRIST, reusing its scratch between images.
#[derive(Clone, Debug)]
pub struct PyramidExtractor {
    params: PyramidParams,
    cells: CentristExtractor,
    layout: Vec<(usize, usize, usize)>,
}

impl PyramidExtractor {
    /// An extractor with the given settings.
    pub fn new(params: PyramidParams) -> Result<Self> {
        params.check()?;
        let cells = CentristExtractor::new(CentristParams {
            sobel: params.sobel,
            grid: 1 << params.levels,
            drop_extremes: false,
        })?;
        let layout = params.layout();
        Ok(PyramidExtractor {
            params,
            cells,
            layout,
        })
    }

    /// The settings.
    pub fn params(&self) -> &PyramidParams {
        &self.params
    }

    /// The descriptor: blocks x bins, each block summing to 1 (or all zeros when a flat block
    /// holds only the dropped codes 0 and 255).
    pub fn describe(&mut self, img: &GrayImage) -> Result<Vec<f32>> {
        let grid = 1usize << self.params.levels;
        let counts = self.cells.count(img)?;
        let (lo, hi) = if self.params.drop_extremes {
            (1, CENSUS_CODES - 1)
        } else {
            (0, CENSUS_CODES)
        };
        let mut out = Vec::with_capacity(self.params.len());
        let mut block = [0u64; CENSUS_CODES];
        for &(c0, r0, side) in &self.layout {
            block.iter_mut().for_each(|b| *b = 0);
            for r in r0..r0 + side {
                for c in c0..c0 + side {
                    let cell = &counts[(r * grid + c) * CENSUS_CODES..][..CENSUS_CODES];
                    block
                        .iter_mut()
                        .zip(cell)
                        .for_each(|(b, &n)| *b += n as u64);
                }
            }
            if block.iter().all(|&n| n == 0) {
                return Err(Error::InvalidData(format!(
                    "a {}x{} image leaves an empty pyramid block ({} levels)",
                    img.width(),
                    img.height(),
                    self.params.levels
                )));
            }
            // A flat block may have only the dropped codes: it stays all zeros.
            let total = block[lo..hi].iter().sum::<u64>().max(1);
            out.extend(
                block[lo..hi]
                    .iter()
                    .map(|&n| (n as f64 / total as f64) as f32),
            );
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thirty_one_blocks_that_sum_their_cells() {
        let p = PyramidParams::default();
        assert_eq!(p.blocks(), 31);
        assert_eq!(p.len(), 31 * 254);
        assert_eq!(
            PyramidParams {
                levels: 1,
                ..p.clone()
            }
            .blocks(),
            1
        );
        let img = GrayImage::test_pattern(96, 80, 3).unwrap();
        let mut ex = PyramidExtractor::new(PyramidParams {
            drop_extremes: false,
            ..p.clone()
        })
        .unwrap();
        let d = ex.describe(&img).unwrap();
        assert_eq!(d.len(), 31 * 256);
        for b in d.chunks_exact(256) {
            assert!((b.iter().sum::<f32>() - 1.0).abs() < 1e-5);
        }
        // Level 0 is the global CENTRIST of the intensity image.
        let mut global = CentristExtractor::new(CentristParams {
            sobel: false,
            grid: 1,
            drop_extremes: false,
        })
        .unwrap();
        let g = global.describe(&img).unwrap();
        for (a, b) in d[..256].iter().zip(g.window(0)) {
            assert!((a - b).abs() < 1e-6);
        }
        // The shifted level-1 block is the centre quarter: cells 2..6 of the 8x8 grid.
        let layout = p.layout();
        assert_eq!(layout[5], (2, 2, 4));
        assert_eq!(layout[6], (0, 0, 2));
        assert_eq!(layout[22], (1, 1, 2));
        assert_eq!(layout[30], (5, 5, 2));
        assert!(PyramidParams { levels: 0, ..p }.check().is_err());
    }
}
