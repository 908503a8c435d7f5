//! `eom eval`: the equations of a model file at one state, as JSON.

use super::{Fail, emit, load, read};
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
}

/// Runs `eom eval`.
pub fn run(a: Args) -> Result<(), Fail> {
    let (model, state) = (a.model.as_path(), a.state.as_path());
    let it = load(model)?;
    let point = parse_state(&it.eq, &read(state)?).map_err(|e| Fail(2, e.to_string()))?;
    let out = it
        .eval_json(&point)
        .map_err(|e| Fail(1, format!("{e} at t = {} s, state {:?}", point.t, point.state(&it.eq))))?;
    // serde_json writes a non-finite number as null: a result, never
    if let Some(path) = first_null(&out, "") {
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

/// The path of the first null (a non-finite number) in `v`.
fn first_null(v: &serde_json::Value, at: &str) -> Option<String> {
    match v {
        serde_json::Value::Null => Some(at.to_string()),
        serde_json::Value::Array(a) => a.iter().enumerate().find_map(|(i, e)| first_null(e, &format!("{at}[{i}]"))),
        serde_json::Value::Object(o) => {
            o.iter().find_map(|(k, e)| first_null(e, &if at.is_empty() { k.clone() } else { format!("{at}.{k}") }))
        }
        _ => None,
    }
}
