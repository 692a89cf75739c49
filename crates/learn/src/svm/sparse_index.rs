//! Exact kernels of one sparse vector against many, through an inverted index of the many.
//!
//! Every kernel placekit has sums one term per coordinate, `t(a, b)` (`a b`, `(a - b)²`,
//! `(a - b)² / (a + b)`, `min(a, b)`; see [`super::kernel`]). On sparse vectors a coordinate
//! stored in one vector only contributes `t(a, 0)` or `t(0, b)`, so the merge of two vectors
//! regroups exactly as
//!
//! ```text
//! Σ_i t(x_i, s_i) = Σ_x t(x_i, 0) + Σ_s t(0, s_i) + Σ_{i in both} [t(x_i, s_i) - t(x_i, 0) - t(0, s_i)]
//! ```
//!
//! For χ² on histograms that is `Σ x + Σ s - Σ_{both} 4 x_i s_i / (x_i + s_i)`: only the cells
//! the two vectors share cost anything. The index keeps, per occupied cell, the list of the
//! stored vectors that have it (row, value), and each row's `Σ t(0, s_i)`; one
//! pass over a query's cells then accumulates the shared-cell sums of every row at once
//! (Pronobis et al.'s composed receptive-field histograms occupy a few thousand of 28^6 cells,
//! so a merge per support vector walks thousands of cells the other vector does not have).
//!
//! A frame meets millions of (row, cell) pairs, most of them in the cells of flat and weakly
//! textured regions that most rows hold; those cells are stored densely (every row's value and
//! `t(0, value)`, 0 where absent) and walked four columns per pass in SIMD lanes, so that each
//! row's sum is loaded and stored once per four cells (the `dense_columns` module: for χ² on
//! AVX2, eight rows per instruction). The pass reads tens of MB, more than
//! the caches hold, so the layout limits the streams: a light cell's postings are (row, value)
//! pairs side by side (one stream; `t(0, value)` is recomputed, the same `f32` expression),
//! their terms computed in lanes into a scratch buffer and then added to their rows; the
//! query's cells are all looked up before any column is read.
//!
//! The terms are the merge's own `f32` terms, accumulated in `f64` (for dense cells, `t(x_i,
//! 0)` is subtracted once for all rows, as every row without the cell adds exactly that): the
//! two paths agree to rounding in the order of the sum (about 1e-15 relative; tested against
//! the merge). Postings
//! are in row order, so the accumulation order, and hence every result, does not depend on the
//! thread count; a query may stop at a row (the lower triangle of a training kernel matrix).

use multiversion::multiversion;

use super::dense_columns::add_dense_columns;
use super::kernel::{SumPart, Term};
use super::vectors::{VectorRef, Vectors};

/// The stored vectors' values in one kernel part's coordinates, by cell.
#[derive(Clone, Debug, PartialEq)]
pub struct SparseIndex {
    term: Term,
    start: u32,
    end: u32,
    /// Occupied cells, increasing.
    cells: Vec<u32>,
    /// Postings of `cells[c]`: `starts[c]..starts[c + 1]` (none for a dense cell).
    starts: Vec<u32>,
    /// Per cell, its column among the dense cells, or `LIGHT`.
    column: Vec<u32>,
    /// Dense cells (held by at least a quarter of the rows): per column, every row's value
    /// (0 where absent), so that the rows are visited in order, in SIMD lanes (the cell of
    /// flat image regions is in every histogram)...
    dense_values: Vec<f32>,
    /// ... and its `t(0, value)`.
    dense_alone: Vec<f32>,
    /// Postings (row, value), rows increasing within a cell.
    postings: Vec<(u32, f32)>,
    /// Per row, `Σ t(0, s_i)` over its stored values in the part.
    row_alone: Vec<f64>,
}

