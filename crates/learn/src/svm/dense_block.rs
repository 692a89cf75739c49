//! Dense kernel sums of frames against every support vector, blocked: several support vectors
//! (and frames) per pass, the support vectors in tiles that stay in cache while a batch of
//! frames runs over them, compiled for AVX2 (or AVX-512) where the CPU has it.
//!
//! Each (frame, support vector) pair is summed exactly as [`super::kernel`]'s one-pair
//! `dense_sum`: the term of coordinate `i` goes to `f32` lane `i mod 8`, the lanes and the tail
//! are added in `f64` in the same order. Blocking changes which pairs share a pass, never the
//! operations of one pair, and no multiply-add is fused (Rust never contracts `a * b + c`), so
//! the values are bit-identical to the one-pair path whatever the block, the batch or the CPU
//! (tested). What blocking buys is independent accumulation chains (the one-pair loop waits
//! on one chain of dependent additions) and each support vector read once per tile of
//! frames instead of once per frame.

use multiversion::multiversion;

use super::kernel::Term;

/// Bytes of support vectors per tile, and of frames per tile: one tile of each stays in a
/// 512 KiB L2 cache while the frames' pairs pass over the support vectors' quads (at 1 240
/// dimensions, 51 support vectors and 25 frames), so a support vector is read from memory
/// once per tile of frames.
const TILE_BYTES: usize = 256 * 1024;
const FRAME_TILE_BYTES: usize = 128 * 1024;

/// Where the support vectors are: rows of `stride` values in `values`, of which coordinates
/// `start..end` are summed (a part of a sum of kernels; `0..stride` for a whole kernel).
#[derive(Clone, Copy)]
pub(crate) struct Rows<'a> {
    pub values: &'a [f32],
    pub stride: usize,
    pub start: usize,
    pub end: usize,
}

/// `out[f * rows + s]` = the sum of `term` over coordinates `start..end` of frame `f`
/// (`frames[f]`, `stride` values each) and support vector `s`, for all frames and all
/// `rows = values.len() / stride` support vectors. One build per target; each arm inlines
/// the tiled loops for one term, so they are compiled with the target's features.
#[multiversion(targets("x86_64+avx512f+avx512vl+avx2+avx", "x86_64+avx2+avx"))]
pub(crate) fn sums(term: Term, sv: Rows, frames: &[&[f32]], out: &mut [f64]) {
    match term {
        Term::Product => tiled::<0>(sv, frames, out),
        Term::SquaredDifference => tiled::<1>(sv, frames, out),
        Term::ChiSquare => tiled::<2>(sv, frames, out),
        Term::Minimum => tiled::<3>(sv, frames, out),
    }
}

/// The term numbered `K` (a constant, so each kernel below is compiled for one term).
#[inline(always)]
fn term_of<const K: u8>() -> Term {
    match K {
        0 => Term::Product,
        1 => Term::SquaredDifference,
        2 => Term::ChiSquare,
        _ => Term::Minimum,
    }
}

/// Frames per block.
const F: usize = 2;
/// Support vectors per block.
const B: usize = 4;

#[inline(always)]
fn tiled<const K: u8>(sv: Rows, frames: &[&[f32]], out: &mut [f64]) {
    let rows = sv.values.len() / sv.stride.max(1);
    let dim = sv.end - sv.start;
    let tile = (TILE_BYTES / (4 * dim.max(1))).max(B);
    let row = |s: usize| &sv.values[s * sv.stride + sv.start..s * sv.stride + sv.end];
    let frames: Vec<&[f32]> = frames.iter().map(|f| &f[sv.start..sv.end]).collect();
    let frame_tile = (FRAME_TILE_BYTES / (4 * dim.max(1))).max(F);
    for f0 in (0..frames.len()).step_by(frame_tile) {
        let f1 = (f0 + frame_tile).min(frames.len());
        for t0 in (0..rows).step_by(tile) {
            let t1 = (t0 + tile).min(rows);
            let mut f = f0;
            while f < f1 {
                let nf = F.min(f1 - f);
                let mut s = t0;
                while s < t1 {
                    let nb = B.min(t1 - s);
                    let at = |i: usize, j: usize| (f + i) * rows + s + j;
                    if nf == F && nb == B {
                        let v = block::<K, F, B>(
                            std::array::from_fn(|i| frames[f + i]),
                            std::array::from_fn(|j| row(s + j)),
                        );
                        for (i, vi) in v.iter().enumerate() {
                            out[at(i, 0)..at(i, B)].copy_from_slice(vi);
                        }
                    } else if nb == B {
                        for i in 0..nf {
                            let v = block::<K, 1, B>(
                                [frames[f + i]],
                                std::array::from_fn(|j| row(s + j)),
                            );
                            out[at(i, 0)..at(i, B)].copy_from_slice(&v[0]);
                        }
                    } else {
                        for i in 0..nf {
                            for j in 0..nb {
                                out[at(i, j)] =
                                    block::<K, 1, 1>([frames[f + i]], [row(s + j)])[0][0];
                            }
                        }
                    }
                    s += nb;
                }
                f += nf;
            }
        }
    }
}

