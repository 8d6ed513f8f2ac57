//! Convergence with the number of specimens: the running mean of a metric with its 95 %
//! t-interval band (`convergence_<metric>.png`), and the running failure probability with
//! its Wilson band (`convergence_failure_probability.png`), each with the homogeneous
//! specimen's value dashed in red. What stopping after n specimens would have reported.

use std::path::Path;

use plotters::prelude::*;

use super::{BASELINE, CAPTION_FONT, DESC_FONT, ENSEMBLE, LABEL_FONT, SIZE, padded, tick_decimals};
use crate::analysis::numbers::sig;
use crate::analysis::summary::ProportionPoint;
use crate::analysis::table::{display_exponent, scaled_unit, unit_suffix};
use crate::pictures::canvas::{check_parent, draw_err, ensure_font};
use crate::stats::convergence::ConvergencePoint;

/// One curve with its band: (n, estimate, low, high), low/high `None` where undefined.
struct Series<'a> {
    points: Vec<(f64, f64, Option<f64>, Option<f64>)>,
    y_desc: String,
    title: String,
    estimate_label: &'a str,
    band_label: &'a str,
    baseline: Option<(f64, String)>,
    final_label: String,
    y_range: Option<(f64, f64)>,
    /// No tick labels above this value (a probability's axis stops at 1; the space above
    /// is the legend's).
    label_max: Option<f64>,
}

fn draw(path: &Path, s: Series<'_>) -> Result<(), String> {
    crate::pictures::canvas::png(path, |tmp| {
        if s.points.is_empty() {
            return Err(format!("{}: no points to draw", path.display()));
        }
        check_parent(path)?;
        ensure_font();
        let n_max = s.points.last().map_or(1.0, |p| p.0);
        // The range: every estimate, the bands from n = 3 on (the n = 2 band, with one degree of
        // freedom, is usually far wider than the rest and is clipped), and the baseline.
        let band_from = if s.points.len() >= 3 { 3.0 } else { 0.0 };
        let (y0, y1) = s.y_range.unwrap_or_else(|| {
            let all = s
                .points
                .iter()
                .flat_map(|p| {
                    let band = p.0 >= band_from;
                    [Some(p.1), p.2.filter(|_| band), p.3.filter(|_| band)]
                })
                .flatten()
                .chain(s.baseline.as_ref().map(|b| b.0));
            let (lo, hi) = all.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
            let (lo, hi) = padded(lo, hi, 0.08);
            (lo, hi + 0.25 * (hi - lo)) // room for the legend
        });
        let root = BitMapBackend::new(tmp, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err(path))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(&s.title, ("sans-serif", CAPTION_FONT))
            .margin(20)
            .x_label_area_size(55)
            .y_label_area_size(80)
            .build_cartesian_2d(0.5..(n_max + 0.5), y0..y1)
            .map_err(draw_err(path))?;
        let decimals = tick_decimals(y1 - y0);
        let label_max = s.label_max.unwrap_or(f64::INFINITY);
        let y_fmt = move |v: &f64| {
            if *v > label_max + 1e-9 {
                String::new()
            } else {
                format!("{v:.decimals$}")
            }
        };
        chart
            .configure_mesh()
            .light_line_style(WHITE.mix(0.0))
            .bold_line_style(BLACK.mix(0.08))
            .x_desc("specimens n (in seed order)")
            .y_desc(&s.y_desc)
            .x_label_formatter(&|v| {
                if v.fract() == 0.0 {
                    format!("{v:.0}")
                } else {
                    String::new()
                }
            })
            .y_label_formatter(&y_fmt)
            .label_style(("sans-serif", LABEL_FONT))
            .axis_desc_style(("sans-serif", DESC_FONT))
            .draw()
            .map_err(draw_err(path))?;
        // The band as one polygon through the upper ends and back along the lower ends.
        let defined: Vec<(f64, f64, f64)> = s
            .points
            .iter()
            .filter_map(|p| Some((p.0, p.2?, p.3?)))
            .collect();
        if !defined.is_empty() {
            let mut poly: Vec<(f64, f64)> =
                defined.iter().map(|p| (p.0, p.2.clamp(y0, y1))).collect();
            poly.extend(defined.iter().rev().map(|p| (p.0, p.1.clamp(y0, y1))));
            chart
                .draw_series(std::iter::once(Polygon::new(
                    poly,
                    ENSEMBLE.mix(0.2).filled(),
                )))
                .map_err(draw_err(path))?
                .label(s.band_label)
                .legend(|(x, y)| {
                    Rectangle::new([(x, y - 6), (x + 16, y + 6)], ENSEMBLE.mix(0.25).filled())
                });
        }
        chart
            .draw_series(LineSeries::new(
                s.points.iter().map(|p| (p.0, p.1)),
                ENSEMBLE.stroke_width(2),
            ))
            .map_err(draw_err(path))?
            .label(s.estimate_label)
            .legend(|(x, y)| PathElement::new([(x, y), (x + 16, y)], ENSEMBLE.stroke_width(2)));
        chart
            .draw_series(
                s.points
                    .iter()
                    .map(|p| Circle::new((p.0, p.1), 3, ENSEMBLE.filled())),
            )
            .map_err(draw_err(path))?;
        chart
            .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
            .map_err(draw_err(path))?
            .label(s.final_label)
            .legend(|(x, y)| Circle::new((x + 8, y), 3, ENSEMBLE.filled()));
        if let Some((b, label)) = s.baseline {
            chart
                .draw_series(DashedLineSeries::new(
                    [(0.5, b), (n_max + 0.5, b)],
                    10,
                    6,
                    BASELINE.stroke_width(2),
                ))
                .map_err(draw_err(path))?
                .label(label)
                .legend(|(x, y)| PathElement::new([(x, y), (x + 16, y)], BASELINE.stroke_width(2)));
        }
        super::draw_legend(&mut chart, SeriesLabelPosition::UpperRight, path)?;
        root.present().map_err(draw_err(path))?;
        Ok(())
    })
}

