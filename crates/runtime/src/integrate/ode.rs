//! The adapter from [`System`] to the solver crate's `ODE` trait (RK4 and
//! the implicit method; Dormand–Prince is this crate's, `dopri5`).

use crate::error::EvalError;
use crate::system::System;
use differential_equations::prelude::ODE;
use nalgebra::DVector;
use std::cell::{Cell, RefCell};

/// Wraps a system; the first evaluation failure is kept (with its time and
/// state) and every later evaluation returns NaN, so the solver stops.
pub(crate) struct Ode<'a> {
    sys: &'a dyn System,
    error: RefCell<Option<(f64, Vec<f64>, EvalError)>>,
    evals: Cell<usize>,
}

impl<'a> Ode<'a> {
    pub(crate) fn new(sys: &'a dyn System) -> Ode<'a> {
        Ode { sys, error: RefCell::new(None), evals: Cell::new(0) }
    }
    pub(crate) fn failed(&self) -> bool {
        self.error.borrow().is_some()
    }
    pub(crate) fn take_error(&self) -> Option<(f64, Vec<f64>, EvalError)> {
        self.error.borrow_mut().take()
    }
    pub(crate) fn evals(&self) -> usize {
        self.evals.get()
    }
}

impl ODE<f64, DVector<f64>> for Ode<'_> {
    fn diff(&self, t: f64, y: &DVector<f64>, dydt: &mut DVector<f64>) {
        if self.failed() {
            dydt.fill(f64::NAN);
            return;
        }
        self.evals.set(self.evals.get() + 1);
        if let Err(e) = self.sys.rhs(t, y.as_slice(), dydt.as_mut_slice()) {
            *self.error.borrow_mut() = Some((t, y.as_slice().to_vec(), e));
            dydt.fill(f64::NAN);
        }
    }
}
