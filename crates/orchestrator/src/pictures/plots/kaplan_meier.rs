//! The Kaplan–Meier curve of the failure time (`kaplan_meier.png`): Ŝ(t) = P(no through
//! crack by t) as a step curve with its pointwise 95 % band, censored specimens as crosses,
//! the median failure time where the curve reaches ½, and the homogeneous specimen's own
//! "curve" (1 until it fails, then 0; 1 throughout if it never does) in red, dashed.

use std::path::Path;

use plotters::prelude::*;

use super::{BASELINE, CAPTION_FONT, DESC_FONT, ENSEMBLE, LABEL_FONT, SIZE};
use crate::analysis::numbers::ms;
use crate::pictures::canvas::{check_parent, draw_err, ensure_font};
use crate::stats::survival::KaplanMeier;

/// Milliseconds per second: times are drawn in ms.
const MS: f64 = 1e3;

/// The step curve through (0, 1) and every row: (t, S) corners in drawing order.
fn steps(km: &KaplanMeier, t_end: f64) -> Vec<(f64, f64)> {
    let mut pts = vec![(0.0, 1.0)];
    let mut s_prev = 1.0;
    for (t, s) in km.time.iter().zip(&km.survival) {
        pts.push((*t, s_prev));
        pts.push((*t, *s));
        s_prev = *s;
    }
    pts.push((t_end, s_prev));
    pts
}

/// The band as (t_from, t_to, low, high) segments: [1, 1] before the first time, then each
/// row's interval until the next time (none where Ŝ = 0).
fn band(km: &KaplanMeier, t_end: f64) -> Vec<(f64, f64, f64, f64)> {
    let mut out = Vec::new();
    for i in 0..km.time.len() {
        let next = km.time.get(i + 1).copied().unwrap_or(t_end);
        if let (Some(l), Some(h)) = (km.low[i], km.high[i]) {
            out.push((km.time[i], next, l, h));
        }
    }
    out
}

