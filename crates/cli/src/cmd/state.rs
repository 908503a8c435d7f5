//! `eom state`: the launcher model's state file at a time of a case's
//! flight (see [`eom::flight::sim::Flight::model_values`]).

use super::{Fail, scenario};
use eom::state::{Point, to_json};
use eom::symbolic::algebra::expr::SymKind;
use std::collections::HashMap;

use std::path::PathBuf;

/// The command line of `eom state`.
#[derive(clap::Args)]
pub struct Args {
    /// Scenario file (TOML); the paper's launcher if absent.
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// The case flown.
    #[arg(long, default_value = "nominal")]
    pub case: String,
    /// Time, s from lift-off.
    #[arg(long, default_value_t = 0.0)]
    pub at: f64,
    /// Output file (JSON).
    #[arg(long)]
    pub out: PathBuf,
    /// The launcher model flown, whose keys the state file has.
    #[command(flatten)]
    pub model: super::ModelArg,
}

/// Runs `eom state`.
pub fn run(a: Args) -> Result<(), Fail> {
    let Args { scenario: scenario_path, case, at, model, out } = a;
    let (case, out) = (case.as_str(), out.as_path());
    let sc = scenario(scenario_path.as_deref(), &model)?;
    // the equations' names only: no tape laid out or compiled
    let eq = match model.model.as_deref() {
        Some(m) => super::derive(m)?,
        None => eom::symbolic::mechanics::derive_text(eom::flight::launcher::MODEL_TEXT)
            .map_err(|e| Fail(1, e.with_file("models/launcher.eom (built in)")))?,
    };
    super::regular_out(out)?;
    use eom::flight::error::FlyError;
    let (flight, x) = eom::flight::run::state_at(&sc, case, at).map_err(|e| match e {
        FlyError::Simulation { .. } | FlyError::Guard { .. } | FlyError::Io { .. } => Fail(1, e.to_string()),
        e => Fail(2, e.to_string()),
    })?;
    let values: HashMap<String, f64> = flight.model_values(at, &x).into_iter().collect();

    let mut point = Point { values: vec![0.0; eq.pool().symbols().len()], t: at };
    let mut missing = Vec::new();
    for (i, s) in eq.pool().symbols().iter().enumerate() {
        if i == eq.model.time.0 as usize {
            point.values[i] = at;
            continue;
        }
        match values.get(&s.name) {
            Some(v) => point.values[i] = *v,
            None if is_declared(s.kind) => missing.push(s.name.clone()),
            None => {}
        }
    }
    if !missing.is_empty() {
        return Err(Fail(
            2,
            format!(
                "the model has names the launcher flight does not give: {} (eom state fills models whose names are the launcher's)",
                missing.join(", ")
            ),
        ));
    }
    let text = serde_json::to_string_pretty(&to_json(&eq, &point)).map_err(|e| Fail(1, e.to_string()))?;
    eom::flight::error::write_atomic(out, format!("{text}\n").as_bytes()).map_err(|e| Fail(2, e.to_string()))?;
    eprintln!("wrote {} (case {case}, t = {at} s)", out.display());
    Ok(())
}

/// True for a symbol a state file gives (parameter, rate, input, coordinate
/// or velocity), false for internal symbols.
fn is_declared(kind: SymKind) -> bool {
    matches!(kind, SymKind::Param(_) | SymKind::ParamRate(..) | SymKind::Input(_) | SymKind::Coord(_) | SymKind::Vel(_))
}
