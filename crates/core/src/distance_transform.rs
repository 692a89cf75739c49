//! The exact Euclidean distance transform of a grid (Felzenszwalb and Huttenlocher,
//! "Distance Transforms of Sampled Functions", Theory of Computing 2012): two passes of the
//! 1-D lower envelope of parabolas. The simulated worlds' clearance (laser) and the room
//! segmentation's distance map (map) both stand on it.

/// Squared Euclidean distance (in cells) of every cell to the nearest `true` cell
/// (Felzenszwalb & Huttenlocher's separable lower-envelope algorithm; `f64::INFINITY` where
/// there is none).
pub fn squared_distance_transform(blocked: &[bool], width: usize, height: usize) -> Vec<f64> {
    transform(blocked, width, height).0
}

/// The index (row-major) of a nearest `true` cell of every cell (itself for a `true` cell),
/// from the same passes as [`squared_distance_transform`] (the feature transform); `None`
/// where there is no `true` cell at all.
pub fn nearest_blocked(blocked: &[bool], width: usize, height: usize) -> Vec<Option<usize>> {
    let (d, nearest) = transform(blocked, width, height);
    d.iter()
        .zip(nearest)
        .map(|(&d, n)| d.is_finite().then_some(n))
        .collect()
}

/// Both: the squared distances and the nearest `true` cells.
fn transform(blocked: &[bool], width: usize, height: usize) -> (Vec<f64>, Vec<usize>) {
    const FAR: f64 = 1e20;
    let mut d: Vec<f64> = blocked.iter().map(|&b| if b { 0.0 } else { FAR }).collect();
    let n = width.max(height);
    let mut f = vec![0.0; n];
    let mut out = vec![0.0; n];
    let mut arg = vec![0usize; n];
    let mut v = vec![0usize; n];
    let mut z = vec![0.0; n + 1];
    // The nearest row within each column, then the nearest column along each row.
    let mut row_of = vec![0usize; d.len()];
    for i in 0..width {
        for j in 0..height {
            f[j] = d[j * width + i];
        }
        dt_1d(
            &f[..height],
            &mut out[..height],
            &mut arg[..height],
            &mut v,
            &mut z,
        );
        for j in 0..height {
            d[j * width + i] = out[j];
            row_of[j * width + i] = arg[j];
        }
    }
    let mut nearest = vec![0usize; d.len()];
    for j in 0..height {
        f[..width].copy_from_slice(&d[j * width..(j + 1) * width]);
        dt_1d(
            &f[..width],
            &mut out[..width],
            &mut arg[..width],
            &mut v,
            &mut z,
        );
        d[j * width..(j + 1) * width].copy_from_slice(&out[..width]);
        for i in 0..width {
            let column = arg[i];
            nearest[j * width + i] = row_of[j * width + column] * width + column;
        }
    }
    let d = d
        .into_iter()
        .map(|x| if x >= FAR / 2.0 { f64::INFINITY } else { x })
        .collect();
    (d, nearest)
}

/// One-dimensional squared distance transform of sampled function `f` (lower envelope of
/// parabolas), with the sample each value comes from in `arg`.
fn dt_1d(f: &[f64], out: &mut [f64], arg: &mut [usize], v: &mut [usize], z: &mut [f64]) {
    let n = f.len();
    if n == 0 {
        return;
    }
    let mut k = 0usize;
    v[0] = 0;
    z[0] = f64::NEG_INFINITY;
    z[1] = f64::INFINITY;
    for q in 1..n {
        loop {
            let p = v[k];
            let s = ((f[q] + (q * q) as f64) - (f[p] + (p * p) as f64)) / (2.0 * (q - p) as f64);
            if s <= z[k] && k > 0 {
                k -= 1;
                continue;
            }
            if s <= z[k] {
                // k == 0 and the new parabola is lower everywhere: replace it.
                v[0] = q;
                z[0] = f64::NEG_INFINITY;
                z[1] = f64::INFINITY;
                break;
            }
            k += 1;
            v[k] = q;
            z[k] = s;
            z[k + 1] = f64::INFINITY;
            break;
        }
    }
    k = 0;
    for (q, (o, a)) in out.iter_mut().zip(arg.iter_mut()).enumerate() {
        while z[k + 1] < q as f64 {
            k += 1;
        }
        let p = v[k];
        let dq = q as f64 - p as f64;
        *o = dq * dq + f[p];
        *a = p;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::SplitMix64;

    #[test]
    fn distance_transform_matches_brute_force() {
        let (w, h) = (13, 9);
        let mut g = SplitMix64::new(5);
        let blocked: Vec<bool> = (0..w * h).map(|_| g.below(7) == 0).collect();
        let d = squared_distance_transform(&blocked, w, h);
        for (c, &dc) in d.iter().enumerate() {
            let best = (0..w * h)
                .filter(|&o| blocked[o])
                .map(|o| {
                    let (dx, dy) = (
                        (c % w) as f64 - (o % w) as f64,
                        (c / w) as f64 - (o / w) as f64,
                    );
                    dx * dx + dy * dy
                })
                .fold(f64::INFINITY, f64::min);
            assert_eq!(dc, best, "cell {c}");
        }
    }

    #[test]
    fn the_nearest_cell_is_at_the_distance() {
        let (w, h) = (23, 17);
        let mut g = SplitMix64::new(9);
        let blocked: Vec<bool> = (0..w * h).map(|_| g.next_u64() % 9 == 0).collect();
        let d = squared_distance_transform(&blocked, w, h);
        let n = nearest_blocked(&blocked, w, h);
        for c in 0..w * h {
            let o = n[c].unwrap();
            assert!(blocked[o]);
            let (dx, dy) = (
                (c % w) as f64 - (o % w) as f64,
                (c / w) as f64 - (o / w) as f64,
            );
            assert_eq!(dx * dx + dy * dy, d[c], "cell {c}");
        }
        assert!(nearest_blocked(&[false; 6], 3, 2)
            .iter()
            .all(|n| n.is_none()));
    }
}
