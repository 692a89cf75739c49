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
/// With AVX2, 16 values at a time in explicit lanes (issue 30, item 6): the gradients in
/// 16-bit lanes, then `gx^2 + gy^2` as one multiply-add of each (gx, gy) pair; the last
/// `n % 16` values, and CPUs without AVX2, take [`sobel_row_scalar`] built for the CPU. The
/// values are the scalar kernel's (tested).
pub fn sobel_row(r0: &[u8], r1: &[u8], r2: &[u8], out: &mut [i32]) {
    #[cfg(target_arch = "x86_64")]
    if let Some(simd) = pulp::x86::V3::try_new() {
        let done = sobel_blocks_v3(simd, [r0, r1, r2], out);
        let rest = &mut out[done..];
        sobel_row_compiled(&r0[done..], &r1[done..], &r2[done..], rest);
        return;
    }
    sobel_row_compiled(r0, r1, r2, out)
}

/// [`sobel_row_scalar`], built also with AVX2 (see [`crate::census`] for why) and run in that
/// build when the CPU has it.
#[multiversion::multiversion(targets("x86_64+avx2+avx"))]
fn sobel_row_compiled(r0: &[u8], r1: &[u8], r2: &[u8], out: &mut [i32]) {
    sobel_row_scalar(r0, r1, r2, out)
}

/// The first `16 * (out.len() / 16)` values of [`sobel_row`] in AVX2 lanes; how many it
/// wrote.
#[cfg(target_arch = "x86_64")]
fn sobel_blocks_v3(simd: pulp::x86::V3, rows: [&[u8]; 3], out: &mut [i32]) -> usize {
    use core::arch::x86_64::__m256i;
    use pulp::{cast, u8x16};

    struct Kernel<'a> {
        simd: pulp::x86::V3,
        rows: [&'a [u8]; 3],
        out: &'a mut [i32],
    }

    impl pulp::NullaryFnOnce for Kernel<'_> {
        type Output = usize;

        // Inlined into the AVX2 function `vectorize` makes, so that the intrinsics are too.
        #[inline(always)]
        fn call(self) -> usize {
            let Kernel { simd, rows, out } = self;
            let avx = simd.avx2;
            let blocks = out.len() / 16;
            let n = blocks * 16;
            let [r0, r1, r2] = rows.map(|r| &r[..n + 2]);
            // Sixteen pixels widened to 16-bit lanes.
            let load = |row: &[u8], at: usize| -> __m256i {
                let bytes: [u8; 16] = row[at..at + 16].try_into().unwrap_or_default();
                cast(simd.convert_u8x16_to_i16x16(cast::<[u8; 16], u8x16>(bytes)))
            };
            let add = |a, b| avx._mm256_add_epi16(a, b);
            for (b, values) in out[..n].chunks_exact_mut(16).enumerate() {
                let at = 16 * b;
                let (a0, a1, a2) = (load(r0, at), load(r0, at + 1), load(r0, at + 2));
                let (b0, b2) = (load(r1, at), load(r1, at + 2));
                let (c0, c1, c2) = (load(r2, at), load(r2, at + 1), load(r2, at + 2));
                // |gx|, |gy| <= 4 * 255: exact in 16 bits, as in the scalar kernel.
                let right = add(add(a2, c2), add(b2, b2));
                let left = add(add(a0, c0), add(b0, b0));
                let down = add(add(c0, c2), add(c1, c1));
                let up = add(add(a0, a2), add(a1, a1));
                let gx = avx._mm256_sub_epi16(right, left);
                let gy = avx._mm256_sub_epi16(down, up);
                // Quadwords (0 2 | 1 3): the in-lane unpacks then give pixels 0-7 and 8-15
                // in order, each as a (gx, gy) pair of 16-bit lanes.
                let gx = avx._mm256_permute4x64_epi64::<0b11_01_10_00>(gx);
                let gy = avx._mm256_permute4x64_epi64::<0b11_01_10_00>(gy);
                let low = avx._mm256_unpacklo_epi16(gx, gy);
                let high = avx._mm256_unpackhi_epi16(gx, gy);
                let squares: [i32; 16] = cast([
                    avx._mm256_madd_epi16(low, low),
                    avx._mm256_madd_epi16(high, high),
                ]);
                values.copy_from_slice(&squares);
            }
            n
        }
    }

    simd.vectorize(Kernel { simd, rows, out })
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

    #[test]
    fn the_lanes_match_the_scalar_kernel_on_extreme_edges() {
        // On a CPU with AVX2 and FMA (every x86-64-v3 one) the lanes run, not the scalar code.
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            assert!(pulp::x86::V3::try_new().is_some());
        }
        // Steps and stripes of 0 and 255 in every direction and phase, rows long enough for
        // the 16-value blocks and their tails: the largest |gx| and |gy| of either sign.
        for n in [18usize, 34, 35, 50, 100] {
            for pattern in 0..8u32 {
                let row = |r: u32| -> Vec<u8> {
                    (0..n as u32)
                        .map(|x| match pattern {
                            0 => (r == 2) as u8 * 255,
                            1 => (r == 0) as u8 * 255,
                            2 => ((x + r) % 2) as u8 * 255,
                            3 => ((x / 3 + r) % 2) as u8 * 255,
                            4 => (x % 2 == 0) as u8 * 255,
                            5 => ((x * 7 + r * 13) % 5 < 2) as u8 * 255,
                            6 => (x * 37 + r * 101) as u8,
                            _ => 255 - (x >= n as u32 / 2) as u8 * 255,
                        })
                        .collect()
                };
                let rows = [row(0), row(1), row(2)];
                let (mut lanes, mut scalar) = (vec![0i32; n - 2], vec![0i32; n - 2]);
                sobel_row(&rows[0], &rows[1], &rows[2], &mut lanes);
                sobel_row_scalar(&rows[0], &rows[1], &rows[2], &mut scalar);
                assert_eq!(lanes, scalar, "{n} values, pattern {pattern}");
            }
        }
    }
}