impl SparseIndex {
    /// The index of `x`'s rows over `part`'s coordinates; `None` when `x` is dense (every row
    /// holds every cell: the dense kernels are faster there).
    pub fn new(part: &SumPart, x: &Vectors) -> Option<SparseIndex> {
        let Vectors::Sparse { .. } = x else {
            return None;
        };
        let term = part.kernel.term();
        let n = x.len();
        let (entries, row_alone) = entries_by_cell(part, x);
        let (mut cells, mut starts, mut column) = (Vec::new(), Vec::new(), Vec::new());
        let (mut postings, mut dense_values) = (Vec::new(), Vec::new());
        let mut dense_alone = Vec::new();
        let mut a = 0;
        while a < entries.len() {
            let cell = entries[a].0;
            // The cell's run (a binary search of the whole rest would miss the cache).
            let b = a + entries[a..].iter().take_while(|e| e.0 == cell).count();
            cells.push(cell);
            starts.push(postings.len() as u32);
            if n >= MIN_ROWS_FOR_DENSE && (b - a) * DENSE_FRACTION >= n {
                column.push((dense_values.len() / n) as u32);
                let at = dense_values.len();
                dense_values.resize(at + n, 0.0);
                dense_alone.resize(at + n, 0.0);
                for &(_, r, v) in &entries[a..b] {
                    dense_values[at + r as usize] = v;
                    dense_alone[at + r as usize] = term.of(0.0, v);
                }
            } else {
                column.push(LIGHT);
                postings.extend(entries[a..b].iter().map(|&(_, r, v)| (r, v)));
            }
            a = b;
        }
        starts.push(postings.len() as u32);
        Some(SparseIndex {
            term,
            start: part.start,
            end: part.end,
            cells,
            starts,
            column,
            dense_values,
            dense_alone,
            postings,
            row_alone,
        })
    }

    /// The number of indexed rows.
    pub fn rows(&self) -> usize {
        self.row_alone.len()
    }

    /// The stored values (postings, and the dense cells' values).
    pub fn postings(&self) -> usize {
        self.postings.len() + self.dense_values.iter().filter(|&&v| v != 0.0).count()
    }

    /// `out[r]` = the part's raw sum (its distance, or its value for linear and intersection
    /// parts) between `x` and row `r`, for the rows `r < out.len()`; `out` is overwritten.
    pub fn raw_sums_into(&self, x: VectorRef, out: &mut [f64]) {
        let limit = out.len().min(self.rows());
        let out = &mut out[..limit];
        out.fill(0.0);
        // A dense query holds every coordinate (its zeros contribute nothing extra).
        let all_cells: Vec<u32>;
        let (idx, val): (&[u32], &[f32]) = match x {
            VectorRef::Sparse { .. } => sparse_segment(x, self.start, self.end),
            VectorRef::Dense(d) => {
                let e = (self.end as usize).min(d.len());
                let s = (self.start as usize).min(e);
                all_cells = (s as u32..e as u32).collect();
                (&all_cells, &d[s..e])
            }
        };
        let mut x_alone = 0f64;
        let mut c = 0usize;
        // The query's cells found first (the cell list stays in cache while it is searched),
        // then walked: light cells (value, cell) one by one, dense cells (value, column
        // offset) four at a time.
        let (mut light, mut dense) = (Vec::new(), Vec::new());
        let mut dense_ox = 0f64;
        for (&i, &v) in idx.iter().zip(val) {
            let ox = self.term.of(v, 0.0);
            x_alone += ox as f64;
            c = gallop(&self.cells, c, i);
            if c == self.cells.len() {
                // No further cell is indexed: only the query's own terms remain.
                continue;
            }
            if self.cells[c] != i {
                continue;
            }
            if self.column[c] != LIGHT {
                dense.push((v, self.column[c] as usize * self.rows()));
                dense_ox += ox as f64;
                continue;
            }
            light.push((v, c));
        }
        let mut terms = Vec::new();
        for (v, c) in light {
            let p = self.starts[c] as usize..self.starts[c + 1] as usize;
            let mut postings = &self.postings[p];
            if postings.last().is_some_and(|&(r, _)| r as usize >= limit) {
                // A linear scan: the prefix is read right after, and a binary search's probes
                // miss the cache (the training kernel matrix's lower triangle).
                let cut = postings.iter().position(|&(r, _)| r as usize >= limit);
                postings = &postings[..cut.unwrap_or(postings.len())];
            }
            terms.resize(postings.len(), 0.0);
            shared_terms(self.term, v, postings, &mut terms);
            for (&(r, _), &t) in postings.iter().zip(&terms) {
                out[r as usize] += t;
            }
        }
        // A query value of 0 adds exactly 0 to every row: it pads the last group of four.
        while dense.len() % 4 != 0 {
            dense.push((0.0, dense[0].1));
        }
        for group in dense.chunks_exact(4) {
            let v = [group[0].0, group[1].0, group[2].0, group[3].0];
            let s = [0, 1, 2, 3].map(|k| &self.dense_values[group[k].1..group[k].1 + limit]);
            let a = [0, 1, 2, 3].map(|k| &self.dense_alone[group[k].1..group[k].1 + limit]);
            add_dense_columns(self.term, v, s, a, out);
        }
        let x_alone = x_alone - dense_ox;
        for (o, &a) in out.iter_mut().zip(&self.row_alone) {
            *o += x_alone + a;
        }
    }
}

