//! The layouts of `summary.parquet` (one row per summarised column of specimens.parquet,
//! [`SummaryRow`]) and `km.parquet` (the Kaplan–Meier curve of the failure time,
//! [`KaplanMeierRow`]), written by `sphmc stats`. Every interval is 95 %. The failure
//! probability (one number per ensemble) is in `summary.json` and in the
//! `sphmc.summary.failure` metadata entry; both files carry the specimens table's metadata
//! plus `sphmc.summary.*` entries.

use serde::{Deserialize, Serialize};

/// One row of `summary.parquet`: a metric of the ensemble against the homogeneous baseline
/// (and, with `--compare`, against a second ensemble).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SummaryRow {
    pub metric: String,
    pub role: String,
    pub unit: String,
    pub n: i64,
    pub n_skipped: i64,
    pub n_excluded: i64,
    pub mean: Option<f64>,
    pub sd: Option<f64>,
    pub se: Option<f64>,
    pub median: Option<f64>,
    pub q1: Option<f64>,
    pub q3: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub ci95_low: Option<f64>,
    pub ci95_high: Option<f64>,
    pub bootstrap_ci95_low: Option<f64>,
    pub bootstrap_ci95_high: Option<f64>,
    pub bootstrap_seed: i64,
    pub bootstrap_resamples: i64,
    pub baseline: Option<f64>,
    pub difference: Option<f64>,
    pub difference_ci95_low: Option<f64>,
    pub difference_ci95_high: Option<f64>,
    pub t_statistic: Option<f64>,
    pub t_p_value: Option<f64>,
    pub wilcoxon_statistic: Option<f64>,
    pub wilcoxon_p_value: Option<f64>,
    pub wilcoxon_method: String,
    pub cohens_d: Option<f64>,
    pub share_above: Option<f64>,
    pub share_below: Option<f64>,
    pub share_equal: Option<f64>,
    pub compare_n: Option<i64>,
    pub compare_mean: Option<f64>,
    pub compare_mean_difference: Option<f64>,
    pub compare_welch_t: Option<f64>,
    pub compare_welch_df: Option<f64>,
    pub compare_welch_p_value: Option<f64>,
    pub compare_mann_whitney_u: Option<f64>,
    pub compare_mann_whitney_p_value: Option<f64>,
    pub compare_mann_whitney_method: String,
    pub compare_ks_statistic: Option<f64>,
    pub compare_ks_p_value: Option<f64>,
    pub compare_ks_method: String,
    pub compare_hedges_g: Option<f64>,
}

/// One row of `km.parquet`: the Kaplan–Meier curve of the failure time at one distinct
/// observed time.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct KaplanMeierRow {
    pub time_s: f64,
    pub at_risk: i64,
    pub events: i64,
    pub censored: i64,
    pub survival: f64,
    pub std_err: Option<f64>,
    pub ci95_low: Option<f64>,
    pub ci95_high: Option<f64>,
}

use crate::tables::layout::{ColumnProblem, table_row};

/// Every value a summary produces may be written: the types say it all.
fn check_summary(_rows: &[SummaryRow]) -> Result<(), ColumnProblem> {
    Ok(())
}

/// As [`check_summary`].
fn check_km(_rows: &[KaplanMeierRow]) -> Result<(), ColumnProblem> {
    Ok(())
}

