//! A model file's trajectory from a state (`eom simulate`, and
//! `Model.simulate` of the Python package): the settings and their checks,
//! the table's columns and its rows.
//!
//! Each row is `t` (s), the state `(q, w)` in the model's order, then the
//! kinetic energy `T` (J), the potential energy `U` (J) and the Rayleigh
//! dissipation function `D` (W) at that state. Parameters and inputs stay
//! at the state's values; time-varying parameters follow the Taylor
//! polynomial of their given rates.

use crate::state::Point;
use eom_runtime::{Method, Options, SimError, Stats, System, TapeModel, TapeSystem, integrate};

/// The integration method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MethodName {
    /// Dormand–Prince 5(4), adaptive.
    Dopri5,
    /// Classical Runge–Kutta 4, fixed step `dt`.
    Rk4,
    /// Kværnø ESDIRK 5(4) (implicit, L-stable), adaptive: for stiff models.
    Implicit,
}

impl std::str::FromStr for MethodName {
    type Err = String;
    fn from_str(s: &str) -> Result<MethodName, String> {
        match s {
            "dopri5" => Ok(MethodName::Dopri5),
            "rk4" => Ok(MethodName::Rk4),
            "implicit" => Ok(MethodName::Implicit),
            _ => Err(format!("expected dopri5, rk4 or implicit, got `{s}`")),
        }
    }
}

/// Smallest accepted tolerance (below, round-off dominates every step).
pub const TOL_MIN: f64 = 1e-14;
/// Largest accepted tolerance.
pub const TOL_MAX: f64 = 1e-2;
/// Most output rows a run may ask for.
pub const MAX_ROWS: usize = 10_000_000;

/// The settings of one run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Final time, s.
    pub until: f64,
    /// The method.
    pub method: MethodName,
    /// Output interval (and the step of RK4), s.
    pub dt: f64,
    /// Relative and absolute error per step of the adaptive methods.
    pub tol: f64,
    /// Step attempts the adaptive methods may take (`None`:
    /// [`MAX_STEPS`]); RK4 takes the steps its span needs.
    pub max_steps: Option<usize>,
}

/// The adaptive methods' default step limit (the integrator's).
pub const MAX_STEPS: usize = 10_000_000;

/// A setting that cannot start a run: its name (`until`, `dt`, `tol`) and
/// what is wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SettingError {
    /// The setting.
    pub key: &'static str,
    /// What is wrong, and what was expected.
    pub msg: String,
}

impl Settings {
    /// Checks the settings for a run starting at `t0` s.
    pub fn check(&self, t0: f64) -> Result<(), SettingError> {
        let Settings { until, dt, tol, max_steps, .. } = *self;
        let bad = |key, msg: String| Err(SettingError { key, msg });
        if !(dt > 0.0 && dt.is_finite()) {
            return bad("dt", format!("must be a positive number of seconds, got {dt}"));
        }
        if !(until > t0 && until.is_finite()) {
            return bad("until", format!("must be after the state's time t = {t0} s, got {until}"));
        }
        if !(TOL_MIN..=TOL_MAX).contains(&tol) {
            return bad(
                "tol",
                format!(
                    "must be a number from {TOL_MIN:e} to {TOL_MAX:e} (relative and absolute error per step), got {tol}"
                ),
            );
        }
        if max_steps == Some(0) {
            return bad("max_steps", "must be at least 1 step, got 0".into());
        }
        let rows = (until - t0) / dt;
        if rows > MAX_ROWS as f64 {
            return bad(
                "until",
                format!("{rows:.3e} output rows at dt = {dt} s; at most {MAX_ROWS} (raise dt or lower until)"),
            );
        }
        Ok(())
    }

    /// The integrator's options.
    pub fn options(&self) -> Options {
        let method = match self.method {
            MethodName::Dopri5 => Method::dopri5(self.tol),
            MethodName::Rk4 => Method::Rk4 { h: self.dt },
            MethodName::Implicit => Method::Implicit { rtol: self.tol, atol: self.tol, h_max: f64::INFINITY },
        };
        Options {
            method,
            output_step: Some(self.dt),
            max_steps: self.max_steps.unwrap_or(MAX_STEPS),
            ..Options::default()
        }
    }
}

/// The columns of the rows: `t`, the state's names, `T`, `U`, `D`.
pub fn columns(model: &TapeModel) -> Vec<String> {
    let mut header = vec!["t".to_string()];
    header.extend(model.layout.state_names.iter().cloned());
    header.extend(["T".to_string(), "U".to_string(), "D".to_string()]);
    header
}

/// Integrates `model` from `point`, its state `x0` (`Point::state`), with
/// `settings` (to be checked first: [`Settings::check`]), handing each
/// output row (see [`columns`]) to `row`; an error of `row` stops the run.
/// The model's tape alone, not its derivation: callable from any thread.
pub fn simulate(
    model: &TapeModel,
    point: &Point,
    x0: &[f64],
    settings: &Settings,
    row: &mut dyn FnMut(&[f64]) -> Result<(), String>,
) -> Result<Stats, SimError> {
    let sys = TapeSystem::new(model, point.values.clone(), point.t);
    let mut r = Vec::with_capacity(x0.len() + 4);
    integrate(&sys, point.t, x0, settings.until, &settings.options(), &mut |t, x| {
        let e = sys.energy(t, x).map_err(|e| e.to_string())?;
        r.clear();
        r.push(t);
        r.extend_from_slice(x);
        r.extend([e.kinetic, e.potential, e.dissipation]);
        row(&r)
    })
}