/// The sums of `FR` frames against `SV` support vectors: `FR x SV` independent pairs, each in
/// eight `f32` lanes as the one-pair sum.
#[inline(always)]
fn block<const K: u8, const FR: usize, const SV: usize>(
    x: [&[f32]; FR],
    s: [&[f32]; SV],
) -> [[f64; SV]; FR] {
    let term = term_of::<K>();
    let n = x[0].len();
    let whole = n / 8 * 8;
    // The FR x SV pairs' lanes side by side, pair p at [8 p, 8 p + 8): the operands are
    // copied into two arrays of the same layout, so that the sum is one loop over contiguous
    // lanes, which the vectoriser turns into full-width operations (left to itself it packs
    // the four support vectors' lanes with gathers instead).
    let mut acc = [[0f32; 8]; 8];
    debug_assert!(FR * SV <= 8);
    for o in (0..whole).step_by(8) {
        let mut a = [[0f32; 8]; 8];
        let mut b = [[0f32; 8]; 8];
        for i in 0..FR {
            for j in 0..SV {
                a[i * SV + j] = *to8(&s[j][o..o + 8]);
                b[i * SV + j] = *to8(&x[i][o..o + 8]);
            }
        }
        for p in 0..FR * SV {
            for l in 0..8 {
                acc[p][l] += term.of(a[p][l], b[p][l]);
            }
        }
    }
    let lanes: [[[f32; 8]; SV]; FR] =
        std::array::from_fn(|i| std::array::from_fn(|j| acc[i * SV + j]));
    let mut out = [[0f64; SV]; FR];
    for i in 0..FR {
        for j in 0..SV {
            let tail: f64 = s[j][whole..n]
                .iter()
                .zip(&x[i][whole..n])
                .map(|(&a, &b)| term.of(a, b) as f64)
                .sum();
            out[i][j] = lanes[i][j].iter().map(|&v| v as f64).sum::<f64>() + tail;
        }
    }
    out
}

#[inline(always)]
fn to8(v: &[f32]) -> &[f32; 8] {
    // The slices are cut to eight values by the caller.
    v.try_into().unwrap_or(&[0.0; 8])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::svm::kernel::{PartKernel, SumPart};
    use crate::svm::vectors::VectorRef;
    use placekit_core::SplitMix64;

    #[test]
    fn blocked_sums_are_the_one_pair_sums_bit_for_bit() {
        let mut g = SplitMix64::new(4);
        for dim in [1usize, 7, 8, 9, 31, 64, 1240] {
            let rows = 23;
            let sv: Vec<f32> = (0..rows * dim)
                .map(|_| {
                    if g.next_f64() < 0.3 {
                        0.0
                    } else {
                        g.next_f64() as f32
                    }
                })
                .collect();
            let frames: Vec<Vec<f32>> = (0..5)
                .map(|_| (0..dim).map(|_| g.next_f64() as f32).collect())
                .collect();
            let refs: Vec<&[f32]> = frames.iter().map(|f| f.as_slice()).collect();
            for kernel in [
                PartKernel::Linear,
                PartKernel::Rbf,
                PartKernel::ChiSquare,
                PartKernel::Intersection,
            ] {
                for (nframes, start) in [(1, 0), (2, 0), (5, 0), (3, dim / 3)] {
                    let part = SumPart::new(kernel, 1.0, 1.0, start as u32, dim as u32);
                    let mut out = vec![f64::NAN; nframes * rows];
                    let rows_of = Rows {
                        values: &sv,
                        stride: dim,
                        start,
                        end: dim,
                    };
                    sums(kernel.term(), rows_of, &refs[..nframes], &mut out);
                    for f in 0..nframes {
                        for s in 0..rows {
                            let want = part.raw_sum(
                                VectorRef::Dense(&sv[s * dim..(s + 1) * dim]),
                                VectorRef::Dense(refs[f]),
                            );
                            assert_eq!(
                                out[f * rows + s].to_bits(),
                                want.to_bits(),
                                "{kernel:?} dim {dim} from {start} frame {f} sv {s}"
                            );
                        }
                    }
                }
            }
        }
    }
}
