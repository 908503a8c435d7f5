//! `eom simulate`: integrates an interpreted model file from a state.

use super::{Fail, emit, load_with, read};
use eom::runtime::CsvRecorder;
use eom::simulate::{Settings, columns, simulate};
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
    /// Step attempts the adaptive methods may take (default 10 000 000;
    /// rk4 takes the steps its span needs).
    #[arg(long, value_name = "N")]
    pub max_steps: Option<usize>,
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

impl From<MethodName> for eom::simulate::MethodName {
    fn from(m: MethodName) -> Self {
        match m {
            MethodName::Dopri5 => Self::Dopri5,
            MethodName::Rk4 => Self::Rk4,
            MethodName::Implicit => Self::Implicit,
        }
    }
}

/// Runs `eom simulate`.
pub fn run(a: Args) -> Result<(), Fail> {
    let Args { model, state, until, out, method, dt, tol, max_steps, engine } = a;
    let (model, state) = (model.as_path(), state.as_path());
    let (it, _) = load_with(model, engine.engine)?;
    let point = parse_state(&it.eq, &read(state)?).map_err(|e| Fail(2, e.to_string()))?;
    let settings = Settings { until, method: method.into(), dt, tol, max_steps };
    settings.check(point.t).map_err(|e| Fail(2, format!("--{}: {}", e.key.replace('_', "-"), e.msg)))?;
    if let Some(path) = &out {
        super::regular_out(path)?;
        if path.as_os_str().to_string_lossy().ends_with('/') {
            return Err(Fail(2, format!("--out `{}` names a directory; give a file name", path.display())));
        }
    }
    let header = columns(it.tape_model());
    let x0 = point.state(&it.eq);
    match out {
        Some(path) => {
            let mut rec = CsvRecorder::create(&path, &header)
                .map_err(|e| Fail(2, format!("cannot write `{}`: {e}", path.display())))?;
            let stats =
                simulate(it.tape_model(), &point, &x0, &settings, &mut |r| rec.row(r).map_err(|e| e.to_string()))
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
            simulate(it.tape_model(), &point, &x0, &settings, &mut |r| {
                lines.push(r.iter().map(|v| format!("{v:?}")).collect::<Vec<_>>().join(","));
                Ok(())
            })
            .map_err(|e| Fail(1, e.to_string()))?;
            emit(format!("{}\n", lines.join("\n")));
        }
    }
    Ok(())
}
