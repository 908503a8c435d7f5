//! One FMU instance: the FMI state machine around a [`FmuModel`], shared
//! by the FMI 3.0 and 2.0 interfaces.
//!
//! Every call checks that it is allowed in the instance's current mode and
//! that its value references and values are valid; a refused call changes
//! nothing and returns a [`Fault`] with a message, which the C layer logs
//! through the importer's logger and returns as the error status. A
//! numerical failure (singular mass matrix, gimbal lock, non-finite
//! derivative, step-size collapse) is a fault too, naming the time and the
//! state; after a failed co-simulation step the state stays at the last
//! communication point.

use crate::description::{Integrator, Role};
use crate::model::FmuModel;
use eom_runtime::TapeSystem;
use eom_runtime::{Method, Options, integrate};
use std::path::Path;

/// Model Exchange or Co-Simulation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// The importer integrates; the FMU gives derivatives.
    ModelExchange,
    /// The FMU integrates between communication points (Dormand–Prince).
    CoSimulation,
}

/// The modes of the FMI state machine (FMI 3.0 §3.2 and §4.2; FMI 2.0's
/// "slave initialized" is [`Mode::Step`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// After instantiation (or reset): parameters and start values may be set.
    Instantiated,
    /// Initialization mode.
    Initialization,
    /// Event mode (Model Exchange).
    Event,
    /// Continuous-time mode (Model Exchange).
    Continuous,
    /// Step mode (Co-Simulation).
    Step,
    /// After terminate.
    Terminated,
}

impl Mode {
    fn name(self) -> &'static str {
        match self {
            Mode::Instantiated => "instantiated",
            Mode::Initialization => "initialization mode",
            Mode::Event => "event mode",
            Mode::Continuous => "continuous-time mode",
            Mode::Step => "step mode",
            Mode::Terminated => "terminated",
        }
    }
}

/// A refused or failed call: what the logger is told.
#[derive(Clone, Debug, PartialEq)]
pub struct Fault(pub String);

/// Result of an instance call.
pub type Outcome<T = ()> = Result<T, Fault>;

/// An instance.
pub struct Instance {
    /// The importer's name for it.
    pub name: String,
    /// Model Exchange or Co-Simulation.
    pub kind: Kind,
    /// The model.
    pub model: FmuModel,
    mode: Mode,
    /// Parameters and inputs as last set (time-varying parameters: their
    /// values and rates at `set_at`).
    syms: Vec<f64>,
    /// For each time-varying parameter, when its value and rates were set.
    set_at: Vec<f64>,
    x: Vec<f64>,
    t: f64,
    tolerance: f64,
    /// Whether debug messages (beyond errors) are logged.
    pub logging: bool,
}

impl Instance {
    /// Loads the model from `resources` and checks the importer's token.
    pub fn new(name: &str, kind: Kind, token: &str, resources: &Path) -> Result<Instance, String> {
        let model = FmuModel::load(resources)?;
        if token != model.desc.token {
            return Err(format!(
                "the instantiation token `{token}` is not this FMU's `{}` (modelDescription.xml and resources/ do not match)",
                model.desc.token
            ));
        }
        Ok(Instance::with_model(name, kind, model))
    }

    /// An instance of a loaded model.
    pub fn with_model(name: &str, kind: Kind, model: FmuModel) -> Instance {
        let mut i = Instance {
            name: name.to_string(),
            kind,
            syms: Vec::new(),
            set_at: Vec::new(),
            x: Vec::new(),
            t: 0.0,
            tolerance: model.desc.tolerance,
            model,
            mode: Mode::Instantiated,
            logging: false,
        };
        i.reset();
        i
    }

    /// The current mode.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// Back to the start values, mode [`Mode::Instantiated`].
    pub fn reset(&mut self) {
        self.syms = self.model.start_symbols();
        self.set_at = vec![0.0; self.model.desc.taylor.len()];
        self.x = self.model.start_state();
        self.t = 0.0;
        self.tolerance = self.model.desc.tolerance;
        self.mode = Mode::Instantiated;
    }

