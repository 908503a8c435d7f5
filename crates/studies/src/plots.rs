//! The figures of a flight, as PNG and SVG.
//!
//! * `fig5_pitch_rate`: q and the guidance command (case `nominal`), whole
//!   flight and the first 30 s;
//! * `fig6_pitch_rate_wind`: q with wind, with and without slosh, and their
//!   difference (the curves nearly coincide);
//! * `fig7_sloshing_moment`: the sloshing part of the slosh moment in pitch
//!   (the paper's slosh moment, [`eom_flight::slosh`]) with and without wind;
//! * `slosh_moment_parts`: frozen-liquid reaction and hinge load in pitch
//!   (case `wind`) with the no-slosh case's hinge load (its frozen
//!   reaction), and below them their difference, the sloshing part;
//! * `fig8_wind_body`: the wind in body axes (case `wind`);
//! * `slosh_angles`: ψ_z and ψ_y of each tank's first mode, and the higher
//!   modes' departure from it (they hang at the same quasi-static angle;
//!   case `wind`);
//! * `settling`: the slosh-induced pitch-rate response with its 5 % band
//!   and the end of the excitation;
//! * `trajectory`: altitude, speed, angle of attack, dynamic pressure of the
//!   nominal and wind cases;
//! * `sweep_damping`: peak sloshing moment and slosh-induced settling time
//!   against the slosh damping ratio (when the scenario sweeps it).
//!
//! Legends sit beside the plotting area, never on the data; axis titles
//! carry the quantity's symbol and unit.

use crate::fly::summary::{Summary, slosh_induced};
use eom_flight::error::{FlyError, write_atomic};
use eom_flight::history::CaseRun;
use eom_flight::scenario::Scenario;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

const FONT: &[u8] = include_bytes!("../../../assets/DejaVuSans.ttf");
const COLORS: [RGBColor; 14] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(227, 119, 194),
    RGBColor(0, 0, 0),
    RGBColor(0, 80, 40),
    RGBColor(120, 0, 60),
    RGBColor(0, 0, 140),
];
const LEGEND_WIDTH: u32 = 250;

/// One curve.
pub struct Series<'a> {
    /// Legend.
    pub label: String,
    /// Abscissae.
    pub x: &'a [f64],
    /// Ordinates.
    pub y: Vec<f64>,
    /// Per point, a shade in [0, 1] (0: the series' colour, 1: light grey)
    /// drawn as markers without a line (a scatter; None: a line).
    pub shade: Option<Vec<f64>>,
}

/// One panel.
pub struct Panel<'a> {
    /// Title.
    pub title: String,
    /// Axis titles (symbol and unit).
    pub x_label: &'a str,
    /// See `x_label`.
    pub y_label: &'a str,
    /// Horizontal range (None: the data's).
    pub x_range: Option<(f64, f64)>,
    /// Curves.
    pub series: Vec<Series<'a>>,
    /// Draw the points as markers too (for short series such as a sweep).
    pub markers: bool,
    /// Logarithmic abscissa: the `x` values are log₁₀ of the quantity, the
    /// tick labels show the quantity.
    pub log_x: bool,
}

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

