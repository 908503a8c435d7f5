//! The figures of a stability analysis (PNG and SVG, [`crate::plots`]):
//!
//! * `mode_map`: natural frequency of every oscillatory closed-loop
//!   pitch-plane mode against time, one marker series per labelled mode, the marker's shade
//!   its damping ratio (dark: ζ ≤ 0.5 %, light: ζ ≥ 20 %), for both
//!   configurations;
//! * `damping`: damping ratio of the closed-loop slosh and bending modes
//!   against time;
//! * `margins`: the pitch loop's rigid phase margin and gain margins, and
//!   the slosh-to-crossover frequency ratio, against time;
//! * `bode_<time>` and `nichols_<time>`: the pitch loop broken at the
//!   actuator command at the chosen times (lift-off, gust, max q,
//!   burnout), with and without slosh, 0 dB and −180° marked.

use super::{ConfigRun, Report};
use crate::plots::{Panel, Series, figure};
use eom_flight::error::FlyError;
use std::path::Path;

/// The series of one mode family: `(label, rank)` → points.
/// One mode family's points: label, times, frequencies (Hz), damping ratios.
type Family = (String, Vec<f64>, Vec<f64>, Vec<f64>);

fn families(c: &ConfigRun, keep: &dyn Fn(&str) -> bool) -> Vec<Family> {
    let mut out: Vec<Family> = Vec::new();
    for p in &c.points {
        let pitch = &p.planes[0];
        let mut seen: Vec<(String, usize)> = Vec::new();
        for m in &pitch.closed {
            // oscillatory modes only (the real ones: drift, integrator, actuator lag)
            if !keep(&m.label) || m.eigenvalue.im <= 0.0 {
                continue;
            }
            let rank = seen.iter().filter(|(l, _)| *l == m.label).count();
            seen.push((m.label.clone(), rank));
            let key = if rank == 0 { m.label.clone() } else { format!("{} ({})", m.label, rank + 1) };
            match out.iter_mut().find(|f| f.0 == key) {
                Some(f) => {
                    f.1.push(p.time);
                    f.2.push(m.frequency_hz);
                    f.3.push(m.damping);
                }
                None => out.push((key, vec![p.time], vec![m.frequency_hz], vec![m.damping])),
            }
        }
    }
    out
}

fn panel<'a>(title: String, x_label: &'a str, y_label: &'a str, series: Vec<Series<'a>>) -> Panel<'a> {
    Panel { title, x_label, y_label, x_range: None, series, markers: false, log_x: false }
}

