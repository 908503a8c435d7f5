//! The Jacobian of the closed-loop flight's right-hand side at one time.
//!
//! The flight is `der(x) = F(x, t)` ([`Flight::evaluate`]), with the model
//! part `der(q) = B w`, `M(q) der(w) = f(q, w, u)` and the loop part
//! `u = U(x)`, the actuator and controller rates ([`closed_loop`]). By the
//! chain rule, for every state component `x_k`:
//!
//! ```text
//! ∂der(q)/∂x_k = ∂(B w)/∂x_k + ∂(B w)/∂u · ∂U/∂x_k
//! ∂der(w)/∂x_k = M_ff⁻¹ [∂f/∂x_k − (∂M/∂x_k) a + (∂f/∂u − (∂M/∂u) a) ∂U/∂x_k]_f
//! ```
//!
//! with the model's symbolic partials at the accelerations `a` of the
//! (constrained) flight (`jacobian_terms` of the generated launcher; rows
//! `f` of the free velocities, the locked ones held at zero acceleration),
//! and `∂U/∂x_k` by forward-mode automatic differentiation (dual numbers)
//! of the same loop code the flight runs. The model sees the unit
//! quaternion `q̂ = q/|q|`: its quaternion columns carry `∂q̂/∂q = (I − q̂
//! q̂ᵀ)/|q|`. Position columns are not computed (zero): position is frozen
//! (see [`crate::stability`]); so is the slosh damping coefficient's
//! dependence on the axial acceleration (`c = 2 ζ m L² √(a/L)` at the
//! nominal `a`).
//!
//! The loop broken at the actuator command: the actuator follows an
//! external input `δ_in` instead of the controller's `δ_c(x)`. Then
//! `A_closed = A_broken + b c` with `b = ∂F/∂δ_in` and `c = ∂δ_c/∂x`, so
//! that `L(s) = −c (sI − A_broken)⁻¹ b` is the loop transfer function
//! (negative feedback convention: the closed loop's poles are the zeros of
//! `1 + L`).

use eom_flight::closed_loop::{LoopOutput, LoopState, closed_loop};
use eom_flight::launcher::{Launcher, LauncherInputs};
use eom_flight::scenario::MODEL_BENDING;
use eom_flight::sim::{DELTA_P, E0, ETA_Y, Flight, INTEGRAL, NQ, NV, NX, U};
use eom_runtime::{EvalError, Model};
use nalgebra::{DMatrix, Quaternion, SVector, Vector3};
use num_dual::Dual64;

/// The frozen state components: position north, east, down.
pub const FROZEN: [usize; 3] = [0, 1, 2];

/// The Jacobians of the flight at one time (flight state order, [`NX`]).
#[derive(Clone, Debug)]
pub struct Linearization {
    /// `∂F/∂x`, closed loop (`NX × NX`; position columns zero).
    pub closed: DMatrix<f64>,
    /// `∂F/∂x` with the loop broken at the actuator command.
    pub broken: DMatrix<f64>,
    /// `b = ∂F/∂δ_in`, `NX × 2` (pitch, yaw actuator inputs).
    pub input: DMatrix<f64>,
    /// `c = ∂δ_c/∂x`, `2 × NX` (the controller's pitch and yaw commands).
    pub output: DMatrix<f64>,
}

/// The flight state components the loop depends on (the seeds of the
/// dual-number passes).
fn loop_columns() -> Vec<usize> {
    let mut c: Vec<usize> = (E0..E0 + 4).collect();
    c.extend(U..U + 6);
    c.extend(ETA_Y..ETA_Y + 2 * MODEL_BENDING);
    c.extend([DELTA_P, DELTA_P + 1, INTEGRAL, INTEGRAL + 1]);
    c
}

/// The loop state in dual numbers, with unit derivative in flight state
/// component `seed`.
fn dual_state(x: &[f64], seed: usize) -> LoopState<Dual64> {
    let d = |i: usize| Dual64::new(x[i], if i == seed { 1.0 } else { 0.0 });
    LoopState {
        attitude: Quaternion::new(d(3), d(4), d(5), d(6)),
        velocity: Vector3::new(d(U), d(U + 1), d(U + 2)),
        omega: Vector3::new(d(U + 3), d(U + 4), d(U + 5)),
        eta_y: std::array::from_fn(|b| d(ETA_Y + b)),
        eta_z: std::array::from_fn(|b| d(ETA_Y + MODEL_BENDING + b)),
        delta: [d(DELTA_P), d(DELTA_P + 1)],
        integral: [d(INTEGRAL), d(INTEGRAL + 1)],
    }
}

