//! What an FMU's `resources/` tell the binary: the variables and the state
//! layout (`resources/eom-model.json`) beside the tape
//! (`resources/eom-model.tape`, [`eom_tape::Tape::to_text`]).
//!
//! The exporter (`eom fmu`) writes both from a derivation; the binary reads
//! them at instantiation. The same list of [`Variable`]s is written into
//! `modelDescription.xml`, in the same order, with the same value
//! references.

use serde::{Deserialize, Serialize};

/// File name of the description in `resources/`.
pub const DESCRIPTION_FILE: &str = "eom-model.json";
/// File name of the tape in `resources/`.
pub const TAPE_FILE: &str = "eom-model.tape";
/// Version of this format.
pub const FORMAT: u32 = 1;

/// The model inside an FMU.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Description {
    /// [`FORMAT`].
    pub format: u32,
    /// The model's name (its `model NAME`).
    pub model: String,
    /// The instantiation token (FMI 3) or GUID (FMI 2): a digest of the
    /// tape and this description, which the importer passes back.
    pub token: String,
    /// Number of symbols the tape reads (its symbol vector's length).
    pub symbols: usize,
    /// Symbol of time.
    pub time: u32,
    /// Symbols of the state `x = (q, w)`: coordinates then velocities.
    pub states: Vec<u32>,
    /// Number of coordinates `q` (the first entries of `states`).
    pub nq: usize,
    /// Unit-norm groups: indices into the state (unit quaternions).
    pub norm_groups: Vec<Vec<usize>>,
    /// Time-varying parameters: the symbols of each one's value then its
    /// rates. Each follows the Taylor polynomial of the value and rates
    /// last set, from the time they were set (as `eom simulate` follows
    /// the state file's).
    pub taylor: Vec<Vec<u32>>,
    /// Every variable, in `modelDescription.xml` order.
    pub variables: Vec<Variable>,
    /// Default relative and absolute tolerance of the co-simulation
    /// integrator.
    pub tolerance: f64,
    /// The co-simulation integrator.
    pub integrator: Integrator,
}

/// The integrator of a co-simulation step (eom's, `eom_runtime::integrate`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    /// Dormand–Prince 5(4), adaptive, explicit.
    #[default]
    Dopri5,
    /// Kværnø's ESDIRK 5(4), adaptive, implicit and L-stable: for stiff
    /// models (fast, lightly damped bending modes).
    Implicit,
}

/// One scalar variable.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Variable {
    /// The name, in FMI's structured naming convention (`psi[0,1]`,
    /// `der(x)`, `der(x,2)`).
    pub name: String,
    /// Its value reference.
    pub vr: u32,
    /// What it is.
    pub role: Role,
    /// Start value (parameters, inputs, states, the tolerance).
    pub start: Option<f64>,
    /// A description for the importer's user (with the unit where known).
    pub description: String,
}

/// What a variable is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// The independent variable, s.
    Time,
    /// A constant parameter: the tape's symbol.
    Parameter(u32),
    /// An input (the model's inputs, and the values and rates of its
    /// time-varying parameters): the tape's symbol.
    Input(u32),
    /// A continuous state: its index in `x`.
    State(usize),
    /// The derivative of state `i` (when it is not itself a state).
    Derivative(usize),
    /// Kinetic energy `T`, J.
    Kinetic,
    /// Potential energy `U`, J.
    Potential,
    /// Rayleigh dissipation function `D`, W.
    Dissipation,
    /// The kinematic singularity measure (dimensionless; only in models
    /// whose kinematics have singular states).
    Margin,
    /// The co-simulation integrator's tolerance (a tunable parameter).
    Tolerance,
}

impl Description {
    /// Number of continuous states.
    pub fn nx(&self) -> usize {
        self.states.len()
    }

    /// Reads and checks a description's JSON text.
    pub fn parse(text: &str) -> Result<Description, String> {
        let d: Description = serde_json::from_str(text).map_err(|e| format!("{DESCRIPTION_FILE}: {e}"))?;
        if d.format != FORMAT {
            return Err(format!("{DESCRIPTION_FILE}: format {} (this binary reads {FORMAT})", d.format));
        }
        let sym_ok = |s: u32| (s as usize) < d.symbols;
        if !sym_ok(d.time) || !d.states.iter().all(|&s| sym_ok(s)) || d.nq > d.states.len() {
            return Err(format!("{DESCRIPTION_FILE}: a symbol or the state layout is out of range"));
        }
        for v in &d.variables {
            let ok = match v.role {
                Role::Parameter(s) | Role::Input(s) => sym_ok(s),
                Role::State(i) | Role::Derivative(i) => i < d.nx(),
                _ => true,
            };
            if !ok {
                return Err(format!("{DESCRIPTION_FILE}: variable `{}` is out of range", v.name));
            }
        }
        if !d.taylor.iter().flatten().all(|&s| sym_ok(s)) {
            return Err(format!("{DESCRIPTION_FILE}: a time-varying parameter's symbol is out of range"));
        }
        if d.norm_groups.iter().flatten().any(|&i| i >= d.nq) {
            return Err(format!("{DESCRIPTION_FILE}: a unit-norm group is out of range"));
        }
        Ok(d)
    }
}