/// Every figure of `report` into `dir`.
pub fn all(dir: &Path, report: &Report) -> Result<(), FlyError> {
    // mode map
    let fams: Vec<_> =
        report.configs.iter().map(|c| (c.name.clone(), families(c, &|l: &str| !l.starts_with("controller")))).collect();
    let panels: Vec<Panel> = fams
        .iter()
        .map(|(name, f)| {
            let series = f
                .iter()
                .map(|(l, t, fr, z)| Series {
                    label: l.clone(),
                    x: t,
                    y: fr.clone(),
                    shade: Some(z.iter().map(|z| ((z.abs() - 0.005) / 0.195).clamp(0.0, 1.0)).collect()),
                })
                .collect();
            panel(
                format!("closed-loop pitch modes, {name} (shade: damping, dark ≤ 0.5 %, light ≥ 20 %)"),
                "time t (s)",
                "natural frequency (Hz)",
                series,
            )
        })
        .collect();
    figure(dir, "mode_map", &panels)?;
    // damping of slosh and bending modes
    let mut panels = Vec::new();
    let dfams: Vec<_> = report
        .configs
        .iter()
        .map(|c| (c.name.clone(), families(c, &|l: &str| l.starts_with("slosh") || l.starts_with("bending"))))
        .collect();
    for (name, f) in &dfams {
        let series =
            f.iter().map(|(l, t, _, z)| Series { label: l.clone(), x: t, y: z.clone(), shade: None }).collect();
        panels.push(panel(
            format!("damping ratio of the closed-loop slosh and bending modes (pitch), {name}"),
            "time t (s)",
            "damping ratio ζ",
            series,
        ));
    }
    figure(dir, "damping", &panels)?;
    // margins against time
    let ts: Vec<Vec<f64>> = report.configs.iter().map(|c| c.points.iter().map(|p| p.time).collect()).collect();
    let col = |f: &dyn Fn(&super::Point) -> Option<f64>| -> Vec<Vec<f64>> {
        report.configs.iter().map(|c| c.points.iter().map(|p| f(p).unwrap_or(f64::NAN)).collect()).collect()
    };
    let pm = col(&|p| p.planes[0].margins.phase_margin_deg);
    let gl = col(&|p| p.planes[0].margins.low_gain_margin_db);
    let gh = col(&|p| p.planes[0].margins.high_gain_margin_db);
    let ratio = col(&|p| {
        let pl = &p.planes[0];
        let f = pl.open.iter().filter(|m| m.label.starts_with("slosh")).map(|m| m.frequency_hz).reduce(f64::min)?;
        Some(f / pl.margins.crossover_hz?)
    });
    let per = |v: &Vec<Vec<f64>>, what: &str| -> Vec<Series> {
        report
            .configs
            .iter()
            .enumerate()
            .map(|(i, c)| Series { label: format!("{what}, {}", c.name), x: &ts[i], y: v[i].clone(), shade: None })
            .collect()
    };
    let mut gains = per(&gl, "low-frequency");
    gains.extend(per(&gh, "high-frequency"));
    figure(
        dir,
        "margins",
        &[
            panel("rigid phase margin of the pitch loop".into(), "time t (s)", "phase margin (deg)", per(&pm, "PM")),
            panel("rigid gain margins of the pitch loop".into(), "time t (s)", "gain margin (dB)", gains),
            panel(
                "lowest slosh frequency over the gain crossover".into(),
                "time t (s)",
                "f_slosh / f_c",
                per(&ratio, "ratio"),
            ),
        ],
    )?;
    // Bode and Nichols at the chosen times
    for c in &report.chosen {
        let lf: Vec<f64> = super::frequencies().iter().map(|f| f.log10()).collect();
        let mut gain = Vec::new();
        let mut phase = Vec::new();
        let mut nichols_x: Vec<Vec<f64>> = Vec::new();
        for (name, r, _) in &c.responses {
            gain.push(Series { label: name.clone(), x: &lf, y: r.gain_db.clone(), shade: None });
            phase.push(Series { label: name.clone(), x: &lf, y: r.phase_deg.clone(), shade: None });
            nichols_x.push(r.phase_deg.clone());
        }
        let ends = vec![lf[0], lf[lf.len() - 1]];
        gain.push(Series { label: "0 dB".into(), x: &ends, y: vec![0.0, 0.0], shade: None });
        let crit: Vec<f64> = {
            let all = c.responses.iter().flat_map(|(_, r, _)| r.phase_deg.iter().copied());
            let (lo, hi) = all.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
            let k0 = ((lo + 180.0) / 360.0).floor() as i64;
            let k1 = ((hi + 180.0) / 360.0).ceil() as i64;
            (k0..=k1).map(|k| -180.0 + 360.0 * k as f64).filter(|p| *p >= lo - 1.0 && *p <= hi + 1.0).collect()
        };
        let crit_x: Vec<Vec<f64>> = crit.iter().map(|_| ends.clone()).collect();
        for (i, p) in crit.iter().enumerate() {
            phase.push(Series { label: format!("{p:.0}°"), x: &crit_x[i], y: vec![*p, *p], shade: None });
        }
        let margins_text = c
            .responses
            .iter()
            .map(|(n, _, m)| {
                format!(
                    "{n} PM {} at {} Hz, GM {} dB{}",
                    m.phase_margin_deg.map(|v| format!("{v:.1}°")).unwrap_or("–".into()),
                    m.crossover_hz.map(|v| format!("{v:.2}")).unwrap_or("–".into()),
                    m.low_gain_margin_db.map(|v| format!("{v:.1}")).unwrap_or("–".into()),
                    m.high_gain_margin_db.map(|v| format!(" / {v:.1}")).unwrap_or_default(),
                )
            })
            .collect::<Vec<_>>()
            .join("; ");
        let mut gp = panel(
            format!("pitch loop at the actuator command, {} (t = {:.1} s): gain", c.name, c.time_s),
            "frequency f (Hz)",
            "|L| (dB)",
            gain,
        );
        gp.log_x = true;
        let mut pp = panel(format!("phase — {margins_text}"), "frequency f (Hz)", "∠L (deg)", phase);
        pp.log_x = true;
        figure(dir, &format!("bode_{}", c.name), &[gp, pp])?;
        let mut ns: Vec<Series> = c
            .responses
            .iter()
            .zip(&nichols_x)
            .map(|((name, r, _), x)| Series { label: name.clone(), x, y: r.gain_db.clone(), shade: None })
            .collect();
        let cx: Vec<Vec<f64>> = crit.iter().map(|p| vec![p - 8.0, p + 8.0, *p, *p, *p]).collect();
        for (i, p) in crit.iter().enumerate() {
            ns.push(Series {
                label: format!("({p:.0}°, 0 dB)"),
                x: &cx[i],
                y: vec![0.0, 0.0, 0.0, 6.0, -6.0],
                shade: None,
            });
        }
        figure(
            dir,
            &format!("nichols_{}", c.name),
            &[panel(
                format!("Nichols, {} (t = {:.1} s): {margins_text}", c.name, c.time_s),
                "phase ∠L (deg)",
                "gain |L| (dB)",
                ns,
            )],
        )?;
    }
    Ok(())
}
