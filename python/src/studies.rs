//! The launcher's studies from Python: `fly`, `stability` and `disperse`
//! write the folder the command writes (the Python side reads its files
//! into frames and dicts, and removes a temporary folder), and
//! `read_runs` reads a campaign's Parquet table. Each flies with the
//! interpreter released and stops on Ctrl-C.

use crate::{detached, errors};
use eom::engine::Engine;
use eom::flight::model::LauncherModel;
use eom::flight::scenario::Scenario;
use eom::studies::dispersion::{self, shard::Shard, table};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::Path;

/// The scenario `text` (`None`: the paper's, built in) read from `name`,
/// flown with the launcher model file text `model` read from `model_file`
/// (`None`: the compiled model whose sizes the scenario's fit), its tape
/// evaluated by `engine`.
fn scenario(
    py: Python<'_>,
    text: Option<&str>,
    name: &str,
    model: Option<&str>,
    model_file: &str,
    engine: &str,
) -> PyResult<Scenario> {
    let engine: Engine =
        engine.parse().map_err(|e: String| errors::input(py, &format!("engine: {e}"), &[("engine".into(), e)]))?;
    let launcher = match model {
        None => None,
        Some(src) => {
            let eq = eom::symbolic::mechanics::derive_text(src).map_err(|e| errors::model(py, &e, model_file))?;
            let m = LauncherModel::from_equations(eq, src, model_file, engine)
                .map_err(|e| errors::input(py, &e, &[("model".into(), e.clone())]))?;
            Some(m)
        }
    };
    let text = text.unwrap_or(eom::flight::PAPER_SCENARIO);
    dispersion::spec::read_scenario(text, launcher.as_ref()).map(|(sc, _)| sc).map_err(|list| {
        let message =
            format!("{name}: bad scenario:\n{}", list.iter().map(|e| format!("  {e}")).collect::<Vec<_>>().join("\n"));
        errors::fly(py, eom::flight::error::FlyError::Scenario(list)).set_message_if_input(py, &message)
    })
}

/// Replaces an `InputError`'s message (the scenario's name before its
/// problems, as the command prints them).
trait SetMessage {
    fn set_message_if_input(self, py: Python<'_>, message: &str) -> PyErr;
}

impl SetMessage for PyErr {
    fn set_message_if_input(self, py: Python<'_>, message: &str) -> PyErr {
        let v = self.value(py);
        let _ = v.setattr("args", (message,));
        self
    }
}

/// Flies every case of the scenario into the folder `out` (as `eom fly
/// --out`); returns the cases' names (each `out/NAME.csv`).
#[pyfunction]
#[pyo3(signature = (out, scenario = None, scenario_name = "paper-launcher.toml (built in)", model = None,
    model_file = "<model text>", engine = "jit"))]
pub fn fly(
    py: Python<'_>,
    out: &str,
    scenario: Option<&str>,
    scenario_name: &str,
    model: Option<&str>,
    model_file: &str,
    engine: &str,
) -> PyResult<Vec<String>> {
    let sc = self::scenario(py, scenario, scenario_name, model, model_file, engine)?;
    let names: Vec<String> = sc.cases.iter().map(|c| c.name.clone()).collect();
    detached::run(py, || eom::studies::fly::fly(&sc, Path::new(out), &mut |_, _| {}))?
        .map_err(|e| errors::fly(py, e))?;
    Ok(names)
}

/// The frozen-time stability analysis at `times` `(A, STEP, B)` s
/// (`None`: every second of the burn from 1 s) into the folder `out` (as
/// `eom stability --out`).
#[pyfunction]
#[pyo3(signature = (out, scenario = None, scenario_name = "paper-launcher.toml (built in)", model = None,
    model_file = "<model text>", engine = "jit", times = None))]