    /// Refuses `func` unless the instance is in one of `allowed`.
    pub fn expect(&self, func: &str, allowed: &[Mode]) -> Outcome {
        if allowed.contains(&self.mode) {
            Ok(())
        } else {
            Err(Fault(format!("{func} must not be called in {} ", self.mode.name()).trim_end().to_string()))
        }
    }

    fn lookup(&self, func: &str, vr: u32) -> Outcome<usize> {
        self.model.variable(vr).ok_or_else(|| Fault(format!("{func}: unknown value reference {vr}")))
    }

    /// Sets the start time (`setupExperiment` / `enterInitializationMode`)
    /// and the co-simulation tolerance when the importer defines one.
    pub fn setup(&mut self, func: &str, tolerance: Option<f64>, start: f64) -> Outcome {
        self.expect(func, &[Mode::Instantiated])?;
        if !start.is_finite() {
            return Err(Fault(format!("{func}: start time {start} is not finite")));
        }
        if let Some(tol) = tolerance {
            if !(tol > 0.0 && tol < 1.0) {
                return Err(Fault(format!("{func}: tolerance {tol} must lie in (0, 1)")));
            }
            self.tolerance = tol.max(1e-14);
        }
        self.t = start;
        self.set_at.fill(start);
        Ok(())
    }

    /// Parameters and inputs now: each time-varying parameter along the
    /// Taylor polynomial of the value and rates last set, from when they
    /// were set (so one left alone drains at its given rate, and one the
    /// importer drives is what it drives).
    fn current(&self) -> Vec<f64> {
        let mut s = self.syms.clone();
        for (g, &t) in self.set_at.iter().enumerate() {
            self.model.advance_group(&mut s, g, self.t - t);
        }
        s
    }

    /// Enters initialization mode.
    pub fn enter_initialization(&mut self, func: &str) -> Outcome {
        self.expect(func, &[Mode::Instantiated])?;
        self.mode = Mode::Initialization;
        Ok(())
    }

    /// Leaves initialization mode: event mode (ME) or step mode (CS). The
    /// start state is checked by evaluating the equations once.
    pub fn exit_initialization(&mut self, func: &str) -> Outcome {
        self.expect(func, &[Mode::Initialization])?;
        self.derivatives(func)?;
        self.mode = match self.kind {
            Kind::ModelExchange => Mode::Event,
            Kind::CoSimulation => Mode::Step,
        };
        Ok(())
    }

    /// Enters event mode (ME).
    pub fn enter_event(&mut self, func: &str) -> Outcome {
        self.me(func)?;
        self.expect(func, &[Mode::Event, Mode::Continuous])?;
        self.mode = Mode::Event;
        Ok(())
    }

    /// Enters continuous-time mode (ME).
    pub fn enter_continuous(&mut self, func: &str) -> Outcome {
        self.me(func)?;
        self.expect(func, &[Mode::Event])?;
        self.mode = Mode::Continuous;
        Ok(())
    }

    /// A discrete-state update in event mode: the model has none.
    pub fn update_discrete(&mut self, func: &str) -> Outcome {
        self.expect(func, &[Mode::Event])
    }

    /// The importer completed an integrator step (ME): nothing to do (the
    /// model has no events; unit-norm groups are evaluated normalized).
    pub fn completed_step(&mut self, func: &str) -> Outcome {
        self.me(func)?;
        self.expect(func, &[Mode::Continuous])
    }

    /// Terminates.
    pub fn terminate(&mut self, func: &str) -> Outcome {
        self.expect(func, &[Mode::Event, Mode::Continuous, Mode::Step, Mode::Initialization])?;
        self.mode = Mode::Terminated;
        Ok(())
    }

    fn me(&self, func: &str) -> Outcome {
        if self.kind == Kind::ModelExchange {
            Ok(())
        } else {
            Err(Fault(format!("{func} is a Model Exchange function; this instance is Co-Simulation")))
        }
    }

    fn cs(&self, func: &str) -> Outcome {
        if self.kind == Kind::CoSimulation {
            Ok(())
        } else {
            Err(Fault(format!("{func} is a Co-Simulation function; this instance is Model Exchange")))
        }
    }

