//! The tables of a summary: `summary.parquet` (one [`SummaryRow`] per summarised column of
//! `specimens.parquet`) and `km.parquet` (one [`KaplanMeierRow`] per distinct observed time
//! of the Kaplan–Meier curve), flattened from the summary. The row types, their layouts and
//! column docs are in `tables/summary.rs`; the
//! failure probability, which is one number per ensemble, is in `summary.json` and in the
//! `sphmc.summary.failure` metadata entry of both files.

use serde::Serialize;

use super::summary::EnsembleSummary;
use crate::stats::Comparison;
use crate::stats::survival::KaplanMeier;
use crate::stats::wilcoxon::RankTestMethod;
pub use crate::tables::{KaplanMeierRow, SummaryRow};

/// The snake-case name a method serialises to ("" when there is none).
fn method<T: Serialize>(m: Option<T>) -> String {
    m.and_then(|m| serde_json::to_value(m).ok())
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}

fn rank_method(m: Option<RankTestMethod>) -> String {
    method(m)
}

/// The rows of `summary.parquet`, in the order of [`crate::tables::metrics::summarised`].
pub fn summary_rows(s: &EnsembleSummary) -> Vec<SummaryRow> {
    let cmp: Vec<Option<&Comparison>> = s
        .metrics
        .iter()
        .map(|m| {
            s.comparison
                .as_ref()
                .and_then(|c| c.metrics.iter().find(|x| x.name == m.summary.name))
        })
        .collect();
    s.metrics
        .iter()
        .zip(cmp)
        .map(|(e, c)| {
            let m = &e.summary;
            SummaryRow {
                metric: m.name.clone(),
                role: e.role.as_str().to_string(),
                unit: e.unit.clone(),
                n: m.n as i64,
                n_skipped: m.n_skipped as i64,
                n_excluded: s.counts.excluded_heterogeneous as i64,
                mean: m.mean,
                sd: m.sd,
                se: m.se,
                median: m.median,
                q1: m.q1,
                q3: m.q3,
                min: m.min,
                max: m.max,
                ci95_low: m.ci95_low,
                ci95_high: m.ci95_high,
                bootstrap_ci95_low: m.bootstrap_ci95_low,
                bootstrap_ci95_high: m.bootstrap_ci95_high,
                bootstrap_seed: m.bootstrap_seed as i64,
                bootstrap_resamples: m.bootstrap_resamples as i64,
                baseline: m.baseline,
                difference: m.difference,
                difference_ci95_low: m.difference_ci95_low,
                difference_ci95_high: m.difference_ci95_high,
                t_statistic: m.t_statistic,
                t_p_value: m.t_p_value,
                wilcoxon_statistic: m.wilcoxon_statistic,
                wilcoxon_p_value: m.wilcoxon_p_value,
                wilcoxon_method: rank_method(m.wilcoxon_method),
                cohens_d: m.effect_size,
                share_above: m.share_above,
                share_below: m.share_below,
                share_equal: m.share_equal,
                compare_n: c.map(|c| c.n_b as i64),
                compare_mean: c.and_then(|c| c.mean_b),
                compare_mean_difference: c.and_then(|c| c.mean_difference),
                compare_welch_t: c.and_then(|c| c.welch_t),
                compare_welch_df: c.and_then(|c| c.welch_df),
                compare_welch_p_value: c.and_then(|c| c.welch_p_value),
                compare_mann_whitney_u: c.and_then(|c| c.mann_whitney_u),
                compare_mann_whitney_p_value: c.and_then(|c| c.mann_whitney_p_value),
                compare_mann_whitney_method: rank_method(c.and_then(|c| c.mann_whitney_method)),
                compare_ks_statistic: c.and_then(|c| c.ks_statistic),
                compare_ks_p_value: c.and_then(|c| c.ks_p_value),
                compare_ks_method: method(c.and_then(|c| c.ks_method)),
                compare_hedges_g: c.and_then(|c| c.hedges_g),
            }
        })
        .collect()
}

/// The rows of `km.parquet`.
pub fn kaplan_meier_rows(km: &KaplanMeier) -> Vec<KaplanMeierRow> {
    (0..km.time.len())
        .map(|i| KaplanMeierRow {
            time_s: km.time[i],
            at_risk: km.at_risk[i] as i64,
            events: km.events[i] as i64,
            censored: km.censored[i] as i64,
            survival: km.survival[i],
            std_err: km.std_err[i],
            ci95_low: km.low[i],
            ci95_high: km.high[i],
        })
        .collect()
}

/// The README's table of the columns of `summary.parquet` and `km.parquet` (Markdown: column,
/// Arrow type, meaning), generated from the column lists that also make the schemas.
pub fn columns_markdown() -> String {
    let mut s = String::from("| column | type | meaning |\n|---|---|---|\n");
    for (name, ty, meaning) in crate::tables::summary_column_docs() {
        s.push_str(&format!(
            "| `{name}` | {ty} | {} |\n",
            meaning.replace('|', "\\|")
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every column of both schemas is documented once, in schema order.
    #[test]
    fn every_column_is_documented() {
        let md = columns_markdown();
        for (table, schema) in [
            ("summary", crate::tables::summary_schema()),
            ("km", crate::tables::km_schema()),
        ] {
            let mut last = 0;
            for f in schema.fields() {
                let needle = format!("| `{table}.{}` |", f.name());
                assert_eq!(md.matches(&needle).count(), 1, "{needle}");
                let at = md.find(&needle).unwrap();
                assert!(at > last, "{needle} out of order");
                last = at;
            }
        }
        assert!(!md.contains("|  |"), "an empty meaning:\n{md}");
        if std::env::var("SPHMC_PRINT_COLUMNS").is_ok() {
            println!("{md}");
        }
    }
}