#[allow(clippy::too_many_arguments)]
pub fn stability(
    py: Python<'_>,
    out: &str,
    scenario: Option<&str>,
    scenario_name: &str,
    model: Option<&str>,
    model_file: &str,
    engine: &str,
    times: Option<(f64, f64, f64)>,
) -> PyResult<()> {
    use eom::studies::stability;
    let sc = self::scenario(py, scenario, scenario_name, model, model_file, engine)?;
    let (a, step, b) = times.unwrap_or((1.0, 1.0, sc.flight.duration));
    let times = stability::times(a, step, b, sc.flight.duration)
        .map_err(|e| errors::input(py, &e, &[("times".into(), e.clone())]))?;
    let out = Path::new(out);
    eom::studies::output::check(out).map_err(|e| errors::fly(py, e))?;
    detached::run(py, || stability::run(&sc, &times, &mut |_, _| {}).and_then(|r| stability::write(out, &r)))?
        .map_err(|e| errors::fly(py, e))
}

/// A dispersion campaign of `runs` runs with `seed` on `threads` threads
/// (`None`: one per core) into the folder `out` (as `eom disperse --out`;
/// run again, it resumes).
#[pyfunction]
#[pyo3(signature = (out, runs, seed = 1, threads = None, scenario = None,
    scenario_name = "paper-launcher.toml (built in)", model = None, model_file = "<model text>", engine = "jit"))]
#[allow(clippy::too_many_arguments)]
pub fn disperse(
    py: Python<'_>,
    out: &str,
    runs: u64,
    seed: u64,
    threads: Option<usize>,
    scenario: Option<&str>,
    scenario_name: &str,
    model: Option<&str>,
    model_file: &str,
    engine: &str,
) -> PyResult<()> {
    let sc = self::scenario(py, scenario, scenario_name, model, model_file, engine)?;
    let max = dispersion::MAX_RUNS;
    if runs == 0 || runs > max {
        let m = format!("runs: expected 1 to {max} runs, got {runs}");
        return Err(errors::input(py, &m, &[("runs".into(), m.clone())]));
    }
    if threads == Some(0) {
        let m = "threads: expected at least 1 thread, got 0".to_string();
        return Err(errors::input(py, &m, &[("threads".into(), m.clone())]));
    }
    let p = dispersion::prepare(&sc).map_err(|e| errors::fly(py, e))?;
    let out = Path::new(out);
    detached::run(py, || dispersion::disperse(&p, seed, runs, Shard::WHOLE, threads, out, &|_, _, _| {}))?
        .map_err(|e| errors::fly(py, e))?;
    Ok(())
}

/// A campaign's table (`runs.parquet`, or a chunk) as columns: `run`
/// (int), the draws and metrics (float, NaN where a metric is null),
/// `status` (`"ok"` or `"failed"`), `failure_time_s` (float, NaN where
/// none), `failure` (str, `None` for a run that flew).
#[pyfunction]
pub fn read_runs<'py>(py: Python<'py>, path: &str) -> PyResult<(Vec<String>, Bound<'py, PyDict>)> {
    let t = table::read(Path::new(path)).map_err(|e| errors::fly(py, e))?;
    let d = PyDict::new(py);
    let mut columns = vec!["run".to_string()];
    d.set_item("run", t.rows.iter().map(|r| r.run).collect::<Vec<u64>>())?;
    for (k, n) in t.layout.drawn.iter().enumerate() {
        d.set_item(n, t.rows.iter().map(|r| r.drawn[k]).collect::<Vec<f64>>())?;
        columns.push(n.clone());
    }
    for (k, n) in t.layout.metrics.iter().enumerate() {
        d.set_item(n, t.rows.iter().map(|r| r.metrics[k].unwrap_or(f64::NAN)).collect::<Vec<f64>>())?;
        columns.push(n.clone());
    }
    use dispersion::table::Status;
    let status: Vec<&str> =
        t.rows.iter().map(|r| if matches!(r.status, Status::Ok) { "ok" } else { "failed" }).collect();
    let time: Vec<f64> = t
        .rows
        .iter()
        .map(|r| match &r.status {
            Status::Failed { time: Some(t), .. } => *t,
            _ => f64::NAN,
        })
        .collect();
    let reason: Vec<Option<String>> = t
        .rows
        .iter()
        .map(|r| match &r.status {
            Status::Failed { reason, .. } => Some(reason.clone()),
            Status::Ok => None,
        })
        .collect();
    d.set_item("status", status)?;
    d.set_item("failure_time_s", time)?;
    d.set_item("failure", reason)?;
    columns.extend(["status".into(), "failure_time_s".into(), "failure".into()]);
    Ok((columns, d))
}
