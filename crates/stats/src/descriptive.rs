//! Descriptive statistics of one sample: n, mean, standard deviation, standard error, median,
//! quartiles, min, max.
//!
//! Quantiles use the linear-interpolation definition that is the default of numpy
//! (`np.quantile(..., method="linear")`), pandas, DuckDB `quantile_cont` and R
//! (`quantile(type = 7)`), **not** statrs' `OrderStatistics::quantile`, which is R type 8
//! (median-unbiased) and would disagree with users' notebooks at small n
//! (docs/statistics.md §6).
//!
//! All functions take finite values only and report a `StatsError` otherwise; skipping NaN
//! rows is the caller's decision (see `summary.rs`).

use serde::Serialize;

use super::error::{StatsError, require_finite, require_len};

/// Arithmetic mean x̄ = Σxᵢ / n, refined by one correction pass x̄ += Σ(xᵢ − x̄)/n so the result
/// is within about one ulp of the exact mean even when the naive sum rounds (numpy uses
/// pairwise summation instead; both agree to ~1e-15 relative).
pub fn mean(values: &[f64]) -> Result<f64, StatsError> {
    require_len("values", values, 1)?;
    require_finite("values", values)?;
    Ok(mean_unchecked(values))
}

pub(crate) fn mean_unchecked(values: &[f64]) -> f64 {
    let n = values.len() as f64;
    let m0 = values.iter().sum::<f64>() / n;
    let correction = values.iter().map(|x| x - m0).sum::<f64>() / n;
    let m = m0 + correction;
    // Constant data must give exactly that constant (and an sd of exactly 0 below).
    if all_equal(values) { values[0] } else { m }
}

fn all_equal(values: &[f64]) -> bool {
    values.iter().all(|&x| x == values[0])
}

/// Sample standard deviation s = √(Σ(xᵢ − x̄)² / (n − 1)) (Bessel's correction; numpy
/// `std(ddof=1)`, R `sd`). Two-pass for accuracy; exactly 0 when all values are equal.
/// Needs n ≥ 2.
pub fn sample_sd(values: &[f64]) -> Result<f64, StatsError> {
    require_len("values", values, 2)?;
    require_finite("values", values)?;
    Ok(sample_sd_unchecked(values, mean_unchecked(values)))
}

pub(crate) fn sample_sd_unchecked(values: &[f64], mean: f64) -> f64 {
    if all_equal(values) {
        return 0.0;
    }
    let ss: f64 = values.iter().map(|x| (x - mean) * (x - mean)).sum();
    (ss / (values.len() as f64 - 1.0)).sqrt()
}

/// Quantile of already **sorted** finite data by R's type 7 / numpy's default "linear" rule:
/// h = (n − 1)·p, Q(p) = x₍⌊h⌋₎ + (h − ⌊h⌋)·(x₍⌊h⌋+1₎ − x₍⌊h⌋₎) with 0-based order statistics
/// (Hyndman & Fan 1996, definition 7). The interpolation is written like numpy's `_lerp`
/// (from the upper point when the fraction is ≥ ½) so the result is monotone in p and exact at
/// the order statistics. Needs 0 ≤ p ≤ 1 and n ≥ 1.
pub fn quantile_sorted(sorted: &[f64], p: f64) -> Result<f64, StatsError> {
    require_len("sorted", sorted, 1)?;
    if !(0.0..=1.0).contains(&p) {
        return Err(StatsError::OutOfRange {
            field: "p",
            value: p,
            allowed: "a probability in [0, 1]",
        });
    }
    Ok(quantile_sorted_unchecked(sorted, p))
}

pub(crate) fn quantile_sorted_unchecked(sorted: &[f64], p: f64) -> f64 {
    let n = sorted.len();
    let h = (n as f64 - 1.0) * p;
    let lo = (h.floor() as usize).min(n - 1);
    let hi = (lo + 1).min(n - 1);
    let t = h - lo as f64;
    let (a, b) = (sorted[lo], sorted[hi]);
    let diff = b - a;
    if t >= 0.5 {
        b - diff * (1.0 - t)
    } else {
        a + diff * t
    }
}

/// Type-7 quantile of unsorted finite data (sorts a copy; see [`quantile_sorted`]).
pub fn quantile(values: &[f64], p: f64) -> Result<f64, StatsError> {
    require_finite("values", values)?;
    let sorted = sorted_copy(values);
    quantile_sorted(&sorted, p)
}

pub(crate) fn sorted_copy(values: &[f64]) -> Vec<f64> {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    v
}

/// The usual one-line description of a sample.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Descriptive {
    /// Number of values.
    pub n: usize,
    /// Arithmetic mean ([`mean`]).
    pub mean: f64,
    /// Sample standard deviation ([`sample_sd`]); `None` for n = 1.
    pub sd: Option<f64>,
    /// Standard error of the mean s/√n; `None` for n = 1.
    pub se: Option<f64>,
    /// Type-7 median.
    pub median: f64,
    /// Type-7 lower quartile Q(0.25).
    pub q1: f64,
    /// Type-7 upper quartile Q(0.75).
    pub q3: f64,
    pub min: f64,
    pub max: f64,
}

/// n, mean, sd, se, median, quartiles, min and max of finite data (n ≥ 1).
pub fn describe(values: &[f64]) -> Result<Descriptive, StatsError> {
    require_len("values", values, 1)?;
    require_finite("values", values)?;
    let n = values.len();
    let mean = mean_unchecked(values);
    let sd = (n >= 2).then(|| sample_sd_unchecked(values, mean));
    let se = sd.map(|s| s / (n as f64).sqrt());
    let sorted = sorted_copy(values);
    Ok(Descriptive {
        n,
        mean,
        sd,
        se,
        median: quantile_sorted_unchecked(&sorted, 0.5),
        q1: quantile_sorted_unchecked(&sorted, 0.25),
        q3: quantile_sorted_unchecked(&sorted, 0.75),
        min: sorted[0],
        max: sorted[n - 1],
    })
}
