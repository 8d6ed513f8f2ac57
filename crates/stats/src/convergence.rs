//! Convergence of the ensemble mean with the number of specimens, and the stop rule "add
//! seeds until the 95 % interval half-width falls below REL of the mean"
//! (docs/statistics.md §5: a mean to ±h at 95 % needs N ≈ (1.96·s/h)²).

use serde::Serialize;

use super::descriptive::{mean_unchecked, sample_sd_unchecked};
use super::error::{StatsError, require_finite, require_level};
use super::intervals::t_half_width;

/// The estimate after the first `n` specimens.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ConvergencePoint {
    pub n: usize,
    pub mean: f64,
    /// Sample sd of the first n values; `None` for n = 1.
    pub sd: Option<f64>,
    /// Student-t half-width t_{1−α/2, n−1}·s/√n; `None` for n = 1.
    pub half_width: Option<f64>,
    /// half_width / |mean|; `None` for n = 1 or mean = 0.
    pub relative_half_width: Option<f64>,
}

/// Running mean and t-interval half-width for n = 1, 2, …, N, in the order the values are
/// given (the specimen order, so the table shows what stopping after n specimens would have
/// reported). Uses Welford's update (Welford 1962): m_k = m_{k−1} + (x_k − m_{k−1})/k,
/// M_k = M_{k−1} + (x_k − m_{k−1})(x_k − m_k), s_k² = M_k/(k − 1). The last point agrees with
/// the two-pass [`t_half_width`] of the whole sample to rounding, not bit for bit.
pub fn running_convergence(
    values: &[f64],
    level: f64,
) -> Result<Vec<ConvergencePoint>, StatsError> {
    require_finite("values", values)?;
    require_level(level)?;
    let mut out = Vec::with_capacity(values.len());
    let (mut m, mut m2) = (0.0f64, 0.0f64);
    for (i, &x) in values.iter().enumerate() {
        let k = i + 1;
        let delta = x - m;
        m += delta / k as f64;
        m2 += delta * (x - m);
        let sd = (k >= 2).then(|| (m2.max(0.0) / (k as f64 - 1.0)).sqrt());
        let half_width = match sd {
            Some(s) => Some(t_half_width(s, k, level)?),
            None => None,
        };
        let relative_half_width = half_width.filter(|_| m != 0.0).map(|h| h / m.abs());
        out.push(ConvergencePoint {
            n: k,
            mean: m,
            sd,
            half_width,
            relative_half_width,
        });
    }
    Ok(out)
}

/// Stop rule: true when the 95 % Student-t half-width of the mean of `values` is strictly
/// below `rel`·|mean|, i.e. t_{0.975, n−1}·s/√n < rel·|x̄|.
///
/// False — "keep adding seeds" — whenever the rule cannot be decided: n < 2, any non-finite
/// value, `rel` not a finite number > 0, or a mean of exactly 0 (no relative precision can be
/// reached). Callers should also impose a minimum n: with two equal values the half-width is
/// already 0.
pub fn half_width_below(values: &[f64], rel: f64) -> bool {
    if values.len() < 2 || values.iter().any(|v| !v.is_finite()) {
        return false;
    }
    if !(rel > 0.0 && rel.is_finite()) {
        return false;
    }
    let m = mean_unchecked(values);
    let s = sample_sd_unchecked(values, m);
    match t_half_width(s, values.len(), 0.95) {
        Ok(h) => m != 0.0 && h < rel * m.abs(),
        Err(_) => false,
    }
}
