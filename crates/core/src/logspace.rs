//! Log-space arithmetic: the naive Bayes scores and the temporal filters stay in log space so
//! that products over 16 codewords or 100 000 frames never underflow.

/// ln(sum(exp(v))), exact for a vector of -infinity (gives -infinity), stable for large |v|.
pub fn log_sum_exp(v: &[f64]) -> f64 {
    let m = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if m == f64::NEG_INFINITY || !m.is_finite() {
        return m;
    }
    m + v.iter().map(|&x| (x - m).exp()).sum::<f64>().ln()
}

/// Normalises log-weights in place so that their exponentials sum to 1; returns the
/// log-normaliser that was subtracted.
pub fn normalise_log(v: &mut [f64]) -> f64 {
    let z = log_sum_exp(v);
    if z.is_finite() {
        v.iter_mut().for_each(|x| *x -= z);
    }
    z
}

/// Index of the largest value, the lowest index on ties (NaN never wins).
pub fn arg_max(v: &[f64]) -> usize {
    let mut best = 0;
    for (i, &x) in v.iter().enumerate() {
        if x > v[best] || v[best].is_nan() {
            best = i;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_sum_exp_is_stable() {
        assert!((log_sum_exp(&[0.0, 0.0]) - 2f64.ln()).abs() < 1e-12);
        assert!((log_sum_exp(&[-1000.0, -1000.0]) - (-1000.0 + 2f64.ln())).abs() < 1e-9);
        assert_eq!(log_sum_exp(&[f64::NEG_INFINITY; 3]), f64::NEG_INFINITY);
        let mut v = vec![-1e4, -1e4 + 1.0];
        normalise_log(&mut v);
        let s: f64 = v.iter().map(|x| x.exp()).sum();
        assert!((s - 1.0).abs() < 1e-12);
    }

    #[test]
    fn arg_max_prefers_lowest_index() {
        assert_eq!(arg_max(&[1.0, 3.0, 3.0]), 1);
        assert_eq!(arg_max(&[f64::NAN, 0.0]), 1);
    }
}
