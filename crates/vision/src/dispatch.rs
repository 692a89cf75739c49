//! Runtime CPU dispatch for the hot row kernels (Sobel, census, GIST's prefilter taps, gains,
//! line placement and magnitude sums, CRFH's scale space).
//!
//! The kernels are written once, as plain scalar Rust (`#[inline(always)]` bodies in
//! [`crate::sobel`], [`crate::census`], [`crate::circular_filter`], [`crate::fft2`] and
//! [`crate::gist`]).
//! Built for baseline x86-64 (SSE2) they vectorise poorly: SSE2 has no 32-bit multiply-low
//! and no unsigned 32-bit compare, and its float lanes are half as wide. Here the same
//! bodies are inlined into functions compiled with AVX2 enabled, so the same source
//! auto-vectorises to 8 x 32-bit (or 32 x 8-bit) lanes; they run only when the CPU reports
//! AVX2 at run time, and the baseline build runs otherwise (and on other architectures).
//! Results are identical by construction: the same integer operations, and for the float
//! kernels the same IEEE operations in the same order in each lane (FMA is not enabled, so
//! nothing is fused); the tests compare both builds. This file holds placekit's only `unsafe`: the calls into the
//! AVX2 builds after the feature check.

use crate::census::CensusValue;
use crate::circular_filter::Sample;

/// True when the AVX2 builds can be used on this CPU (checked once, cached by `std`).
#[inline]
pub fn avx2_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// [`crate::sobel::sobel_row_scalar`], in its fastest build for this CPU.
#[inline]
pub fn sobel_row(r0: &[u8], r1: &[u8], r2: &[u8], out: &mut [i32]) {
    #[cfg(target_arch = "x86_64")]
    if avx2_available() {
        // SAFETY: the function needs only AVX2, which the CPU was just checked to have.
        #[allow(unsafe_code)]
        return unsafe { avx2::sobel_row(r0, r1, r2, out) };
    }
    crate::sobel::sobel_row_scalar(r0, r1, r2, out)
}

/// [`crate::census::census_row_scalar`], in its fastest build for this CPU.
#[inline]
pub fn census_row<T: CensusValue>(r0: &[T], r1: &[T], r2: &[T], out: &mut [u8]) {
    #[cfg(target_arch = "x86_64")]
    if avx2_available() {
        // SAFETY: as above.
        #[allow(unsafe_code)]
        return unsafe { avx2::census_row(r0, r1, r2, out) };
    }
    crate::census::census_row_scalar(r0, r1, r2, out)
}

/// [`crate::circular_filter::symmetric_taps_scalar`], in its fastest build for this CPU.
#[inline]
pub fn symmetric_taps<'a, T: Sample>(
    dst: &mut [T],
    taps: &[T],
    centre: &[T],
    pair: impl Fn(usize) -> (&'a [T], &'a [T]),
) {
    #[cfg(target_arch = "x86_64")]
    if avx2_available() {
        // SAFETY: as above.
        #[allow(unsafe_code)]
        return unsafe { avx2::symmetric_taps(dst, taps, centre, pair) };
    }
    crate::circular_filter::symmetric_taps_scalar(dst, taps, centre, pair)
}

/// [`crate::gist::add_magnitudes_scalar`], in its fastest build for this CPU.
#[inline]
pub fn add_magnitudes(z: &[rustfft::num_complex::Complex32], acc: &mut [f32]) {
    #[cfg(target_arch = "x86_64")]
    if avx2_available() {
        // SAFETY: as above.
        #[allow(unsafe_code)]
        return unsafe { avx2::add_magnitudes(z, acc) };
    }
    crate::gist::add_magnitudes_scalar(z, acc)
}

/// [`crate::fft2::multiply_gains_scalar`], in its fastest build for this CPU.
#[inline]
pub fn multiply_gains(
    dst: &mut [rustfft::num_complex::Complex32],
    src: &[rustfft::num_complex::Complex32],
    g: &[rustfft::num_complex::Complex32],
) {
    #[cfg(target_arch = "x86_64")]
    if avx2_available() {
        // SAFETY: as above.
        #[allow(unsafe_code)]
        return unsafe { avx2::multiply_gains(dst, src, g) };
    }
    crate::fft2::multiply_gains_scalar(dst, src, g)
}

