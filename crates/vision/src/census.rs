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

/// Census codes of the centre row `r1`: `out[i]` is the code of column `i + 1`;
/// `out.len()` must be `r1.len() - 2`.
#[inline]
pub fn census_row<T: Copy + PartialOrd>(r0: &[T], r1: &[T], r2: &[T], out: &mut [u8]) {
    let n = out.len();
    let (r0, r1, r2) = (&r0[..n + 2], &r1[..n + 2], &r2[..n + 2]);
    for i in 0..n {
        let c = r1[i + 1];
        out[i] = ((c >= r0[i]) as u8) << 7
            | ((c >= r0[i + 1]) as u8) << 6
            | ((c >= r0[i + 2]) as u8) << 5
            | ((c >= r1[i]) as u8) << 4
            | ((c >= r1[i + 2]) as u8) << 3
            | ((c >= r2[i]) as u8) << 2
            | ((c >= r2[i + 1]) as u8) << 1
            | (c >= r2[i + 2]) as u8;
    }
}

/// The census transform of a row-major `width x height` array: `(width-2, height-2, codes)`,
/// code (i, j) belonging to input pixel (i+1, j+1). Empty for arrays under 3x3.
pub fn census_transform<T: Copy + PartialOrd>(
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
    fn equality_sets_the_bit_and_works_on_u32() {
        assert_eq!(census_transform(3, 3, &[5u32; 9]).2, vec![255]);
        let rising: Vec<u32> = (0..9).collect();
        // Centre 4 >= 0,1,2,3 (the first four) and < 5,6,7,8.
        assert_eq!(census_transform(3, 3, &rising).2, vec![0b1111_0000]);
    }

    #[test]
    fn too_small_inputs_give_no_codes() {
        assert!(census_transform(2, 5, &[0u8; 10]).2.is_empty());
        assert!(census_transform(3, 3, &[0u8; 8]).2.is_empty());
    }
}
