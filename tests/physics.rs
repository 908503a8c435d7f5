//! Physics of the compiled equations through the runtime: conservation,
//! power balance, the small-angle period, convergence orders, and failures
//! that stop with the time and the state.

use eom::runtime::{Compiled, Method, Options, SimErrorKind, System, integrate};
use eom::{Energy, Model};

eom::model!(file = "models/examples/double_pendulum.eom");
eom::model!(file = "models/examples/cart_pole.eom");
eom::model! {
    model Pendulum {
        parameters { m, L, g }
        coordinates { th }
        let bob = vec(L*sin(th), -L*cos(th), 0);
        kinetic = 1/2*m*norm2(der(bob));
        potential = m*g*bob.y;
    }
}
eom::model! {
    model Spring {
        parameters { m, k, c }
        coordinates { x }
        kinetic = 1/2*m*der(x)^2;
        potential = 1/2*k*x^2;
        dissipation = 1/2*c*der(x)^2;
    }
}
eom::model! {
    // M = m x², singular at x = 0.
    model Degenerate {
        parameters { m }
        coordinates { x }
        kinetic = 1/2*m*x^2*der(x)^2;
    }
}

fn no_drive<P, R, U>(_: f64, _: &[f64], _: &mut P, _: &mut R, _: &mut U) -> Result<(), String> {
    Ok(())
}

/// Integrates and collects (t, x, energy) at every output.
fn run(sys: &dyn System, x0: &[f64], tf: f64, opts: &Options) -> Vec<(f64, Vec<f64>, Energy)> {
    let mut out = Vec::new();
    integrate(sys, 0.0, x0, tf, opts, &mut |t, x| {
        let e = sys.energy(t, x).map_err(|e| e.to_string())?;
        out.push((t, x.to_vec(), e));
        Ok(())
    })
    .unwrap_or_else(|e| panic!("{e}"));
    out
}

#[test]
fn undamped_double_pendulum_conserves_energy_over_100_periods() {
    let p = DoublePendulumParameters { m1: 1.0, m2: 0.7, l1: 1.0, l2: 0.8, g: 9.81 };
    let sys = Compiled::<DoublePendulum, _, 2, 2>::new(p, no_drive);
    // Small-oscillation periods are about 1.5 s and 2.6 s: 100 of the longer is 260 s.
    let opts = Options { method: Method::dopri5(1e-13), output_step: Some(0.5), ..Options::default() };
    let out = run(&sys, &[0.6, -0.4, 0.0, 0.3], 260.0, &opts);
    let e0 = out[0].2.kinetic + out[0].2.potential;
    let worst = out.iter().map(|(_, _, e)| ((e.kinetic + e.potential - e0) / e0).abs()).fold(0.0, f64::max);
    assert!(worst < 1e-9, "relative energy drift {worst:e}");
    assert!(out.len() > 500);
}

#[test]
fn damped_forced_cart_pole_power_balance() {
    // dE/dt = Q·q̇ − 2D for a scleronomic system: here Q = (F, 0), E = T + U.
    // Integrated form: E(t) − E(0) = ∫₀ᵗ (F ẋ − 2D) dt, by Simpson's rule on
    // the outputs (quadrature error O(dt⁴)).
    let p = CartPoleParameters { mc: 1.2, mp: 0.4, l: 0.6, g: 9.81, c_cart: 0.3, c_pivot: 0.05 };
    let force = 0.7;
    let sys = Compiled::<CartPole, _, 2, 2>::new(p, move |_, _, _, _, u: &mut CartPoleInputs| {
        u.F = force;
        Ok(())
    });
    let dt = 1e-3;
    let opts = Options { method: Method::dopri5(1e-13), output_step: Some(dt), ..Options::default() };
    let out = run(&sys, &[0.0, 1.0, 0.2, 0.0], 3.0, &opts);
    let energy = |i: usize| out[i].2.kinetic + out[i].2.potential;
    let power = |i: usize| force * out[i].1[2] - 2.0 * out[i].2.dissipation;
    let mut work = 0.0;
    let mut worst = 0.0f64;
    let mut dissipated = 0.0f64;
    for i in (2..out.len()).step_by(2) {
        work += dt / 3.0 * (power(i - 2) + 4.0 * power(i - 1) + power(i));
        dissipated +=
            dt / 3.0 * 2.0 * (out[i - 2].2.dissipation + 4.0 * out[i - 1].2.dissipation + out[i].2.dissipation);
        worst = worst.max((energy(i) - energy(0) - work).abs());
    }
    assert!(dissipated > 0.1, "the test must exercise real dissipation ({dissipated} J)");
    assert!(worst < 1e-9 * energy(0).abs().max(1.0), "energy balance off by {worst:e} J");
}

