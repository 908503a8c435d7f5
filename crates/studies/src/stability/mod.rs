//! Frozen-time (frozen-coefficient) stability along the nominal trajectory.
//!
//! At each analysis time `t` the closed-loop flight is linearized about the
//! nominal state `x₀(t)` of a calm flight ([`linearize`]): the launcher
//! model's own symbolic Jacobians, and the environment, aerodynamics,
//! propulsion, actuator and controller differentiated exactly by forward
//! mode (dual numbers) through the code that flies. What moves on the time
//! scale of the attitude dynamics is kept: attitude, lateral velocity and
//! rate, slosh angles, bending, gimbal angle and integrated error, per plane
//! ([`plane`]); position and the speed along the path change over tens of
//! seconds and are frozen parameters with the mass properties, thrust, air
//! and wind (they enter through the nominal state), as is the guidance
//! command, a function of time (the design flight's programme). The
//! resulting `der(z) = A(t) z` is analysed as if time stood still: its
//! eigenvalues ([`modes`]) and the loop broken at the actuator command
//! ([`response`]).
//!
//! Two configurations, each with its own nominal flight: `slosh` (the
//! pendulums free, bending free) and `no_slosh` (the pendulums locked, as
//! in the flight's no-slosh cases; bending free). For each: the closed
//! loop's and the open loop's modes (open: the gimbal command held, no
//! integrator), and the pitch loop's margins at every time.
//!
//! Validity: frozen-time analysis holds when the coefficients change slowly
//! against the modes' periods (mass flow changes the vehicle by 0.8 %/s
//! here, against slosh periods of 0.7–1.1 s); it says nothing about the
//! nonlinear limits (actuator saturation, large slosh angles).

pub mod eigen;
pub mod figures;
pub mod linearize;
pub mod modes;
pub mod plane;
pub mod response;

use eom_flight::error::{FlyError, write_atomic};
use eom_flight::guidance::Steering;
use eom_flight::scenario::{Case, Scenario};
use eom_flight::sim::Flight;
use modes::{Mode, plane_modes};
use plane::{Plane, plane_system};
use response::{LoopTransfer, Margins, Response, grid, margins, response};
use serde::Serialize;
use std::path::Path;

/// The analysis configurations: `(name, case)`.
pub fn configurations() -> Vec<(&'static str, Case)> {
    let case = |name: &str, slosh| Case {
        name: name.into(),
        slosh,
        wind: false,
        elasticity: true,
        quasi_static_modes: vec![],
        tolerance: None,
    };
    vec![("slosh", case("stability_slosh", true)), ("no_slosh", case("stability_no_slosh", false))]
}

/// Frequency grid of the responses: 0.01 Hz to 30 Hz (ten times the first
/// bending frequency), 4000 points (a step of 0.2 %: a few points across
/// the half-power width of a 1 % damped peak; the peaks themselves are
/// refined off the grid).
pub fn frequencies() -> Vec<f64> {
    grid(0.01, 30.0, 4000)
}

/// A nominal flight's states at the output times.
#[derive(Clone, Debug, Default)]
pub struct Nominal {
    /// Times, s.
    pub t: Vec<f64>,
    /// States (flight order).
    pub x: Vec<Vec<f64>>,
    /// Dynamic pressure, Pa.
    pub qbar: Vec<f64>,
    /// Altitude, m.
    pub altitude: Vec<f64>,
}

impl Nominal {
    /// The state at `t`, interpolated linearly between outputs.
    pub fn at(&self, t: f64) -> Option<Vec<f64>> {
        let (i, s) = eom_flight::table::locate(self.t.len(), |k| self.t[k], t);
        if t < self.t[0] - 1e-9 || t > self.t[self.t.len() - 1] + 1e-9 {
            return None;
        }
        let a = &self.x[i];
        Some(match self.x.get(i + 1) {
            Some(b) if s > 0.0 => a.iter().zip(b).map(|(a, b)| a + s * (b - a)).collect(),
            _ => a.clone(),
        })
    }
}