/// The (cell, row, value) entries of the rows' cells within `part`, in (cell, row) order, and
/// each row's `Σ t(0, s_i)`.
///
/// A radix sort on the cell, stable, so the rows (read in order) stay increasing within each
/// cell: the order of a sort by (cell, row), in streaming passes instead of a comparison sort
/// of millions of entries. The first pass scatters the rows' entries straight into buckets of
/// the cell's top [`RADIX_BITS`] bits (counted beforehand); each bucket is then sorted on the
/// lower bits, least significant digit first, in a scratch buffer the size of the largest
/// bucket (buckets are small enough to stay in cache).
fn entries_by_cell(part: &SumPart, x: &Vectors) -> (Vec<(u32, u32, f32)>, Vec<f64>) {
    let term = part.kernel.term();
    let n = x.len();
    let segment = |r: usize| sparse_segment(x.row(r), part.start, part.end);
    let largest = (0..n)
        .filter_map(|r| segment(r).0.last().copied())
        .max()
        .unwrap_or(0);
    let bits = u32::BITS - largest.leading_zeros();
    let top_shift = bits.saturating_sub(RADIX_BITS);
    let buckets = 1usize << (bits - top_shift);
    let mut start = vec![0usize; buckets + 1];
    for r in 0..n {
        for &i in segment(r).0 {
            start[(i >> top_shift) as usize + 1] += 1;
        }
    }
    for b in 0..buckets {
        start[b + 1] += start[b];
    }
    let mut entries = vec![(0u32, 0u32, 0f32); start[buckets]];
    let mut next = start.clone();
    let mut row_alone = Vec::with_capacity(n);
    for r in 0..n {
        let (idx, val) = segment(r);
        let mut a = 0f64;
        for (&i, &v) in idx.iter().zip(val) {
            let b = (i >> top_shift) as usize;
            entries[next[b]] = (i, r as u32, v);
            next[b] += 1;
            a += term.of(0.0, v) as f64;
        }
        row_alone.push(a);
    }
    let widest = start.windows(2).map(|w| w[1] - w[0]).max().unwrap_or(0);
    let mut spare = vec![(0u32, 0u32, 0f32); widest];
    for w in start.windows(2) {
        sort_low_bits(&mut entries[w[0]..w[1]], top_shift, &mut spare);
    }
    (entries, row_alone)
}

/// Sorts `entries` stably on the cell's bits below `bits`, [`RADIX_BITS`] a pass, least
/// significant first; `spare` is at least as long.
fn sort_low_bits(entries: &mut [(u32, u32, f32)], bits: u32, spare: &mut [(u32, u32, f32)]) {
    let spare = &mut spare[..entries.len()];
    let mut in_spare = false;
    // Passes of equal width (18 bits: two of 9), so that no pass walks more counters than
    // it needs.
    let passes = bits.div_ceil(RADIX_BITS);
    let mut shift = 0;
    while shift < bits && entries.len() > 1 {
        let width = bits.div_ceil(passes).min(bits - shift);
        if in_spare {
            radix_pass(spare, entries, shift, width);
        } else {
            radix_pass(entries, spare, shift, width);
        }
        in_spare = !in_spare;
        shift += width;
    }
    if in_spare {
        entries.copy_from_slice(spare);
    }
}

/// One stable counting-sort pass of `from` into `to` on the cell's `width` bits at `shift`.
fn radix_pass(from: &[(u32, u32, f32)], to: &mut [(u32, u32, f32)], shift: u32, width: u32) {
    let digit = |cell: u32| ((cell >> shift) as usize) & ((1 << width) - 1);
    let mut next = [0usize; 1 << RADIX_BITS];
    for e in from {
        next[digit(e.0)] += 1;
    }
    let mut at = 0;
    for slot in next[..1 << width].iter_mut() {
        let count = *slot;
        *slot = at;
        at += count;
    }
    for &e in from {
        let d = digit(e.0);
        to[next[d]] = e;
        next[d] += 1;
    }
}

/// Bits of the cell sorted on per radix pass of [`entries_by_cell`] (2 048 buckets: their
/// write positions stay in the first-level cache).
const RADIX_BITS: u32 = 11;