    /// Sets Float64 (Real) variables: all or none.
    pub fn set_real(&mut self, func: &str, vrs: &[u32], values: &[f64]) -> Outcome {
        if self.mode == Mode::Terminated {
            return Err(Fault(format!("{func} must not be called after terminate")));
        }
        let mut targets = Vec::with_capacity(vrs.len());
        for (&vr, &v) in vrs.iter().zip(values) {
            let var = &self.model.desc.variables[self.lookup(func, vr)?];
            if !v.is_finite() {
                return Err(Fault(format!(
                    "{func}: `{}` (value reference {vr}) set to {v}, not a finite number",
                    var.name
                )));
            }
            let early = matches!(self.mode, Mode::Instantiated | Mode::Initialization);
            let ok = match var.role {
                Role::Input(_) | Role::Tolerance => true,
                Role::Parameter(_) | Role::State(_) => early,
                _ => false,
            };
            if !ok {
                let why = match var.role {
                    Role::Parameter(_) => "a fixed parameter is set only before initialization ends",
                    Role::State(_) => {
                        "a state is set here only before initialization ends (then through the continuous-state call)"
                    }
                    _ => "it is calculated, not set",
                };
                return Err(Fault(format!(
                    "{func}: `{}` (value reference {vr}) cannot be set in {}: {why}",
                    var.name,
                    self.mode.name()
                )));
            }
            if var.role == Role::Tolerance && !(v > 0.0 && v < 1.0) {
                return Err(Fault(format!("{func}: `{}` must lie in (0, 1), got {v}", var.name)));
            }
            targets.push((var.role, v));
        }
        for (role, v) in targets {
            if let Role::Input(s) = role
                && let Some(g) = self.model.group_of(s)
            {
                // the parameter's other rates go on from where they are now
                self.model.advance_group(&mut self.syms, g, self.t - self.set_at[g]);
                self.set_at[g] = self.t;
            }
            match role {
                Role::Input(s) | Role::Parameter(s) => self.syms[s as usize] = v,
                Role::State(i) => self.x[i] = v,
                Role::Tolerance => self.tolerance = v.max(1e-14),
                _ => unreachable!("checked above"),
            }
        }
        Ok(())
    }

    /// Gets Float64 (Real) variables.
    pub fn get_real(&mut self, func: &str, vrs: &[u32], out: &mut [f64]) -> Outcome {
        let mut need_eval = false;
        let mut idx = Vec::with_capacity(vrs.len());
        for &vr in vrs {
            let i = self.lookup(func, vr)?;
            need_eval |= matches!(
                self.model.desc.variables[i].role,
                Role::Derivative(_) | Role::Kinetic | Role::Potential | Role::Dissipation | Role::Margin
            );
            idx.push(i);
        }
        let now = self.current();
        let (dx, scalars) = if need_eval { self.evaluate(func, now.clone())? } else { (Vec::new(), [0.0; 4]) };
        for (o, i) in out.iter_mut().zip(idx) {
            let var = &self.model.desc.variables[i];
            *o = match var.role {
                Role::Time => self.t,
                Role::Parameter(s) | Role::Input(s) => now[s as usize],
                Role::State(k) => self.x[k],
                Role::Derivative(k) => dx[k],
                Role::Kinetic => scalars[0],
                Role::Potential => scalars[1],
                Role::Dissipation => scalars[2],
                Role::Margin => scalars[3],
                Role::Tolerance => self.tolerance,
            };
        }
        Ok(())
    }

    /// Sets time (ME).
    pub fn set_time(&mut self, func: &str, t: f64) -> Outcome {
        self.me(func)?;
        self.expect(func, &[Mode::Event, Mode::Continuous])?;
        if !t.is_finite() {
            return Err(Fault(format!("{func}: time {t} is not finite")));
        }
        self.t = t;
        Ok(())
    }

