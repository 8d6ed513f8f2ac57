//! Per-metric summaries of an ensemble against the homogeneous baseline, failure
//! summaries, and two-ensemble comparisons: the rows of `summary.parquet` / `summary.json`
//! (docs/statistics.md §2).
//!
//! **Non-finite values are skipped, not rejected**: a specimen that went unstable may carry
//! NaN metrics (its status column says why), and one such row must not wipe out the summary
//! of the other hundreds. The count of skipped values is reported (`n_skipped`) so it is never
//! silent. Every statistic that is undefined for the remaining data (n too small, zero
//! variance, no baseline) is `None`, serialized as JSON `null`; these functions never fail.
//!
//! The baseline is the single homogeneous specimen's value, a deterministic number, so it is
//! treated as a constant: the interval of the difference is the t interval of the mean shifted
//! by it.

use serde::Serialize;

use super::bootstrap::{self, DEFAULT_RESAMPLES};
use super::descriptive::describe;
use super::effect::{baseline_shares, cohens_d_vs, hedges_g};
use super::error::StatsError;
use super::intervals::{clopper_pearson_interval, t_interval_mean, wilson_interval};
use super::ks::{KsMethod, ks_two_sample};
use super::mann_whitney::mann_whitney_u;
use super::survival::{ConfType, KaplanMeier, kaplan_meier, median_survival};
use super::ttest::{one_sample_t, welch_t};
use super::wilcoxon::{RankTestMethod, signed_rank};

/// Confidence level of every interval in the summaries.
pub const LEVEL: f64 = 0.95;

/// Summary of one numeric metric over an ensemble, against the baseline value.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MetricSummary {
    pub name: String,
    /// Finite values used.
    pub n: usize,
    /// NaN / infinite values skipped.
    pub n_skipped: usize,
    pub mean: Option<f64>,
    /// Sample sd (n − 1 denominator).
    pub sd: Option<f64>,
    /// Standard error of the mean, sd/√n.
    pub se: Option<f64>,
    /// Median and quartiles, type-7 (numpy / R default) quantiles.
    pub median: Option<f64>,
    pub q1: Option<f64>,
    pub q3: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// 95 % Student-t interval of the mean (n ≥ 2).
    pub ci95_low: Option<f64>,
    pub ci95_high: Option<f64>,
    /// 95 % percentile-bootstrap interval of the mean, seeded by `bootstrap_seed`.
    pub bootstrap_ci95_low: Option<f64>,
    pub bootstrap_ci95_high: Option<f64>,
    pub bootstrap_seed: u64,
    pub bootstrap_resamples: usize,
    /// The baseline (homogeneous specimen) value; `None` when absent or not finite.
    pub baseline: Option<f64>,
    /// mean − baseline and its 95 % t interval.
    pub difference: Option<f64>,
    pub difference_ci95_low: Option<f64>,
    pub difference_ci95_high: Option<f64>,
    /// One-sample t test of mean = baseline (`None` statistic when it is ±∞, i.e. sd = 0).
    pub t_statistic: Option<f64>,
    pub t_p_value: Option<f64>,
    /// Wilcoxon signed-rank test of the values against the baseline (scipy's defaults).
    pub wilcoxon_statistic: Option<f64>,
    pub wilcoxon_p_value: Option<f64>,
    pub wilcoxon_method: Option<RankTestMethod>,
    /// Cohen's d = (mean − baseline)/sd.
    pub effect_size: Option<f64>,
    /// Shares of specimens strictly above / strictly below / equal to the baseline.
    pub share_above: Option<f64>,
    pub share_below: Option<f64>,
    pub share_equal: Option<f64>,
}

