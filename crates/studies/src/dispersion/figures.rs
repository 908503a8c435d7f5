//! The figures of a campaign (`figures/`, PNG and SVG):
//!
//! * per main metric ([`MAIN`]), `NAME.png`: the histogram (40 equal bins
//!   over the range, runs per bin) and the empirical distribution function
//!   (the fraction of runs at or below a value), both with P50, P99 and
//!   P99.73 marked;
//! * `scatter.png`: the peak sloshing moment against the two draws most
//!   correlated with it (largest |Pearson r|, over the runs flown to the
//!   end); a `choice` of numbers is drawn at the option's value, not its
//!   index.
//!
//! A percentile is marked only where the runs can bound it
//! ([`confidence_interval`]).

use super::Campaign;
use super::statistics::{confidence_interval, percentile};
use super::table::{Row, Status};
use crate::plots::{Panel, Series, figure};
use eom_flight::error::FlyError;
use std::path::Path;

/// The metrics drawn, with their axis titles.
pub const MAIN: &[(&str, &str)] = &[
    ("peak_sloshing_moment_nm", "peak sloshing moment |M_s,y| (N m)"),
    ("peak_hinge_moment_nm", "peak hinge moment |M_h,y| (N m)"),
    ("peak_qbar_alpha_kpa_deg", "peak q̄|α| (kPa deg)"),
    ("peak_gimbal_deg", "peak gimbal angle (deg)"),
    ("peak_gimbal_rate_degps", "peak gimbal rate (deg/s)"),
    ("burnout_altitude_m", "burnout altitude (m)"),
];

/// Pearson's correlation of `x` and `y` (0 if either is constant).
pub fn correlation(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    if x.len() < 2 {
        return 0.0;
    }
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx) * (a - mx);
        syy += (b - my) * (b - my);
    }
    if sxx > 0.0 && syy > 0.0 { sxy / (sxx * syy).sqrt() } else { 0.0 }
}

/// Writes every figure of the campaign into `dir`; `choices` per drawn
/// value, its options where it is a choice of numbers
/// ([`super::spec::Dispersion::numeric_options`]; empty: every draw by its
/// drawn value).
pub fn all(dir: &Path, c: &Campaign, rows: &[Row], choices: &[Option<Vec<f64>>]) -> Result<(), FlyError> {
    let ok: Vec<&Row> = rows.iter().filter(|r| r.status == Status::Ok).collect();
    for (name, label) in MAIN {
        let Some(i) = c.metrics.iter().position(|m| m == name) else { continue };
        let mut v: Vec<f64> = ok.iter().filter_map(|r| r.metrics[i]).collect();
        if v.is_empty() {
            continue;
        }
        v.sort_by(f64::total_cmp);
        distribution(dir, name, label, &v, rows.len() - ok.len())?;
    }
    let Some(m) = c.metrics.iter().position(|m| m == "peak_sloshing_moment_nm") else { return Ok(()) };
    let pairs: Vec<(&Row, f64)> = ok.iter().filter_map(|r| r.metrics[m].map(|y| (*r, y))).collect();
    let y: Vec<f64> = pairs.iter().map(|(_, y)| *y).collect();
    // a choice of numbers at the option's value
    let value = |d: usize, x: f64| match choices.get(d) {
        Some(Some(opts)) => opts.get(x as usize).copied().unwrap_or(f64::NAN),
        _ => x,
    };
    let mut ranked: Vec<(usize, f64)> = (0..c.drawn.len())
        .map(|d| {
            let x: Vec<f64> = pairs.iter().map(|(r, _)| value(d, r.drawn[d])).collect();
            (d, correlation(&x, &y))
        })
        .collect();
    ranked.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()).then(a.0.cmp(&b.0)));
    let xs: Vec<(usize, f64, Vec<f64>)> = ranked
        .iter()
        .take(2)
        .map(|(d, r)| (*d, *r, pairs.iter().map(|(row, _)| value(*d, row.drawn[*d])).collect()))
        .collect();
    let x_labels: Vec<String> = xs
        .iter()
        .map(|(d, _, _)| match choices.get(*d) {
            Some(Some(_)) => format!("{} (the option drawn)", c.drawn[*d]),
            _ => c.drawn[*d].clone(),
        })
        .collect();
    if xs.is_empty() || y.is_empty() {
        return Ok(());
    }
    let panels: Vec<Panel> = xs
        .iter()
        .zip(&x_labels)
        .map(|((d, r, x), x_label)| Panel {
            title: format!("peak sloshing moment against {} (r = {r:.2})", c.drawn[*d]),
            x_label,
            y_label: "|M_s,y| peak (N m)",
            x_range: None,
            series: vec![Series {
                label: format!("{} runs", x.len()),
                x,
                y: y.clone(),
                shade: Some(vec![0.0; x.len()]),
            }],
            markers: false,
            log_x: false,
        })
        .collect();
    figure(dir, "scatter", &panels)
}