    /// Sets the continuous states (ME).
    pub fn set_states(&mut self, func: &str, x: &[f64]) -> Outcome {
        self.me(func)?;
        self.expect(func, &[Mode::Continuous, Mode::Event])?;
        self.check_len(func, x.len())?;
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(Fault(format!("{func}: state {i} is {}, not a finite number", x[i])));
        }
        self.x.copy_from_slice(x);
        Ok(())
    }

    fn check_len(&self, func: &str, n: usize) -> Outcome {
        if n == self.x.len() {
            Ok(())
        } else {
            Err(Fault(format!("{func}: {n} states given, the model has {}", self.x.len())))
        }
    }

    /// The continuous states.
    pub fn states(&self, func: &str, out: &mut [f64]) -> Outcome {
        self.expect(func, &[Mode::Initialization, Mode::Event, Mode::Continuous, Mode::Step, Mode::Terminated])?;
        self.check_len(func, out.len())?;
        out.copy_from_slice(&self.x);
        Ok(())
    }

    /// The state derivatives at the current time, state and inputs.
    pub fn derivatives(&self, func: &str) -> Outcome<Vec<f64>> {
        self.evaluate(func, self.current()).map(|(dx, _)| dx)
    }

    /// The derivatives and the energies, dissipation function and
    /// singularity measure, from one evaluation at parameters and inputs
    /// `syms` and the current time and state.
    fn evaluate(&self, func: &str, mut syms: Vec<f64>) -> Outcome<(Vec<f64>, [f64; 4])> {
        self.expect(func, &[Mode::Initialization, Mode::Event, Mode::Continuous, Mode::Step, Mode::Terminated])?;
        self.model.load_state(&mut syms, self.t, &self.x);
        let mut dx = vec![0.0; self.x.len()];
        let scalars = self
            .model
            .evaluate(&syms, &mut dx)
            .map_err(|e| Fault(format!("{func}: {e} at t = {} s, {}", self.t, self.state_text())))?;
        Ok((dx, scalars))
    }

    fn state_text(&self) -> String {
        let held = TapeSystem::new(&self.model.tape, self.syms.clone(), self.t);
        let names = eom_runtime::System::state_names(&held);
        let parts: Vec<String> = names.iter().zip(&self.x).map(|(n, v)| format!("{n} = {v}")).collect();
        format!("state {}", parts.join(", "))
    }

    /// Nominal values of the states (all 1: the model gives no scale).
    pub fn nominals(&self, func: &str, out: &mut [f64]) -> Outcome {
        self.check_len(func, out.len())?;
        out.fill(1.0);
        Ok(())
    }

    /// One co-simulation step from `t` to `t + h` with the FMU's integrator
    /// (Dormand–Prince 5(4) or the implicit ESDIRK) at the instance's
    /// tolerance: inputs held, time-varying parameters
    /// along the Taylor polynomial of their value and rates last set (see
    /// [`TapeSystem`]); unit-norm
    /// groups are renormalized after every accepted step, as in `eom
    /// simulate`. A failed step leaves the instance at `t`.
    pub fn do_step(&mut self, func: &str, t: f64, h: f64) -> Outcome {
        self.cs(func)?;
        self.expect(func, &[Mode::Step])?;
        if !(h > 0.0 && h.is_finite()) {
            return Err(Fault(format!("{func}: communication step {h} s must be a positive number")));
        }
        if !t.is_finite() || (t - self.t).abs() > 1e-9 * (1.0 + self.t.abs()) {
            return Err(Fault(format!("{func}: the step starts at {t} s, but the instance is at {} s", self.t)));
        }
        let held = TapeSystem::new(&self.model.tape, self.current(), self.t);
        let opts = Options {
            method: match self.model.desc.integrator {
                Integrator::Dopri5 => Method::dopri5(self.tolerance),
                Integrator::Implicit => {
                    Method::Implicit { rtol: self.tolerance, atol: self.tolerance, h_max: f64::INFINITY }
                }
            },
            output_step: None,
            max_steps: 1_000_000,
            ..Options::default()
        };
        let mut last = self.x.clone();
        integrate(&held, self.t, &self.x, self.t + h, &opts, &mut |_, x| {
            last.copy_from_slice(x);
            Ok(())
        })
        .map_err(|e| Fault(format!("{func}: step from {} s to {} s failed: {e}", self.t, self.t + h)))?;
        self.x = last;
        self.t += h;
        Ok(())
    }

    /// The instance's time, s.
    pub fn time(&self) -> f64 {
        self.t
    }
}
