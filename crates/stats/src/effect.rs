//! Effect sizes: how far the ensemble lies from the baseline, in units of its spread, and
//! which share of specimens lies above or below it.

use serde::Serialize;
use statrs::function::gamma::ln_gamma;

use super::descriptive::{mean_unchecked, sample_sd_unchecked};
use super::error::{StatsError, require_finite, require_len};

fn require_finite_scalar(field: &'static str, x: f64) -> Result<(), StatsError> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(StatsError::OutOfRange {
            field,
            value: x,
            allowed: "a finite number",
        })
    }
}

/// One-sample Cohen's d against a reference value: d = (x̄ − baseline)/s, s the sample
/// standard deviation (Cohen 1988, §2.2, with the sample in place of the population sd).
/// Needs n ≥ 2; `StatsError::Degenerate` when s = 0 (d would be ±∞ or 0/0).
pub fn cohens_d_vs(values: &[f64], baseline: f64) -> Result<f64, StatsError> {
    require_len("values", values, 2)?;
    require_finite("values", values)?;
    require_finite_scalar("baseline", baseline)?;
    let m = mean_unchecked(values);
    let s = sample_sd_unchecked(values, m);
    if s == 0.0 {
        return Err(StatsError::Degenerate {
            what: "Cohen's d",
            reason: "the values have zero standard deviation",
        });
    }
    Ok((m - baseline) / s)
}

/// Pooled standard deviation s_p = √(((n_a − 1)s_a² + (n_b − 1)s_b²)/(n_a + n_b − 2)).
pub fn pooled_sd(a: &[f64], b: &[f64]) -> Result<f64, StatsError> {
    require_len("a", a, 2)?;
    require_len("b", b, 2)?;
    require_finite("a", a)?;
    require_finite("b", b)?;
    let (na, nb) = (a.len() as f64, b.len() as f64);
    let sa = sample_sd_unchecked(a, mean_unchecked(a));
    let sb = sample_sd_unchecked(b, mean_unchecked(b));
    Ok((((na - 1.0) * sa * sa + (nb - 1.0) * sb * sb) / (na + nb - 2.0)).sqrt())
}

/// Two-sample Cohen's d with the pooled sd: d = (ā − b̄)/s_p (Cohen 1988, eq. 2.5.2).
pub fn cohens_d_two_sample(a: &[f64], b: &[f64]) -> Result<f64, StatsError> {
    let sp = pooled_sd(a, b)?;
    if sp == 0.0 {
        return Err(StatsError::Degenerate {
            what: "Cohen's d",
            reason: "both samples have zero standard deviation",
        });
    }
    Ok((mean_unchecked(a) - mean_unchecked(b)) / sp)
}

/// Hedges' small-sample correction J(ν) = Γ(ν/2) / (√(ν/2)·Γ((ν−1)/2)), ν = n_a + n_b − 2, in
/// its exact gamma-function form (Hedges 1981, eq. 6e; ≈ 1 − 3/(4ν − 1)). Needs ν > 1.
pub fn hedges_correction(df: f64) -> f64 {
    (ln_gamma(df / 2.0) - ln_gamma((df - 1.0) / 2.0)).exp() / (df / 2.0).sqrt()
}

/// Hedges' g = J(n_a + n_b − 2)·(ā − b̄)/s_p, the bias-corrected two-sample standardized mean
/// difference (Hedges 1981; Hedges & Olkin 1985, ch. 5). Needs n_a, n_b ≥ 2 and
/// n_a + n_b ≥ 4 (so that ν > 1).
pub fn hedges_g(a: &[f64], b: &[f64]) -> Result<f64, StatsError> {
    let d = cohens_d_two_sample(a, b)?;
    let df = (a.len() + b.len()) as f64 - 2.0;
    Ok(hedges_correction(df) * d)
}

/// How the values lie relative to a baseline value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BaselineShares {
    pub above: usize,
    pub below: usize,
    pub equal: usize,
    /// above / n, below / n, equal / n.
    pub share_above: f64,
    pub share_below: f64,
    pub share_equal: f64,
}

/// Counts and shares of values strictly above, strictly below and exactly equal to the
/// baseline (exact float comparison). Needs n ≥ 1.
pub fn baseline_shares(values: &[f64], baseline: f64) -> Result<BaselineShares, StatsError> {
    require_len("values", values, 1)?;
    require_finite("values", values)?;
    require_finite_scalar("baseline", baseline)?;
    let above = values.iter().filter(|&&x| x > baseline).count();
    let below = values.iter().filter(|&&x| x < baseline).count();
    let equal = values.len() - above - below;
    let n = values.len() as f64;
    Ok(BaselineShares {
        above,
        below,
        equal,
        share_above: above as f64 / n,
        share_below: below as f64 / n,
        share_equal: equal as f64 / n,
    })
}
