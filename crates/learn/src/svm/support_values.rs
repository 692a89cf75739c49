//! K(sv_s, x) for every support vector `s` of a model, for one frame or a batch, by the fastest
//! exact path the vectors allow:
//!
//! - sparse support vectors (composed receptive-field histograms): an inverted index of their
//!   cells per kernel part ([`super::sparse_index`]), built on first use and kept with the
//!   model (not saved: it is derived from the support vectors);
//! - dense support vectors and dense frames: blocked sums, several support vectors and frames
//!   per pass ([`super::dense_block`]), bit-identical to the one-pair sums;
//! - otherwise (a sparse frame against dense support vectors): pair by pair.
//!
//! Every path computes the same per-coordinate `f32` terms and finishes them as
//! [`super::kernel::Kernel::eval`] does; the tests compare them with the pair-by-pair values.

use std::sync::OnceLock;

use super::dense_block::{self, Rows};
use super::kernel::{Kernel, SumPart};
use super::sparse_index::SparseIndex;
use super::vectors::{VectorRef, Vectors};

/// The inverted indices of a model's sparse support vectors, one per kernel part, built on
/// first use. Derived data: two caches always compare equal, and a clone starts empty.
#[derive(Debug, Default)]
pub(crate) struct SupportIndex(OnceLock<Vec<(SumPart, SparseIndex)>>);

impl Clone for SupportIndex {
    fn clone(&self) -> Self {
        SupportIndex::default()
    }
}

impl PartialEq for SupportIndex {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl SupportIndex {
    /// Builds the indices now (if the support vectors are sparse), not at the first frame.
    pub(crate) fn prepare(&self, kernel: Kernel, sv: &Vectors) {
        if matches!(sv, Vectors::Sparse { .. }) && !sv.is_empty() {
            self.get(kernel, sv);
        }
    }

    fn get(&self, kernel: Kernel, sv: &Vectors) -> &[(SumPart, SparseIndex)] {
        self.0.get_or_init(|| {
            kernel
                .as_parts(sv.dim())
                .into_iter()
                .filter_map(|p| SparseIndex::new(&p, sv).map(|i| (p, i)))
                .collect()
        })
    }
}

/// `K(sv_s, frames[f])` at `[f * sv.len() + s]`.
pub(crate) fn kernel_values(
    kernel: Kernel,
    sv: &Vectors,
    index: &SupportIndex,
    frames: &[VectorRef],
) -> Vec<f64> {
    let n = sv.len();
    let mut out = vec![0f64; n * frames.len()];
    if n == 0 {
        return out;
    }
    let gamma = kernel.gamma().unwrap_or(1.0);
    let dim = sv.dim();
    match sv {
        Vectors::Sparse { .. } => {
            let mut raw = vec![0f64; n];
            for (f, &x) in frames.iter().enumerate() {
                let kv = &mut out[f * n..(f + 1) * n];
                for (part, index) in index.get(kernel, sv) {
                    index.raw_sums_into(x, &mut raw);
                    finish(part, gamma, &raw, kv);
                }
            }
        }
        Vectors::Dense { values, .. } => {
            let dense: Option<Vec<&[f32]>> = frames
                .iter()
                .map(|x| match x {
                    VectorRef::Dense(v) if v.len() == dim => Some(*v),
                    _ => None,
                })
                .collect();
            match dense {
                Some(dense) => {
                    let mut raw = vec![0f64; n * frames.len()];
                    for part in kernel.as_parts(dim) {
                        let rows = Rows {
                            values,
                            stride: dim,
                            start: part.start as usize,
                            end: (part.end as usize).min(dim),
                        };
                        dense_block::sums(part.kernel.term(), rows, &dense, &mut raw);
                        finish(&part, gamma, &raw, &mut out);
                    }
                }
                None => {
                    for (f, &x) in frames.iter().enumerate() {
                        for s in 0..n {
                            out[f * n + s] = kernel.eval(sv.row(s), x);
                        }
                    }
                }
            }
        }
    }
    out
}

/// `kv += weight K` from the part's raw sums.
fn finish(part: &SumPart, gamma: f64, raw: &[f64], kv: &mut [f64]) {
    for (k, &r) in kv.iter_mut().zip(raw) {
        *k += part.weight * part.value_of_sum(r, gamma);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::svm::kernel::PartKernel;
    use placekit_core::SplitMix64;

    fn kernels(dim: u32) -> Vec<Kernel> {
        let part = |k, w, g, a, b| Some(SumPart::new(k, w, g, a, b));
        vec![
            Kernel::Linear,
            Kernel::Rbf { gamma: 0.3 },
            Kernel::ChiSquare { gamma: 1.7 },
            Kernel::Intersection,
            Kernel::Sum {
                parts: [
                    part(PartKernel::ChiSquare, 2.0, 0.5, 0, dim / 2),
                    part(PartKernel::Rbf, 0.5, 3.0, dim / 2, dim),
                    None,
                    None,
                ],
                gamma: 1.5,
            },
        ]
    }

    #[test]
    fn every_path_gives_the_pairwise_kernel_values() {
        let mut g = SplitMix64::new(8);
        let dim = 41;
        let dense: Vec<f32> = (0..30 * dim)
            .map(|_| {
                if g.next_f64() < 0.7 {
                    0.0
                } else {
                    g.next_f64() as f32
                }
            })
            .collect();
        let dv = Vectors::dense(dim, dense.clone()).unwrap();
        let rows: Vec<Vec<(u32, f32)>> = dense
            .chunks(dim)
            .map(|r| {
                (0..dim)
                    .filter(|&i| r[i] != 0.0)
                    .map(|i| (i as u32, r[i]))
                    .collect()
            })
            .collect();
        let sv = Vectors::sparse(dim, rows.iter().map(|r| r.as_slice())).unwrap();
        let frames: Vec<usize> = vec![3, 17, 29];
        for kernel in kernels(dim as u32) {
            for set in [&dv, &sv] {
                for query in [&dv, &sv] {
                    let xs: Vec<VectorRef> = frames.iter().map(|&f| query.row(f)).collect();
                    let got = kernel_values(kernel, set, &SupportIndex::default(), &xs);
                    for (f, &x) in xs.iter().enumerate() {
                        for s in 0..set.len() {
                            let want = kernel.eval(set.row(s), x);
                            let v = got[f * set.len() + s];
                            assert!(
                                (v - want).abs() <= 1e-12 * (1.0 + want.abs()),
                                "{kernel:?}: {v} vs {want}"
                            );
                        }
                    }
                }
            }
        }
    }
}
