//! Runtime CPU dispatch for the hot row kernels (Sobel, census, GIST's prefilter taps and
//! magnitude sums, CRFH's scale space).
//!
//! The kernels are written once, as plain scalar Rust (`#[inline(always)]` bodies in
//! [`crate::sobel`], [`crate::census`], [`crate::circular_filter`] and [`crate::gist`]).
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

/// [`crate::fft2::multiply_real_scalar`], in its fastest build for this CPU.
#[inline]
pub fn multiply_real(
    dst: &mut [rustfft::num_complex::Complex32],
    src: &[rustfft::num_complex::Complex32],
    g: &[f32],
) {
    #[cfg(target_arch = "x86_64")]
    if avx2_available() {
        // SAFETY: as above.
        #[allow(unsafe_code)]
        return unsafe { avx2::multiply_real(dst, src, g) };
    }
    crate::fft2::multiply_real_scalar(dst, src, g)
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    #[target_feature(enable = "avx2")]
    pub fn multiply_real(
        dst: &mut [rustfft::num_complex::Complex32],
        src: &[rustfft::num_complex::Complex32],
        g: &[f32],
    ) {
        crate::fft2::multiply_real_scalar(dst, src, g)
    }

    use crate::circular_filter::Sample;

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
            let gains: Vec<f32> = (0..n).map(|_| f()).collect();
            let (mut za, mut zb) = (z.clone(), z.clone());
            multiply_real(&mut za, &z, &gains);
            crate::fft2::multiply_real_scalar(&mut zb, &z, &gains);
            assert_eq!(za, zb, "multiply, n = {n}");
            let (mut ma, mut mb) = (lines[0].clone(), lines[0].clone());
            add_magnitudes(&z, &mut ma);
            crate::gist::add_magnitudes_scalar(&z, &mut mb);
            assert_eq!(ma, mb, "magnitudes, n = {n}");
        }
    }
}
