//! The 8-bit greyscale image every placekit descriptor reads.
//!
//! A concrete, contiguous, row-major buffer with a fallible constructor (kornia-rs style):
//! no generic pixel type, no strides.

use crate::error::{Error, Result};

/// A row-major 8-bit greyscale image.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GrayImage {
    width: usize,
    height: usize,
    data: Vec<u8>,
}

impl GrayImage {
    /// Wraps `data` (row-major, `width * height` bytes) as an image.
    ///
    /// Fails when the buffer length does not match or a side is zero.
    pub fn new(width: usize, height: usize, data: Vec<u8>) -> Result<Self> {
        if width == 0 || height == 0 {
            return Err(Error::InvalidData(format!(
                "image of {width}x{height} pixels: both sides must be at least 1"
            )));
        }
        if width.checked_mul(height) != Some(data.len()) {
            return Err(Error::InvalidData(format!(
                "image of {width}x{height} pixels needs {} bytes, got {}",
                width.saturating_mul(height),
                data.len()
            )));
        }
        Ok(GrayImage {
            width,
            height,
            data,
        })
    }

    /// An image filled by `f(x, y)`.
    pub fn from_fn(
        width: usize,
        height: usize,
        mut f: impl FnMut(usize, usize) -> u8,
    ) -> Result<Self> {
        let mut data = Vec::with_capacity(width.saturating_mul(height));
        for y in 0..height {
            for x in 0..width {
                data.push(f(x, y));
            }
        }
        GrayImage::new(width, height, data)
    }

    /// A deterministic test pattern (checkerboard of 37x23 cells, a horizontal ramp, noise from
    /// `seed`) for benchmarks and tests that need a realistic mix of edges and flat areas.
    pub fn test_pattern(width: usize, height: usize, seed: u64) -> Result<Self> {
        let mut g = crate::rng::SplitMix64::new(seed);
        let w = width.max(1) as u64;
        GrayImage::from_fn(width, height, |x, y| {
            let structure = ((x / 37 + y / 23) % 2) as u64 * 90 + (x as u64 * 255 / w) / 3;
            (structure + g.below(30) as u64).min(255) as u8
        })
    }

    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The pixels, row-major.
    pub fn as_slice(&self) -> &[u8] {
        &self.data
    }

    /// Row `y` (panics if `y >= height`, an internal invariant, never user input).
    pub fn row(&self, y: usize) -> &[u8] {
        &self.data[y * self.width..(y + 1) * self.width]
    }

    /// The pixel at (`x`, `y`).
    pub fn get(&self, x: usize, y: usize) -> u8 {
        self.data[y * self.width + x]
    }

    /// Consumes the image, returning its buffer.
    pub fn into_vec(self) -> Vec<u8> {
        self.data
    }

    /// The image mirrored left to right.
    pub fn mirrored(&self) -> GrayImage {
        GrayImage {
            data: mirror_rows(&self.data, self.width, 1),
            ..*self
        }
    }
}

/// Row-major interleaved pixels of `channels` bytes, each row reversed pixel by pixel.
fn mirror_rows(data: &[u8], width: usize, channels: usize) -> Vec<u8> {
    data.chunks_exact(width * channels)
        .flat_map(|row| row.chunks_exact(channels).rev().flatten().copied())
        .collect()
}

/// A row-major 8-bit RGB image (interleaved R, G, B).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RgbImage {
    width: usize,
    height: usize,
    data: Vec<u8>,
}

impl RgbImage {
    /// Wraps `data` (row-major, `3 * width * height` bytes) as an image.
    pub fn new(width: usize, height: usize, data: Vec<u8>) -> Result<Self> {
        if width == 0
            || height == 0
            || width.checked_mul(height).and_then(|n| n.checked_mul(3)) != Some(data.len())
        {
            return Err(Error::InvalidData(format!(
                "RGB image of {width}x{height} pixels cannot hold {} bytes",
                data.len()
            )));
        }
        Ok(RgbImage {
            width,
            height,
            data,
        })
    }

    /// A grey image seen as RGB (R = G = B).
    pub fn from_gray(g: &GrayImage) -> Self {
        RgbImage {
            width: g.width(),
            height: g.height(),
            data: g.as_slice().iter().flat_map(|&v| [v, v, v]).collect(),
        }
    }

    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The interleaved bytes.
    pub fn as_slice(&self) -> &[u8] {
        &self.data
    }

    /// The image mirrored left to right.
    pub fn mirrored(&self) -> RgbImage {
        RgbImage {
            data: mirror_rows(&self.data, self.width, 3),
            ..*self
        }
    }

    /// Channel `c` (0 = R, 1 = G, 2 = B) as a plane.
    pub fn channel(&self, c: usize) -> Vec<u8> {
        self.data.iter().skip(c).step_by(3).copied().collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mirroring_reverses_rows_and_twice_is_identity() {
        let g = GrayImage::new(3, 2, vec![1, 2, 3, 4, 5, 6]).unwrap();
        assert_eq!(g.mirrored().as_slice(), &[3, 2, 1, 6, 5, 4]);
        assert_eq!(g.mirrored().mirrored(), g);
        let c = RgbImage::new(2, 1, vec![1, 2, 3, 4, 5, 6]).unwrap();
        assert_eq!(c.mirrored().as_slice(), &[4, 5, 6, 1, 2, 3]);
    }

    #[test]
    fn constructor_checks_length_and_sides() {
        assert!(GrayImage::new(2, 2, vec![0; 4]).is_ok());
        assert!(GrayImage::new(2, 2, vec![0; 3]).is_err());
        assert!(GrayImage::new(0, 2, vec![]).is_err());
        assert!(GrayImage::new(usize::MAX, 2, vec![]).is_err());
    }

    #[test]
    fn from_fn_is_row_major() {
        let img = GrayImage::from_fn(3, 2, |x, y| (10 * y + x) as u8).unwrap();
        assert_eq!(img.as_slice(), &[0, 1, 2, 10, 11, 12]);
        assert_eq!(img.get(2, 1), 12);
        assert_eq!(img.row(1), &[10, 11, 12]);
    }
}
