//! Wilcoxon signed-rank test of one sample against a reference value (Wilcoxon 1945).
//!
//! Not in statrs. Written to reproduce scipy 1.17 `stats.wilcoxon(values - mu)` with its
//! defaults (`zero_method="wilcox"`, `correction=False`, `alternative="two-sided"`,
//! `method="auto"`), whose `auto` rule is:
//!
//! * n > 50 (n counts the zero differences too): normal approximation;
//! * n ≤ 50, no zero differences and no ties among |dᵢ|: exact null distribution;
//! * n ≤ 13 with zeros or ties: exact sign-flip permutation distribution (scipy runs
//!   `permutation_test`, which enumerates all 2ⁿ sign patterns since 2¹³ < 9999 resamples);
//! * 14 ≤ n ≤ 50 with zeros or ties: normal approximation.
//!
//! This rule is scipy 1.17's (read from its `_wilcoxon.py`); other scipy releases have used
//! other thresholds. R's `wilcox.test` uses the exact distribution for n < 50 without ties or
//! zeros and otherwise the normal approximation *with* a continuity correction, so p-values
//! from R differ slightly in the tied / zero / large-n cases.

use serde::Serialize;

use super::distributions::normal_sf;
use super::error::{StatsError, require_finite};
use super::ranks::average_ranks;

/// How the p-value of a rank test was obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RankTestMethod {
    /// Exact null distribution of the statistic (no ties, no zeros).
    Exact,
    /// Exact permutation distribution conditional on the observed ranks (ties or zeros).
    Permutation,
    /// Normal approximation with the tie correction of the variance.
    Normal,
}

/// Result of [`signed_rank`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SignedRank {
    /// min(R⁺, R⁻), the statistic scipy reports for the two-sided test.
    pub statistic: f64,
    /// Sum of the ranks of |dᵢ| over positive differences.
    pub r_plus: f64,
    /// Sum of the ranks over negative differences.
    pub r_minus: f64,
    /// Number of non-zero differences (the ones ranked).
    pub n_nonzero: usize,
    /// Number of differences exactly zero (dropped, `zero_method="wilcox"`).
    pub n_zero: usize,
    /// Two-sided p-value.
    pub p_value: f64,
    pub method: RankTestMethod,
    /// Standardised statistic (R⁺ − n(n+1)/4)/σ when the normal approximation was used.
    pub z: Option<f64>,
}

/// Largest n for which scipy's `auto` uses an exact or permutation distribution.
const EXACT_MAX_N: usize = 50;
/// Largest n for which the exact sign-flip enumeration (2ⁿ patterns) is used with ties/zeros.
const PERMUTATION_MAX_N: usize = 13;

