//! The stop request (`eom_runtime::interrupt`): one flag for the process,
//! so its test is a binary of its own (any other integration running
//! beside it would stop too).

use eom_runtime::{Energy, EvalError, Method, Options, SimErrorKind, System, integrate, interrupt};

/// `ẋ = 1`: a system that never fails by itself.
struct Ramp;

impl System for Ramp {
    fn nq(&self) -> usize {
        1
    }
    fn nv(&self) -> usize {
        0
    }
    fn state_names(&self) -> Vec<String> {
        vec!["x".into()]
    }
    fn rhs(&self, _t: f64, _x: &[f64], dx: &mut [f64]) -> Result<(), EvalError> {
        dx[0] = 1.0;
        Ok(())
    }
    fn energy(&self, _t: f64, _x: &[f64]) -> Result<Energy, EvalError> {
        Ok(Energy::default())
    }
}

#[test]
fn a_request_stops_every_method_at_its_next_step_and_clear_lets_it_run() {
    let methods = [
        Method::dopri5(1e-9),
        Method::Rk4 { h: 0.01 },
        Method::Implicit { rtol: 1e-9, atol: 1e-9, h_max: f64::INFINITY },
    ];
    for method in methods {
        let opts = Options { method, output_step: Some(0.1), ..Options::default() };
        interrupt::request();
        let e = integrate(&Ramp, 0.0, &[0.0], 10.0, &opts, &mut |_, _| Ok(())).expect_err("interrupted");
        interrupt::clear();
        assert_eq!(e.kind, SimErrorKind::Interrupted, "{method:?}");
        // stopped at the first step's end (or the start), on the solution x = t
        assert!((0.0..1.0).contains(&e.t), "{method:?} stopped at {}", e.t);
        assert!((e.state[0] - e.t).abs() < 1e-9, "{method:?}: {:?} at {}", e.state, e.t);
        let s = integrate(&Ramp, 0.0, &[0.0], 10.0, &opts, &mut |_, _| Ok(())).expect("runs after clear");
        assert_eq!(s.outputs, 101, "{method:?}");
    }
}
