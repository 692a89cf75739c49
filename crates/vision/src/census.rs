//! The census transform (Zabih & Woodfill 1994) as CENTRIST uses it.
//!
//! Each pixel is compared with its eight neighbours; a bit is 1 where the centre is greater
//! than or equal to the neighbour (Wu et al. 2009, Eq. 1). The bits are read left to right, top
//! to bottom, the top-left neighbour being the most significant bit, so the paper's example
//!
//! ```text
//! 32 64 96
//! 32 64 96   ->  1 1 0 / 1 . 0 / 1 1 0  ->  (11010110)_2 = 214
//! 32 32 96
//! ```
//!
//! Only pixels whose full 3x3 neighbourhood is defined get a code.

/// Values the census transform compares.
pub trait CensusValue: Copy {
    /// The code of centre `c` against its neighbours in reading order (top-left first):
    /// bit 7 - k is set where `c >= neighbours[k]`.
    fn census_code(c: Self, neighbours: [Self; 8]) -> u8;
}

impl CensusValue for u8 {
    #[inline(always)]
    fn census_code(c: u8, n: [u8; 8]) -> u8 {
        // Byte lanes: `>=` compiles to max + compare-equal, 16 or 32 pixels at a time.
        let mut code = 0u8;
        for (k, &v) in n.iter().enumerate() {
            code |= ((c >= v) as u8) << (7 - k);
        }
        code
    }
}

/// Values must lie in [-2^30, 2^30) (squared Sobel magnitudes are below 2^21).
impl CensusValue for i32 {
    #[inline(always)]
    fn census_code(c: i32, n: [i32; 8]) -> u8 {
        // `c >= v` as the sign bit of `v - c - 1`: plain 32-bit lane arithmetic.
        let mut code = 0u32;
        for (k, &v) in n.iter().enumerate() {
            code |= (((v - c - 1) as u32) >> 31) << (7 - k);
        }
        code as u8
    }
}

/// Census codes of the centre row `r1`: `out[i]` is the code of column `i + 1`;
/// `out.len()` must be `r1.len() - 2`. Runs the AVX2 build of [`census_row_scalar`] when the
/// CPU has it.
///
/// The row kernels (this one, [`crate::sobel::sobel_row`], the taps of
/// [`crate::circular_filter`], the gains and line placement of [`crate::fft2`], the magnitude
/// sums of [`crate::gist`]) are written once, as plain scalar Rust (`#[inline(always)]`
/// `*_scalar` bodies). Built for baseline x86-64 (SSE2) they vectorise poorly: SSE2 has no
/// 32-bit multiply-low and no unsigned 32-bit compare, and its float lanes are half as wide.
/// Each is therefore also built with AVX2 where it is written (the `multiversion` crate),
/// so the same source auto-vectorises to 8 x 32-bit (or 32 x 8-bit) lanes, and the build
/// the CPU supports is picked at run time. Results are identical by construction: the same
/// integer operations, and for the float kernels the same IEEE operations in the same order
/// in each lane (FMA is not enabled, so nothing is fused); tests compare each dispatched
/// kernel with its scalar body built for the baseline.
#[multiversion::multiversion(targets("x86_64+avx2+avx"))]
pub fn census_row<T: CensusValue>(r0: &[T], r1: &[T], r2: &[T], out: &mut [u8]) {
    census_row_scalar(r0, r1, r2, out)
}

/// The scalar kernel behind [`census_row`] (the oracle of its dispatched builds).
#[inline(always)]
pub fn census_row_scalar<T: CensusValue>(r0: &[T], r1: &[T], r2: &[T], out: &mut [u8]) {
    let n = out.len();
    // Nine slices of exactly n values: indexing them by i < n needs no bounds check, which
    // lets the loop vectorise.
    let (a0, a1, a2) = (&r0[..n], &r0[1..n + 1], &r0[2..n + 2]);
    let (b0, c, b2) = (&r1[..n], &r1[1..n + 1], &r1[2..n + 2]);
    let (d0, d1, d2) = (&r2[..n], &r2[1..n + 1], &r2[2..n + 2]);
    for i in 0..n {
        out[i] = T::census_code(
            c[i],
            [a0[i], a1[i], a2[i], b0[i], b2[i], d0[i], d1[i], d2[i]],
        );
    }
}

