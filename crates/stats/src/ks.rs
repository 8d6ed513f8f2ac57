//! Two-sample Kolmogorov–Smirnov test (Smirnov 1939).
//!
//! statrs 0.19.1 has `ks_twosample`, but it does not match scipy and is not used: its ECDFs
//! accumulate 1/n in floating point (measured D = 1.0000000000000002 for separated samples),
//! its exact p-value is 1 − (inside paths)/(all paths), which cancels for small p (measured for
//! 25 vs 35 separated values: 1.1e-15 where scipy gives 3.85e-17), its exact method refuses
//! n₁·n₂ > 10 000 and there is no automatic choice. This module reproduces scipy 1.17
//! `stats.ks_2samp(a, b)` with its defaults (`alternative="two-sided"`, `method="auto"`):
//!
//! * max(n₁, n₂) ≤ 10 000: exact p-value (scipy's `auto` rule), here by the 1 − p recursion on
//!   the lattice paths (Hodges 1958; Viehmann 2021, arXiv:2102.08037), the recursion scipy
//!   uses for n₁ ≠ n₂. For n₁ = n₂ scipy uses a closed-form alternating series instead; both
//!   are exact and agree to rounding.
//! * larger samples, as long as n₁·n₂ ≤ 10⁸: still exact. **Differs from scipy**, which
//!   switches to `kstwo.sf(D, round(n₁n₂/(n₁+n₂)))` there (a one-sample approximation); the
//!   exact value is what that approximates, and it agrees with scipy's `method="exact"`.
//! * n₁·n₂ > 10⁸: the Kolmogorov limit P(K > D·√(n₁n₂/(n₁+n₂))) (R `ks.test` for large
//!   samples, scipy `kstwobign.sf`); differs from scipy's `auto` by O(1/√n).

use serde::Serialize;

use super::error::{StatsError, require_finite, require_len};

/// How the KS p-value was obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum KsMethod {
    /// Exact distribution of D under H₀ (continuous data).
    Exact,
    /// Kolmogorov's limiting distribution.
    Asymptotic,
}

/// Result of [`ks_two_sample`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct KsTwoSample {
    /// D = sup |F_a(x) − F_b(x)|.
    pub statistic: f64,
    /// Two-sided p-value P(D_null ≥ D).
    pub p_value: f64,
    pub method: KsMethod,
}

/// Largest n₁·n₂ for which the exact recursion is run (~10⁸ cheap steps, well under a second).
const EXACT_MAX_CELLS: u64 = 100_000_000;

/// Two-sided two-sample KS test of H₀: A and B have the same continuous distribution.
///
/// D is found exactly in integers: with the ECDF counts c_a(x), c_b(x) at every pooled value,
/// D·L = max |c_a·(n_b/g) − c_b·(n_a/g)|, g = gcd(n_a, n_b), L = lcm(n_a, n_b). The exact
/// p-value is the share of the C(n_a+n_b, n_a) equally likely lattice paths from (0,0) to
/// (n_a, n_b) that touch |i/n_a − j/n_b| ≥ D. Ties in the data are allowed (D is computed at
/// distinct values), but the p-value then assumes continuity, as scipy's does.
pub fn ks_two_sample(a: &[f64], b: &[f64]) -> Result<KsTwoSample, StatsError> {
    require_len("a", a, 1)?;
    require_len("b", b, 1)?;
    require_finite("a", a)?;
    require_finite("b", b)?;
    let mut sa = a.to_vec();
    let mut sb = b.to_vec();
    sa.sort_by(f64::total_cmp);
    sb.sort_by(f64::total_cmp);
    let (n1, n2) = (sa.len() as u64, sb.len() as u64);
    let g = gcd(n1, n2);
    let (w1, w2) = (n2 / g, n1 / g);
    let lcm = n1 / g * n2;

    // Walk both sorted samples; after consuming every value ≤ x, compare the counts.
    let (mut i, mut j) = (0usize, 0usize);
    let mut h: u64 = 0;
    while i < sa.len() || j < sb.len() {
        let x = match (sa.get(i), sb.get(j)) {
            (Some(&u), Some(&v)) => u.min(v),
            (Some(&u), None) => u,
            (None, Some(&v)) => v,
            (None, None) => unreachable!(),
        };
        while i < sa.len() && sa[i] <= x {
            i += 1;
        }
        while j < sb.len() && sb[j] <= x {
            j += 1;
        }
        let diff = (i as u64 * w1).abs_diff(j as u64 * w2);
        h = h.max(diff);
    }
    let statistic = h as f64 / lcm as f64;

    if n1 * n2 <= EXACT_MAX_CELLS {
        return Ok(KsTwoSample {
            statistic,
            p_value: exact_p(n1, n2, h).clamp(0.0, 1.0),
            method: KsMethod::Exact,
        });
    }
    let en = (n1 as f64) * (n2 as f64) / (n1 as f64 + n2 as f64);
    Ok(KsTwoSample {
        statistic,
        p_value: kolmogorov_sf(statistic * en.sqrt()).clamp(0.0, 1.0),
        method: KsMethod::Asymptotic,
    })
}

