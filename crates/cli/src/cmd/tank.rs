//! `eom tank`: the equivalent pendulum model of a cylindrical tank (the
//! paper's Eq. 1, corrected: `docs/errata.md`).

use super::{Fail, emit};

/// The command line of `eom tank`.
#[derive(clap::Args)]
pub struct Args {
    /// Tank diameter, m.
    #[arg(long)]
    pub diameter: f64,
    /// Liquid depth above the flat bottom, m.
    #[arg(long)]
    pub fill_height: f64,
    /// Liquid density, kg/m³.
    #[arg(long)]
    pub density: f64,
    /// Number of slosh modes.
    #[arg(long)]
    pub modes: usize,
    /// Axial acceleration for the frequencies, m/s² (default standard gravity).
    #[arg(long, default_value_t = 9.80665)]
    pub acceleration: f64,
    /// Damping ratio of every mode.
    #[arg(long, default_value_t = 0.0)]
    pub damping: f64,
    /// Print JSON: {"liquid_mass", "modes": [{"mass", "length", "hinge", "bob", "frequency_hz", "damping_ratio"}], "fixed": {...}}.
    #[arg(long)]
    pub json: bool,
}

/// Runs `eom tank`.
pub fn run(a: Args) -> Result<(), Fail> {
    let Args { diameter, fill_height, density, modes, acceleration, damping, json } = a;
    let tank = eom_models::tank::Tank { diameter, fill_height, density };
    let m = tank
        .pendulum_model(modes, acceleration, eom_models::tank::Damping::Ratio(damping))
        .map_err(|e| Fail(2, e.to_string()))?;
    if json {
        let modes: Vec<serde_json::Value> = m
            .modes
            .iter()
            .map(|k| {
                serde_json::json!({
                    "mass": k.mass, "length": k.length, "hinge": k.hinge, "bob": k.bob,
                    "frequency_hz": k.frequency_hz, "damping_ratio": k.damping_ratio
                })
            })
            .collect();
        let out = serde_json::json!({
            "liquid_mass": m.liquid_mass,
            "modes": modes,
            "fixed": { "mass": m.fixed.mass, "position": m.fixed.position, "inertia": m.fixed.inertia },
        });
        emit(format!("{}\n", serde_json::to_string_pretty(&out).unwrap_or_default()));
    } else {
        emit(format!("{m}\n"));
    }
    Ok(())
}
