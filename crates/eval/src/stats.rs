//! Statistics over repeated trials: mean and standard deviation, and the paired t-test the
//! room-categorization paper uses to compare settings (Uršič et al. 2013, Sec. 6.1.1 and
//! Fig. 8 c: "a series of t-tests ... the null hypothesis, at alpha = 0.01 significance level,
//! that the two distributions of calculated accuracies have equal means").
//!
//! The trials of two settings share their random splits (the same seeds), so the test is
//! paired: t = mean(d) / (sd(d) / sqrt(n)) over the per-trial differences d, with n - 1
//! degrees of freedom, two-sided. The Student t distribution function comes from the
//! regularised incomplete beta function, evaluated by its continued fraction (Lentz's method,
//! as in Press et al., Numerical Recipes, Sec. 6.4).

use placekit_core::{Error, Result};
use serde::{Deserialize, Serialize};

/// Mean and sample standard deviation (sd 0 for fewer than two values; mean 0 for none).
pub fn mean_sd(v: &[f64]) -> (f64, f64) {
    if v.is_empty() {
        return (0.0, 0.0);
    }
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    if v.len() < 2 {
        return (mean, 0.0);
    }
    let ss: f64 = v.iter().map(|x| (x - mean).powi(2)).sum();
    (mean, (ss / (v.len() - 1) as f64).sqrt())
}

/// The outcome of a paired t-test.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TTest {
    /// The t statistic (NaN-free: 0 when every difference is 0).
    pub t: f64,
    /// Degrees of freedom.
    pub dof: usize,
    /// Two-sided p-value.
    pub p: f64,
    /// Mean difference (first minus second).
    pub mean_difference: f64,
}

impl TTest {
    /// True when the null hypothesis of equal means is rejected at `alpha`.
    pub fn rejects(&self, alpha: f64) -> bool {
        self.p < alpha
    }
}

/// The paired t-test of `a` against `b` (same trials in the same order).
pub fn paired_t_test(a: &[f64], b: &[f64]) -> Result<TTest> {
    if a.len() != b.len() || a.len() < 2 {
        return Err(Error::InvalidData(format!(
            "a paired t-test needs two equally long samples of at least 2 trials ({} and {})",
            a.len(),
            b.len()
        )));
    }
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
    let (mean, sd) = mean_sd(&d);
    let dof = d.len() - 1;
    if sd == 0.0 {
        // Every trial differs by the same amount: no variance to test against.
        let p = if mean == 0.0 { 1.0 } else { 0.0 };
        return Ok(TTest {
            t: if mean == 0.0 {
                0.0
            } else {
                mean.signum() * f64::INFINITY
            },
            dof,
            p,
            mean_difference: mean,
        });
    }
    let t = mean / (sd / (d.len() as f64).sqrt());
    Ok(TTest {
        t,
        dof,
        p: student_t_two_sided(t, dof as f64),
        mean_difference: mean,
    })
}

/// P(|T| >= |t|) for Student's t with `dof` degrees of freedom.
pub fn student_t_two_sided(t: f64, dof: f64) -> f64 {
    let x = dof / (dof + t * t);
    incomplete_beta(dof / 2.0, 0.5, x).clamp(0.0, 1.0)
}

/// ln Γ(x) for x > 0 (Lanczos approximation, g = 7, 9 coefficients; relative error < 1e-15).
fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection.
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + G + 0.5;
    for (i, &c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// The regularised incomplete beta function I_x(a, b).
pub fn incomplete_beta(a: f64, b: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let front =
        (ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln()).exp();
    // The continued fraction converges fast for x < (a + 1) / (a + b + 2); else use symmetry.
    if x < (a + 1.0) / (a + b + 2.0) {
        front * beta_fraction(a, b, x) / a
    } else {
        1.0 - front * beta_fraction(b, a, 1.0 - x) / b
    }
}

/// The continued fraction of the incomplete beta function (modified Lentz).
fn beta_fraction(a: f64, b: f64, x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    const EPS: f64 = 1e-15;
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let guard = |v: f64| if v.abs() < TINY { TINY } else { v };
    // One Lentz update with the fraction's next coefficient: returns the factor of h.
    let step = |aa: f64, c: &mut f64, d: &mut f64| {
        *d = 1.0 / guard(1.0 + aa * *d);
        *c = guard(1.0 + aa / *c);
        *d * *c
    };
    let mut c = 1.0;
    let mut d = 1.0 / guard(1.0 - qab * x / qap);
    let mut h = d;
    for m in 1..=300 {
        let m = m as f64;
        let m2 = 2.0 * m;
        h *= step(m * (b - m) * x / ((qam + m2) * (a + m2)), &mut c, &mut d);
        let del = step(
            -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2)),
            &mut c,
            &mut d,
        );
        h *= del;
        if (del - 1.0).abs() < EPS {
            break;
        }
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_distribution_matches_tables() {
        // Two-sided critical values: t_{0.975, 10} = 2.228, t_{0.995, 999} = 2.581,
        // t_{0.975, 1} = 12.706.
        assert!((student_t_two_sided(2.228_139, 10.0) - 0.05).abs() < 1e-5);
        assert!((student_t_two_sided(2.580_755, 999.0) - 0.01).abs() < 1e-5);
        assert!((student_t_two_sided(12.706_2, 1.0) - 0.05).abs() < 1e-5);
        assert!((student_t_two_sided(0.0, 5.0) - 1.0).abs() < 1e-12);
        assert!((ln_gamma(5.0) - 24f64.ln()).abs() < 1e-12);
        assert!((ln_gamma(0.5) - std::f64::consts::PI.sqrt().ln()).abs() < 1e-12);
    }

    #[test]
    fn paired_test_separates_shifted_samples() {
        let a: Vec<f64> = (0..50)
            .map(|i| 0.8 + 0.01 * ((i * 7) % 11) as f64)
            .collect();
        let b: Vec<f64> = a
            .iter()
            .enumerate()
            .map(|(i, x)| x - 0.02 + 0.001 * (i % 3) as f64)
            .collect();
        let t = paired_t_test(&a, &b).unwrap();
        assert!(t.rejects(0.01) && t.mean_difference > 0.0);
        let same = paired_t_test(&a, &a).unwrap();
        assert!(!same.rejects(0.01) && same.p == 1.0);
        assert!(paired_t_test(&a, &b[..3]).is_err());
        assert_eq!(mean_sd(&[2.0, 4.0]), (3.0, 2f64.sqrt()));
    }
}