/// Marks a cell kept as postings.
const LIGHT: u32 = u32::MAX;
/// A cell is dense when at least 1 / `DENSE_FRACTION` of the rows hold it...
const DENSE_FRACTION: usize = 4;
/// ... and there are this many rows.
const MIN_ROWS_FOR_DENSE: usize = 64;

/// `out[j] = t(v, s_j) - t(v, 0) - t(0, s_j)`, in SIMD lanes (a light cell's postings, added
/// to their scattered rows afterwards).
#[multiversion(targets("x86_64+avx512f+avx512vl+avx2+avx", "x86_64+avx2+avx"))]
fn shared_terms(term: Term, v: f32, s: &[(u32, f32)], out: &mut [f64]) {
    #[inline(always)]
    fn terms(term: Term, v: f32, s: &[(u32, f32)], out: &mut [f64]) {
        let ox = term.of(v, 0.0) as f64;
        for (o, &(_, s)) in out.iter_mut().zip(s) {
            *o = term.of(v, s) as f64 - ox - term.of(0.0, s) as f64;
        }
    }
    match term {
        Term::Product => terms(Term::Product, v, s, out),
        Term::SquaredDifference => terms(Term::SquaredDifference, v, s, out),
        Term::ChiSquare => terms(Term::ChiSquare, v, s, out),
        Term::Minimum => terms(Term::Minimum, v, s, out),
    }
}

/// A sparse vector's entries within [start, end).
fn sparse_segment(x: VectorRef<'_>, start: u32, end: u32) -> (&[u32], &[f32]) {
    match super::kernel::segment(x, start, end) {
        VectorRef::Sparse { indices, values } => (indices, values),
        VectorRef::Dense(_) => (&[], &[]),
    }
}

