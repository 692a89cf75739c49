//! The dense columns of [`super::sparse_index::SparseIndex`]: four of a query's dense cells
//! against every stored row at once.
//!
//! `out[r] += Σ_k t(v_k, s_kr) - t(0, s_kr)` over four cells `k`, where `s_kr` is row `r`'s
//! value in cell `k` (0 where the row does not hold it) and `t` the kernel's term (Pronobis et
//! al.'s χ² on composed receptive-field histograms, or the others of [`super::kernel`]). This
//! is most of a CRFH frame's kernel time: the cells of flat and weakly textured regions are in
//! most histograms.
//!
//! The terms are `f32` and the sums `f64`, so a loop the compiler vectorises runs at the `f64`
//! width, four lanes, and χ²'s division, the costliest step, fills half a 256-bit register. For
//! χ² on x86-64 with AVX2 the terms are computed here eight rows at a time (the `pulp` crate's
//! safe intrinsics) and widened four by four: every lane does the very operations of the
//! portable loop in the same order, so the sums are bit-identical to it (tested), whichever
//! path the CPU takes.

use multiversion::multiversion;

use super::kernel::Term;

/// `out[r] += (d_0r + d_1r) + (d_2r + d_3r)` with `d_kr = t(v_k, s_kr) as f64 - alone_kr as
/// f64`, for every row `r < out.len()` (`alone[k]` holds `t(0, s_kr)`; the caller subtracts
/// `t(v_k, 0)`, what a row without cell `k` adds, once for all rows).
pub(crate) fn add_dense_columns(
    term: Term,
    v: [f32; 4],
    s: [&[f32]; 4],
    alone: [&[f32]; 4],
    out: &mut [f64],
) {
    #[cfg(target_arch = "x86_64")]
    if term == Term::ChiSquare {
        if let Some(simd) = pulp::x86::V3::try_new() {
            chi_square_v3(simd, v, s, alone, out);
            return;
        }
    }
    add_dense_columns_portable(term, v, s, alone, out);
}

/// [`add_dense_columns`] as a loop the compiler vectorises (the reference of the χ² kernel).
#[multiversion(targets("x86_64+avx512f+avx512vl+avx2+avx", "x86_64+avx2+avx"))]
fn add_dense_columns_portable(
    term: Term,
    v: [f32; 4],
    s: [&[f32]; 4],
    alone: [&[f32]; 4],
    out: &mut [f64],
) {
    #[inline(always)]
    fn add(term: Term, v: [f32; 4], s: [&[f32]; 4], alone: [&[f32]; 4], out: &mut [f64]) {
        let n = out.len();
        let (s, alone) = (s.map(|c| &c[..n]), alone.map(|c| &c[..n]));
        for (r, o) in out.iter_mut().enumerate() {
            *o += rowwise(term, v, s, alone, r);
        }
    }
    match term {
        Term::Product => add(Term::Product, v, s, alone, out),
        Term::SquaredDifference => add(Term::SquaredDifference, v, s, alone, out),
        Term::ChiSquare => add(Term::ChiSquare, v, s, alone, out),
        Term::Minimum => add(Term::Minimum, v, s, alone, out),
    }
}

/// Row `r`'s addition, in the order both paths use.
#[inline(always)]
fn rowwise(term: Term, v: [f32; 4], s: [&[f32]; 4], alone: [&[f32]; 4], r: usize) -> f64 {
    let t = |k: usize| term.of(v[k], s[k][r]) as f64 - alone[k][r] as f64;
    (t(0) + t(1)) + (t(2) + t(3))
}