/// Flies the nominal (calm) flight of `case`.
pub fn nominal(sc: &Scenario, case: &Case, steering: &Steering) -> Result<Nominal, FlyError> {
    let mut n = Nominal::default();
    eom_flight::run::fly_with(sc, case, steering.clone(), eom_flight::run::Loads::None, &mut |t, x, d| {
        n.t.push(t);
        n.x.push(x.to_vec());
        n.qbar.push(d.air_data.qbar);
        n.altitude.push(d.altitude);
    })?;
    Ok(n)
}

/// The analysis of one plane at one time.
#[derive(Clone, Debug)]
pub struct PlanePoint {
    /// The plane.
    pub plane: Plane,
    /// Closed-loop modes.
    pub closed: Vec<Mode>,
    /// Open-loop modes.
    pub open: Vec<Mode>,
    /// Margins of the loop (pitch plane only; default for yaw).
    pub margins: Margins,
    /// Group names of the plane system (the share columns).
    pub groups: Vec<String>,
}

/// The analysis at one time, one configuration.
#[derive(Clone, Debug)]
pub struct Point {
    /// Time, s.
    pub time: f64,
    /// Dynamic pressure, Pa.
    pub qbar: f64,
    /// Both planes.
    pub planes: Vec<PlanePoint>,
}

/// Analyses `flight` at `t`, state `x`: both planes, and the pitch loop's
/// transfer function with its response on [`frequencies`].
pub fn analyse(flight: &Flight, t: f64, x: &[f64], qbar: f64) -> Result<(Point, LoopTransfer, Response), String> {
    let fail = |e: String| format!("at t = {t} s: {e}");
    let lin = linearize::linearize(flight, t, x).map_err(|e| fail(e.to_string()))?;
    let mut planes = Vec::new();
    let mut pitch_loop = None;
    for plane in [Plane::Pitch, Plane::Yaw] {
        let sys = plane_system(&lin, flight, x, plane);
        let (closed, open) = plane_modes(&sys).map_err(fail)?;
        let mut m = Margins::default();
        if plane == Plane::Pitch {
            let l = LoopTransfer::new(&sys).map_err(fail)?;
            let r = response(&l, &frequencies());
            m = margins(&l, &r, &bands(&open));
            pitch_loop = Some((l, r));
        }
        planes.push(PlanePoint {
            plane,
            closed,
            open,
            margins: m,
            groups: sys.groups.iter().map(|g| g.name.clone()).collect(),
        });
    }
    let (l, r) = pitch_loop.ok_or_else(|| fail("no pitch plane".into()))?;
    Ok((Point { time: t, qbar, planes }, l, r))
}

/// The slosh and bending modes of an open loop, as resonance bands.
pub fn bands(open: &[Mode]) -> Vec<response::Band> {
    open.iter()
        .filter(|m| (m.label.starts_with("slosh") || m.label.starts_with("bending")) && m.eigenvalue.im > 0.0)
        .map(|m| response::Band {
            label: m.label.clone(),
            frequency_hz: m.eigenvalue.im / (2.0 * std::f64::consts::PI),
            damping: m.damping,
        })
        .collect()
}

/// A time chosen for the frequency-response figures.
#[derive(Clone, Debug, Serialize)]
pub struct Chosen {
    /// `lift_off`, `gust`, `max_q`, `burnout`.
    pub name: String,
    /// Time, s.
    pub time_s: f64,
    /// Per configuration: the response and margins.
    #[serde(skip)]
    pub responses: Vec<(String, Response, Margins)>,
}

/// One configuration's results.
#[derive(Clone, Debug)]
pub struct ConfigRun {
    /// `slosh` or `no_slosh`.
    pub name: String,
    /// One point per analysis time.
    pub points: Vec<Point>,
}

