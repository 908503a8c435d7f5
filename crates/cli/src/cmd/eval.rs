//! `eom eval`: the equations of a model file at one state, as JSON.

use super::{Fail, emit, load_with, read};
use eom::state::parse_state;

use std::path::PathBuf;

/// The command line of `eom eval`.
#[derive(clap::Args)]
pub struct Args {
    /// Model file (*.eom).
    pub model: PathBuf,
    /// State file (JSON: t, parameters, parameter_rates, coordinates, velocities, inputs).
    #[arg(long)]
    pub state: PathBuf,
    #[command(flatten)]
    pub engine: super::EngineArg,
    /// Evaluate N times (the equations and the solve of `M der(w) = f`,
    /// as an integrator's right-hand side) and print one JSON line:
    /// `{"engine", "evaluations", "ns_per_evaluation", "compile_ms"}`
    #[arg(long, value_name = "N")]
    pub bench: Option<u64>,
}

/// Most evaluations `--bench` may ask for.
pub const MAX_BENCH: u64 = 1_000_000_000;

/// Runs `eom eval`.
pub fn run(a: Args) -> Result<(), Fail> {
    let (model, state) = (a.model.as_path(), a.state.as_path());
    if let Some(n) = a.bench
        && !(1..=MAX_BENCH).contains(&n)
    {
        return Err(Fail(2, format!("--bench must be 1 to {MAX_BENCH} evaluations, got {n}")));
    }
    let (it, compile_ms) = load_with(model, a.engine.engine)?;
    let point = parse_state(&it.eq, &read(state)?).map_err(|e| Fail(2, e.to_string()))?;
    if let Some(n) = a.bench {
        return bench(&it, &point, n, compile_ms);
    }
    let out = it
        .eval_json(&point)
        .map_err(|e| Fail(1, format!("{e} at t = {} s, state {:?}", point.t, point.state(&it.eq))))?;
    // serde_json writes a non-finite number as null: a result, never
    if let Some(path) = eom::interp::first_null(&out) {
        return Err(Fail(
            1,
            format!(
                "the evaluation is not finite: `{path}` at t = {} s, state {:?} (values overflow f64)",
                point.t,
                point.state(&it.eq)
            ),
        ));
    }
    emit(format!("{}\n", serde_json::to_string_pretty(&out).unwrap_or_default()));
    Ok(())
}

/// `--bench N`: `N` evaluations of `der(x)` at the state's point (the tape
/// and the solve), timed together; one JSON line.
fn bench(it: &eom::interp::Interpreter, point: &eom::state::Point, n: u64, compile_ms: f64) -> Result<(), Fail> {
    let model = it.tape_model();
    let mut dx = vec![0.0; it.eq.nq() + it.eq.nv()];
    let fail =
        |e: eom::runtime::EvalError| Fail(1, format!("{e} at t = {} s, state {:?}", point.t, point.state(&it.eq)));
    model.derivatives(&point.values, &mut dx).map_err(fail)?;
    let start = std::time::Instant::now();
    for _ in 0..n {
        model.derivatives(std::hint::black_box(&point.values), &mut dx).map_err(fail)?;
        std::hint::black_box(&dx);
    }
    let ns = start.elapsed().as_secs_f64() * 1e9 / n as f64;
    let line = serde_json::json!({
        "engine": it.engine(),
        "evaluations": n,
        "ns_per_evaluation": ns,
        "compile_ms": compile_ms,
    });
    emit(format!("{line}\n"));
    Ok(())
}