fn gcd(mut a: u64, mut b: u64) -> u64 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

/// P(D ≥ h/L) by the "1 − p" inside recursion: Q(i, j) is the probability that a uniformly
/// random monotone lattice path to (i, j) has already left the band |i·w₁ − j·w₂| < h
/// (w₁ = n₂/g, w₂ = n₁/g); Q = 1 outside the band and, inside,
/// Q(i, j) = (i·Q(i−1, j) + j·Q(i, j−1))/(i + j), since a fraction i/(i+j) of the paths to
/// (i, j) arrives from (i−1, j). The answer is Q(n₁, n₂). Averaging probabilities keeps small
/// p-values accurate, unlike 1 − (inside paths)/(all paths).
fn exact_p(n1: u64, n2: u64, h: u64) -> f64 {
    if h == 0 {
        return 1.0;
    }
    let g = gcd(n1, n2);
    let (w1, w2) = (n2 / g, n1 / g);
    let outside = |i: u64, j: u64| (i * w1).abs_diff(j * w2) >= h;
    let cols = n2 as usize + 1;
    // Row i = 0.
    let mut prev = vec![0.0f64; cols];
    for j in 0..cols {
        prev[j] = if outside(0, j as u64) {
            1.0
        } else if j == 0 {
            0.0
        } else {
            prev[j - 1]
        };
    }
    let mut cur = vec![0.0f64; cols];
    for i in 1..=n1 {
        for j in 0..cols {
            let jj = j as u64;
            cur[j] = if outside(i, jj) {
                1.0
            } else if j == 0 {
                prev[0]
            } else {
                (i as f64 * prev[j] + jj as f64 * cur[j - 1]) / (i + jj) as f64
            };
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[cols - 1]
}

/// Kolmogorov's limiting survival function P(K > x) = 2·Σ_{k≥1} (−1)^{k−1} e^{−2k²x²}
/// (Kolmogorov 1933; scipy `kstwobign.sf`). For x < 1 the alternating series converges slowly
/// and cancels, so there the complementary form from the Jacobi theta transformation is used:
/// P(K ≤ x) = (√(2π)/x)·Σ_{k≥1} e^{−(2k−1)²π²/(8x²)}.
pub fn kolmogorov_sf(x: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    if x <= 0.0 {
        return 1.0;
    }
    if x < 1.0 {
        let mut cdf = 0.0;
        for k in 1..=20 {
            let m = (2 * k - 1) as f64;
            cdf += (-(m * m) * std::f64::consts::PI * std::f64::consts::PI / (8.0 * x * x)).exp();
        }
        cdf *= (2.0 * std::f64::consts::PI).sqrt() / x;
        return 1.0 - cdf;
    }
    let mut sum = 0.0;
    for k in 1..=100 {
        let kf = k as f64;
        let term = (-2.0 * kf * kf * x * x).exp();
        sum += if k % 2 == 1 { term } else { -term };
        if term < 1e-300 {
            break;
        }
    }
    2.0 * sum
}
