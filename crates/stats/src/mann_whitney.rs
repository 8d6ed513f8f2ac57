//! Mann–Whitney U test of two independent samples (Mann & Whitney 1947).
//!
//! statrs 0.19.1 has `mannwhitneyu`, but it does not match scipy and is not used. Measured on
//! the fixtures: its exact two-sided p-value is wrong whenever the first sample is not the
//! larger one (3 vs 20 values: 1.0 where scipy gives 0.830; 8 vs 8: 1.0 vs 0.0830); its exact
//! method enumerates all C(n₁+n₂, n₁) subsets and overflows a usize counter (panics in a debug
//! build) at 8 vs 200; and its comparability check loops over all pairs (O(n²)). This module
//! ranks in O(n log n) and reproduces scipy 1.17 `stats.mannwhitneyu(a, b)` with its defaults
//! (`use_continuity=True`, `alternative="two-sided"`, `method="auto"`): exact null
//! distribution when at least one sample has ≤ 8 values and there are no ties, otherwise the
//! normal approximation with tie correction and continuity correction.

use serde::Serialize;

use super::distributions::normal_sf;
use super::error::{StatsError, require_finite, require_len};
use super::ranks::average_ranks;
pub use super::wilcoxon::RankTestMethod;

/// Result of [`mann_whitney_u`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MannWhitney {
    /// U₁ = R₁ − n₁(n₁+1)/2 of the first sample (scipy's reported statistic).
    pub u: f64,
    /// Two-sided p-value.
    pub p_value: f64,
    pub method: RankTestMethod,
}

/// scipy switches to the normal approximation once both samples exceed this size.
const EXACT_MAX_SMALLER: usize = 8;
/// Beyond this many counts (n₁·n₂/2) the exact table is not built; only reached when one
/// sample has ≤ 8 values and the other millions, where scipy would still be exact — the
/// normal approximation is used instead (documented difference).
const EXACT_MAX_TABLE: usize = 50_000_000;

/// Two-sided Mann–Whitney U test of H₀: P(A > B) = P(B > A).
///
/// With average ranks R of the pooled sample, U₁ = R₁ − n₁(n₁+1)/2, U₂ = n₁n₂ − U₁ and
/// U = max(U₁, U₂).
/// * Exact (no ties and min(n₁, n₂) ≤ 8): p = 2·P(U_null ≥ U), the null counts being the
///   coefficients of the Gaussian binomial [n₁+n₂ choose n₁]_q (Mann & Whitney 1947).
/// * Otherwise: z = (U − n₁n₂/2 − ½)/σ with σ² = n₁n₂/12·((N+1) − Σ(t³ − t)/(N(N−1))),
///   N = n₁ + n₂, and p = 2·(1 − Φ(z)) (scipy's form).
///
/// p is capped at 1. Needs at least one finite value in each sample.
pub fn mann_whitney_u(a: &[f64], b: &[f64]) -> Result<MannWhitney, StatsError> {
    require_len("a", a, 1)?;
    require_len("b", b, 1)?;
    require_finite("a", a)?;
    require_finite("b", b)?;
    let (n1, n2) = (a.len(), b.len());
    let pooled: Vec<f64> = a.iter().chain(b).copied().collect();
    let ranks = average_ranks(&pooled);
    let r1_2: u64 = ranks.doubled[..n1].iter().sum();
    // 2·U₁ = 2·R₁ − n₁(n₁+1), an exact integer.
    let u1_2 = r1_2 - (n1 * (n1 + 1)) as u64;
    let mn2 = 2 * (n1 * n2) as u64;
    let u_max2 = u1_2.max(mn2 - u1_2);
    let u1 = u1_2 as f64 / 2.0;

    let exact_ok =
        n1.min(n2) <= EXACT_MAX_SMALLER && !ranks.has_ties() && n1 * n2 / 2 <= EXACT_MAX_TABLE;
    if exact_ok {
        // No ties, so U is an integer; P(U ≥ u) = P(U ≤ n₁n₂ − u) by symmetry.
        let lower = ((mn2 - u_max2) / 2) as usize;
        if let Some(p) = exact_lower_tail(n1.min(n2), n1.max(n2), lower) {
            return Ok(MannWhitney {
                u: u1,
                p_value: (2.0 * p).min(1.0),
                method: RankTestMethod::Exact,
            });
        }
    }
    let (f1, f2) = (n1 as f64, n2 as f64);
    let n = f1 + f2;
    let var = f1 * f2 / 12.0 * ((n + 1.0) - ranks.tie_term() / (n * (n - 1.0)));
    let numerator = u_max2 as f64 / 2.0 - f1 * f2 / 2.0 - 0.5;
    let z = if var > 0.0 {
        numerator / var.sqrt()
    } else {
        // Every value tied: U = n₁n₂/2, so the numerator is −½ and z = −∞ (p = 1), as scipy.
        numerator.signum() * f64::INFINITY
    };
    Ok(MannWhitney {
        u: u1,
        p_value: (2.0 * normal_sf(z)).min(1.0),
        method: RankTestMethod::Normal,
    })
}

/// P(U ≤ k) under H₀ for sample sizes m ≤ n without ties.
///
/// The number of arrangements with U = u is the coefficient of q^u in
/// [m+n choose m]_q = Π_{i=1}^{m} (1 − q^{n+i})/(1 − q^i); the product is built one factor
/// at a time, as a power series truncated after q^k, in exact integer arithmetic (each
/// partial product [n+i choose i]_q has non-negative integer coefficients). Returns `None`
/// if a coefficient would overflow i128, which cannot happen for m ≤ 8 and n below ~10⁶.
fn exact_lower_tail(m: usize, n: usize, k: usize) -> Option<f64> {
    let mut c = vec![0i128; k + 1];
    c[0] = 1;
    for i in 1..=m {
        // Multiply by (1 − q^{n+i}): descending so each term uses the old coefficients.
        let shift = n + i;
        for j in (shift..=k).rev() {
            c[j] = c[j].checked_sub(c[j - shift])?;
        }
        // Divide by (1 − q^i): c_new[j] = c[j] + c_new[j − i], ascending.
        for j in i..=k {
            c[j] = c[j].checked_add(c[j - i])?;
        }
    }
    let favourable: f64 = c.iter().map(|&x| x as f64).sum();
    Some(favourable / binomial_f64(m + n, m))
}

/// C(N, m) as f64 via the running product C(N, j) = C(N, j − 1)·(N − j + 1)/j, exact in u128
/// while it fits (always for m ≤ 8 and N < 10¹⁴).
fn binomial_f64(big_n: usize, m: usize) -> f64 {
    let mut exact: Option<u128> = Some(1);
    let mut approx = 1.0f64;
    for j in 1..=m {
        let factor = (big_n - j + 1) as u128;
        exact = exact
            .and_then(|v| v.checked_mul(factor))
            .map(|v| v / j as u128);
        approx = approx * factor as f64 / j as f64;
    }
    exact.map(|v| v as f64).unwrap_or(approx)
}
