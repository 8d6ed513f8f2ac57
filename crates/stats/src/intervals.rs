//! Two-sided confidence intervals: Student-t for a mean, Wilson and Clopper–Pearson for a
//! binomial proportion (the probability of failure).

use serde::Serialize;

use super::descriptive::{mean_unchecked, sample_sd_unchecked};
use super::distributions::{beta_quantile, normal_quantile, student_t_quantile};
use super::error::{StatsError, require_finite, require_len, require_level};

/// A closed interval [low, high].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Interval {
    pub low: f64,
    pub high: f64,
}

impl Interval {
    /// high − low.
    pub fn width(&self) -> f64 {
        self.high - self.low
    }

    /// Whether `x` lies in [low, high].
    pub fn contains(&self, x: f64) -> bool {
        self.low <= x && x <= self.high
    }
}

/// Half-width of the two-sided Student-t interval of a mean: t_{1−α/2, n−1} · s/√n with
/// α = 1 − `level` (any statistics textbook; scipy `stats.t.interval(level, n−1, loc, se)`).
/// Needs n ≥ 2 and a finite s ≥ 0.
pub fn t_half_width(sd: f64, n: usize, level: f64) -> Result<f64, StatsError> {
    require_level(level)?;
    if n < 2 {
        return Err(StatsError::TooFew {
            field: "n",
            needed: 2,
            got: n,
        });
    }
    if !(sd >= 0.0 && sd.is_finite()) {
        return Err(StatsError::OutOfRange {
            field: "sd",
            value: sd,
            allowed: "a finite standard deviation ≥ 0",
        });
    }
    let t = student_t_quantile(0.5 + 0.5 * level, n as f64 - 1.0)?;
    Ok(t * sd / (n as f64).sqrt())
}

/// Student-t interval x̄ ± t_{1−α/2, n−1} · s/√n from summary numbers (see [`t_half_width`]).
pub fn t_interval(mean: f64, sd: f64, n: usize, level: f64) -> Result<Interval, StatsError> {
    if !mean.is_finite() {
        return Err(StatsError::OutOfRange {
            field: "mean",
            value: mean,
            allowed: "a finite number",
        });
    }
    let h = t_half_width(sd, n, level)?;
    Ok(Interval {
        low: mean - h,
        high: mean + h,
    })
}

/// Student-t interval of the mean of finite data (n ≥ 2). Zero-width when all values are
/// equal.
pub fn t_interval_mean(values: &[f64], level: f64) -> Result<Interval, StatsError> {
    require_len("values", values, 2)?;
    require_finite("values", values)?;
    let m = mean_unchecked(values);
    t_interval(m, sample_sd_unchecked(values, m), values.len(), level)
}

fn check_counts(successes: u64, n: u64) -> Result<(), StatsError> {
    if n == 0 {
        return Err(StatsError::TooFew {
            field: "n",
            needed: 1,
            got: 0,
        });
    }
    if successes > n {
        return Err(StatsError::OutOfRange {
            field: "successes",
            value: successes as f64,
            allowed: "a count between 0 and n",
        });
    }
    Ok(())
}

/// Wilson score interval for a binomial proportion p̂ = k/n, without continuity correction
/// (Wilson 1927; Newcombe 1998 method 3; scipy `binomtest(k, n).proportion_ci(level,
/// method="wilson")`, R `prop.test(correct = FALSE)$conf.int`):
///
/// centre = (2np̂ + z²) / (2(n + z²)), half = z·√(4np̂(1 − p̂) + z²) / (2(n + z²)),
/// z = Φ⁻¹(1 − α/2),
///
/// with low = 0 exactly at k = 0 and high = 1 exactly at k = n (as scipy does; the formula
/// gives those values up to rounding).
pub fn wilson_interval(successes: u64, n: u64, level: f64) -> Result<Interval, StatsError> {
    check_counts(successes, n)?;
    require_level(level)?;
    let z = normal_quantile(0.5 + 0.5 * level)?;
    let nf = n as f64;
    let p = successes as f64 / nf;
    let denom = 2.0 * (nf + z * z);
    let centre = (2.0 * nf * p + z * z) / denom;
    let half = z / denom * (4.0 * nf * p * (1.0 - p) + z * z).sqrt();
    Ok(Interval {
        low: if successes == 0 { 0.0 } else { centre - half },
        high: if successes == n { 1.0 } else { centre + half },
    })
}

/// Clopper–Pearson ("exact") interval for a binomial proportion (Clopper & Pearson 1934):
///
/// low = B⁻¹(α/2; k, n − k + 1) (0 when k = 0), high = B⁻¹(1 − α/2; k + 1, n − k) (1 when
/// k = n),
///
/// B⁻¹ the Beta quantile. Same limits as scipy `binomtest(k, n).proportion_ci(level,
/// method="exact")` (which solves the equivalent binomial-tail equations with brentq, to
/// ~2e-12) and R `binom.test(k, n)$conf.int`. With k = 0 the upper limit is 1 − (α/2)^{1/n},
/// the exact form behind the "rule of three" (≈ 3/n at one-sided 95 %).
pub fn clopper_pearson_interval(
    successes: u64,
    n: u64,
    level: f64,
) -> Result<Interval, StatsError> {
    check_counts(successes, n)?;
    require_level(level)?;
    let alpha = 1.0 - level;
    let k = successes as f64;
    let nf = n as f64;
    let low = if successes == 0 {
        0.0
    } else {
        beta_quantile(alpha / 2.0, k, nf - k + 1.0)?
    };
    let high = if successes == n {
        1.0
    } else {
        beta_quantile(1.0 - alpha / 2.0, k + 1.0, nf - k)?
    };
    Ok(Interval { low, high })
}