fn range(panel: &Panel) -> ((f64, f64), (f64, f64)) {
    let (x0, x1) = panel.x_range.unwrap_or_else(|| {
        let xs = panel.series.iter().flat_map(|s| s.x.iter().copied());
        let (a, b) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
        // a scatter's markers at the extremes (a discrete draw's first and
        // last option) would be cut in half by the frame: pad as y is padded
        if !(a.is_finite() && b.is_finite()) {
            // no data: an empty frame (an axis over an empty range has no
            // ticks to find, which plotters searches for without end)
            (0.0, 1.0)
        } else if panel.series.iter().any(|s| s.shade.is_some()) {
            let pad = ((b - a) * 0.04).max(1e-12 + 1e-9 * a.abs().max(b.abs()));
            (a - pad, b + pad)
        } else if a == b {
            (a - 0.5, b + 0.5)
        } else {
            (a, b)
        }
    });
    let (mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in &panel.series {
        for (x, y) in s.x.iter().zip(&s.y) {
            if *x >= x0 && *x <= x1 && y.is_finite() {
                y0 = y0.min(*y);
                y1 = y1.max(*y);
            }
        }
    }
    if !(y0.is_finite() && y1.is_finite()) {
        (y0, y1) = (-1.0, 1.0);
    }
    let pad = ((y1 - y0) * 0.06).max(1e-12 + 1e-9 * y1.abs().max(y0.abs()));
    ((x0, x1), (y0 - pad, y1 + pad))
}

/// A tick label with the decimals a tick step of about an eighth of the
/// axis span needs, in scientific notation for tiny steps; values within
/// 1e-9 of the span of zero read 0.
fn tick(v: f64, span: f64) -> String {
    let span = span.abs().max(1e-300);
    let decimals = (-(span / 8.0).log10()).ceil();
    if v.abs() < 1e-9 * span {
        "0".into()
    } else if decimals > 5.0 {
        format!("{v:.1e}")
    } else {
        format!("{v:.*}", decimals.max(0.0) as usize)
    }
}

/// The label of a logarithmic tick at log₁₀ value `v`: the quantity with
/// two significant digits.
fn log_tick(v: f64) -> String {
    let x = 10f64.powf(v);
    let decimals = (1.0 - x.log10().floor()).max(0.0) as usize;
    format!("{x:.decimals$}")
}

fn draw<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, panels: &[Panel]) -> Result<(), String> {
    area.fill(&WHITE).map_err(|e| e.to_string())?;
    let parts = area.split_evenly((panels.len(), 1));
    for (panel, part) in panels.iter().zip(parts.iter()) {
        let width = part.dim_in_pixel().0;
        let (plot, legend) = part.split_horizontally(width.saturating_sub(LEGEND_WIDTH));
        let ((x0, x1), (y0, y1)) = range(panel);
        let mut chart = ChartBuilder::on(&plot)
            .caption(&panel.title, ("sans-serif", 19))
            .margin(12)
            .margin_right(28)
            .x_label_area_size(48)
            .y_label_area_size(86)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc(panel.x_label)
            .y_desc(panel.y_label)
            .y_label_formatter(&|v| tick(*v, y1 - y0))
            .x_label_formatter(&|v| if panel.log_x { log_tick(*v) } else { tick(*v, x1 - x0) })
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(|e| e.to_string())?;
        let dashed = coinciding(panel, y1 - y0);
        let mut drawn = vec![false; panel.series.len()];
        for (i, s) in panel.series.iter().enumerate() {
            let color = COLORS[i % COLORS.len()];
            let pts: Vec<(f64, f64)> =
                s.x.iter()
                    .zip(&s.y)
                    .filter(|(x, y)| **x >= x0 && **x <= x1 && y.is_finite())
                    .map(|(x, y)| (*x, *y))
                    .collect();
            drawn[i] = !pts.is_empty();
            if let Some(shade) = &s.shade {
                let shades: Vec<f64> =
                    s.x.iter()
                        .zip(&s.y)
                        .zip(shade)
                        .filter(|((x, y), _)| **x >= x0 && **x <= x1 && y.is_finite())
                        .map(|(_, h)| *h)
                        .collect();
                chart
                    .draw_series(pts.iter().zip(&shades).map(|(p, h)| Circle::new(*p, 3, mix(color, *h).filled())))
                    .map_err(|e| e.to_string())?;
                continue;
            }
            if dashed[i] {
                chart
                    .draw_series(DashedLineSeries::new(pts.iter().copied(), 9, 6, color.stroke_width(2)))
                    .map_err(|e| e.to_string())?;
            } else {
                chart
                    .draw_series(LineSeries::new(pts.iter().copied(), color.stroke_width(2)))
                    .map_err(|e| e.to_string())?;
            }
            if panel.markers {
                chart.draw_series(pts.iter().map(|p| Circle::new(*p, 4, color.filled()))).map_err(|e| e.to_string())?;
            }
        }
        // the legend, beside the plot: a key for each series drawn
        let top = 60;
        for (row, (i, s)) in panel.series.iter().enumerate().filter(|(i, _)| drawn[*i]).enumerate() {
            let color = COLORS[i % COLORS.len()];
            let y = top + 24 * row as i32;
            if s.shade.is_some() {
                // a scatter's key is its marker, not a line
                legend.draw(&Circle::new((17, y), 4, color.filled())).map_err(|e| e.to_string())?;
            } else if dashed[i] {
                for (a, b) in [(4, 12), (17, 25)] {
                    legend
                        .draw(&PathElement::new(vec![(a, y), (b, y)], color.stroke_width(3)))
                        .map_err(|e| e.to_string())?;
                }
            } else {
                legend
                    .draw(&PathElement::new(vec![(4, y), (30, y)], color.stroke_width(3)))
                    .map_err(|e| e.to_string())?;
            }
            legend
                .draw(&Text::new(s.label.clone(), (36, y - 8), ("sans-serif", 14).into_font()))
                .map_err(|e| e.to_string())?;
        }
    }
    area.present().map_err(|e| e.to_string())
}