/// The histogram and distribution function of the sorted values `v` of
/// metric `name`; `failed` runs are not in it (said in the legend).
fn distribution(dir: &Path, name: &str, label: &str, v: &[f64], failed: usize) -> Result<(), FlyError> {
    const BINS: usize = 40;
    let (lo, hi) = (v[0], v[v.len() - 1]);
    let width = if hi > lo { (hi - lo) / BINS as f64 } else { 1.0 };
    let mut counts = [0usize; BINS];
    for x in v {
        let b = (((x - lo) / width) as usize).min(BINS - 1);
        counts[b] += 1;
    }
    // the histogram as a staircase
    let (mut hx, mut hy) = (Vec::new(), Vec::new());
    for (b, n) in counts.iter().enumerate() {
        let (a, e) = (lo + b as f64 * width, lo + (b + 1) as f64 * width);
        hx.extend([a, e]);
        hy.extend([*n as f64, *n as f64]);
    }
    let top = counts.iter().copied().max().unwrap_or(1) as f64;
    let n = v.len() as f64;
    let (mut cx, mut cy) = (Vec::with_capacity(2 * v.len()), Vec::with_capacity(2 * v.len()));
    for (i, x) in v.iter().enumerate() {
        cx.extend([*x, *x]);
        cy.extend([i as f64 / n, (i + 1) as f64 / n]);
    }
    // the percentiles the runs can bound (a 95 % interval inside the values)
    let marks: Vec<(String, f64)> = [("P50", 50.0), ("P99", 99.0), ("P99.73", 99.73)]
        .iter()
        .filter(|(_, p)| confidence_interval(v, *p).is_some())
        .map(|(k, p)| (k.to_string(), percentile(v, *p)))
        .collect();
    let mark_x: Vec<[f64; 2]> = marks.iter().map(|(_, x)| [*x, *x]).collect();
    let legend =
        if failed > 0 { format!("{} runs ({failed} failed, left out)", v.len()) } else { format!("{} runs", v.len()) };
    let mut hist = vec![Series { label: legend.clone(), x: &hx, y: hy, shade: None }];
    let mut cdf = vec![Series { label: legend, x: &cx, y: cy, shade: None }];
    for ((k, x), mx) in marks.iter().zip(&mark_x) {
        hist.push(Series { label: format!("{k} = {}", short(*x)), x: mx, y: vec![0.0, top], shade: None });
        cdf.push(Series { label: format!("{k} = {}", short(*x)), x: mx, y: vec![0.0, 1.0], shade: None });
    }
    let panels = vec![
        Panel {
            title: format!("{name}: histogram"),
            x_label: label,
            y_label: "runs per bin",
            x_range: None,
            series: hist,
            markers: false,
            log_x: false,
        },
        Panel {
            title: format!("{name}: empirical distribution function"),
            x_label: label,
            y_label: "fraction of runs ≤ value",
            x_range: None,
            series: cdf,
            markers: false,
            log_x: false,
        },
    ];
    figure(dir, name, &panels)
}

/// Four significant digits.
fn short(x: f64) -> String {
    if x == 0.0 || (1e-3..1e6).contains(&x.abs()) {
        let d = (3 - x.abs().log10().floor() as i32).max(0) as usize;
        format!("{x:.d$}")
    } else {
        format!("{x:.3e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn correlation_of_lines_and_of_constants() {
        let x = [1.0, 2.0, 3.0, 4.0];
        assert!((correlation(&x, &[3.0, 5.0, 7.0, 9.0]) - 1.0).abs() < 1e-15);
        assert!((correlation(&x, &[-1.0, -2.0, -3.0, -4.0]) + 1.0).abs() < 1e-15);
        // y = (1, −1, −1, 1) is symmetric about x = 2.5: Σ (x − 2.5)(y − 0) = 0
        assert_eq!(correlation(&x, &[1.0, -1.0, -1.0, 1.0]), 0.0);
        assert_eq!(correlation(&x, &[2.0; 4]), 0.0);
    }
}
