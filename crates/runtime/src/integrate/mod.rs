//! Integration of a [`System`] with a choice of method, behind one function.
//!
//! Classical fixed-step RK4 and Kværnø's implicit, L-stable ESDIRK 5(4)
//! for stiff systems (fast bending modes) come from the
//! `differential-equations` crate; Dormand–Prince 5(4) with error control
//! and dense output is this crate's (`dopri5.rs`: the crate's steps and
//! numbers bit for bit, in buffers that are not allocated again a step;
//! a dispersion run 3.6 % fewer instructions). What this module adds is
//! the contract of eom:
//!
//! * outputs at a fixed interval, interpolated from the dense output, or at
//!   every step, handed to a sink as they are produced (nothing is kept);
//! * a failure of the equations (singular mass matrix, a callback error),
//!   a non-finite state, a step-size collapse or a step limit stops the run
//!   with a [`SimError`] that gives the time and the state;
//! * [`System::project`] is applied after every accepted step (unit
//!   quaternions; a compiled model projects only once the norm has drifted,
//!   see [`crate::model::DRIFT`]), and the restarts it causes are counted.

mod dopri5;
mod rk4;
pub use dopri5::same_point;
mod ode;
mod sampler;

use crate::error::{SimError, SimErrorKind};
use crate::system::System;
use differential_equations::prelude::*;
use nalgebra::DVector;
use ode::Ode;
use sampler::{CrateSampler, Sampler};

/// An integration method and its settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Method {
    /// Classical fourth-order Runge–Kutta with a fixed step `h`, s.
    Rk4 {
        /// Step, s.
        h: f64,
    },
    /// Dormand–Prince 5(4), adaptive.
    Dopri5 {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
        /// Largest step, s (`f64::INFINITY` for none).
        h_max: f64,
        /// β of the stabilized (PI) step-size control, 0 to 0.2 (Hairer &
        /// Wanner, *Solving Ordinary Differential Equations II*, §IV.2;
        /// DOPRI5's `WORK(5)`, whose default is 0.04): the next step scales by
        /// `0.9 ‖err‖^−(1/5 − 0.75 β) ‖err_prev‖^β`, with `err_prev` the
        /// last accepted step's error (at least 10⁻⁴). 0: the classical
        /// `0.9 ‖err‖^−1/5`, step for step the differential-equations
        /// crate's. A larger β follows an oscillating error estimate
        /// (a lightly damped mode near the step's accuracy limit) with
        /// fewer rejections.
        beta: f64,
    },
    /// Kværnø's ESDIRK 5(4) (7 stages, implicit, L-stable), adaptive: for
    /// stiff systems such as fast bending modes. (The crate's Radau IIA 5
    /// cannot be used with run-time sized states: its first step sizes its
    /// stage vectors from `Y::zeros()`, which is empty for `DVector`.)
    Implicit {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
        /// Largest step, s.
        h_max: f64,
    },
}

impl Method {
    /// Dormand–Prince with tolerances `rtol = atol = tol`.
    pub fn dopri5(tol: f64) -> Method {
        Method::Dopri5 { rtol: tol, atol: tol, h_max: f64::INFINITY, beta: 0.0 }
    }
}

/// Settings of one run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// The method.
    pub method: Method,
    /// Interval between outputs, s; `None` outputs every accepted step.
    pub output_step: Option<f64>,
    /// Step limit.
    pub max_steps: usize,
    /// Smallest adaptive step, s: below it the run stops (step-size collapse).
    pub h_min: f64,
    /// First step of the adaptive methods, s (`None`: the solver's estimate).
    pub h0: Option<f64>,
}

impl Default for Options {
    fn default() -> Options {
        Options { method: Method::dopri5(1e-9), output_step: None, max_steps: 10_000_000, h_min: 1e-12, h0: None }
    }
}

/// Receives outputs `(t, x)`; an error stops the run.
pub type Sink<'a> = dyn FnMut(f64, &[f64]) -> Result<(), String> + 'a;

/// Receives the start and every accepted step's end `(t, x, ẋ)`, with
/// `ẋ = f(t, x)` as the method has it (Dormand–Prince: its seventh stage,
/// evaluated at the new solution to rounding; the other methods: evaluated
/// for the sink); an error stops the run.
pub type StepSink<'a> = dyn FnMut(f64, &[f64], &[f64]) -> Result<(), String> + 'a;

/// Counts of one run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Right-hand-side evaluations.
    pub rhs_evals: usize,
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Outputs handed to the sink.
    pub outputs: usize,
    /// Projections that changed the state after a step ([`System::project`]):
    /// each restarts the solver (a new first step, the step-size history
    /// lost).
    pub restarts: usize,
}