/// The χ² kernel in 256-bit lanes: per block of eight rows and per cell, the eight terms
/// `(v - s)² / (v + s)` (0 where `v + s` is not positive, as [`Term::of`]), then two groups
/// of four widened to `f64`.
#[cfg(target_arch = "x86_64")]
fn chi_square_v3(
    simd: pulp::x86::V3,
    v: [f32; 4],
    s: [&[f32]; 4],
    alone: [&[f32]; 4],
    out: &mut [f64],
) {
    use pulp::{cast, f32x4, f32x8, f64x4};

    struct Kernel<'a> {
        simd: pulp::x86::V3,
        v: [f32; 4],
        s: [&'a [f32]; 4],
        alone: [&'a [f32]; 4],
        out: &'a mut [f64],
    }

    impl pulp::NullaryFnOnce for Kernel<'_> {
        type Output = ();

        // Inlined into the AVX2 function `vectorize` makes, so that the intrinsics are too.
        #[inline(always)]
        fn call(self) {
            let Kernel {
                simd,
                v,
                s,
                alone,
                out,
            } = self;
            let n = out.len();
            let (s, alone) = (s.map(|c| &c[..n]), alone.map(|c| &c[..n]));
            let blocks = n / 8;
            let zero = simd.splat_f32x8(0.0);
            let vv = v.map(|v| simd.splat_f32x8(v));
            let s8 = s.map(|c| pulp::as_arrays::<8, f32>(c).0);
            let alone8 = alone.map(|c| pulp::as_arrays::<8, f32>(c).0);
            let (out8, _) = pulp::as_arrays_mut::<8, f64>(out);
            for (b, o) in out8.iter_mut().enumerate() {
                let mut lo = [simd.splat_f64x4(0.0); 4];
                let mut hi = [simd.splat_f64x4(0.0); 4];
                for k in 0..4 {
                    let (sk, ak): (f32x8, f32x8) = (cast(s8[k][b]), cast(alone8[k][b]));
                    let sum = simd.add_f32x8(vv[k], sk);
                    let d = simd.sub_f32x8(vv[k], sk);
                    let t = simd.div_f32x8(simd.mul_f32x8(d, d), sum);
                    let t = simd.select_f32x8(simd.cmp_gt_f32x8(sum, zero), t, zero);
                    let [t_lo, t_hi]: [f32x4; 2] = cast(t);
                    let [a_lo, a_hi]: [f32x4; 2] = cast(ak);
                    lo[k] = simd.sub_f64x4(
                        simd.convert_f32x4_to_f64x4(t_lo),
                        simd.convert_f32x4_to_f64x4(a_lo),
                    );
                    hi[k] = simd.sub_f64x4(
                        simd.convert_f32x4_to_f64x4(t_hi),
                        simd.convert_f32x4_to_f64x4(a_hi),
                    );
                }
                let add4 = |d: [f64x4; 4]| {
                    simd.add_f64x4(simd.add_f64x4(d[0], d[1]), simd.add_f64x4(d[2], d[3]))
                };
                let [o_lo, o_hi]: [f64x4; 2] = cast(*o);
                let o_lo = simd.add_f64x4(o_lo, add4(lo));
                let o_hi = simd.add_f64x4(o_hi, add4(hi));
                *o = cast([o_lo, o_hi]);
            }
            for (r, o) in out.iter_mut().enumerate().skip(8 * blocks) {
                *o += rowwise(Term::ChiSquare, v, s, alone, r);
            }
        }
    }

    simd.vectorize(Kernel {
        simd,
        v,
        s,
        alone,
        out,
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use placekit_core::SplitMix64;

    /// Columns about half full (zeros where a row lacks the cell), some query values 0.
    fn columns(g: &mut SplitMix64, n: usize) -> ([Vec<f32>; 4], [Vec<f32>; 4]) {
        let s: [Vec<f32>; 4] = std::array::from_fn(|_| {
            (0..n)
                .map(|_| {
                    if g.next_f64() < 0.5 {
                        0.0
                    } else {
                        g.next_f64() as f32 * 0.01
                    }
                })
                .collect()
        });
        let alone =
            std::array::from_fn(|k| s[k].iter().map(|&v| Term::ChiSquare.of(0.0, v)).collect());
        (s, alone)
    }

    #[test]
    fn every_path_gives_the_same_bits_as_the_portable_loop() {
        // On a CPU with AVX2 and FMA (every x86-64-v3 one), χ² below runs the eight-lane path.
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            assert!(pulp::x86::V3::try_new().is_some());
        }
        let mut g = SplitMix64::new(7);
        // Row counts with and without a remainder of the blocks of eight, and fewer than eight.
        for n in [0, 5, 8, 61, 2949] {
            let (s, alone) = columns(&mut g, n);
            for v in [[0.004, 0.0, 0.02, 1e-6], [0.0; 4], [0.3, 0.001, 0.0, 0.05]] {
                for term in [
                    Term::Product,
                    Term::SquaredDifference,
                    Term::ChiSquare,
                    Term::Minimum,
                ] {
                    let start: Vec<f64> = (0..n).map(|_| g.next_f64()).collect();
                    let (mut got, mut want) = (start.clone(), start.clone());
                    let s = [0, 1, 2, 3].map(|k| s[k].as_slice());
                    let a = [0, 1, 2, 3].map(|k| alone[k].as_slice());
                    add_dense_columns(term, v, s, a, &mut got);
                    // χ² takes the eight-lane path where the CPU has AVX2 (as here).
                    add_dense_columns_portable(term, v, s, a, &mut want);
                    for r in 0..n {
                        assert_eq!(
                            got[r].to_bits(),
                            want[r].to_bits(),
                            "{term:?} n {n} row {r}"
                        );
                        // ... and the scalar expression, row by row.
                        let one = start[r] + rowwise(term, v, s, a, r);
                        assert_eq!(got[r].to_bits(), one.to_bits(), "{term:?} n {n} row {r}");
                    }
                }
            }
        }
    }
}
