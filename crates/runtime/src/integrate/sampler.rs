//! The output strategy: fixed-interval samples from the dense output (or
//! every step), checks for failure after every step, projection.

use super::dopri5::Next;
use super::ode::Ode;
use crate::error::{EvalError, SimErrorKind};
use crate::model::kinematic_check;
use crate::system::System;
use differential_equations::prelude::*;
use nalgebra::DVector;

pub(crate) struct Sampler<'a, 'b, 'c> {
    sys: &'a dyn System,
    /// Receives the start and every accepted step's end with its derivative.
    steps: Option<&'c mut super::StepSink<'c>>,
    t0: f64,
    tf: f64,
    step: Option<f64>,
    next: u64,
    sink: &'b mut super::Sink<'b>,
    pub(crate) outputs: usize,
    pub(crate) restarts: usize,
    pub(crate) error: Option<(SimErrorKind, f64, Vec<f64>)>,
    started: bool,
    done: bool,
    margin: Option<f64>,
}

impl<'a, 'b, 'c> Sampler<'a, 'b, 'c> {
    pub(crate) fn new(
        sys: &'a dyn System,
        t0: f64,
        tf: f64,
        step: Option<f64>,
        sink: &'b mut super::Sink<'b>,
        steps: Option<&'c mut super::StepSink<'c>>,
    ) -> Self {
        Sampler {
            sys,
            steps,
            t0,
            tf,
            step,
            next: 0,
            sink,
            outputs: 0,
            restarts: 0,
            error: None,
            started: false,
            done: false,
            margin: None,
        }
    }

    fn emit(&mut self, t: f64, y: &[f64]) -> bool {
        // Outputs as the equations see them (dense-output samples between
        // steps, unit quaternions normalized).
        let mut y = y.to_vec();
        self.sys.output_state(&mut y);
        let y = y.as_slice();
        match (self.sink)(t, y) {
            Ok(()) => {
                self.outputs += 1;
                true
            }
            Err(m) => {
                self.error = Some((SimErrorKind::Output(m), t, y.to_vec()));
                false
            }
        }
    }
}