/// Everything an analysis produces.
#[derive(Clone, Debug)]
pub struct Report {
    /// Both configurations.
    pub configs: Vec<ConfigRun>,
    /// The chosen times' responses.
    pub chosen: Vec<Chosen>,
    /// The summary.
    pub summary: StabilitySummary,
}

/// Most analysis times one `--times` may ask for.
pub const MAX_TIMES: usize = 100_000;

/// The analysis times `a, a + step, …, ≤ b` (checked).
pub fn times(a: f64, step: f64, b: f64, duration: f64) -> Result<Vec<f64>, String> {
    if !(a.is_finite() && step.is_finite() && b.is_finite()) {
        return Err("--times: expected finite numbers A:STEP:B".into());
    }
    if step <= 0.0 {
        return Err(format!("--times: STEP must be positive, got {step}"));
    }
    if a <= 0.0 || b > duration || a > b {
        return Err(format!(
            "--times: expected 0 < A ≤ B ≤ {duration} s (the flight's duration; at t = 0 the vehicle is at rest and the air data have no derivative), got {a}:{step}:{b}"
        ));
    }
    // counted as a float before any conversion: a tiny step's count would
    // saturate usize and wrap on the + 1
    let count = ((b - a) / step + 1e-9).floor() + 1.0;
    if count.is_nan() || count > MAX_TIMES as f64 {
        return Err(format!("--times: {count:.3e} times; at most {MAX_TIMES} (a larger STEP)"));
    }
    let n = count as usize;
    Ok((0..n).map(|i| a + i as f64 * step).collect())
}

/// Runs the analysis at `times`; `progress` gets (configuration index,
/// time done).
pub fn run(sc: &Scenario, times: &[f64], progress: &mut dyn FnMut(usize, f64)) -> Result<Report, FlyError> {
    sc.check().map_err(FlyError::Scenario)?;
    let steering = eom_flight::run::steering(sc)?;
    let mut configs = Vec::new();
    let mut nominals = Vec::new();
    for (ci, (name, case)) in configurations().into_iter().enumerate() {
        let nom = nominal(sc, &case, &steering)?;
        let flight = Flight::new(sc, &case, steering.clone())
            .map_err(|message| FlyError::Setup { case: case.name.clone(), message })?;
        let mut points = Vec::with_capacity(times.len());
        for &t in times {
            if eom_runtime::interrupt::requested() {
                return Err(FlyError::Interrupted);
            }
            let x = state(&nom, t, &case)?;
            let qbar = eom_flight::table::interp(&nom.t, &nom.qbar, t);
            let (p, _, _) = analyse(&flight, t, &x, qbar).map_err(|e| analysis_error(&case, e))?;
            points.push(p);
            progress(ci, t);
        }
        configs.push(ConfigRun { name: name.to_string(), points });
        nominals.push((case, flight, nom));
    }
    // chosen times, from the first configuration's nominal flight
    let nom = &nominals[0].2;
    let mut chosen = Vec::new();
    let (first, last) = (times[0], times[times.len() - 1]);
    let mut add = |name: &str, t: f64| {
        if t >= first && t <= last {
            chosen.push(Chosen { name: name.into(), time_s: t, responses: Vec::new() });
        }
    };
    add("lift_off", first);
    if let Some(g) = sc.wind.gusts.first() {
        let h = g.altitude + 0.5 * g.length;
        if let Some(i) = nom.altitude.iter().position(|&a| a >= h) {
            add("gust", nom.t[i]);
        }
    }
    let imax = (0..nom.qbar.len()).max_by(|&a, &b| nom.qbar[a].total_cmp(&nom.qbar[b])).unwrap_or(0);
    add("max_q", nom.t[imax]);
    add("burnout", last);
    for c in &mut chosen {
        for ((name, _), (case, flight, nom)) in configurations().iter().zip(&nominals) {
            let x = state(nom, c.time_s, case)?;
            let (p, _, r) = analyse(flight, c.time_s, &x, 0.0).map_err(|e| analysis_error(case, e))?;
            let m = p.planes[0].margins.clone();
            c.responses.push((name.to_string(), r, m));
        }
    }
    let summary = StabilitySummary::of(&configs, &chosen);
    Ok(Report { configs, chosen, summary })
}