/// The census transform of a row-major `width x height` array: `(width-2, height-2, codes)`,
/// code (i, j) belonging to input pixel (i+1, j+1). Empty for arrays under 3x3.
pub fn census_transform<T: CensusValue>(
    width: usize,
    height: usize,
    values: &[T],
) -> (usize, usize, Vec<u8>) {
    if width < 3 || height < 3 || values.len() != width * height {
        return (0, 0, Vec::new());
    }
    let (cw, ch) = (width - 2, height - 2);
    let mut out = vec![0u8; cw * ch];
    let row = |j: usize| &values[j * width..(j + 1) * width];
    for (j, o) in out.chunks_exact_mut(cw).enumerate() {
        census_row(row(j), row(j + 1), row(j + 2), o);
    }
    (cw, ch, out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_example_gives_214() {
        let patch: [u8; 9] = [32, 64, 96, 32, 64, 96, 32, 32, 96];
        let (w, h, codes) = census_transform(3, 3, &patch);
        assert_eq!((w, h), (1, 1));
        assert_eq!(codes, vec![214]);
    }

    #[test]
    fn bit_order_is_row_major_from_top_left() {
        // Only the top-left neighbour is smaller than the centre -> only the MSB is set.
        let mut patch = [200u8; 9];
        patch[4] = 100;
        patch[0] = 50;
        assert_eq!(census_transform(3, 3, &patch).2, vec![0b1000_0000]);
        // Only the bottom-right neighbour is smaller -> only the LSB.
        let mut patch = [200u8; 9];
        patch[4] = 100;
        patch[8] = 50;
        assert_eq!(census_transform(3, 3, &patch).2, vec![1]);
    }

    #[test]
    fn equality_sets_the_bit_and_works_on_i32() {
        assert_eq!(census_transform(3, 3, &[5i32; 9]).2, vec![255]);
        let rising: Vec<i32> = (0..9).collect();
        // Centre 4 >= 0,1,2,3 (the first four) and < 5,6,7,8.
        assert_eq!(census_transform(3, 3, &rising).2, vec![0b1111_0000]);
    }

    #[test]
    fn dispatched_kernels_match_the_scalar_build() {
        use crate::sobel::{sobel_row, sobel_row_scalar};
        let mut g = placekit_core::SplitMix64::new(99);
        for n in [3usize, 4, 17, 64, 333, 1282] {
            let rows: Vec<Vec<u8>> = (0..3)
                .map(|_| {
                    (0..n)
                        .map(|_| {
                            if g.below(4) == 0 {
                                128
                            } else {
                                g.below(256) as u8
                            }
                        })
                        .collect()
                })
                .collect();
            let (mut a, mut b) = (vec![0i32; n - 2], vec![0i32; n - 2]);
            sobel_row(&rows[0], &rows[1], &rows[2], &mut a);
            sobel_row_scalar(&rows[0], &rows[1], &rows[2], &mut b);
            assert_eq!(a, b);
            let (mut ca, mut cb) = (vec![0u8; n - 2], vec![0u8; n - 2]);
            census_row(&rows[0], &rows[1], &rows[2], &mut ca);
            census_row_scalar(&rows[0], &rows[1], &rows[2], &mut cb);
            assert_eq!(ca, cb);
            let wide: Vec<Vec<i32>> = rows
                .iter()
                .map(|r| r.iter().map(|&v| v as i32 * 8191).collect())
                .collect();
            census_row(&wide[0], &wide[1], &wide[2], &mut ca);
            census_row_scalar(&wide[0], &wide[1], &wide[2], &mut cb);
            assert_eq!(ca, cb);
        }
    }

    #[test]
    fn too_small_inputs_give_no_codes() {
        assert!(census_transform(2, 5, &[0u8; 10]).2.is_empty());
        assert!(census_transform(3, 3, &[0u8; 8]).2.is_empty());
    }
}
