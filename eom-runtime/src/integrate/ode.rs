//! The adapter from [`System`] to the solver crate's `ODE` trait.

use crate::error::EvalError;
use crate::system::System;
use differential_equations::prelude::ODE;
use nalgebra::DVector;
use std::cell::{Cell, RefCell};

/// Wraps a system; the first evaluation failure is kept (with its time and
/// state) and every later evaluation returns NaN, so the solver stops.
///
/// With `first_same_as_last`, an evaluation at the time of the previous one
/// and at a state equal to it to rounding ([`same_point`]) returns the
/// previous derivative. That is the Dormand–Prince step's seventh stage:
/// the crate evaluates it at `y + h Σ a₇ⱼ kⱼ`, the new solution (`a₇ⱼ = bⱼ`),
/// and after accepting the step evaluates again at the new solution
/// `y + h Σ bⱼ kⱼ`, the same point summed in another order. Hairer's DOPRI5
/// uses the stage (one evaluation fewer a step, an eighth of an elastic
/// flight's; docs/speed.md "Elastic flights"); so does this adapter.
pub(crate) struct Ode<'a> {
    sys: &'a dyn System,
    error: RefCell<Option<(f64, Vec<f64>, EvalError)>>,
    evals: Cell<usize>,
    first_same_as_last: bool,
    /// The last evaluation: time, state, derivative.
    last: RefCell<(f64, Vec<f64>, Vec<f64>)>,
}

/// Whether two states are the same point to rounding: every component
/// within 64 ε of the larger magnitude (a sum of seven terms in two orders
/// differs by a few ε of its terms; where the terms cancel, the test fails
/// and the derivative is evaluated).
pub(crate) fn same_point(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 64.0 * f64::EPSILON * x.abs().max(y.abs()))
}

impl<'a> Ode<'a> {
    pub(crate) fn new(sys: &'a dyn System, first_same_as_last: bool) -> Ode<'a> {
        Ode {
            sys,
            error: RefCell::new(None),
            evals: Cell::new(0),
            first_same_as_last,
            last: RefCell::new((f64::NAN, Vec::new(), Vec::new())),
        }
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
        if self.first_same_as_last {
            let last = self.last.borrow();
            if last.0 == t && same_point(&last.1, y.as_slice()) {
                dydt.copy_from_slice(&last.2);
                return;
            }
        }
        self.evals.set(self.evals.get() + 1);
        if let Err(e) = self.sys.rhs(t, y.as_slice(), dydt.as_mut_slice()) {
            *self.error.borrow_mut() = Some((t, y.as_slice().to_vec(), e));
            dydt.fill(f64::NAN);
            return;
        }
        if self.first_same_as_last {
            let mut last = self.last.borrow_mut();
            last.0 = t;
            last.1.clear();
            last.1.extend_from_slice(y.as_slice());
            last.2.clear();
            last.2.extend_from_slice(dydt.as_slice());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::{Method, Options, integrate};
    use crate::model::Energy;

    /// `x″ = −x` (ω = 1 rad/s): `x = cos t`, `v = −sin t` from (1, 0).
    struct Oscillator;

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

    #[test]
    fn same_point_is_rounding_only() {
        let a = [1.0f64, -3.5e-3, 2.0e4];
        let mut b = a;
        b[1] = f64::from_bits(b[1].to_bits() + 3);
        assert!(same_point(&a, &b));
        b[2] *= 1.0 + 1e-12;
        assert!(!same_point(&a, &b));
        assert!(!same_point(&a, &a[..2]));
    }

    #[test]
    fn dormand_prince_takes_six_evaluations_a_step() {
        // Six stages a step (the seventh is the next step's first); the
        // crate alone takes seven an accepted step. The solution is the
        // closed form to the tolerance's order after 20 periods.
        let opts = Options { method: Method::dopri5(1e-10), ..Options::default() };
        let mut last = (0.0, vec![]);
        let tf = 40.0 * std::f64::consts::PI;
        let s = integrate(&Oscillator, 0.0, &[1.0, 0.0], tf, &opts, &mut |t, x| {
            last = (t, x.to_vec());
            Ok(())
        })
        .unwrap_or_else(|e| panic!("{e}"));
        let steps = s.accepted + s.rejected;
        // the first derivative and the initial step's trial evaluation
        // besides; a step whose new state has a component near zero (the
        // terms cancel: x and v cross zero 80 times here) evaluates again,
        // which at most one step in a hundred may do (the crate alone: 7
        // an accepted step, 20 510 here)
        assert!(s.rhs_evals <= 6 * steps + 2 + s.accepted / 100, "{s:?}");
        assert!(s.accepted > 500, "{s:?}");
        assert_eq!(last.0, tf);
        assert!((last.1[0] - tf.cos()).abs() < 1e-7 && (last.1[1] + tf.sin()).abs() < 1e-7, "{:?}", last.1);
    }

    #[test]
    fn the_reused_derivative_is_the_evaluated_one_to_rounding() {
        // a state one ulp from the last evaluated, at its time: the last
        // derivative, equal to the one evaluated there to rounding
        let y = DVector::from_vec(vec![0.3, -0.7]);
        let mut reused = DVector::zeros(2);
        let mut evaluated = DVector::zeros(2);
        let with = Ode::new(&Oscillator, true);
        with.diff(1.0, &y, &mut reused);
        let near = DVector::from_vec(vec![f64::from_bits(0.3f64.to_bits() + 1), -0.7]);
        with.diff(1.0, &near, &mut reused);
        assert_eq!(with.evals(), 1);
        Ode::new(&Oscillator, false).diff(1.0, &near, &mut evaluated);
        assert!((reused[1] - evaluated[1]).abs() <= 2.0 * f64::EPSILON * 0.3, "{reused} {evaluated}");
        // another time is another evaluation
        with.diff(1.5, &near, &mut reused);
        assert_eq!(with.evals(), 2);
    }
}