fn finite_only(values: &[f64]) -> (Vec<f64>, usize) {
    let kept: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    let skipped = values.len() - kept.len();
    (kept, skipped)
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// Summarises one metric: descriptive statistics, t and bootstrap intervals of the mean, and —
/// when `baseline` is given and finite — the difference to it with its interval, the
/// one-sample t and Wilcoxon signed-rank tests, Cohen's d and the shares above / below.
/// See the module doc for the handling of NaN and small n.
pub fn summarize_metric(
    name: &str,
    values: &[f64],
    baseline: Option<f64>,
    bootstrap_seed: u64,
) -> MetricSummary {
    let (x, n_skipped) = finite_only(values);
    let desc = describe(&x).ok();
    let ci = t_interval_mean(&x, LEVEL).ok();
    let boot = bootstrap::mean_interval(&x, LEVEL, bootstrap_seed).ok();
    let baseline = baseline.filter(|b| b.is_finite());

    let mut s = MetricSummary {
        name: name.to_string(),
        n: x.len(),
        n_skipped,
        mean: desc.as_ref().map(|d| d.mean),
        sd: desc.as_ref().and_then(|d| d.sd),
        se: desc.as_ref().and_then(|d| d.se),
        median: desc.as_ref().map(|d| d.median),
        q1: desc.as_ref().map(|d| d.q1),
        q3: desc.as_ref().map(|d| d.q3),
        min: desc.as_ref().map(|d| d.min),
        max: desc.as_ref().map(|d| d.max),
        ci95_low: ci.map(|c| c.low),
        ci95_high: ci.map(|c| c.high),
        bootstrap_ci95_low: boot.map(|c| c.low),
        bootstrap_ci95_high: boot.map(|c| c.high),
        bootstrap_seed,
        bootstrap_resamples: DEFAULT_RESAMPLES,
        baseline,
        difference: None,
        difference_ci95_low: None,
        difference_ci95_high: None,
        t_statistic: None,
        t_p_value: None,
        wilcoxon_statistic: None,
        wilcoxon_p_value: None,
        wilcoxon_method: None,
        effect_size: None,
        share_above: None,
        share_below: None,
        share_equal: None,
    };
    let Some(b) = baseline else {
        return s;
    };
    s.difference = s.mean.map(|m| m - b);
    s.difference_ci95_low = ci.map(|c| c.low - b);
    s.difference_ci95_high = ci.map(|c| c.high - b);
    if let Ok(t) = one_sample_t(&x, b) {
        s.t_statistic = finite(t.statistic);
        s.t_p_value = Some(t.p_value);
    }
    if let Ok(w) = signed_rank(&x, b) {
        s.wilcoxon_statistic = Some(w.statistic);
        s.wilcoxon_p_value = Some(w.p_value);
        s.wilcoxon_method = Some(w.method);
    }
    s.effect_size = cohens_d_vs(&x, b).ok();
    if let Ok(sh) = baseline_shares(&x, b) {
        s.share_above = Some(sh.share_above);
        s.share_below = Some(sh.share_below);
        s.share_equal = Some(sh.share_equal);
    }
    s
}

/// Probability of failure and time to failure over an ensemble.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FailureSummary {
    /// Specimens.
    pub n: usize,
    /// Specimens with a through crack before their end time.
    pub failures: usize,
    /// failures / n.
    pub probability: Option<f64>,
    /// 95 % Wilson score interval of the probability.
    pub wilson_low: Option<f64>,
    pub wilson_high: Option<f64>,
    /// 95 % Clopper–Pearson interval (conservative; the one to quote at 0 or n failures).
    pub clopper_pearson_low: Option<f64>,
    pub clopper_pearson_high: Option<f64>,
    /// Kaplan–Meier curve of the failure time, R's default log-scale 95 % interval.
    pub kaplan_meier: KaplanMeier,
    /// Median failure time (R `quantile.survfit` rule); `None` when fewer than half failed.
    pub median_failure_time: Option<f64>,
}