/// [`crate::fft2::place_lines_scalar`], in its fastest build for this CPU.
#[inline]
pub fn place_lines(
    work: &[rustfft::num_complex::Complex32],
    len: usize,
    lines: &[usize],
    y0: usize,
    chunk: &mut [rustfft::num_complex::Complex32],
    across: usize,
) {
    #[cfg(target_arch = "x86_64")]
    if avx2_available() {
        // SAFETY: as above.
        #[allow(unsafe_code)]
        return unsafe { avx2::place_lines(work, len, lines, y0, chunk, across) };
    }
    crate::fft2::place_lines_scalar(work, len, lines, y0, chunk, across)
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use crate::circular_filter::Sample;

    #[target_feature(enable = "avx2")]
    pub fn place_lines(
        work: &[rustfft::num_complex::Complex32],
        len: usize,
        lines: &[usize],
        y0: usize,
        chunk: &mut [rustfft::num_complex::Complex32],
        across: usize,
    ) {
        crate::fft2::place_lines_scalar(work, len, lines, y0, chunk, across)
    }

    #[target_feature(enable = "avx2")]
    pub fn multiply_gains(
        dst: &mut [rustfft::num_complex::Complex32],
        src: &[rustfft::num_complex::Complex32],
        g: &[rustfft::num_complex::Complex32],
    ) {
        crate::fft2::multiply_gains_scalar(dst, src, g)
    }

    #[target_feature(enable = "avx2")]
    pub fn symmetric_taps<'a, T: Sample>(
        dst: &mut [T],
        taps: &[T],
        centre: &[T],
        pair: impl Fn(usize) -> (&'a [T], &'a [T]),
    ) {
        crate::circular_filter::symmetric_taps_scalar(dst, taps, centre, pair)
    }

    #[target_feature(enable = "avx2")]
    pub fn add_magnitudes(z: &[rustfft::num_complex::Complex32], acc: &mut [f32]) {
        crate::gist::add_magnitudes_scalar(z, acc)
    }

    use crate::census::CensusValue;

    #[target_feature(enable = "avx2")]
    pub fn sobel_row(r0: &[u8], r1: &[u8], r2: &[u8], out: &mut [i32]) {
        crate::sobel::sobel_row_scalar(r0, r1, r2, out)
    }

    #[target_feature(enable = "avx2")]
    pub fn census_row<T: CensusValue>(r0: &[T], r1: &[T], r2: &[T], out: &mut [u8]) {
        crate::census::census_row_scalar(r0, r1, r2, out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rustfft::num_complex::Complex32;

    #[test]
    fn float_kernels_match_their_scalar_builds_bit_for_bit() {
        let mut g = placekit_core::SplitMix64::new(7);
        let mut f = || (g.next_f64() * 4.0 - 2.0) as f32;
        for n in [1usize, 7, 16, 17, 138, 266] {
            let lines: Vec<Vec<f32>> = (0..9).map(|_| (0..n).map(|_| f()).collect()).collect();
            let refs: Vec<&[f32]> = lines.iter().map(|l| l.as_slice()).collect();
            let taps = [0.4f32, 0.2, 0.07, 0.01, 0.001];
            let (mut a, mut b) = (vec![0f32; n], vec![0f32; n]);
            let pair = |t: usize| (refs[2 * t - 1], refs[2 * t]);
            symmetric_taps(&mut a, &taps, refs[0], pair);
            crate::circular_filter::symmetric_taps_scalar(&mut b, &taps, refs[0], pair);
            assert_eq!(a, b, "taps, n = {n}");
            let z: Vec<Complex32> = (0..n).map(|_| Complex32::new(f(), f())).collect();
            let gains: Vec<Complex32> = (0..n)
                .map(|_| {
                    let g = f();
                    Complex32::new(g, g)
                })
                .collect();
            let (mut za, mut zb) = (z.clone(), z.clone());
            multiply_gains(&mut za, &z, &gains);
            crate::fft2::multiply_gains_scalar(&mut zb, &z, &gains);
            assert_eq!(za, zb, "multiply, n = {n}");
            let (mut ma, mut mb) = (lines[0].clone(), lines[0].clone());
            add_magnitudes(&z, &mut ma);
            crate::gist::add_magnitudes_scalar(&z, &mut mb);
            assert_eq!(ma, mb, "magnitudes, n = {n}");
        }
    }

    #[test]
    fn placing_lines_matches_its_scalar_build() {
        // Kept lines with runs of four and single ones; chunks of 8 and of 3 rows.
        let (len, across) = (11usize, 19usize);
        let lines = [0usize, 1, 2, 3, 5, 8, 9, 10, 11, 15, 18];
        let work: Vec<Complex32> = (0..lines.len() * len)
            .map(|i| Complex32::new(i as f32, -(i as f32)))
            .collect();
        for (y0, rows) in [(0usize, 8usize), (8, 3)] {
            let mut a = vec![Complex32::new(0.5, 0.5); rows * across];
            let mut b = a.clone();
            place_lines(&work, len, &lines, y0, &mut a, across);
            crate::fft2::place_lines_scalar(&work, len, &lines, y0, &mut b, across);
            assert_eq!(a, b);
            for (r, row) in a.chunks_exact(across).enumerate() {
                for (i, &l) in lines.iter().enumerate() {
                    assert_eq!(row[l], work[i * len + y0 + r]);
                }
                assert_eq!(row[4], Complex32::new(0.5, 0.5), "other columns untouched");
            }
        }
    }
}