/// The first position at or after `from` whose cell is >= `cell` (exponential search, then
/// binary: queries walk the cells in increasing order).
fn gallop(cells: &[u32], from: usize, cell: u32) -> usize {
    let mut hi = from;
    let mut step = 1;
    while hi < cells.len() && cells[hi] < cell {
        hi = from + step;
        step *= 2;
    }
    let lo = from + step / 4;
    let hi = hi.min(cells.len());
    let lo = lo.min(hi);
    lo + cells[lo..hi].partition_point(|&c| c < cell)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::svm::kernel::PartKernel;
    use placekit_core::SplitMix64;

    /// Rows with cells below 20 held by about half the rows (dense cells once there are 64
    /// rows), the others by `fill`.
    fn random_sparse(g: &mut SplitMix64, n: usize, dim: u32, fill: f64) -> Vectors {
        let rows: Vec<Vec<(u32, f32)>> = (0..n)
            .map(|_| {
                let mut row = Vec::new();
                for i in 0..dim {
                    if g.next_f64() < if i < 20 { 0.5 } else { fill } {
                        row.push((i, g.next_f64() as f32 + 1e-3));
                    }
                }
                row
            })
            .collect();
        Vectors::sparse(dim as usize, rows.iter().map(|r| r.as_slice())).unwrap()
    }

    #[test]
    fn gallop_finds_the_first_cell_not_below() {
        let cells: Vec<u32> = (0..100).map(|i| i * 3).collect();
        for from in [0, 1, 7, 50, 99, 100] {
            for cell in 0..310 {
                let want = from + cells[from..].partition_point(|&c| c < cell);
                assert_eq!(gallop(&cells, from, cell), want, "from {from} cell {cell}");
            }
        }
        assert_eq!(gallop(&[], 0, 5), 0);
    }

    #[test]
    fn index_sums_match_the_merge_for_every_kernel_and_segment() {
        let mut g = SplitMix64::new(11);
        let x = random_sparse(&mut g, 90, 300, 0.1);
        let q = random_sparse(&mut g, 6, 300, 0.15);
        for kernel in [
            PartKernel::Linear,
            PartKernel::Rbf,
            PartKernel::ChiSquare,
            PartKernel::Intersection,
        ] {
            for (start, end) in [(0, 300), (40, 170), (299, 300)] {
                let part = SumPart::new(kernel, 1.0, 1.0, start, end);
                let index = SparseIndex::new(&part, &x).unwrap();
                assert_eq!(index.column.iter().any(|&c| c != LIGHT), start < 20);
                let mut out = vec![0.0; x.len()];
                for qi in 0..q.len() {
                    index.raw_sums_into(q.row(qi), &mut out);
                    for (r, &got) in out.iter().enumerate() {
                        let want = part.raw_sum(q.row(qi), x.row(r));
                        assert!(
                            (got - want).abs() <= 1e-12 * (1.0 + want.abs()),
                            "{kernel:?} [{start}, {end}) row {r}: {got} vs {want}"
                        );
                    }
                }
                // Five dense cells: the last group of four is padded with zero values.
                let five: Vec<(u32, f32)> = (0..5).map(|i| (i, 0.1 + i as f32 * 0.2)).collect();
                let five = Vectors::sparse(300, [five.as_slice()]).unwrap();
                index.raw_sums_into(five.row(0), &mut out);
                for (r, &got) in out.iter().enumerate() {
                    let want = part.raw_sum(five.row(0), x.row(r));
                    assert!((got - want).abs() <= 1e-12 * (1.0 + want.abs()));
                }
                // A dense query reads the same.
                let dq: Vec<f32> = (0..300).map(|i| (i % 7) as f32 * 0.1).collect();
                index.raw_sums_into(VectorRef::Dense(&dq), &mut out);
                for (r, &got) in out.iter().enumerate() {
                    let want = part.raw_sum(VectorRef::Dense(&dq), x.row(r));
                    assert!((got - want).abs() <= 1e-9 * (1.0 + want.abs()));
                }
            }
        }
        let part = SumPart::new(PartKernel::ChiSquare, 1.0, 1.0, 0, 300);
        assert!(SparseIndex::new(&part, &Vectors::dense(2, vec![1.0; 4]).unwrap()).is_none());
    }

    #[test]
    fn the_radix_sort_orders_entries_as_a_sort_by_cell_and_row() {
        let mut g = SplitMix64::new(8);
        // Cells up to 2^30: two passes on the low bits after the top bits' buckets.
        let wide_rows: Vec<Vec<(u32, f32)>> = (0..60)
            .map(|_| {
                let mut cells: Vec<u32> = (0..200).map(|_| g.below(1 << 30) as u32).collect();
                cells.extend((0..20).map(|_| g.below(64) as u32 * 7919));
                cells.sort_unstable();
                cells.dedup();
                cells.into_iter().map(|c| (c, 0.5)).collect()
            })
            .collect();
        let wide = Vectors::sparse(1 << 30, wide_rows.iter().map(|r| r.as_slice())).unwrap();
        for (rows, dim, density) in [
            (90, 300u32, 0.1),
            (40, 1 << 20, 0.001),
            (3, 5, 1.0),
            (0, 1 << 30, 0.0),
        ] {
            let x = if rows == 0 {
                wide.clone()
            } else {
                random_sparse(&mut g, rows, dim, density)
            };
            for (start, end) in [(0, dim), (dim / 3, dim)] {
                let part = SumPart::new(PartKernel::ChiSquare, 1.0, 1.0, start, end);
                let (got, _) = entries_by_cell(&part, &x);
                let mut want: Vec<(u32, u32, f32)> = (0..x.len())
                    .flat_map(|r| {
                        let (idx, val) = sparse_segment(x.row(r), start, end);
                        idx.iter()
                            .zip(val)
                            .map(move |(&i, &v)| (i, r as u32, v))
                            .collect::<Vec<_>>()
                    })
                    .collect();
                want.sort_by_key(|&(cell, row, _)| (cell, row));
                assert_eq!(got, want, "{rows} rows of {dim}, [{start}, {end})");
            }
        }
    }

    #[test]
    fn a_short_output_stops_at_that_row() {
        let mut g = SplitMix64::new(3);
        let x = random_sparse(&mut g, 70, 100, 0.2);
        let part = SumPart::new(PartKernel::ChiSquare, 1.0, 1.0, 0, 100);
        let index = SparseIndex::new(&part, &x).unwrap();
        let (mut full, mut head) = (vec![0.0; 70], vec![f64::NAN; 12]);
        index.raw_sums_into(x.row(5), &mut full);
        index.raw_sums_into(x.row(5), &mut head);
        assert_eq!(&full[..12], &head[..]);
        // χ² of a vector with itself is (about) zero.
        assert!(full[5].abs() < 1e-6, "{}", full[5]);
        assert_eq!(index.rows(), 70);
        let stored: usize = (0..70).map(|r| x.row(r).values().len()).sum();
        assert_eq!(index.postings(), stored);
    }
}