/// The running mean of one metric (`label`, SI `unit`) after 1..n specimens, with its 95 %
/// t-interval band from n = 2, and the baseline when there is one.
pub fn write_convergence(
    path: &Path,
    label: &str,
    unit: &str,
    integer: bool,
    points: &[ConvergencePoint],
    baseline: Option<f64>,
) -> Result<(), String> {
    let max_abs = points
        .iter()
        .flat_map(|p| [Some(p.mean.abs()), p.half_width.map(|h| p.mean.abs() + h)])
        .flatten()
        .chain(baseline.map(f64::abs))
        .fold(0.0f64, f64::max);
    let k = display_exponent(unit, integer, max_abs);
    let scale = 10f64.powi(-k);
    let u = scaled_unit(unit, k);
    let us = unit_suffix(&u);
    let last = points.last();
    let final_label = match last {
        Some(p) => match (p.half_width, p.relative_half_width) {
            (Some(h), Some(r)) => format!(
                "after n = {}: {} ± {}{us} (± {} % of the mean)",
                p.n,
                sig(p.mean * scale, 3),
                sig(h * scale, 2),
                sig(100.0 * r, 2)
            ),
            (Some(h), None) => format!(
                "after n = {}: {} ± {}{us}",
                p.n,
                sig(p.mean * scale, 3),
                sig(h * scale, 2)
            ),
            _ => format!("after n = {}: {}{us}", p.n, sig(p.mean * scale, 3)),
        },
        None => String::new(),
    };
    draw(
        path,
        Series {
            points: points
                .iter()
                .map(|p| {
                    (
                        p.n as f64,
                        p.mean * scale,
                        p.half_width.map(|h| (p.mean - h) * scale),
                        p.half_width.map(|h| (p.mean + h) * scale),
                    )
                })
                .collect(),
            y_desc: if us.is_empty() {
                format!("mean {label}")
            } else {
                format!("mean {label} [{u}]")
            },
            title: format!("Convergence of the mean: {label}"),
            estimate_label: "running mean of the first n specimens",
            band_label: "95 % t interval of that mean",
            baseline: baseline.map(|b| {
                (
                    b * scale,
                    format!("homogeneous specimen: {}{us}", sig(b * scale, 3)),
                )
            }),
            final_label,
            y_range: None,
            label_max: None,
        },
    )
}

/// The running probability of a through crack with its 95 % Wilson band; the homogeneous
/// specimen's outcome (1 if it fails, 0 if not) dashed.
pub fn write_failure_convergence(
    path: &Path,
    points: &[ProportionPoint],
    baseline_failed: Option<bool>,
) -> Result<(), String> {
    let final_label = points.last().map_or(String::new(), |p| {
        format!(
            "after n = {}: {} of {} = {} [Wilson {}, {}]",
            p.n,
            p.failures,
            p.n,
            sig(p.probability, 2),
            sig(p.wilson_low, 2),
            sig(p.wilson_high, 2)
        )
    });
    draw(
        path,
        Series {
            points: points
                .iter()
                .map(|p| {
                    (
                        p.n as f64,
                        p.probability,
                        Some(p.wilson_low),
                        Some(p.wilson_high),
                    )
                })
                .collect(),
            y_desc: "P(through crack)".to_string(),
            title: "Convergence of the probability of a through crack".to_string(),
            estimate_label: "share of the first n specimens that fail",
            band_label: "95 % Wilson interval",
            baseline: baseline_failed.map(|f| {
                let v = if f { 1.0 } else { 0.0 };
                let what = if f { "fails (1)" } else { "does not fail (0)" };
                (v, format!("homogeneous specimen {what}"))
            }),
            final_label,
            y_range: Some((-0.02, 1.45)),
            label_max: Some(1.0),
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pictures::plots::test_support::{out_dir, png_size};
    use crate::stats::convergence::running_convergence;
    use crate::stats::intervals::wilson_interval;

    #[test]
    fn convergence_figures() {
        let dir = out_dir();
        let cracks = [2.0, 1.0, 1.0, 1.0, 1.0, 1.0, 3.0, 1.0];
        let pts = running_convergence(&cracks, 0.95).unwrap();
        let p = dir.join("convergence_crack_count.png");
        write_convergence(&p, "cracks", "count", true, &pts, Some(5.0)).unwrap();
        assert_eq!(png_size(&p), SIZE);
        let flags = [true, true, false, true, true, false, true, true];
        let mut k = 0;
        let props: Vec<ProportionPoint> = flags
            .iter()
            .enumerate()
            .map(|(i, &f)| {
                k += usize::from(f);
                let w = wilson_interval(k as u64, i as u64 + 1, 0.95).unwrap();
                ProportionPoint {
                    n: i + 1,
                    failures: k,
                    probability: k as f64 / (i + 1) as f64,
                    wilson_low: w.low,
                    wilson_high: w.high,
                }
            })
            .collect();
        let p = dir.join("convergence_failure_probability.png");
        write_failure_convergence(&p, &props, Some(false)).unwrap();
        assert_eq!(png_size(&p), SIZE);
        let one = running_convergence(&[3.0], 0.95).unwrap();
        write_convergence(
            &dir.join("convergence_one.png"),
            "x",
            "m",
            false,
            &one,
            None,
        )
        .unwrap();
        eprintln!("convergence figures in {}", dir.display());
    }
}