/// Which line series of a panel to draw dashed: those that lie within
/// 1 % of the panel's vertical span `span` (two line widths at the figures'
/// size) of an earlier line series on the same abscissae at 90 % of their
/// points or more, so that a curve hidden under another still shows (both
/// tanks' first slosh modes, the calm and wind altitudes, a frozen
/// reaction under its hinge load).
fn coinciding(panel: &Panel, span: f64) -> Vec<bool> {
    let s = &panel.series;
    let close = |a: &Series, b: &Series| {
        if a.shade.is_some() || b.shade.is_some() || a.x.len() != b.x.len() || a.y.len() != b.y.len() {
            return false;
        }
        if a.y.is_empty() || a.x.iter().zip(b.x).any(|(p, q)| p != q) {
            return false;
        }
        let pairs = a.y.iter().zip(&b.y).filter(|(p, q)| p.is_finite() && q.is_finite());
        let (n, near) =
            pairs.fold((0usize, 0usize), |(n, k), (p, q)| (n + 1, k + usize::from((p - q).abs() <= 1e-2 * span)));
        n > 0 && near * 10 >= n * 9
    };
    (0..s.len()).map(|i| (0..i).any(|j| close(&s[j], &s[i]))).collect()
}

/// `c` mixed toward light grey by `h` in [0, 1].
fn mix(c: RGBColor, h: f64) -> RGBColor {
    let h = h.clamp(0.0, 1.0) * 0.85;
    let m = |a: u8| (a as f64 + (225.0 - a as f64) * h).round() as u8;
    RGBColor(m(c.0), m(c.1), m(c.2))
}

/// Writes `stem.png` and `stem.svg` into `dir` (through temporary files).
pub fn figure(dir: &Path, stem: &str, panels: &[Panel]) -> Result<(), FlyError> {
    register_font();
    let size = (1150, 400 * panels.len() as u32);
    let png = dir.join(format!("{stem}.png"));
    let tmp = dir.join(format!(".{stem}.tmp.png"));
    let fail = |path: &Path, e: String| FlyError::Io { path: path.to_path_buf(), error: std::io::Error::other(e) };
    {
        let area = BitMapBackend::new(&tmp, size).into_drawing_area();
        draw(&area, panels).map_err(|e| fail(&png, e))?;
    }
    std::fs::rename(&tmp, &png).map_err(|e| fail(&png, e.to_string()))?;
    let mut svg = String::new();
    {
        let area = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        draw(&area, panels).map_err(|e| fail(&dir.join(format!("{stem}.svg")), e))?;
    }
    write_atomic(&dir.join(format!("{stem}.svg")), svg.as_bytes())
}

fn panel<'a>(title: String, y_label: &'a str, x_range: Option<(f64, f64)>, series: Vec<Series<'a>>) -> Panel<'a> {
    Panel { title, x_label: "time t (s)", y_label, x_range, series, markers: false, log_x: false }
}