/// The band segments as closed step polygons, one per run of adjacent segments (so that
/// neighbouring segments leave no seam): along the upper ends, back along the lower ends.
fn band_polygons(band: &[(f64, f64, f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    let mut runs: Vec<Vec<(f64, f64, f64, f64)>> = Vec::new();
    for &seg in band {
        match runs.last_mut() {
            Some(run) if run.last().is_some_and(|p| p.1 == seg.0) => run.push(seg),
            _ => runs.push(vec![seg]),
        }
    }
    runs.into_iter()
        .map(|run| {
            let mut poly: Vec<(f64, f64)> = run
                .iter()
                .flat_map(|&(a, b, _, h)| [(a, h), (b, h)])
                .collect();
            poly.extend(run.iter().rev().flat_map(|&(a, b, l, _)| [(b, l), (a, l)]));
            poly
        })
        .collect()
}

/// The homogeneous specimen's outcome for the figure: whether it failed, and when (s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaselineOutcome {
    pub failed: bool,
    pub failure_time_s: Option<f64>,
}

/// Writes the Kaplan–Meier figure. `end_time_s` is the ensemble's end time (the right edge);
/// `median_s` the median failure time when reached. Errors name the file.
pub fn write_kaplan_meier(
    path: &Path,
    km: &KaplanMeier,
    end_time_s: Option<f64>,
    median_s: Option<f64>,
    baseline: Option<BaselineOutcome>,
) -> Result<(), String> {
    crate::pictures::canvas::png(path, |tmp| {
        if km.time.is_empty() {
            return Err(format!(
                "{}: the Kaplan-Meier curve is empty",
                path.display()
            ));
        }
        check_parent(path)?;
        ensure_font();
        let last = km.time.last().copied().unwrap_or(0.0);
        let t_end = end_time_s.unwrap_or(last).max(last);
        let x1 = 1.04 * t_end * MS;
        let n = km.at_risk.first().copied().unwrap_or(0);
        let failures: usize = km.events.iter().sum();

        let root = BitMapBackend::new(tmp, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err(path))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!(
                    "Time to a through crack: Kaplan-Meier estimate ({failures} of {n} failed)"
                ),
                ("sans-serif", CAPTION_FONT),
            )
            .margin(20)
            .x_label_area_size(55)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..x1, 0.0..1.08)
            .map_err(draw_err(path))?;
        chart
            .configure_mesh()
            .light_line_style(WHITE.mix(0.0))
            .bold_line_style(BLACK.mix(0.08))
            .x_desc("time t [ms]")
            .y_desc("P(no through crack by t)")
            .x_label_formatter(&|v| format!("{v:.2}"))
            .y_label_formatter(&|v| format!("{v:.1}"))
            .label_style(("sans-serif", LABEL_FONT))
            .axis_desc_style(("sans-serif", DESC_FONT))
            .draw()
            .map_err(draw_err(path))?;
        let band = band(km, t_end);
        chart
            .draw_series(band_polygons(&band).into_iter().map(|poly| {
                let pts: Vec<(f64, f64)> = poly.into_iter().map(|(t, s)| (t * MS, s)).collect();
                Polygon::new(pts, ENSEMBLE.mix(0.18).filled())
            }))
            .map_err(draw_err(path))?
            .label("pointwise 95 % interval (Greenwood, log scale)")
            .legend(|(x, y)| {
                Rectangle::new([(x, y - 6), (x + 16, y + 6)], ENSEMBLE.mix(0.25).filled())
            });
        let curve: Vec<(f64, f64)> = steps(km, t_end)
            .into_iter()
            .map(|(t, s)| (t * MS, s))
            .collect();
        chart
            .draw_series(LineSeries::new(curve, ENSEMBLE.stroke_width(3)))
            .map_err(draw_err(path))?
            .label(format!("heterogeneous specimens, n = {n}"))
            .legend(|(x, y)| PathElement::new([(x, y), (x + 16, y)], ENSEMBLE.stroke_width(3)));
        let censored: Vec<(f64, f64)> = (0..km.time.len())
            .filter(|&i| km.censored[i] > 0)
            .map(|i| (km.time[i] * MS, km.survival[i]))
            .collect();
        if !censored.is_empty() {
            let total: usize = km.censored.iter().sum();
            chart
                .draw_series(
                    censored
                        .iter()
                        .map(|&p| Cross::new(p, 7, BLACK.stroke_width(2))),
                )
                .map_err(draw_err(path))?
                .label(format!("censored: no through crack by the end ({total})"))
                .legend(|(x, y)| Cross::new((x + 8, y), 6, BLACK.stroke_width(2)));
        }
        if let Some(m) = median_s {
            chart
                .draw_series(DashedLineSeries::new(
                    [(0.0, 0.5), (m * MS, 0.5), (m * MS, 0.0)],
                    6,
                    5,
                    BLACK.mix(0.6).stroke_width(1),
                ))
                .map_err(draw_err(path))?
                .label(format!("median failure time {}", ms(m)))
                .legend(|(x, y)| PathElement::new([(x, y), (x + 16, y)], BLACK.mix(0.6)));
        }
        if let Some(b) = baseline {
            let (pts, text) = match (b.failed, b.failure_time_s) {
                (true, Some(t)) => (
                    vec![(0.0, 1.0), (t * MS, 1.0), (t * MS, 0.0), (x1, 0.0)],
                    format!("homogeneous specimen: fails at {}", ms(t)),
                ),
                _ => (
                    vec![(0.0, 1.0), (x1, 1.0)],
                    format!("homogeneous specimen: no through crack by {}", ms(t_end)),
                ),
            };
            chart
                .draw_series(DashedLineSeries::new(pts, 10, 6, BASELINE.stroke_width(2)))
                .map_err(draw_err(path))?
                .label(text)
                .legend(|(x, y)| PathElement::new([(x, y), (x + 16, y)], BASELINE.stroke_width(2)));
        }
        super::draw_legend(&mut chart, SeriesLabelPosition::LowerLeft, path)?;
        root.present().map_err(draw_err(path))?;
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pictures::plots::test_support::{out_dir, png_size};
    use crate::stats::summarize_failure;

    fn km_of(times: &[Option<f64>]) -> crate::stats::FailureSummary {
        let failed: Vec<bool> = times.iter().map(|t| t.is_some()).collect();
        summarize_failure(&failed, times, &vec![3e-4; times.len()]).unwrap()
    }

    #[test]
    fn steps_and_band_follow_the_curve() {
        let f = km_of(&[Some(1e-4), None, Some(2e-4), None]);
        let s = steps(&f.kaplan_meier, 3e-4);
        assert_eq!(s[0], (0.0, 1.0));
        assert_eq!(s[1], (1e-4, 1.0));
        assert_eq!(s[2], (1e-4, 0.75));
        assert_eq!(*s.last().unwrap(), (3e-4, 0.5));
        let b = band(&f.kaplan_meier, 3e-4);
        assert_eq!(b[0].0, 1e-4);
        assert_eq!(b[0].1, 2e-4);
        let polys = band_polygons(&b);
        assert_eq!(polys.len(), 1, "adjacent segments make one polygon");
        assert_eq!(polys[0].len(), 4 * b.len());
    }

    /// The quick ensemble's 8 failure times (seeds 1-8, all failed) and a censored mix.
    #[test]
    fn kaplan_meier_figures() {
        let dir = out_dir();
        let all = [
            1.6026e-4, 1.5016e-4, 1.5011e-4, 1.7024e-4, 1.6034e-4, 2.2040e-4, 1.8044e-4, 1.7046e-4,
        ];
        let f = km_of(&all.map(Some));
        let p = dir.join("kaplan_meier_all_failed.png");
        let base = BaselineOutcome {
            failed: false,
            failure_time_s: None,
        };
        write_kaplan_meier(
            &p,
            &f.kaplan_meier,
            Some(3e-4),
            f.median_failure_time,
            Some(base),
        )
        .unwrap();
        assert_eq!(png_size(&p), SIZE);
        let f = km_of(&[Some(1.2e-4), None, Some(2.5e-4), None, None, Some(1.9e-4)]);
        let p = dir.join("kaplan_meier_censored.png");
        let base = BaselineOutcome {
            failed: true,
            failure_time_s: Some(1.6e-4),
        };
        write_kaplan_meier(
            &p,
            &f.kaplan_meier,
            Some(3e-4),
            f.median_failure_time,
            Some(base),
        )
        .unwrap();
        assert_eq!(png_size(&p), SIZE);
        eprintln!("Kaplan-Meier figures in {}", dir.display());
    }
}
