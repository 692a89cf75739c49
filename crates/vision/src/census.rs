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

impl CensusValue for i32 {
    #[inline(always)]
    fn census_code(c: i32, n: [i32; 8]) -> u8 {
        // `c >= v` is `!(v > c)`: one compare per neighbour gives an all-ones lane where the
        // bit is 0; the bits are masked in and the code complemented once.
        let mut unset = 0i32;
        for (k, &v) in n.iter().enumerate() {
            unset |= -((v > c) as i32) & (1 << (7 - k));
        }
        (!unset) as u8
    }
}

/// Census codes of the centre row `r1`: `out[i]` is the code of column `i + 1`;
/// `out.len()` must be `r1.len() - 2`. Runs the AVX2 build of [`census_row_scalar`] when the
/// CPU has it.
///
/// The row kernels (this one, the Sobel rows of [`crate::sobel::sobel_row`], the taps of
/// [`crate::circular_filter`], the gains and line placement of [`crate::fft2`], the magnitude
/// sums of [`crate::gist`]) are written once, as plain scalar Rust (`#[inline(always)]`
/// `*_scalar` bodies); the two hottest, [`census_row_i32`] and `sobel_row`, also have explicit
/// AVX2 lanes in front of them, tested against these bodies. Built for baseline x86-64 (SSE2) they vectorise poorly: SSE2 has no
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

/// [`census_row`] of 32-bit values (the squared Sobel magnitudes of CENTRIST), 32 codes at
/// a time in AVX2 lanes when the CPU has it (issue 30, item 6): per neighbour, four 8-lane
/// compares `v > c` masked with the neighbour's bit and or-ed into 32-bit lanes, then the
/// complement packed to bytes once per 32 codes. The codes are [`census_row_scalar`]'s
/// (tested); the last `n % 32` codes, and CPUs without AVX2, take [`census_row`].
pub fn census_row_i32(r0: &[i32], r1: &[i32], r2: &[i32], out: &mut [u8]) {
    #[cfg(target_arch = "x86_64")]
    if let Some(simd) = pulp::x86::V3::try_new() {
        let done = census_blocks_v3(simd, [r0, r1, r2], out);
        let rest = &mut out[done..];
        census_row(&r0[done..], &r1[done..], &r2[done..], rest);
        return;
    }
    census_row(r0, r1, r2, out)
}

