//! t tests: one sample against a reference value, and Welch's two-sample test.
//!
//! statrs 0.19.1 has `ttest_onesample`, but it forms the two-sided p-value as
//! 2·(1 − cdf(|t|)), which cancels for small p (measured: p = 1.15449e-10 where scipy gives
//! 1.154489e-10, a relative error of 6.5e-7); here p = 2·sf(|t|) with the survival function
//! evaluated directly, as scipy does. Welch's test is not in statrs.

use serde::Serialize;

use super::descriptive::{mean_unchecked, sample_sd_unchecked};
use super::distributions::student_t_sf;
use super::error::{StatsError, require_finite, require_len};

/// A t statistic, its degrees of freedom and the two-sided p-value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TTest {
    pub statistic: f64,
    pub df: f64,
    pub p_value: f64,
}

fn two_sided_p(t: f64, df: f64) -> Result<f64, StatsError> {
    Ok((2.0 * student_t_sf(t.abs(), df)?).min(1.0))
}

/// One-sample t test of H₀: E(X) = μ against the two-sided alternative:
/// t = (x̄ − μ)/(s/√n), ν = n − 1, p = 2·P(T_ν > |t|) (Student 1908; scipy
/// `ttest_1samp(values, mu)`, R `t.test(x, mu = mu)`).
///
/// Needs n ≥ 2 finite values. With s = 0 the statistic is ±∞ and p = 0 when x̄ ≠ μ (as
/// scipy); when also x̄ = μ it is 0/0 and a `StatsError::Degenerate` is returned.
pub fn one_sample_t(values: &[f64], mu: f64) -> Result<TTest, StatsError> {
    require_len("values", values, 2)?;
    require_finite("values", values)?;
    if !mu.is_finite() {
        return Err(StatsError::OutOfRange {
            field: "mu",
            value: mu,
            allowed: "a finite reference value",
        });
    }
    let n = values.len() as f64;
    let m = mean_unchecked(values);
    let s = sample_sd_unchecked(values, m);
    let df = n - 1.0;
    let diff = m - mu;
    if s == 0.0 {
        if diff == 0.0 {
            return Err(StatsError::Degenerate {
                what: "one-sample t statistic",
                reason: "every value equals the reference value (0/0)",
            });
        }
        return Ok(TTest {
            statistic: diff.signum() * f64::INFINITY,
            df,
            p_value: 0.0,
        });
    }
    let t = diff / (s / n.sqrt());
    Ok(TTest {
        statistic: t,
        df,
        p_value: two_sided_p(t, df)?,
    })
}

/// Welch's unequal-variance two-sample t test of H₀: E(A) = E(B) (Welch 1947):
/// t = (ā − b̄)/√(s_a²/n_a + s_b²/n_b), with the Welch–Satterthwaite degrees of freedom
/// ν = (s_a²/n_a + s_b²/n_b)² / ((s_a²/n_a)²/(n_a − 1) + (s_b²/n_b)²/(n_b − 1)),
/// p = 2·P(T_ν > |t|) (scipy `ttest_ind(a, b, equal_var=False)`, R `t.test(a, b)`).
///
/// Needs n ≥ 2 finite values in each sample; `StatsError::Degenerate` when both samples have
/// zero variance (ν is then 0/0).
pub fn welch_t(a: &[f64], b: &[f64]) -> Result<TTest, StatsError> {
    require_len("a", a, 2)?;
    require_len("b", b, 2)?;
    require_finite("a", a)?;
    require_finite("b", b)?;
    let (na, nb) = (a.len() as f64, b.len() as f64);
    let (ma, mb) = (mean_unchecked(a), mean_unchecked(b));
    let (sa, sb) = (sample_sd_unchecked(a, ma), sample_sd_unchecked(b, mb));
    let (va, vb) = (sa * sa / na, sb * sb / nb);
    if va + vb == 0.0 {
        return Err(StatsError::Degenerate {
            what: "Welch t statistic",
            reason: "both samples have zero variance",
        });
    }
    let t = (ma - mb) / (va + vb).sqrt();
    let df = (va + vb) * (va + vb) / (va * va / (na - 1.0) + vb * vb / (nb - 1.0));
    Ok(TTest {
        statistic: t,
        df,
        p_value: two_sided_p(t, df)?,
    })
}
