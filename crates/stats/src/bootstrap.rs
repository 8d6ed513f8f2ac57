//! Seeded percentile bootstrap intervals (Efron & Tibshirani 1993, ch. 13).
//!
//! Reproducible by seed, bit for bit: the generator is `rand_pcg::Pcg64` (pinned at =0.10.3 in
//! the workspace) seeded with `Pcg64::seed_from_u64(mix_seed(seed))`, resample indices are
//! drawn one after another in a fixed order with our own bounded-integer rule
//! ([`uniform_below`]), and nothing runs in parallel. The interval cannot equal scipy's
//! `stats.bootstrap` numerically (different generator), only statistically.

use rand_pcg::Pcg64;
use rand_pcg::rand_core::{Rng, SeedableRng};

use super::descriptive::{mean_unchecked, quantile_sorted_unchecked};
use super::error::{StatsError, require_finite, require_len, require_level};
use super::intervals::Interval;

/// Default number of resamples, as scipy's `stats.bootstrap` (`n_resamples=9999`).
pub const DEFAULT_RESAMPLES: usize = 9999;

/// SplitMix64 output function (Steele, Lea & Flood 2014, "Fast splittable pseudorandom number
/// generators", the `mix64` finalizer with the golden-ratio increment 0x9E3779B97F4A7C15):
/// z = s + γ; z = (z ⊕ z≫30)·0xBF58476D1CE4E5B9; z = (z ⊕ z≫27)·0x94D049BB133111EB;
/// return z ⊕ z≫31. A bijection on u64, so different seeds always give different generator
/// keys, and neighbouring seeds (0, 1, 2, …) give unrelated ones.
pub fn mix_seed(seed: u64) -> u64 {
    let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The generator a bootstrap with this seed uses: `Pcg64::seed_from_u64(mix_seed(seed))`.
pub fn bootstrap_rng(seed: u64) -> Pcg64 {
    Pcg64::seed_from_u64(mix_seed(seed))
}

/// Unbiased integer in [0, n) from 64-bit draws, by Lemire's multiply-and-reject method
/// (D. Lemire, "Fast random integer generation in an interval", ACM TOMACS 29(1), 2019).
/// Written out here rather than taken from `rand` so the resample indices depend only on the
/// PCG stream, never on a change of rand's sampling algorithm. `n` must be > 0.
pub fn uniform_below<R: Rng>(rng: &mut R, n: u64) -> u64 {
    debug_assert!(n > 0);
    let mut m = u128::from(rng.next_u64()) * u128::from(n);
    let mut low = m as u64;
    if low < n {
        let threshold = n.wrapping_neg() % n;
        while low < threshold {
            m = u128::from(rng.next_u64()) * u128::from(n);
            low = m as u64;
        }
    }
    (m >> 64) as u64
}

/// Percentile bootstrap interval of a statistic θ = `statistic(sample)`:
/// draw `resamples` samples of size n with replacement, θ*_b = statistic(resample b), and
/// return the type-7 quantiles of {θ*_b} at α/2 and 1 − α/2, α = 1 − `level` (Efron &
/// Tibshirani 1993, §13.3; the same quantile rule as scipy `bootstrap(method="percentile")`).
///
/// Needs n ≥ 1 finite values and `resamples` ≥ 2. A statistic that returns a non-finite value
/// for some resample gives `StatsError::Degenerate`.
pub fn percentile_interval<F>(
    values: &[f64],
    statistic: F,
    resamples: usize,
    level: f64,
    seed: u64,
) -> Result<Interval, StatsError>
where
    F: Fn(&[f64]) -> f64,
{
    require_len("values", values, 1)?;
    require_finite("values", values)?;
    require_level(level)?;
    if resamples < 2 {
        return Err(StatsError::OutOfRange {
            field: "resamples",
            value: resamples as f64,
            allowed: "at least 2 resamples (9999 is the default)",
        });
    }
    let n = values.len();
    let mut rng = bootstrap_rng(seed);
    let mut sample = vec![0.0; n];
    let mut thetas = Vec::with_capacity(resamples);
    for _ in 0..resamples {
        for slot in sample.iter_mut() {
            *slot = values[uniform_below(&mut rng, n as u64) as usize];
        }
        let theta = statistic(&sample);
        if !theta.is_finite() {
            return Err(StatsError::Degenerate {
                what: "bootstrap interval",
                reason: "the statistic is NaN or infinite for some resample",
            });
        }
        thetas.push(theta);
    }
    thetas.sort_by(f64::total_cmp);
    let alpha = 1.0 - level;
    Ok(Interval {
        low: quantile_sorted_unchecked(&thetas, alpha / 2.0),
        high: quantile_sorted_unchecked(&thetas, 1.0 - alpha / 2.0),
    })
}

/// Percentile bootstrap interval of the mean with [`DEFAULT_RESAMPLES`] resamples.
pub fn mean_interval(values: &[f64], level: f64, seed: u64) -> Result<Interval, StatsError> {
    percentile_interval(values, mean_unchecked, DEFAULT_RESAMPLES, level, seed)
}