fn analysis_error(case: &Case, message: String) -> FlyError {
    FlyError::Setup { case: case.name.clone(), message }
}

fn state(nom: &Nominal, t: f64, case: &Case) -> Result<Vec<f64>, FlyError> {
    let x = nom.at(t).ok_or_else(|| FlyError::Setup {
        case: case.name.clone(),
        message: format!("t = {t} s is outside the flight (0 to {} s)", nom.t.last().copied().unwrap_or(0.0)),
    })?;
    Ok(x)
}

/// A minimum along the flight and where it occurs.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Extreme {
    /// The value.
    pub value: f64,
    /// Its time, s.
    pub time_s: f64,
    /// The mode (for damping and frequency ratios).
    #[serde(skip_serializing_if = "String::is_empty")]
    pub label: String,
}

/// One configuration's summary.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ConfigSummary {
    /// `slosh` or `no_slosh`.
    pub config: String,
    /// Lowest damping ratio of a closed-loop slosh mode (pitch plane).
    pub min_slosh_damping: Option<Extreme>,
    /// Lowest damping ratio of a closed-loop bending mode (pitch plane).
    pub min_bending_damping: Option<Extreme>,
    /// Lowest damping ratio of the closed-loop rigid attitude mode (the
    /// complex rigid pair, pitch plane).
    pub min_rigid_damping: Option<Extreme>,
    /// Closed-loop modes with a positive real part (count over times and
    /// planes) and the first such time.
    pub unstable_modes: usize,
    /// See `unstable_modes`.
    pub first_unstable_time_s: Option<f64>,
    /// Lowest rigid phase margin, deg.
    pub min_phase_margin_deg: Option<Extreme>,
    /// Lowest low-frequency (aerodynamic) gain margin, dB.
    pub min_low_gain_margin_db: Option<Extreme>,
    /// Lowest high-frequency rigid gain margin, dB.
    pub min_high_gain_margin_db: Option<Extreme>,
    /// Smallest ratio of the lowest slosh frequency (open loop) to the
    /// rigid gain crossover.
    pub min_slosh_to_control_ratio: Option<Extreme>,
    /// Largest such ratio.
    pub max_slosh_to_control_ratio: Option<Extreme>,
    /// Smallest margin of a gain-stabilized peak, dB.
    pub min_gain_stabilized_margin_db: Option<Extreme>,
    /// Smallest margin of a phase-stabilized peak, deg.
    pub min_phase_stabilized_margin_deg: Option<Extreme>,
    /// Peaks whose stabilization changes between two analysis times (a
    /// slosh peak rising through 0 dB passes from gain to phase
    /// stabilization: its gain-stabilized margin goes to 0 dB there
    /// without the loop losing stability).
    pub stabilization_changes: Vec<StabilizationChange>,
}

/// A peak that changes its stabilization between two analysis times.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StabilizationChange {
    /// The mode whose peak it is.
    pub label: String,
    /// The first analysis time with the new stabilization, s.
    pub time_s: f64,
    /// The analysis time before it, s.
    pub previous_time_s: f64,
    /// The stabilization it passes to: `gain` or `phase`.
    pub to: String,
}

/// The whole summary.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct StabilitySummary {
    /// Per configuration.
    pub configs: Vec<ConfigSummary>,
    /// The chosen times.
    pub chosen_times: Vec<(String, f64)>,
}

fn lower(slot: &mut Option<Extreme>, value: f64, time_s: f64, label: &str) {
    if value.is_finite() && slot.as_ref().is_none_or(|e| value < e.value) {
        *slot = Some(Extreme { value, time_s, label: label.into() });
    }
}

