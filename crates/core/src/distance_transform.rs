//! The exact Euclidean distance transform of a grid (Felzenszwalb and Huttenlocher,
//! "Distance Transforms of Sampled Functions", Theory of Computing 2012): two passes of the
//! 1-D lower envelope of parabolas. The simulated worlds' clearance (laser) and the room
//! segmentation's distance map (map) both stand on it.

/// Squared Euclidean distance (in cells) of every cell to the nearest `true` cell
/// (Felzenszwalb & Huttenlocher's separable lower-envelope algorithm; `f64::INFINITY` where
/// there is none).
pub fn squared_distance_transform(blocked: &[bool], width: usize, height: usize) -> Vec<f64> {
    const FAR: f64 = 1e20;
    let mut d: Vec<f64> = blocked.iter().map(|&b| if b { 0.0 } else { FAR }).collect();
    let mut f = vec![0.0; width.max(height)];
    let mut out = vec![0.0; width.max(height)];
    let mut v = vec![0usize; width.max(height)];
    let mut z = vec![0.0; width.max(height) + 1];
    for i in 0..width {
        for j in 0..height {
            f[j] = d[j * width + i];
        }
        dt_1d(&f[..height], &mut out[..height], &mut v, &mut z);
        for j in 0..height {
            d[j * width + i] = out[j];
        }
    }
    for j in 0..height {
        f[..width].copy_from_slice(&d[j * width..(j + 1) * width]);
        dt_1d(&f[..width], &mut out[..width], &mut v, &mut z);
        d[j * width..(j + 1) * width].copy_from_slice(&out[..width]);
    }
    d.into_iter()
        .map(|x| if x >= FAR / 2.0 { f64::INFINITY } else { x })
        .collect()
}

/// One-dimensional squared distance transform of sampled function `f` (lower envelope of
/// parabolas).
fn dt_1d(f: &[f64], out: &mut [f64], v: &mut [usize], z: &mut [f64]) {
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
    for (q, o) in out.iter_mut().enumerate() {
        while z[k + 1] < q as f64 {
            k += 1;
        }
        let p = v[k];
        let dq = q as f64 - p as f64;
        *o = dq * dq + f[p];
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
}