/// Summarises failure: specimen i failed at `failure_time[i]` when `failed[i]`, otherwise it is
/// right-censored at its `end_time[i]` (docs/metrics.md §1: censored, not dropped).
///
/// The probability counts failures among all n specimens; that reads as "probability of
/// failure before the end time" when every specimen ran to the same end time, while the
/// Kaplan–Meier curve is the estimate that respects different end times.
///
/// Errors name the offending field and specimen: lengths that differ, `failed` without a
/// failure time (or a failure time without `failed`), and non-finite times.
pub fn summarize_failure(
    failed: &[bool],
    failure_time: &[Option<f64>],
    end_time: &[f64],
) -> Result<FailureSummary, StatsError> {
    let n = failed.len();
    for (field, len) in [
        ("failure_time", failure_time.len()),
        ("end_time", end_time.len()),
    ] {
        if len != n {
            return Err(StatsError::LengthMismatch {
                field,
                expected: n,
                got: len,
            });
        }
    }
    let mut times = Vec::with_capacity(n);
    for i in 0..n {
        let t = match (failed[i], failure_time[i]) {
            (true, Some(t)) => t,
            (true, None) => {
                return Err(StatsError::Inconsistent {
                    field: "failure_time",
                    index: i,
                    reason: "the specimen failed but has no failure time",
                });
            }
            (false, None) => end_time[i],
            (false, Some(_)) => {
                return Err(StatsError::Inconsistent {
                    field: "failure_time",
                    index: i,
                    reason: "a failure time is given but `failed` is false",
                });
            }
        };
        if !t.is_finite() {
            let field = if failed[i] {
                "failure_time"
            } else {
                "end_time"
            };
            return Err(StatsError::NonFinite { field, index: i });
        }
        times.push(t);
    }
    let failures = failed.iter().filter(|&&f| f).count();
    let wilson = wilson_interval(failures as u64, n as u64, LEVEL).ok();
    let cp = clopper_pearson_interval(failures as u64, n as u64, LEVEL).ok();
    let km = kaplan_meier(&times, failed, LEVEL, ConfType::Log)?;
    let median_failure_time = median_survival(&km);
    Ok(FailureSummary {
        n,
        failures,
        probability: (n > 0).then(|| failures as f64 / n as f64),
        wilson_low: wilson.map(|w| w.low),
        wilson_high: wilson.map(|w| w.high),
        clopper_pearson_low: cp.map(|c| c.low),
        clopper_pearson_high: cp.map(|c| c.high),
        kaplan_meier: km,
        median_failure_time,
    })
}

/// One metric compared between two ensembles A and B (e.g. two variants of heterogeneity).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    pub name: String,
    /// Finite values used from A and from B.
    pub n_a: usize,
    pub n_b: usize,
    /// Non-finite values skipped from A and from B.
    pub n_skipped_a: usize,
    pub n_skipped_b: usize,
    pub mean_a: Option<f64>,
    pub mean_b: Option<f64>,
    /// mean_a − mean_b.
    pub mean_difference: Option<f64>,
    /// Welch's t test (scipy `ttest_ind(equal_var=False)`).
    pub welch_t: Option<f64>,
    pub welch_df: Option<f64>,
    pub welch_p_value: Option<f64>,
    /// Mann–Whitney U of A (scipy `mannwhitneyu` defaults).
    pub mann_whitney_u: Option<f64>,
    pub mann_whitney_p_value: Option<f64>,
    pub mann_whitney_method: Option<RankTestMethod>,
    /// Two-sample Kolmogorov–Smirnov D (scipy `ks_2samp` defaults up to 10 000 per sample).
    pub ks_statistic: Option<f64>,
    pub ks_p_value: Option<f64>,
    pub ks_method: Option<KsMethod>,
    /// Hedges' g of A against B (pooled sd, exact small-sample correction).
    pub hedges_g: Option<f64>,
}

/// Compares one metric between ensembles `a` and `b`; non-finite values are skipped and
/// counted, undefined statistics are `None` (never fails).
pub fn compare_metric(name: &str, a: &[f64], b: &[f64]) -> Comparison {
    let (xa, n_skipped_a) = finite_only(a);
    let (xb, n_skipped_b) = finite_only(b);
    let mean_a = describe(&xa).ok().map(|d| d.mean);
    let mean_b = describe(&xb).ok().map(|d| d.mean);
    let welch = welch_t(&xa, &xb).ok();
    let mw = mann_whitney_u(&xa, &xb).ok();
    let ks = ks_two_sample(&xa, &xb).ok();
    Comparison {
        name: name.to_string(),
        n_a: xa.len(),
        n_b: xb.len(),
        n_skipped_a,
        n_skipped_b,
        mean_a,
        mean_b,
        mean_difference: mean_a.zip(mean_b).map(|(x, y)| x - y),
        welch_t: welch.and_then(|w| finite(w.statistic)),
        welch_df: welch.and_then(|w| finite(w.df)),
        welch_p_value: welch.map(|w| w.p_value),
        mann_whitney_u: mw.map(|m| m.u),
        mann_whitney_p_value: mw.map(|m| m.p_value),
        mann_whitney_method: mw.map(|m| m.method),
        ks_statistic: ks.map(|k| k.statistic),
        ks_p_value: ks.map(|k| k.p_value),
        ks_method: ks.map(|k| k.method),
        hedges_g: hedges_g(&xa, &xb).ok(),
    }
}