/// The codes of the first `32 * (out.len() / 32)` pixels of [`census_row_i32`] in AVX2
/// lanes; how many it wrote.
#[cfg(target_arch = "x86_64")]
fn census_blocks_v3(simd: pulp::x86::V3, rows: [&[i32]; 3], out: &mut [u8]) -> usize {
    use pulp::{cast, i32x8, u8x32};

    struct Kernel<'a> {
        simd: pulp::x86::V3,
        rows: [&'a [i32]; 3],
        out: &'a mut [u8],
    }

    impl pulp::NullaryFnOnce for Kernel<'_> {
        type Output = usize;

        // Inlined into the AVX2 function `vectorize` makes, so that the intrinsics are too.
        #[inline(always)]
        fn call(self) -> usize {
            let Kernel { simd, rows, out } = self;
            let blocks = out.len() / 32;
            let n = blocks * 32;
            let [r0, r1, r2] = rows.map(|r| &r[..n + 2]);
            // The neighbours in reading order (row, column offset): bit 7 - k for the k-th.
            let neighbours: [(&[i32], usize); 8] = [
                (r0, 0),
                (r0, 1),
                (r0, 2),
                (r1, 0),
                (r1, 2),
                (r2, 0),
                (r2, 1),
                (r2, 2),
            ];
            let load = |row: &[i32], at: usize| -> i32x8 {
                let lanes: [i32; 8] = row[at..at + 8].try_into().unwrap_or_default();
                cast(lanes)
            };
            let ones = simd.splat_i32x8(0xFF);
            // packs interleave 128-bit halves: dwords (a0 b0 c0 d0 a1 b1 c1 d1) of the four
            // groups of eight codes go back to (a0 a1 b0 b1 c0 c1 d0 d1).
            let order: i32x8 = cast([0i32, 4, 1, 5, 2, 6, 3, 7]);
            for (b, codes) in out[..n].chunks_exact_mut(32).enumerate() {
                let at = 32 * b;
                let centre: [i32x8; 4] = std::array::from_fn(|g| load(r1, at + 1 + 8 * g));
                let mut unset = [simd.splat_i32x8(0); 4];
                for (k, &(row, dx)) in neighbours.iter().enumerate() {
                    let bit = simd.splat_i32x8(1 << (7 - k));
                    for g in 0..4 {
                        let greater = simd.cmp_gt_i32x8(load(row, at + dx + 8 * g), centre[g]);
                        let masked = simd.and_i32x8(cast(greater), bit);
                        unset[g] = simd.or_i32x8(unset[g], masked);
                    }
                }
                let code = unset.map(|u| simd.xor_i32x8(u, ones));
                let low = simd.pack_with_signed_saturation_i32x8(code[0], code[1]);
                let high = simd.pack_with_signed_saturation_i32x8(code[2], code[3]);
                let bytes: u8x32 = simd.pack_with_unsigned_saturation_i16x16(low, high);
                let bytes = simd
                    .avx2
                    ._mm256_permutevar8x32_epi32(cast(bytes), cast(order));
                let bytes: [u8; 32] = cast(bytes);
                codes.copy_from_slice(&bytes);
            }
            n
        }
    }

    simd.vectorize(Kernel { simd, rows, out })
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
        for n in [3usize, 4, 17, 18, 19, 33, 34, 64, 333, 1282] {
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
    fn the_avx2_census_of_i32_rows_matches_the_scalar_kernel() {
        // On a CPU with AVX2 and FMA (every x86-64-v3 one) the lanes run, not the scalar code.
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            assert!(pulp::x86::V3::try_new().is_some());
        }
        let mut g = placekit_core::SplitMix64::new(30);
        for n in [3usize, 33, 34, 35, 66, 97, 130, 1278, 1282] {
            for spread in [3u64, 1 << 21, 1 << 32] {
                let rows: Vec<Vec<i32>> = (0..3)
                    .map(|_| {
                        (0..n)
                            .map(|_| match g.below(10) {
                                0 => i32::MIN,
                                1 => i32::MAX,
                                _ => (g.next_u64() % spread) as i64 as i32,
                            })
                            .collect()
                    })
                    .collect();
                let (mut fast, mut oracle) = (vec![0u8; n - 2], vec![0u8; n - 2]);
                census_row_i32(&rows[0], &rows[1], &rows[2], &mut fast);
                census_row_scalar(&rows[0], &rows[1], &rows[2], &mut oracle);
                assert_eq!(fast, oracle, "{n} values, spread {spread}");
                // And by the definition: bit 7 - k set where the centre >= neighbour k.
                for (i, &code) in fast.iter().enumerate() {
                    let c = rows[1][i + 1];
                    let nb = [
                        rows[0][i],
                        rows[0][i + 1],
                        rows[0][i + 2],
                        rows[1][i],
                        rows[1][i + 2],
                        rows[2][i],
                        rows[2][i + 1],
                        rows[2][i + 2],
                    ];
                    for (k, &v) in nb.iter().enumerate() {
                        assert_eq!((code >> (7 - k)) & 1 == 1, c >= v, "pixel {i}, bit {k}");
                    }
                }
            }
        }
    }

    #[test]
    fn too_small_inputs_give_no_codes() {
        assert!(census_transform(2, 5, &[0u8; 10]).2.is_empty());
        assert!(census_transform(3, 3, &[0u8; 8]).2.is_empty());
    }
}