/// Two-sided Wilcoxon signed-rank test of H₀: the differences dᵢ = xᵢ − μ are symmetric
/// about 0.
///
/// Zero differences are dropped before ranking (Wilcoxon's original rule). R⁺ = Σ_{dᵢ>0}
/// rank(|dᵢ|) with average ranks for ties. Under the normal approximation
/// E[R⁺] = n(n+1)/4, Var[R⁺] = n(n+1)(2n+1)/24 − Σ(t³ − t)/48 over tie groups of size t
/// (Lehmann 1975, §3.2), z = (R⁺ − E)/σ without continuity correction and p = 2·(1 − Φ(|z|)).
/// The exact and permutation p-values are 2·min(P(R⁺ ≥ r), P(R⁺ ≤ r)), capped at 1. See the
/// module doc for which method is chosen (scipy's rule).
///
/// Needs finite values and at least one value; all-zero differences with n > 13 give
/// `StatsError::Degenerate` (scipy returns NaN there).
pub fn signed_rank(values: &[f64], mu: f64) -> Result<SignedRank, StatsError> {
    if values.is_empty() {
        return Err(StatsError::TooFew {
            field: "values",
            needed: 1,
            got: 0,
        });
    }
    require_finite("values", values)?;
    if !mu.is_finite() {
        return Err(StatsError::OutOfRange {
            field: "mu",
            value: mu,
            allowed: "a finite reference value",
        });
    }
    let n_total = values.len();
    let d: Vec<f64> = values
        .iter()
        .map(|x| x - mu)
        .filter(|&d| d != 0.0)
        .collect();
    let n = d.len();
    let n_zero = n_total - n;
    let abs: Vec<f64> = d.iter().map(|x| x.abs()).collect();
    let ranks = average_ranks(&abs);
    let r_plus2: u64 = d
        .iter()
        .zip(&ranks.doubled)
        .filter(|(di, _)| **di > 0.0)
        .map(|(_, r)| *r)
        .sum();
    let total2 = (n * (n + 1)) as u64;
    let r_minus2 = total2 - r_plus2;
    let r_plus = r_plus2 as f64 / 2.0;
    let r_minus = r_minus2 as f64 / 2.0;
    let ties_or_zeros = ranks.has_ties() || n_zero > 0;

    let (p_value, method, z) = if n_total <= EXACT_MAX_N && !ties_or_zeros {
        (exact_p(n, r_plus2 / 2), RankTestMethod::Exact, None)
    } else if n_total <= PERMUTATION_MAX_N {
        (
            permutation_p(&ranks.doubled, r_plus2),
            RankTestMethod::Permutation,
            None,
        )
    } else {
        let nf = n as f64;
        let mean = nf * (nf + 1.0) / 4.0;
        let var = (nf * (nf + 1.0) * (2.0 * nf + 1.0) - ranks.tie_term() / 2.0) / 24.0;
        if var <= 0.0 {
            return Err(StatsError::Degenerate {
                what: "Wilcoxon signed-rank p-value",
                reason: "every difference is zero",
            });
        }
        let z = (r_plus - mean) / var.sqrt();
        (
            (2.0 * normal_sf(z.abs())).min(1.0),
            RankTestMethod::Normal,
            Some(z),
        )
    };
    Ok(SignedRank {
        statistic: r_plus.min(r_minus),
        r_plus,
        r_minus,
        n_nonzero: n,
        n_zero,
        p_value,
        method,
        z,
    })
}

/// Exact two-sided p-value for R⁺ = r with n untied, non-zero differences: the number of
/// subsets of {1, …, n} with sum s, c(s), follows from the subset-sum recursion; then
/// p = 2·min(Σ_{s≥r} c(s), Σ_{s≤r} c(s)) / 2ⁿ. Counts are exact in u64 for n ≤ 63.
fn exact_p(n: usize, r: u64) -> f64 {
    let max_sum = n * (n + 1) / 2;
    let mut counts = vec![0u64; max_sum + 1];
    counts[0] = 1;
    for k in 1..=n {
        for s in (k..=k * (k + 1) / 2).rev() {
            counts[s] += counts[s - k];
        }
    }
    let r = r as usize;
    let upper: u64 = counts[r.min(max_sum + 1)..].iter().sum();
    let lower: u64 = counts[..=r.min(max_sum)].iter().sum();
    let total = 2f64.powi(n as i32);
    (2.0 * upper.min(lower) as f64 / total).min(1.0)
}

/// Exact sign-flip permutation p-value: every one of the 2ⁿ sign patterns of the ranked
/// differences is equally likely under H₀; count the patterns whose R⁺ is ≥ and ≤ the observed
/// one (doubled ranks, so the comparisons are exact) and return 2·min(count≥, count≤)/2ⁿ,
/// capped at 1 (scipy `permutation_test(..., permutation_type="samples")` with all
/// permutations). Zero differences, which scipy also flips, change no pattern's R⁺ and are
/// left out, which leaves the proportions unchanged.
fn permutation_p(doubled_ranks: &[u64], observed2: u64) -> f64 {
    let n = doubled_ranks.len();
    let patterns = 1u64 << n;
    let (mut ge, mut le) = (0u64, 0u64);
    for mask in 0..patterns {
        let s: u64 = doubled_ranks
            .iter()
            .enumerate()
            .filter(|(i, _)| mask & (1 << i) != 0)
            .map(|(_, r)| *r)
            .sum();
        if s >= observed2 {
            ge += 1;
        }
        if s <= observed2 {
            le += 1;
        }
    }
    (2.0 * ge.min(le) as f64 / patterns as f64).min(1.0)
}