/// Integrates `sys` from `(t0, x0)` to `tf`, handing outputs `(t, x)` to
/// `sink` (the first at `t0`, the last at `tf`).
pub fn integrate(
    sys: &dyn System,
    t0: f64,
    x0: &[f64],
    tf: f64,
    opts: &Options,
    sink: &mut Sink<'_>,
) -> Result<Stats, SimError> {
    integrate_with_steps(sys, t0, x0, tf, opts, sink, None)
}

/// [`integrate`], handing also the start and every accepted step's end,
/// with the state's derivative there, to `steps` (for quantities that
/// need the accelerations: sampled at the steps, they cost no evaluation
/// with Dormand–Prince).
pub fn integrate_with_steps(
    sys: &dyn System,
    t0: f64,
    x0: &[f64],
    tf: f64,
    opts: &Options,
    sink: &mut Sink<'_>,
    steps: Option<&mut StepSink<'_>>,
) -> Result<Stats, SimError> {
    let names = sys.state_names();
    let fail = |kind: SimErrorKind, t: f64, state: Vec<f64>| SimError { kind, t, state, names: names.clone() };
    let n = sys.nq() + sys.nv();
    if x0.len() != n {
        return Err(fail(
            SimErrorKind::BadInput(format!("initial state has {} components, the system {n}", x0.len())),
            t0,
            x0.to_vec(),
        ));
    }
    if x0.iter().any(|v| !v.is_finite()) {
        return Err(fail(SimErrorKind::NonFiniteState, t0, x0.to_vec()));
    }
    if tf <= t0 || !tf.is_finite() {
        return Err(fail(SimErrorKind::BadInput(format!("final time {tf} must be after {t0}")), t0, x0.to_vec()));
    }
    if let Some(dt) = opts.output_step
        && !(dt > 0.0 && dt.is_finite())
    {
        return Err(fail(SimErrorKind::BadInput(format!("output step {dt} must be positive")), t0, x0.to_vec()));
    }
    let mut x0v = DVector::from_column_slice(x0);
    let mut projected = x0.to_vec();
    if sys.project(&mut projected) {
        x0v = DVector::from_vec(projected);
    }
    // the sink's own lifetime shortened to the borrow's (a coercion
    // `Option` does not make by itself)
    let steps = steps.map(|s| s as &mut StepSink<'_>);
    if let Method::Dopri5 { rtol, atol, h_max, beta } = opts.method {
        if !(0.0..=0.2).contains(&beta) {
            return Err(fail(
                SimErrorKind::BadInput(format!("the step control's beta {beta} must be in [0, 0.2]")),
                t0,
                x0.to_vec(),
            ));
        }
        let settings = dopri5::Settings {
            rtol,
            atol,
            h_max: h_max.min(tf - t0),
            h_min: opts.h_min,
            max_steps: opts.max_steps,
            h0: opts.h0,
            beta,
        };
        let x0 = x0v.as_slice();
        return own_run(sys, t0, tf, opts, sink, steps, &fail, &mut |observe| {
            dopri5::solve(sys, t0, tf, x0, settings, observe)
        });
    }
    if let Method::Rk4 { h } = opts.method {
        if !(h > 0.0 && h.is_finite()) {
            return Err(fail(SimErrorKind::BadInput(format!("RK4 step {h} must be positive")), t0, x0.to_vec()));
        }
        let n = rk4::steps(t0, tf, h);
        if n.is_nan() || n >= 1e12 {
            return Err(fail(
                SimErrorKind::BadInput(format!("RK4 step {h} s over {} s: {n:e} steps", tf - t0)),
                t0,
                x0.to_vec(),
            ));
        }
        let x0 = x0v.as_slice();
        return own_run(sys, t0, tf, opts, sink, steps, &fail, &mut |observe| rk4::solve(sys, t0, tf, x0, h, observe));
    }
    let ode = Ode::new(sys);
    let mut sampler = Sampler::new(sys, t0, tf, opts.output_step, sink, steps);
    let mut handler = CrateSampler { sampler: &mut sampler, ode: &ode };
    let problem = IVP::ode(&ode, t0, tf, x0v);
    let result = match opts.method {
        Method::Implicit { rtol, atol, h_max } => {
            let mut m = DiagonallyImplicitRungeKutta::kvaerno745()
                .rtol(rtol)
                .atol(atol)
                .h_max(h_max.min(tf - t0))
                .h_min(opts.h_min)
                .max_steps(opts.max_steps);
            if let Some(h0) = opts.h0 {
                m = m.h0(h0);
            }
            problem.method(m).solout(&mut handler).solve()
        }
        Method::Dopri5 { .. } | Method::Rk4 { .. } => unreachable!("flown by own_run above"),
    };
    let (outputs, restarts) = (sampler.outputs, sampler.restarts);
    let sampler_error = sampler.error.take();
    // A failure of the equations takes precedence: it is the cause.
    if let Some((t, x, e)) = ode.take_error() {
        return Err(fail(SimErrorKind::Eval(e), t, x));
    }
    if let Some((kind, t, x)) = sampler_error {
        return Err(fail(kind, t, x));
    }
    match result {
        Ok(sol) => {
            if let Status::Error(e) = &sol.status {
                return Err(crate_error(e.clone(), &names));
            }
            Ok(Stats {
                rhs_evals: ode.evals(),
                accepted: sol.steps.accepted,
                rejected: sol.steps.rejected,
                outputs,
                restarts,
            })
        }
        Err(e) => Err(crate_error(e, &names)),
    }
}

/// Observes each step of one of this crate's own methods.
type Observe<'o> = dyn FnMut(&dopri5::Step<'_>) -> dopri5::Next + 'o;