impl StabilitySummary {
    fn of(configs: &[ConfigRun], chosen: &[Chosen]) -> StabilitySummary {
        let mut out = StabilitySummary {
            chosen_times: chosen.iter().map(|c| (c.name.clone(), c.time_s)).collect(),
            ..Default::default()
        };
        for c in configs {
            let mut s = ConfigSummary { config: c.name.clone(), ..Default::default() };
            // each peak's stabilization at the last time it was seen
            let mut last: std::collections::HashMap<String, (response::Stabilization, f64)> =
                std::collections::HashMap::new();
            for p in &c.points {
                let t = p.time;
                for pl in &p.planes {
                    for m in &pl.closed {
                        if m.eigenvalue.re > 0.0 {
                            s.unstable_modes += 1;
                            s.first_unstable_time_s.get_or_insert(t);
                        }
                    }
                }
                let pitch = &p.planes[0];
                for m in &pitch.closed {
                    if m.label.starts_with("slosh") {
                        lower(&mut s.min_slosh_damping, m.damping, t, &m.label);
                    } else if m.label.starts_with("bending") {
                        lower(&mut s.min_bending_damping, m.damping, t, &m.label);
                    } else if m.label.starts_with("rigid") && m.eigenvalue.im > 0.0 {
                        lower(&mut s.min_rigid_damping, m.damping, t, &m.label);
                    }
                }
                let mg = &pitch.margins;
                if let Some(v) = mg.phase_margin_deg {
                    lower(&mut s.min_phase_margin_deg, v, t, "");
                }
                if let Some(v) = mg.low_gain_margin_db {
                    lower(&mut s.min_low_gain_margin_db, v, t, "");
                }
                if let Some(v) = mg.high_gain_margin_db {
                    lower(&mut s.min_high_gain_margin_db, v, t, "");
                }
                let slosh = pitch
                    .open
                    .iter()
                    .filter(|m| m.label.starts_with("slosh"))
                    .min_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
                if let (Some(m), Some(fc)) = (slosh, mg.crossover_hz) {
                    let ratio = m.frequency_hz / fc;
                    lower(&mut s.min_slosh_to_control_ratio, ratio, t, &m.label);
                    let mut neg = s.max_slosh_to_control_ratio.take().map(|e| Extreme { value: -e.value, ..e });
                    lower(&mut neg, -ratio, t, &m.label);
                    s.max_slosh_to_control_ratio = neg.map(|e| Extreme { value: -e.value, ..e });
                }
                for pk in &mg.peaks {
                    if let Some((was, t0)) = last.get(&pk.label)
                        && *was != pk.stabilization
                    {
                        s.stabilization_changes.push(StabilizationChange {
                            label: pk.label.clone(),
                            time_s: t,
                            previous_time_s: *t0,
                            to: stabilization_name(pk.stabilization).into(),
                        });
                    }
                    last.insert(pk.label.clone(), (pk.stabilization, t));
                    match pk.stabilization {
                        response::Stabilization::Gain => {
                            lower(&mut s.min_gain_stabilized_margin_db, pk.margin, t, &pk.label)
                        }
                        response::Stabilization::Phase => {
                            lower(&mut s.min_phase_stabilized_margin_deg, pk.margin, t, &pk.label)
                        }
                    }
                }
            }
            out.configs.push(s);
        }
        out
    }
}

/// Writes the report into `out` (which appears only when every file is
/// written, [`crate::output`]): `modes.csv`, `margins.csv`, `peaks.csv`,
/// `response_<time>.csv`, `stability_summary.json` and the figures.
pub fn write(out: &Path, report: &Report) -> Result<(), FlyError> {
    let staging = crate::output::Staging::new(out)?;
    let out = staging.path();
    write_atomic(&out.join("modes.csv"), modes_csv(report).as_bytes())?;
    write_atomic(&out.join("margins.csv"), margins_csv(report).as_bytes())?;
    write_atomic(&out.join("peaks.csv"), peaks_csv(report).as_bytes())?;
    for c in &report.chosen {
        let mut s = String::from("frequency_hz");
        for (name, _, _) in &c.responses {
            s += &format!(",gain_db_{name},phase_deg_{name}");
        }
        s.push('\n');
        let f = frequencies();
        for (i, fi) in f.iter().enumerate() {
            s += &format!("{fi}");
            for (_, r, _) in &c.responses {
                s += &format!(",{},{}", r.gain_db[i], r.phase_deg[i]);
            }
            s.push('\n');
        }
        write_atomic(&out.join(format!("response_{}.csv", c.name)), s.as_bytes())?;
    }
    let json = crate::output::json(&report.summary);
    write_atomic(&out.join("stability_summary.json"), json.as_bytes())?;
    figures::all(out, report)?;
    staging.commit()
}