#[test]
fn small_angle_period() {
    let (l, g) = (0.8, 9.81);
    let sys = Compiled::<Pendulum, _, 1, 1>::new(PendulumParameters { m: 2.0, L: l, g }, no_drive);
    let th0 = 1e-3;
    let opts = Options { method: Method::dopri5(1e-12), output_step: Some(1e-3), ..Options::default() };
    let out = run(&sys, &[th0, 0.0], 20.0, &opts);
    // Downward zero crossings of θ, linearly interpolated (θ is nearly linear there).
    let mut crossings = Vec::new();
    for w in out.windows(2) {
        let (a, b) = (w[0].1[0], w[1].1[0]);
        if a > 0.0 && b <= 0.0 {
            crossings.push(w[0].0 + (w[1].0 - w[0].0) * a / (a - b));
        }
    }
    let n = crossings.len() - 1;
    let period = (crossings[n] - crossings[0]) / n as f64;
    // Exact period for amplitude θ0: 2π√(L/g)(1 + θ0²/16 + ...).
    let expected = 2.0 * std::f64::consts::PI * (l / g).sqrt() * (1.0 + th0 * th0 / 16.0);
    assert!(n >= 10);
    assert!((period / expected - 1.0).abs() < 1e-7, "period {period} vs {expected}");
}

/// Error at t = 5 s of the undamped spring (exact x = cos ω t) for a method.
fn spring_error(method: Method, h0: Option<f64>) -> f64 {
    let (m, k) = (1.0, 4.0);
    let sys = Compiled::<Spring, _, 1, 1>::new(SpringParameters { m, k, c: 0.0 }, no_drive);
    let opts = Options { method, output_step: None, h0, ..Options::default() };
    let mut last = vec![];
    integrate(&sys, 0.0, &[1.0, 0.0], 5.0, &opts, &mut |_, x| {
        last = x.to_vec();
        Ok(())
    })
    .unwrap_or_else(|e| panic!("{e}"));
    let w = (k / m).sqrt();
    (last[0] - (5.0 * w).cos()).abs().max((last[1] + w * (5.0 * w).sin()).abs())
}

fn orders(errors: &[f64]) -> Vec<f64> {
    errors.windows(2).map(|e| (e[0] / e[1]).log2()).collect()
}

#[test]
fn rk4_converges_at_order_4() {
    let errs: Vec<f64> = [0.1, 0.05, 0.025, 0.0125].iter().map(|&h| spring_error(Method::Rk4 { h }, None)).collect();
    for p in orders(&errs) {
        assert!((p - 4.0).abs() < 0.15, "measured order {p} (errors {errs:?})");
    }
}

#[test]
fn dopri5_converges_at_order_5() {
    // Error control off (huge tolerances) and the step pinned: the 5th-order
    // solution propagated with a fixed step.
    let errs: Vec<f64> = [0.1, 0.05, 0.025, 0.0125]
        .iter()
        .map(|&h| spring_error(Method::Dopri5 { rtol: 1e6, atol: 1e6, h_max: h, beta: 0.0 }, Some(h)))
        .collect();
    for p in orders(&errs) {
        assert!((p - 5.0).abs() < 0.3, "measured order {p} (errors {errs:?})");
    }
}