/// Runs one of this crate's own methods, handing each step to an observer.
type OwnSolve<'s> = dyn FnMut(&mut Observe<'_>) -> Result<dopri5::Counts, dopri5::Failure> + 's;

/// [`integrate`] with one of this crate's own methods ([`dopri5`],
/// [`rk4`]): `solve` runs it from `x0`, handing each step to the sampler.
#[allow(clippy::too_many_arguments)]
fn own_run<'c>(
    sys: &dyn System,
    t0: f64,
    tf: f64,
    opts: &Options,
    sink: &mut Sink<'_>,
    steps: Option<&'c mut StepSink<'c>>,
    fail: &dyn Fn(SimErrorKind, f64, Vec<f64>) -> SimError,
    solve: &mut OwnSolve<'_>,
) -> Result<Stats, SimError> {
    let mut sampler = Sampler::new(sys, t0, tf, opts.output_step, sink, steps);
    let mut observe = |s: &dopri5::Step<'_>| {
        let mut interpolate = |t: f64| {
            (s.t_prev..=s.t).contains(&t).then(|| {
                let mut y = vec![0.0; s.y.len()];
                s.interpolate(t, &mut y);
                y
            })
        };
        sampler.after_step(s.t, s.t_prev, s.y, s.y_prev, Some(s.dy), &mut interpolate)
    };
    let result = solve(&mut observe);
    let (outputs, restarts) = (sampler.outputs, sampler.restarts);
    match result {
        Err(dopri5::Failure::Eval(t, x, e)) => Err(fail(SimErrorKind::Eval(e), t, x)),
        Err(dopri5::Failure::StepSize(t, x)) => Err(fail(SimErrorKind::StepSizeCollapse, t, x)),
        Err(dopri5::Failure::MaxSteps(t, x)) => Err(fail(SimErrorKind::MaxSteps, t, x)),
        Err(dopri5::Failure::BadInput(m)) => Err(fail(SimErrorKind::BadInput(m), f64::NAN, vec![])),
        Ok(counts) => match sampler.error.take() {
            Some((kind, t, x)) => Err(fail(kind, t, x)),
            None => Ok(Stats {
                rhs_evals: counts.evals,
                accepted: counts.accepted,
                rejected: counts.rejected,
                outputs,
                restarts,
            }),
        },
    }
}

fn crate_error(e: Error<f64, DVector<f64>>, names: &[String]) -> SimError {
    let (kind, t, state) = match e {
        Error::StepSize { t, y } => (SimErrorKind::StepSizeCollapse, t, y.as_slice().to_vec()),
        Error::MaxSteps { t, y } => (SimErrorKind::MaxSteps, t, y.as_slice().to_vec()),
        Error::Stiffness { t, y } => (SimErrorKind::Solver("stiffness detected".into()), t, y.as_slice().to_vec()),
        Error::LinearAlgebra { t, y, msg } => (SimErrorKind::Solver(msg), t, y.as_slice().to_vec()),
        Error::BadInput { msg } => (SimErrorKind::BadInput(msg), f64::NAN, vec![]),
        other => (SimErrorKind::Solver(format!("{other:?}")), f64::NAN, vec![]),
    };
    SimError { kind, t, state, names: names.to_vec() }
}

/// Systems with closed-form solutions for the integrators' unit tests.
#[cfg(test)]
pub(crate) mod test_systems {
    use crate::error::EvalError;
    use crate::model::Energy;
    use crate::system::System;

    /// `x″ = −x` (ω = 1 rad/s): `x = cos t`, `v = −sin t` from (1, 0).
    pub(crate) struct Oscillator;

    impl System for Oscillator {
        fn nq(&self) -> usize {
            1
        }
        fn nv(&self) -> usize {
            1
        }
        fn state_names(&self) -> Vec<String> {
            vec!["x".into(), "v".into()]
        }
        fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), EvalError> {
            dx[0] = x[1];
            dx[1] = -x[0];
            Ok(())
        }
        fn energy(&self, _t: f64, x: &[f64]) -> Result<Energy, EvalError> {
            Ok(Energy { kinetic: 0.5 * x[1] * x[1], potential: 0.5 * x[0] * x[0], dissipation: 0.0 })
        }
    }
}