/// The curve of column `c` of `r` against `x`.
fn series<'a>(label: &str, x: &'a [f64], r: &CaseRun, c: &str) -> Series<'a> {
    Series { label: label.into(), x, y: r.column(c), shade: None }
}

/// All figures of a flight.
pub fn all(dir: &Path, sc: &Scenario, runs: &[CaseRun], s: &Summary) -> Result<(), FlyError> {
    let find = |n: &str| runs.iter().find(|r| r.name == n);
    let t_of = |r: &CaseRun| r.column("t_s");
    if let Some(nom) = find("nominal").or(runs.first()) {
        let t = t_of(nom);
        let mk = |range, title: String| {
            panel(
                title,
                "pitch rate q (rad/s)",
                range,
                vec![series("q", &t, nom, "q_radps"), series("guidance q_c", &t, nom, "q_cmd_radps")],
            )
        };
        figure(
            dir,
            "fig5_pitch_rate",
            &[
                mk(None, format!("Fig. 5: pitch rate, case {}", nom.name)),
                mk(Some((0.0, 30.0)), format!("Fig. 5, first 30 s, case {}", nom.name)),
            ],
        )?;
    }
    if let (Some(a), Some(b)) = (find("no_slosh_wind"), find("wind")) {
        let t = t_of(b);
        let diff: Vec<f64> = b.column("q_radps").iter().zip(a.column("q_radps")).map(|(x, y)| x - y).collect();
        figure(
            dir,
            "fig6_pitch_rate_wind",
            &[
                panel(
                    "Fig. 6: pitch rate with wind".into(),
                    "pitch rate q (rad/s)",
                    None,
                    vec![
                        series(&format!("without slosh ({})", a.name), &t, a, "q_radps"),
                        series(&format!("with slosh ({})", b.name), &t, b, "q_radps"),
                    ],
                ),
                panel(
                    "Fig. 6, difference: with slosh − without".into(),
                    "Δq (rad/s)",
                    None,
                    vec![Series { label: format!("{} − {}", b.name, a.name), x: &t, y: diff, shade: None }],
                ),
            ],
        )?;
    }
    if let (Some(a), Some(b)) = (find("nominal"), find("wind")) {
        let t = t_of(b);
        figure(
            dir,
            "fig7_sloshing_moment",
            &[panel(
                "Fig. 7: sloshing moment in pitch, M_s,y (the paper's slosh moment)".into(),
                "sloshing moment M_s,y (N m)",
                None,
                vec![
                    series(&format!("without wind ({})", a.name), &t, a, "sloshing_moment_pitch_nm"),
                    series(&format!("with wind ({})", b.name), &t, b, "sloshing_moment_pitch_nm"),
                ],
            )],
        )?;
        let mut parts = vec![
            series("frozen reaction M_f,y", &t, b, "frozen_moment_pitch_nm"),
            series("hinge load M_h,y", &t, b, "hinge_moment_pitch_nm"),
        ];
        if let Some(ns) = find("no_slosh_wind") {
            parts.push(series(&format!("{}: M_h,y = M_f,y", ns.name), &t, ns, "hinge_moment_pitch_nm"));
        }
        figure(
            dir,
            "slosh_moment_parts",
            &[
                panel(
                    format!("slosh moment in pitch: frozen reaction and hinge load, case {} (nearly coincide)", b.name),
                    "moment M_y (N m)",
                    None,
                    parts,
                ),
                panel(
                    format!("their difference, the sloshing part M_s,y = M_h,y − M_f,y, case {}", b.name),
                    "moment M_s,y (N m)",
                    None,
                    vec![series("sloshing part M_s,y", &t, b, "sloshing_moment_pitch_nm")],
                ),
            ],
        )?;
    }
    if let Some(w) = find("wind").or(runs.iter().find(|r| sc.cases.iter().any(|c| c.name == r.name && c.wind))) {
        let t = t_of(w);
        figure(
            dir,
            "fig8_wind_body",
            &[panel(
                format!("Fig. 8: wind in body axes, case {}", w.name),
                "wind velocity (m/s)",
                None,
                ["x", "y", "z"]
                    .iter()
                    .map(|a| series(&format!("W_{a} (body {a})"), &t, w, &format!("wind_{a}_body_mps")))
                    .collect(),
            )],
        )?;
        // The modes of a tank hang at the same quasi-static angle (lateral
        // over axial acceleration, whatever their length): mode 1 of each
        // tank, then the higher modes' departure from it.
        let mut panels = Vec::new();
        for (plane, sym) in [("psi_z", "ψ_z (pitch)"), ("psi_y", "ψ_y (yaw)")] {
            let first = sc
                .vehicle
                .tanks
                .iter()
                .enumerate()
                .map(|(j, tank)| series(&format!("{}, mode 1", tank.name), &t, w, &format!("{plane}_{j}_0_deg")))
                .collect();
            panels.push(panel(format!("slosh angle {sym}, first mode, case {}", w.name), "angle (deg)", None, first));
            let mut higher = Vec::new();
            for (j, tank) in sc.vehicle.tanks.iter().enumerate() {
                let base = w.column(&format!("{plane}_{j}_0_deg"));
                for k in 1..sc.model.shape().modes {
                    let y = w.column(&format!("{plane}_{j}_{k}_deg")).iter().zip(&base).map(|(a, b)| a - b).collect();
                    higher.push(Series {
                        label: format!("{}, mode {} − mode 1", tank.name, k + 1),
                        x: &t,
                        y,
                        shade: None,
                    });
                }
            }
            if higher.is_empty() {
                // one slosh mode a tank: no higher modes to show
                continue;
            }
            panels.push(panel(
                format!("slosh angle {sym}, higher modes minus the first, case {}", w.name),
                "angle difference (deg)",
                None,
                higher,
            ));
        }
        figure(dir, "slosh_angles", &panels)?;
    }
    if let (Some(w), Some(c), Some(nw), Some(nc), Some((_, end))) =
        (find("wind"), find("nominal"), find("no_slosh_wind"), find("no_slosh"), s.excitation_s)
    {
        let t = t_of(w);
        let dq = slosh_induced(w, c, nw, nc);
        let band = 0.05 * dq.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let line = |v: f64| t.iter().map(|_| v).collect::<Vec<f64>>();
        let peak = 20.0 * band;
        let at_end = [end, end];
        figure(
            dir,
            "settling",
            &[panel(
                format!("slosh-induced pitch-rate response; the excitation ends at {end:.1} s"),
                "Δq (rad/s)",
                None,
                vec![
                    Series { label: "(q_w − q_c) − (q_w,ns − q_c,ns)".into(), x: &t, y: dq.clone(), shade: None },
                    Series { label: "+5 % of peak".into(), x: &t, y: line(band), shade: None },
                    Series { label: "−5 % of peak".into(), x: &t, y: line(-band), shade: None },
                    Series {
                        label: format!("end of the excitation, {end:.1} s"),
                        x: &at_end,
                        y: vec![-peak, peak],
                        shade: None,
                    },
                ],
            )],
        )?;
    }
    let traj: Vec<&CaseRun> = ["nominal", "wind"].iter().filter_map(|n| find(n)).collect();
    if let Some(first) = traj.first() {
        let t = t_of(first);
        // (column, scale to the axis's unit, axis title, panel title)
        let four = [
            ("altitude_m", 1e-3, "altitude h (km)", "altitude"),
            ("alpha_deg", 1.0, "angle of attack α (deg)", "angle of attack"),
            ("qbar_pa", 1e-3, "dynamic pressure q̄ (kPa)", "dynamic pressure"),
            ("gamma_deg", 1.0, "flight-path angle γ (deg)", "flight-path angle"),
        ];
        let panels: Vec<Panel> = four
            .iter()
            .map(|(c, scale, y, title)| {
                let curves = traj
                    .iter()
                    .map(|r| Series {
                        label: r.name.clone(),
                        x: &t,
                        y: r.column(c).iter().map(|v| v * scale).collect(),
                        shade: None,
                    })
                    .collect();
                panel(title.to_string(), y, None, curves)
            })
            .collect();
        figure(dir, "trajectory", &panels)?;
    }
    if !s.sweep.is_empty() {
        let z: Vec<f64> = s.sweep.iter().map(|p| p.damping_ratio.log10()).collect();
        let peak_w: Vec<f64> = s.sweep.iter().map(|p| p.peak_sloshing_moment_wind_nm).collect();
        let peak_c: Vec<f64> = s.sweep.iter().map(|p| p.peak_sloshing_moment_calm_nm).collect();
        let settle: Vec<f64> = s.sweep.iter().map(|p| p.settling_slosh_induced_s.unwrap_or(f64::NAN)).collect();
        let mut a = panel(
            "peak sloshing moment against slosh damping".into(),
            "peak |M_s,y| (N m)",
            None,
            vec![
                Series { label: "with wind".into(), x: &z, y: peak_w, shade: None },
                Series { label: "without wind".into(), x: &z, y: peak_c, shade: None },
            ],
        );
        let mut b = panel(
            "settling of the slosh-induced response against slosh damping".into(),
            "settling time (s)",
            None,
            vec![Series { label: "5 % band, after the excitation".into(), x: &z, y: settle, shade: None }],
        );
        for p in [&mut a, &mut b] {
            p.x_label = "slosh damping ratio ζ (logarithmic scale)";
            p.log_x = true;
            p.markers = true;
        }
        figure(dir, "sweep_damping", &[a, b])?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    /// A curve within a line width of an earlier one over most of the
    /// panel is dashed; one that departs from it is not.
    #[test]
    fn a_hidden_curve_is_dashed() {
        let x: Vec<f64> = (0..100).map(f64::from).collect();
        let base: Vec<f64> = x.iter().map(|t| t * t).collect();
        let span = 99.0 * 99.0;
        let near: Vec<f64> = base.iter().map(|y| y + 0.005 * span).collect();
        let apart: Vec<f64> = base.iter().enumerate().map(|(i, y)| if i < 50 { *y } else { y + 0.1 * span }).collect();
        let s = |y: &Vec<f64>| Series { label: String::new(), x: &x, y: y.clone(), shade: None };
        let p = Panel {
            title: String::new(),
            x_label: "",
            y_label: "",
            x_range: None,
            series: vec![s(&base), s(&near), s(&apart)],
            markers: false,
            log_x: false,
        };
        assert_eq!(coinciding(&p, span), [false, true, false]);
    }

    use super::*;

    fn panel(shade: bool, x: &[f64]) -> Panel<'_> {
        let series =
            vec![Series { label: "runs".into(), x, y: vec![1.0; x.len()], shade: shade.then(|| vec![0.0; x.len()]) }];
        Panel { title: String::new(), x_label: "", y_label: "", x_range: None, series, markers: false, log_x: false }
    }

    #[test]
    fn a_scatter_keeps_its_extreme_markers_inside_the_frame() {
        // a discrete draw among options 0..3: 4 % of the span, 0.12, each side
        let x = [0.0, 1.0, 2.0, 3.0, 3.0, 0.0];
        let ((x0, x1), _) = range(&panel(true, &x));
        assert!((x0 + 0.12).abs() < 1e-12 && (x1 - 3.12).abs() < 1e-12, "{x0} {x1}");
        // a history starts and ends at the frame
        let ((x0, x1), _) = range(&panel(false, &x));
        assert_eq!((x0, x1), (0.0, 3.0));
    }

    /// A panel without data (a model of one slosh mode a tank has no
    /// higher modes) is drawn as an empty frame: its range was (∞, −∞),
    /// over which plotters searched for ticks without end.
    #[test]
    fn a_panel_without_data_draws_an_empty_frame() {
        let empty = Panel { series: Vec::new(), ..panel(false, &[]) };
        assert_eq!(range(&empty).0, (0.0, 1.0));
        let dir = std::env::temp_dir().join(format!("eom-empty-panel-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{e}"));
        figure(&dir, "empty", &[empty]).unwrap_or_else(|e| panic!("{e}"));
        assert!(dir.join("empty.png").is_file() && dir.join("empty.svg").is_file());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