impl Sampler<'_, '_, '_> {
    /// After the accepted step `(t_prev, y_prev) → (t_curr, y_curr)` (and
    /// once at the start, with `t_prev = t_curr`): the step's end to the
    /// step sink, with its derivative `dy` (`None`: evaluated here), the
    /// outputs it covers, from `interpolate` (`None` outside the step: the
    /// step's end is used), the failure checks and the projection.
    pub(crate) fn after_step(
        &mut self,
        t_curr: f64,
        t_prev: f64,
        y_curr: &[f64],
        y_prev: &[f64],
        dy: Option<&[f64]>,
        interpolate: &mut dyn FnMut(f64) -> Option<Vec<f64>>,
    ) -> Next {
        if y_curr.iter().any(|v| !v.is_finite()) {
            self.error = Some((SimErrorKind::NonFiniteState, t_curr, y_curr.to_vec()));
            return Next::Stop;
        }
        if crate::interrupt::requested() {
            self.error = Some((SimErrorKind::Interrupted, t_curr, y_curr.to_vec()));
            return Next::Stop;
        }
        // the start (before `started` is set below), then each step's end
        if let Some(steps) = self.steps.as_mut()
            && (t_curr > t_prev || !self.started)
        {
            let evaluated;
            let dy = match dy {
                Some(dy) => dy,
                None => {
                    let mut d = vec![0.0; y_curr.len()];
                    if let Err(e) = self.sys.rhs(t_curr, y_curr, &mut d) {
                        self.error = Some((SimErrorKind::Eval(e), t_curr, y_curr.to_vec()));
                        return Next::Stop;
                    }
                    evaluated = d;
                    &evaluated
                }
            };
            if let Err(m) = steps(t_curr, y_curr, dy) {
                self.error = Some((SimErrorKind::Output(m), t_curr, y_curr.to_vec()));
                return Next::Stop;
            }
        }
        if !self.started {
            self.started = true;
            if self.step.is_some() || t_prev == self.t0 {
                if !self.emit(self.t0, y_prev) {
                    return Next::Stop;
                }
                self.next = 1;
            }
        }
        match self.step {
            None => {
                if t_curr > t_prev && !self.emit(t_curr, y_curr) {
                    return Next::Stop;
                }
            }
            Some(dt) => {
                // Every sample before t_prev was emitted by an earlier step.
                while !self.done {
                    let ts = (self.t0 + self.next as f64 * dt).min(self.tf);
                    if ts > t_curr + 1e-9 * dt {
                        break;
                    }
                    let y = if (ts - t_curr).abs() <= 1e-9 * dt {
                        y_curr.to_vec()
                    } else {
                        interpolate(ts).unwrap_or_else(|| y_curr.to_vec())
                    };
                    if !self.emit(ts, &y) {
                        return Next::Stop;
                    }
                    self.done = ts >= self.tf;
                    self.next += 1;
                }
            }
        }
        // Kinematic singularity: too close, or crossed within the step.
        match self.sys.margin(t_curr, y_curr) {
            Ok(m) => {
                let crossed = self
                    .margin
                    .is_some_and(|prev: f64| prev.is_finite() && m.is_finite() && prev.signum() != m.signum());
                if kinematic_check(m).is_err() || crossed {
                    // Where it crossed, by linear interpolation of the measure.
                    let (t, y) = match self.margin {
                        Some(prev) if crossed => {
                            let ts = t_prev + (t_curr - t_prev) * prev / (prev - m);
                            (ts, interpolate(ts).unwrap_or_else(|| y_curr.to_vec()))
                        }
                        _ => (t_curr, y_curr.to_vec()),
                    };
                    self.error = Some((SimErrorKind::Eval(EvalError::KinematicSingularity { margin: m }), t, y));
                    return Next::Stop;
                }
                self.margin = Some(m);
            }
            Err(e) => {
                self.error = Some((SimErrorKind::Eval(e), t_curr, y_curr.to_vec()));
                return Next::Stop;
            }
        }
        // Projection (unit quaternions); not within the last two steps: a
        // modified state restarts the solver, whose first-step estimate
        // must fit in what is left (the outputs are projected anyway).
        let mut y = y_curr.to_vec();
        if self.tf - t_curr > 2.0 * (t_curr - t_prev) && self.sys.project(&mut y) {
            self.restarts += 1;
            return Next::Restart(y);
        }
        Next::Continue
    }
}

/// The sampler as the crate's output handler (RK4 and the implicit
/// method), with the adapter's evaluation failures as a stop.
pub(crate) struct CrateSampler<'s, 'a, 'b, 'c> {
    pub(crate) sampler: &'s mut Sampler<'a, 'b, 'c>,
    pub(crate) ode: &'s Ode<'s>,
}

impl Solout<f64, DVector<f64>> for &mut CrateSampler<'_, '_, '_, '_> {
    fn solout<I>(
        &mut self,
        t_curr: f64,
        t_prev: f64,
        y_curr: &DVector<f64>,
        y_prev: &DVector<f64>,
        interpolator: &mut I,
        _solution: &mut Solution<f64, DVector<f64>>,
    ) -> ControlFlag<f64, DVector<f64>>
    where
        I: Interpolation<f64, DVector<f64>> + ?Sized,
    {
        if self.ode.failed() {
            return ControlFlag::Terminate;
        }
        let mut interpolate = |t: f64| interpolator.interpolate(t).ok().map(|y| y.as_slice().to_vec());
        match self.sampler.after_step(t_curr, t_prev, y_curr.as_slice(), y_prev.as_slice(), None, &mut interpolate) {
            Next::Continue => ControlFlag::Continue,
            Next::Stop => ControlFlag::Terminate,
            Next::Restart(y) => ControlFlag::ModifyState(t_curr, DVector::from_vec(y)),
        }
    }
}
