//! Runtime CPU dispatch for the hot row kernels (Sobel, census).
//!
//! The kernels are written once, as plain scalar Rust (`#[inline(always)]` bodies in
//! [`crate::sobel`] and [`crate::census`]). Built for baseline x86-64 (SSE2) they vectorise
//! poorly: SSE2 has no 32-bit multiply-low and no unsigned 32-bit compare. Here the same
//! bodies are inlined into functions compiled with AVX2 enabled, so the same source
//! auto-vectorises to 8 x 32-bit (or 32 x 8-bit) lanes; they run only when the CPU reports
//! AVX2 at run time, and the baseline build runs otherwise (and on other architectures).
//! Results are identical by construction (the same integer operations) and the tests compare
//! both builds on random rows. This file holds placekit's only `unsafe`: the calls into the
//! AVX2 builds after the feature check.

use crate::census::CensusValue;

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

#[cfg(target_arch = "x86_64")]
mod avx2 {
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