/// The model's inputs as one vector in the model's input order
/// (`Launcher::INPUTS`: fields in declaration order, arrays flattened).
pub fn input_vector(u: &LauncherInputs) -> Vec<f64> {
    fn walk(v: &serde_json::Value, out: &mut Vec<f64>) {
        match v {
            serde_json::Value::Number(n) => out.push(n.as_f64().unwrap_or(f64::NAN)),
            serde_json::Value::Array(a) => a.iter().for_each(|e| walk(e, out)),
            serde_json::Value::Object(o) => o.values().for_each(|e| walk(e, out)),
            _ => out.push(f64::NAN),
        }
    }
    let mut out = Vec::with_capacity(Launcher::NU);
    walk(&serde_json::to_value(u).unwrap_or_default(), &mut out);
    out
}

/// The derivative parts of a dual-number loop output.
fn derivative(o: &LoopOutput<Dual64>) -> LoopOutput<f64> {
    o.map(|v| v.eps)
}

/// Linearizes `flight` at `(t, x)` (see the module documentation).
pub fn linearize(flight: &Flight, t: f64, x: &[f64]) -> Result<Linearization, EvalError> {
    if x.len() != NX || x.iter().any(|v| !v.is_finite()) {
        return Err(EvalError::NonFinite { what: "state".into() });
    }
    if flight.quasi_static().contains(&true) {
        return Err(EvalError::Callback(format!(
            "case `{}`: the frozen-time linearization takes dynamic bending modes only (quasi-static modes {:?})",
            flight.case().name,
            flight.case().quasi_static_modes
        )));
    }
    let sc = flight.scenario();
    let s = flight.schedule().at(t);
    let (frozen, g) = flight.frozen(t, x, &s);
    let lp = closed_loop(sc, &frozen, &Flight::loop_state(x), None);
    let u0 = Flight::inputs(&lp, &g);
    let (p, r) = flight.parameters(&s, lp.axial_acceleration.max(1.0));
    let (qv, wv) = Flight::model_state(x);
    let dy = Launcher::dynamics(t, &qv, &wv, &p, &r, &u0);
    let acc = flight.solve(&dy.mass, &dy.forces)?;
    let jt = Launcher::jacobian_terms(t, &qv, &wv, &p, &r, &u0, &acc);
    // ∂q̂/∂q
    let q = nalgebra::Vector4::new(x[E0], x[E0 + 1], x[E0 + 2], x[E0 + 3]);
    let qn = q.norm();
    let qh = q / qn;
    let dnorm = (nalgebra::Matrix4::identity() - qh * qh.transpose()) / qn;
    let zero_g = Vector3::zeros();
    let held = lp.delta_cmd.map(Dual64::from);
    let mut closed = DMatrix::zeros(NX, NX);
    let mut broken = DMatrix::zeros(NX, NX);
    let mut output = DMatrix::zeros(2, NX);
    let mut input = DMatrix::zeros(NX, 2);
    let loop_cols = loop_columns();
    for k in 3..NX {
        // the model-state part of the columns
        let (mut rates, mut g_col) = (SVector::<f64, NQ>::zeros(), SVector::<f64, NV>::zeros());
        if (3..7).contains(&k) {
            for j in 0..4 {
                rates += jt.rates_x.column(3 + j) * dnorm[(j, k - 3)];
                g_col += jt.accel_x.column(3 + j) * dnorm[(j, k - 3)];
            }
        } else if k < NQ + NV {
            rates += jt.rates_x.column(k);
            g_col += jt.accel_x.column(k);
        }
        // the loop's part
        let mut loop_rates = None;
        if loop_cols.contains(&k) {
            let d = derivative(&closed_loop(sc, &frozen, &dual_state(x, k), Some(held)));
            let du = nalgebra::DVector::from_vec(input_vector(&Flight::inputs(&d, &zero_g)));
            rates += jt.rates_u * &du;
            g_col += jt.accel_u * &du;
            output[(0, k)] = d.delta_cmd[0];
            output[(1, k)] = d.delta_cmd[1];
            loop_rates = Some((d.delta_rate, d.integral_rate));
        }
        let a_col = flight.solve(&dy.mass, &g_col)?;
        for i in 0..NQ {
            closed[(i, k)] = rates[i];
        }
        for i in 0..NV {
            closed[(NQ + i, k)] = a_col[i];
        }
        if let Some((dr, ir)) = loop_rates {
            closed[(DELTA_P, k)] = dr[0];
            closed[(DELTA_P + 1, k)] = dr[1];
            closed[(INTEGRAL, k)] = ir[0];
            closed[(INTEGRAL + 1, k)] = ir[1];
        }
    }
    // the actuator input's columns, and the closed loop's actuator rows
    broken.copy_from(&closed);
    for ch in 0..2 {
        let mut held = held;
        held[ch] = Dual64::new(lp.delta_cmd[ch], 1.0);
        let d = derivative(&closed_loop(sc, &frozen, &dual_state(x, usize::MAX), Some(held)));
        input[(DELTA_P, ch)] = d.delta_rate[0];
        input[(DELTA_P + 1, ch)] = d.delta_rate[1];
    }
    let bc = &input * &output;
    closed += bc;
    Ok(Linearization { closed, broken, input, output })
}