#[test]
fn implicit_method_integrates_a_stiff_damped_spring() {
    // ω = 1000 rad/s, ζ = 5 (overdamped, stiff): x(t) = A e^{s1 t} + B e^{s2 t}.
    let (m, k, c) = (1.0, 1e6, 1e4);
    let sys = Compiled::<Spring, _, 1, 1>::new(SpringParameters { m, k, c }, no_drive);
    let opts = Options {
        method: Method::Implicit { rtol: 1e-8, atol: 1e-10, h_max: f64::INFINITY },
        output_step: Some(0.01),
        ..Options::default()
    };
    let out = run(&sys, &[1.0, 0.0], 0.2, &opts);
    let disc = (c * c - 4.0 * m * k).sqrt();
    let (s1, s2) = ((-c + disc) / (2.0 * m), (-c - disc) / (2.0 * m));
    let b = -s1 / (s2 - s1);
    let a = 1.0 - b;
    for (t, x, _) in &out {
        let exact = a * (s1 * t).exp() + b * (s2 * t).exp();
        assert!((x[0] - exact).abs() < 1e-6, "t = {t}: {} vs {exact}", x[0]);
    }
}

#[test]
fn singular_mass_matrix_stops_with_time_and_state() {
    let sys = Compiled::<Degenerate, _, 1, 1>::new(DegenerateParameters { m: 1.0 }, no_drive);
    let e = integrate(&sys, 0.0, &[0.0, 1.0], 1.0, &Options::default(), &mut |_, _| Ok(()));
    let e = e.err().unwrap_or_else(|| panic!("must fail"));
    assert!(matches!(e.kind, SimErrorKind::Eval(eom::runtime::EvalError::SingularMassMatrix)), "{e}");
    assert_eq!(e.t, 0.0);
    assert_eq!(e.state, vec![0.0, 1.0]);
    let msg = e.to_string();
    assert!(msg.contains("t = 0 s") && msg.contains("x = 0e0") && msg.contains("der(x) = 1e0"), "{msg}");
}

/// A fixed-step run of more than the solver crate's default 10 000 steps
/// (it stopped there once: 0.001 s over 10 s) ends at its final time, as
/// many steps as the span takes, on the spring's closed form.
#[test]
fn rk4_runs_as_many_steps_as_the_span_takes() {
    let (m, k) = (1.0, 4.0);
    let sys = Compiled::<Spring, _, 1, 1>::new(SpringParameters { m, k, c: 0.0 }, no_drive);
    let opts = Options { method: Method::Rk4 { h: 1e-3 }, output_step: None, ..Options::default() };
    let mut last = (0.0, vec![]);
    let stats = integrate(&sys, 0.0, &[1.0, 0.0], 12.0, &opts, &mut |t, x| {
        last = (t, x.to_vec());
        Ok(())
    })
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(last.0, 12.0, "the last step ends on the final time");
    assert_eq!(stats.accepted, 12_000, "no sliver of a step at the end");
    assert!((last.1[0] - (12.0 * 2.0f64).cos()).abs() < 1e-9, "{:?}", last.1);
}

#[test]
fn non_finite_input_stops_with_time_and_state() {
    let p = CartPoleParameters { mc: 1.0, mp: 0.1, l: 0.5, g: 9.81, c_cart: 0.0, c_pivot: 0.0 };
    let sys = Compiled::<CartPole, _, 2, 2>::new(p, |t, _, _, _, u: &mut CartPoleInputs| {
        u.F = if t > 0.5 { f64::NAN } else { 1.0 };
        Ok(())
    });
    let opts = Options { method: Method::Rk4 { h: 0.01 }, ..Options::default() };
    let e = integrate(&sys, 0.0, &[0.0, 0.1, 0.0, 0.0], 1.0, &opts, &mut |_, _| Ok(())).err();
    let e = e.unwrap_or_else(|| panic!("must fail"));
    assert!(matches!(e.kind, SimErrorKind::Eval(eom::runtime::EvalError::NonFinite { .. })), "{e}");
    assert!(e.t > 0.5 && e.t <= 0.52, "stopped at {}", e.t);
    assert_eq!(e.state.len(), 4);
    assert!(e.state.iter().all(|v| v.is_finite()));
}

#[test]
fn model_trait_constants() {
    assert_eq!(<CartPole as Model<2, 2>>::COORDINATES, ["x", "th"]);
    assert_eq!(Pendulum::NV, 1);
}
