//! Kaplan–Meier estimate of the survival function S(t) = P(failure time > t) from
//! right-censored failure times, with Greenwood's variance, pointwise confidence intervals and
//! the median survival time.
//!
//! Reproduces R's `survival::survfit(Surv(time, status) ~ 1)` (survival 3.x): one row per
//! distinct time (event or censoring), `std.err` = the Greenwood standard error of log S, the
//! default `conf.type = "log"` interval, and `quantile.survfit`'s median rule (including the
//! midpoint rule on a flat stretch at exactly ½). The `LogLog` interval equals R's
//! `conf.type = "log-log"` and lifelines' default "exponential Greenwood" interval.

use serde::Serialize;

use super::distributions::normal_quantile;
use super::error::{StatsError, require_level};

/// Scale on which the pointwise interval is symmetric.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ConfType {
    /// S ± z·se(S), clipped to [0, 1] (R `conf.type = "plain"`).
    Plain,
    /// exp(log S ± z·se(log S)), upper end clipped at 1 (R's default `conf.type = "log"`).
    Log,
    /// exp(−exp(log(−log S) ± z·se(log S)/log S)) (R `"log-log"`, lifelines' default).
    LogLog,
}

/// A Kaplan–Meier curve, one entry per distinct observed time, in increasing time.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KaplanMeier {
    pub time: Vec<f64>,
    /// Number still at risk just before `time` (observed time ≥ `time`).
    pub at_risk: Vec<usize>,
    /// Failures at `time`.
    pub events: Vec<usize>,
    /// Censorings at `time`.
    pub censored: Vec<usize>,
    /// Ŝ(t) = Π_{tᵢ ≤ t} (nᵢ − dᵢ)/nᵢ (Kaplan & Meier 1958).
    pub survival: Vec<f64>,
    /// Greenwood standard error of log Ŝ, √(Σ_{tᵢ ≤ t} dᵢ/(nᵢ(nᵢ − dᵢ))) (Greenwood 1926; R's
    /// `std.err`); `None` once Ŝ = 0 (the sum is infinite).
    pub std_err: Vec<Option<f64>>,
    /// Pointwise interval; `None` where Ŝ = 0 (R reports NA there).
    pub low: Vec<Option<f64>>,
    pub high: Vec<Option<f64>>,
    pub level: f64,
    pub conf_type: ConfType,
}

/// Kaplan–Meier estimate from observed times and event flags (`true` = failure observed at
/// that time, `false` = censored then). Censorings tied with failures count as still at risk
/// at that time (the usual convention, as R). Times must be finite; `level` in (0, 1).
/// An empty input gives an empty curve.
pub fn kaplan_meier(
    times: &[f64],
    observed: &[bool],
    level: f64,
    conf_type: ConfType,
) -> Result<KaplanMeier, StatsError> {
    if observed.len() != times.len() {
        return Err(StatsError::LengthMismatch {
            field: "observed",
            expected: times.len(),
            got: observed.len(),
        });
    }
    if let Some(index) = times.iter().position(|t| !t.is_finite()) {
        return Err(StatsError::NonFinite {
            field: "times",
            index,
        });
    }
    require_level(level)?;
    let z = normal_quantile(0.5 + 0.5 * level)?;

    let mut order: Vec<usize> = (0..times.len()).collect();
    order.sort_by(|&a, &b| times[a].total_cmp(&times[b]));

    let mut km = KaplanMeier {
        time: Vec::new(),
        at_risk: Vec::new(),
        events: Vec::new(),
        censored: Vec::new(),
        survival: Vec::new(),
        std_err: Vec::new(),
        low: Vec::new(),
        high: Vec::new(),
        level,
        conf_type,
    };
    let mut at_risk = times.len();
    let mut s = 1.0f64;
    let mut greenwood = 0.0f64;
    let mut k = 0;
    while k < order.len() {
        let t = times[order[k]];
        let mut end = k;
        let (mut d, mut c) = (0usize, 0usize);
        while end < order.len() && times[order[end]] == t {
            if observed[order[end]] {
                d += 1;
            } else {
                c += 1;
            }
            end += 1;
        }
        if d > 0 {
            let (n, df) = (at_risk as f64, d as f64);
            s *= (n - df) / n;
            greenwood += if d == at_risk {
                f64::INFINITY
            } else {
                df / (n * (n - df))
            };
        }
        let se = (s > 0.0).then(|| greenwood.sqrt());
        let (low, high) = match se {
            Some(se) => {
                let (l, h) = interval(s, se, z, conf_type);
                (Some(l), Some(h))
            }
            None => (None, None),
        };
        km.time.push(t);
        km.at_risk.push(at_risk);
        km.events.push(d);
        km.censored.push(c);
        km.survival.push(s);
        km.std_err.push(se);
        km.low.push(low);
        km.high.push(high);
        at_risk -= d + c;
        k = end;
    }
    Ok(km)
}

/// Pointwise interval for Ŝ = s > 0 with se = se(log Ŝ) (R `survfit` formulas).
fn interval(s: f64, se: f64, z: f64, conf_type: ConfType) -> (f64, f64) {
    match conf_type {
        ConfType::Plain => ((s - z * se * s).max(0.0), (s + z * se * s).min(1.0)),
        ConfType::Log => ((s.ln() - z * se).exp(), (s.ln() + z * se).exp().min(1.0)),
        ConfType::LogLog => {
            if s == 1.0 {
                // log S = 0: R special-cases the degenerate start of the curve to [1, 1].
                return (1.0, 1.0);
            }
            let ls = s.ln();
            let centre = (-ls).ln();
            (
                (-(centre - z * se / ls).exp()).exp(),
                (-(centre + z * se / ls).exp()).exp(),
            )
        }
    }
}

/// Median survival time by R's `quantile.survfit` rule (tolerance √ε ≈ 1.49e-8): the first time
/// at which Ŝ falls below ½; if Ŝ equals ½ (within the tolerance) on a stretch, the midpoint of
/// that stretch — from the time Ŝ reached ½ to the next time it drops, or to the last observed
/// time if it never drops again. `None` if Ŝ stays above ½ (median not reached).
pub fn median_survival(km: &KaplanMeier) -> Option<f64> {
    survival_quantile(km, 0.5)
}

/// Time at which the failure probability 1 − Ŝ reaches `p` ∈ (0, 1), by the same rule as
/// [`median_survival`] (R `quantile(fit, p)`). `None` when not reached or p is outside (0, 1).
pub fn survival_quantile(km: &KaplanMeier, p: f64) -> Option<f64> {
    if !(p > 0.0 && p < 1.0) || km.time.is_empty() {
        return None;
    }
    let tol = f64::EPSILON.sqrt();
    // The failure-probability curve F = 1 − Ŝ as steps (x, y) starting at (0, 0); keep only the
    // first row of each level (censor-only rows repeat the level).
    let mut x = vec![0.0];
    let mut y = vec![0.0];
    for (t, s) in km.time.iter().zip(&km.survival) {
        let f = 1.0 - s;
        // F is non-decreasing, so repeated levels are adjacent.
        if f != y[y.len() - 1] {
            x.push(*t);
            y.push(f);
        }
    }
    let xmax = *km.time.last()?;
    let i1 = y.iter().position(|&v| v + tol >= p)?;
    let last = y.len() - 1;
    if (p - y[last]).abs() < tol {
        return Some((x[i1] + xmax) / 2.0);
    }
    let i2 = y.iter().position(|&v| v - tol >= p)?;
    Some((x[i1] + x[i2]) / 2.0)
}