/// The share columns of `modes.csv`: every group name of the `slosh`
/// configuration.
fn share_columns(report: &Report) -> Vec<String> {
    let mut cols: Vec<String> = Vec::new();
    for c in &report.configs {
        for p in c.points.iter().take(1) {
            for pl in &p.planes {
                for g in &pl.groups {
                    if !cols.contains(g) {
                        cols.push(g.clone());
                    }
                }
            }
        }
    }
    cols
}

fn modes_csv(report: &Report) -> String {
    let cols = share_columns(report);
    let mut s = String::from("time_s,config,loop,plane,label,frequency_hz,damping_ratio,real_per_s,imag_rad_per_s");
    for c in &cols {
        s += &format!(",share_{}", c.replace(' ', "_"));
    }
    s.push('\n');
    for c in &report.configs {
        for p in &c.points {
            for pl in &p.planes {
                for (lp, modes, groups) in [("closed", &pl.closed, &pl.groups), ("open", &pl.open, &pl.groups)] {
                    for m in modes {
                        let damping = if m.damping.is_finite() { m.damping.to_string() } else { String::new() };
                        s += &format!(
                            "{},{},{lp},{},{},{},{damping},{},{}",
                            p.time,
                            c.name,
                            pl.plane.name(),
                            m.label,
                            m.frequency_hz,
                            m.eigenvalue.re,
                            m.eigenvalue.im
                        );
                        // shares by group name (open loop: no controller group)
                        let names: Vec<&String> =
                            groups.iter().filter(|g| lp == "closed" || g.as_str() != "controller").collect();
                        for col in &cols {
                            let v = names.iter().position(|g| *g == col).map(|i| m.shares[i]).unwrap_or(0.0);
                            s += &format!(",{v}");
                        }
                        s.push('\n');
                    }
                }
            }
        }
    }
    s
}

fn opt(v: Option<f64>) -> String {
    v.map(|v| v.to_string()).unwrap_or_default()
}

fn margins_csv(report: &Report) -> String {
    let mut s = String::from(
        "time_s,config,qbar_pa,crossover_hz,phase_margin_deg,low_gain_margin_db,low_gain_margin_hz,high_gain_margin_db,high_gain_margin_hz\n",
    );
    for c in &report.configs {
        for p in &c.points {
            let m = &p.planes[0].margins;
            s += &format!(
                "{},{},{},{},{},{},{},{},{}\n",
                p.time,
                c.name,
                p.qbar,
                opt(m.crossover_hz),
                opt(m.phase_margin_deg),
                opt(m.low_gain_margin_db),
                opt(m.low_gain_margin_hz),
                opt(m.high_gain_margin_db),
                opt(m.high_gain_margin_hz)
            );
        }
    }
    s
}

fn peaks_csv(report: &Report) -> String {
    let mut s = String::from("time_s,config,label,frequency_hz,gain_db,phase_deg,stabilization,margin\n");
    for c in &report.configs {
        for p in &c.points {
            for k in &p.planes[0].margins.peaks {
                let st = stabilization_name(k.stabilization);
                s += &format!(
                    "{},{},{},{},{},{},{st},{}\n",
                    p.time, c.name, k.label, k.frequency_hz, k.gain_db, k.phase_deg, k.margin
                );
            }
        }
    }
    s
}