table_row!(SummaryRow, "summary", check = check_summary, {
    metric: String = "The column of specimens.parquet summarised in this row, e.g. \
        crack_count.",
    role: String = "\"metric\" (a physical outcome) or \"quality\" (a numerical check: \
        energy_balance_error, impulse_balance_error).",
    unit: String = "SI unit of mean, sd, se, median, q1, q3, min, max, the intervals, \
        baseline and difference: \"count\", \"1\" (dimensionless), \"m^3\", \"kg\", \"s\", \
        \"N\", \"m/s\", \"J\" or \"m\".",
    n: i64 = "Heterogeneous specimens with status \"ok\" and a value: the sample.",
    n_skipped: i64 = "Heterogeneous specimens with status \"ok\" but no value (null, e.g. \
        damage_onset_time_s when damage never reached the onset threshold).",
    n_excluded: i64 = "Heterogeneous specimens left out because their status is not \"ok\" \
        (the same in every row).",
    mean: Option<f64> = "Sample mean.",
    sd: Option<f64> = "Sample standard deviation (n - 1 denominator); null for n < 2.",
    se: Option<f64> = "Standard error of the mean, sd / sqrt(n); null for n < 2.",
    median: Option<f64> = "Median (type-7 quantile, numpy / R default).",
    q1: Option<f64> = "First quartile (type 7).",
    q3: Option<f64> = "Third quartile (type 7).",
    min: Option<f64> = "Smallest value.",
    max: Option<f64> = "Largest value.",
    ci95_low: Option<f64> = "Lower end of the 95 % Student-t interval of the mean; null for \
        n < 2.",
    ci95_high: Option<f64> = "Upper end of the 95 % Student-t interval of the mean.",
    bootstrap_ci95_low: Option<f64> = "Lower end of the 95 % percentile-bootstrap interval \
        of the mean (bootstrap_resamples resamples, seeded by bootstrap_seed).",
    bootstrap_ci95_high: Option<f64> = "Upper end of the percentile-bootstrap interval.",
    bootstrap_seed: i64 = "Seed of the bootstrap (default: the ensemble seed; sphmc stats \
        --bootstrap-seed).",
    bootstrap_resamples: i64 = "Bootstrap resamples (9999, as scipy.stats.bootstrap).",
    baseline: Option<f64> = "The homogeneous specimen's value; null when it has none, is \
        missing or its status is not \"ok\".",
    difference: Option<f64> = "mean - baseline.",
    difference_ci95_low: Option<f64> = "Lower end of the 95 % interval of the difference \
        (the t interval of the mean minus the baseline, a constant).",
    difference_ci95_high: Option<f64> = "Upper end of the interval of the difference.",
    t_statistic: Option<f64> = "One-sample t statistic of mean = baseline; null when \
        infinite (sd = 0) or undefined.",
    t_p_value: Option<f64> = "Two-sided p-value of the one-sample t test (0 when sd = 0 and \
        mean != baseline).",
    wilcoxon_statistic: Option<f64> = "Wilcoxon signed-rank statistic min(R+, R-) of the \
        values against the baseline (scipy.stats.wilcoxon defaults).",
    wilcoxon_p_value: Option<f64> = "Two-sided p-value of the signed-rank test.",
    wilcoxon_method: String = "How its p-value was obtained: \"exact\", \"permutation\" \
        (ties or zeros), \"normal\"; \"\" when the test was not done.",
    cohens_d: Option<f64> = "Effect size: Cohen's d = (mean - baseline) / sd; null when \
        sd = 0 or n < 2.",
    share_above: Option<f64> = "Share of specimens strictly above the baseline, in [0, 1].",
    share_below: Option<f64> = "Share of specimens strictly below the baseline, in [0, 1].",
    share_equal: Option<f64> = "Share of specimens equal to the baseline, in [0, 1].",
    compare_n: Option<i64> = "With --compare DIR2: the second ensemble's n; null without \
        --compare (as every compare_* column).",
    compare_mean: Option<f64> = "The second ensemble's mean.",
    compare_mean_difference: Option<f64> = "mean - compare_mean.",
    compare_welch_t: Option<f64> = "Welch's two-sample t statistic (scipy ttest_ind, \
        equal_var=False).",
    compare_welch_df: Option<f64> = "Welch-Satterthwaite degrees of freedom.",
    compare_welch_p_value: Option<f64> = "Two-sided p-value of Welch's t test.",
    compare_mann_whitney_u: Option<f64> = "Mann-Whitney U of this ensemble against the \
        second (scipy mannwhitneyu defaults).",
    compare_mann_whitney_p_value: Option<f64> = "Two-sided p-value of the Mann-Whitney U \
        test.",
    compare_mann_whitney_method: String = "\"exact\", \"permutation\" or \"normal\"; \"\" \
        when not done.",
    compare_ks_statistic: Option<f64> = "Two-sample Kolmogorov-Smirnov D.",
    compare_ks_p_value: Option<f64> = "Two-sided p-value of the KS test (scipy ks_2samp \
        defaults).",
    compare_ks_method: String = "\"exact\" or \"asymptotic\"; \"\" when not done.",
    compare_hedges_g: Option<f64> = "Hedges' g of this ensemble against the second (pooled \
        sd, exact small-sample correction).",
});

table_row!(KaplanMeierRow, "km", check = check_km, {
    time_s: f64 = "A distinct observed time, s: a failure time (first through crack) or a \
        censoring time (the end time of a specimen without one).",
    at_risk: i64 = "Specimens still without a through crack and not yet censored just \
        before time_s.",
    events: i64 = "Specimens whose through crack appeared at time_s.",
    censored: i64 = "Specimens censored at time_s (no through crack by their end time).",
    survival: f64 = "Kaplan-Meier estimate S(t) of P(no through crack by time_s); the \
        failure probability by then is 1 - survival.",
    std_err: Option<f64> = "Greenwood standard error of log S (R survfit std.err); null \
        once S = 0.",
    ci95_low: Option<f64> = "Lower end of the pointwise 95 % interval of S (R's default \
        log scale); null once S = 0.",
    ci95_high: Option<f64> = "Upper end of the pointwise 95 % interval of S.",
});
