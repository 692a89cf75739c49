//! Sobel gradient magnitude, kept in integers.
//!
//! The VPC system computes CENTRIST on the Sobel gradient image rather than on the
//! intensities (Wu et al. 2009, Sec. V-C: "we first compute the Sobel gradients of the input
//! image"). The census transform only compares values, so any strictly increasing function of
//! the magnitude gives the same codes; placekit keeps gx^2 + gy^2 exactly as a `u32` (at most
//! 2 * 1020^2), which avoids a square root and the ties that rounding to 8 bits would create.
//!
//! The gradient is defined only where the full 3x3 neighbourhood exists: a W x H image gives a
//! (W-2) x (H-2) gradient image whose pixel (i, j) sits at (i+1, j+1) of the input.

use placekit_core::GrayImage;

/// Squared Sobel magnitude of the centre row `r1` given the rows above (`r0`) and below (`r2`).
///
/// `out[i]` is the value at input column `i + 1`; `out.len()` must be `r1.len() - 2`.
/// [`sobel_row_scalar`], built also with AVX2 (see [`crate::census`] for why) and run in that
/// build when the CPU has it.
#[multiversion::multiversion(targets("x86_64+avx2+avx"))]
pub fn sobel_row(r0: &[u8], r1: &[u8], r2: &[u8], out: &mut [i32]) {
    sobel_row_scalar(r0, r1, r2, out)
}

/// The scalar kernel behind [`sobel_row`] (the oracle of its dispatched builds).
#[inline(always)]
pub fn sobel_row_scalar(r0: &[u8], r1: &[u8], r2: &[u8], out: &mut [i32]) {
    let n = out.len();
    // Slices of exactly n values, so that indexing by i < n needs no bounds check.
    let (a0, a1, a2) = (&r0[..n], &r0[1..n + 1], &r0[2..n + 2]);
    let (b0, b2) = (&r1[..n], &r1[2..n + 2]);
    let (c0, c1, c2) = (&r2[..n], &r2[1..n + 1], &r2[2..n + 2]);
    for i in 0..n {
        // |gx|, |gy| <= 4 * 255 fit in i16 (twice the lanes of i32); the squares need i32.
        let (a0, a1, a2) = (a0[i] as i16, a1[i] as i16, a2[i] as i16);
        let (b0, b2) = (b0[i] as i16, b2[i] as i16);
        let (c0, c1, c2) = (c0[i] as i16, c1[i] as i16, c2[i] as i16);
        let gx = ((a2 + 2 * b2 + c2) - (a0 + 2 * b0 + c0)) as i32;
        let gy = ((c0 + 2 * c1 + c2) - (a0 + 2 * a1 + a2)) as i32;
        out[i] = gx * gx + gy * gy;
    }
}

/// The squared Sobel magnitude image: `(width - 2, height - 2, values)`, or an empty result
/// for images narrower or shorter than 3 pixels.
pub fn sobel_magnitude_sq(img: &GrayImage) -> (usize, usize, Vec<i32>) {
    let (w, h) = (img.width(), img.height());
    if w < 3 || h < 3 {
        return (0, 0, Vec::new());
    }
    let (gw, gh) = (w - 2, h - 2);
    let mut out = vec![0i32; gw * gh];
    for (j, row) in out.chunks_exact_mut(gw).enumerate() {
        sobel_row(img.row(j), img.row(j + 1), img.row(j + 2), row);
    }
    (gw, gh, out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vertical_edge_has_horizontal_gradient() {
        // Columns 0,0,255,255: the gradient at column 1 and 2 is gx = 4 * 255, gy = 0.
        let img = GrayImage::from_fn(4, 3, |x, _| if x >= 2 { 255 } else { 0 }).unwrap();
        let (gw, gh, g) = sobel_magnitude_sq(&img);
        assert_eq!((gw, gh), (2, 1));
        assert_eq!(g, vec![1020 * 1020, 1020 * 1020]);
    }

    #[test]
    fn constant_image_has_zero_gradient_and_tiny_images_are_empty() {
        let img = GrayImage::from_fn(5, 5, |_, _| 77).unwrap();
        assert!(sobel_magnitude_sq(&img).2.iter().all(|&v| v == 0));
        let tiny = GrayImage::from_fn(2, 9, |_, _| 0).unwrap();
        assert_eq!(sobel_magnitude_sq(&tiny).2.len(), 0);
    }

    #[test]
    fn maximal_gradient_fits() {
        // The largest possible magnitude: a corner of 255 against 0.
        let img = GrayImage::from_fn(3, 3, |x, y| if x == 2 || y == 2 { 255 } else { 0 }).unwrap();
        let (_, _, g) = sobel_magnitude_sq(&img);
        // gx = gy = 3 * 255: the magnitude is 2 * 765^2.
        assert_eq!(g[0], 2 * 765 * 765);
    }
}