/// `gain` or `phase`.
fn stabilization_name(s: response::Stabilization) -> &'static str {
    match s {
        response::Stabilization::Gain => "gain",
        response::Stabilization::Phase => "phase",
    }
}

/// The smallest gain-stabilized margin, and whether that peak changes
/// between gain and phase stabilization next to that time (its margin
/// near 0 dB is then the peak rising through 0 dB, not a loss of margin).
fn gain_margin_text(c: &ConfigSummary) -> String {
    let noted = c.min_gain_stabilized_margin_db.as_ref().map(|e| {
        let change = c
            .stabilization_changes
            .iter()
            .find(|ch| ch.label == e.label && (ch.previous_time_s == e.time_s || ch.time_s == e.time_s));
        match change {
            Some(ch) => {
                Extreme { label: format!("{}, {}-stabilized from {:.0} s", e.label, ch.to, ch.time_s), ..e.clone() }
            }
            None => e.clone(),
        }
    });
    extreme_text(&noted, "dB", 1.0, 1)
}

/// An extreme as the table prints it: the value times `scale` with
/// `digits` decimals, its unit, time and label; `–` for none.
fn extreme_text(e: &Option<Extreme>, unit: &str, scale: f64, digits: usize) -> String {
    match e {
        Some(e) if e.label.is_empty() => format!("{:.*} {unit} at {:.0} s", digits, e.value * scale, e.time_s),
        Some(e) => format!("{:.*} {unit} at {:.0} s ({})", digits, e.value * scale, e.time_s, e.label),
        None => "–".into(),
    }
}

/// The summary as a text table.
pub fn table(s: &StabilitySummary) -> String {
    let ext = extreme_text;
    type Row<'a> = (&'a str, Box<dyn Fn(&ConfigSummary) -> String + 'a>);
    let rows: [Row; 10] = [
        ("min slosh damping", Box::new(|c| ext(&c.min_slosh_damping, "%", 100.0, 3))),
        ("min bending damping", Box::new(|c| ext(&c.min_bending_damping, "%", 100.0, 2))),
        ("min rigid damping", Box::new(|c| ext(&c.min_rigid_damping, "", 1.0, 3))),
        ("unstable closed-loop modes", Box::new(|c| format!("{}", c.unstable_modes))),
        ("min phase margin", Box::new(|c| ext(&c.min_phase_margin_deg, "deg", 1.0, 1))),
        ("min low-frequency GM", Box::new(|c| ext(&c.min_low_gain_margin_db, "dB", 1.0, 1))),
        ("min high-frequency GM", Box::new(|c| ext(&c.min_high_gain_margin_db, "dB", 1.0, 1))),
        ("min f_slosh / f_c", Box::new(|c| ext(&c.min_slosh_to_control_ratio, "", 1.0, 2))),
        ("min gain-stabilized peak margin", Box::new(gain_margin_text)),
        ("min phase-stabilized peak margin", Box::new(|c| ext(&c.min_phase_stabilized_margin_deg, "deg", 1.0, 1))),
    ];
    let cells: Vec<Vec<String>> = rows.iter().map(|(_, f)| s.configs.iter().map(f).collect()).collect();
    // each column as wide as its longest cell, and at least 52
    let width = cells.iter().flatten().map(|c| c.chars().count() + 2).max().unwrap_or(0).max(52);
    let mut out = String::from("frozen-time stability (pitch plane)\n");
    out += &format!("{:<34}", "");
    for c in &s.configs {
        out += &format!("{:<width$}", c.config);
    }
    out.push('\n');
    for ((name, _), row) in rows.iter().zip(&cells) {
        out += &format!("{name:<34}");
        for cell in row {
            out += &format!("{cell:<width$}");
        }
        out.push('\n');
    }
    out += "chosen times:";
    for (n, t) in &s.chosen_times {
        out += &format!(" {n} {t:.2} s;");
    }
    out.push('\n');
    out
}
