//! `eom simulate`: integrates an interpreted model file from a state.

use super::{Fail, emit, load_with, read};
use eom::runtime::{CsvRecorder, Method, Options, integrate};
use eom::state::parse_state;
use std::path::PathBuf;

/// The command line of `eom simulate`.
#[derive(clap::Args)]
pub struct Args {
    /// Model file (*.eom).
    pub model: PathBuf,
    /// Initial state file (JSON, as for `eval`); parameters and inputs stay constant,
    /// time-varying parameters follow the Taylor polynomial of their given rates.
    #[arg(long)]
    pub state: PathBuf,
    /// Final time, s.
    #[arg(long)]
    pub until: f64,
    /// Output CSV (columns t, coordinates, velocities, T, U, D); standard output if absent.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Integration method.
    #[arg(long, value_enum, default_value = "dopri5")]
    pub method: MethodName,
    /// Output interval, s (and the step of rk4).
    #[arg(long, default_value_t = 0.01)]
    pub dt: f64,
    /// Tolerance of the adaptive methods (relative and absolute).
    #[arg(long, default_value_t = 1e-9)]
    pub tol: f64,
    #[command(flatten)]
    pub engine: super::EngineArg,
}

/// Integration method of `eom simulate`.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum MethodName {
    /// Dormand–Prince 5(4), adaptive
    Dopri5,
    /// Classical Runge–Kutta 4, fixed step
    Rk4,
    /// Kværnø ESDIRK 5(4) (implicit, L-stable), adaptive: for stiff models
    Implicit,
}

/// Smallest accepted `--tol` (below, round-off dominates every step).
pub const TOL_MIN: f64 = 1e-14;
/// Largest accepted `--tol`.
pub const TOL_MAX: f64 = 1e-2;
/// Most output rows `--until` and `--dt` may ask for.
pub const MAX_ROWS: usize = 10_000_000;

/// Runs `eom simulate`.
pub fn run(a: Args) -> Result<(), Fail> {
    let Args { model, state, until, out, method, dt, tol, engine } = a;
    let (model, state) = (model.as_path(), state.as_path());
    let (it, _) = load_with(model, engine.engine)?;
    let point = parse_state(&it.eq, &read(state)?).map_err(|e| Fail(2, e.to_string()))?;
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(Fail(2, format!("--dt must be a positive number of seconds, got {dt}")));
    }
    if !(until > point.t && until.is_finite()) {
        return Err(Fail(2, format!("--until must be after the state's time t = {} s, got {until}", point.t)));
    }
    if !(TOL_MIN..=TOL_MAX).contains(&tol) {
        return Err(Fail(
            2,
            format!(
                "--tol must be a number from {TOL_MIN:e} to {TOL_MAX:e} (relative and absolute error per step), got {tol}"
            ),
        ));
    }
    let rows = (until - point.t) / dt;
    if rows > MAX_ROWS as f64 {
        return Err(Fail(
            2,
            format!(
                "--until and --dt ask for {rows:.3e} output rows; at most {MAX_ROWS} (raise --dt or lower --until)"
            ),
        ));
    }
    if let Some(path) = &out {
        super::regular_out(path)?;
        if path.as_os_str().to_string_lossy().ends_with('/') {
            return Err(Fail(2, format!("--out `{}` names a directory; give a file name", path.display())));
        }
    }
    let sys = it.system(&point);
    let method = match method {
        MethodName::Dopri5 => Method::dopri5(tol),
        MethodName::Rk4 => Method::Rk4 { h: dt },
        MethodName::Implicit => Method::Implicit { rtol: tol, atol: tol, h_max: f64::INFINITY },
    };
    let opts = Options { method, output_step: Some(dt), ..Options::default() };
    let mut header = vec!["t".to_string()];
    header.extend(eom::System::state_names(&sys));
    header.extend(["T".to_string(), "U".to_string(), "D".to_string()]);
    let x0 = point.state(&it.eq);
    let row = |t: f64, x: &[f64]| -> Result<Vec<f64>, String> {
        let e = eom::System::energy(&sys, t, x).map_err(|e| e.to_string())?;
        let mut r = vec![t];
        r.extend_from_slice(x);
        r.extend([e.kinetic, e.potential, e.dissipation]);
        Ok(r)
    };
    match out {
        Some(path) => {
            let mut rec = CsvRecorder::create(&path, &header)
                .map_err(|e| Fail(2, format!("cannot write `{}`: {e}", path.display())))?;
            let stats = integrate(&sys, point.t, &x0, until, &opts, &mut |t, x| {
                rec.row(&row(t, x)?).map_err(|e| e.to_string())
            })
            .map_err(|e| Fail(1, e.to_string()))?;
            let rows = rec.rows();
            rec.finish().map_err(|e| Fail(1, format!("cannot write `{}`: {e}", path.display())))?;
            eprintln!(
                "wrote {} rows to {} ({} steps, {} rejected, {} evaluations)",
                rows,
                path.display(),
                stats.accepted,
                stats.rejected,
                stats.rhs_evals
            );
        }
        None => {
            let mut lines = vec![header.join(",")];
            integrate(&sys, point.t, &x0, until, &opts, &mut |t, x| {
                lines.push(row(t, x)?.iter().map(|v| format!("{v:?}")).collect::<Vec<_>>().join(","));
                Ok(())
            })
            .map_err(|e| Fail(1, e.to_string()))?;
            emit(format!("{}\n", lines.join("\n")));
        }
    }
    Ok(())
}
