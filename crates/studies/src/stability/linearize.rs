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
use eom_flight::model::Shape;
use eom_flight::sim::Flight;
use eom_runtime::{Cholesky, EvalError};
use nalgebra::{DMatrix, DVector, Quaternion, Vector3};
use num_dual::Dual64;

/// The frozen state components: position north, east, down.
pub const FROZEN: [usize; 3] = [0, 1, 2];

/// The Jacobians of the flight at one time (flight state order, `nx`).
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
fn loop_columns(sh: &Shape) -> Vec<usize> {
    let mut c: Vec<usize> = (sh.e0..sh.e0 + 4).collect();
    c.extend(sh.u_state()..sh.u_state() + 6);
    c.extend(sh.eta_y..sh.eta_y + sh.bending);
    c.extend(sh.eta_z..sh.eta_z + sh.bending);
    c.extend([sh.delta_p(), sh.delta_p() + 1, sh.integral(), sh.integral() + 1]);
    c
}

/// The loop state in dual numbers, with unit derivative in flight state
/// component `seed`.
fn dual_state(sh: &Shape, x: &[f64], seed: usize) -> LoopState<Dual64> {
    let d = |i: usize| Dual64::new(x[i], if i == seed { 1.0 } else { 0.0 });
    let eta = |first: usize| std::array::from_fn(|b| if b < sh.bending { d(first + b) } else { Dual64::from(0.0) });
    let (e0, u, dp, di) = (sh.e0, sh.u_state(), sh.delta_p(), sh.integral());
    LoopState {
        attitude: Quaternion::new(d(e0), d(e0 + 1), d(e0 + 2), d(e0 + 3)),
        velocity: Vector3::new(d(u), d(u + 1), d(u + 2)),
        omega: Vector3::new(d(u + 3), d(u + 4), d(u + 5)),
        eta_y: eta(sh.eta_y),
        eta_z: eta(sh.eta_z),
        delta: [d(dp), d(dp + 1)],
        integral: [d(di), d(di + 1)],
    }
}

/// The derivative parts of a dual-number loop output.
fn derivative(o: &LoopOutput<Dual64>) -> LoopOutput<f64> {
    o.map(|v| v.eps)
}

/// Linearizes `flight` at `(t, x)` (see the module documentation).
pub fn linearize(flight: &Flight, t: f64, x: &[f64]) -> Result<Linearization, EvalError> {
    if x.len() != flight.shape().nx() || x.iter().any(|v| !v.is_finite()) {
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
    let sh = flight.shape();
    let (nq, nv, nx) = (sh.nq, sh.nv, sh.nx());
    let (e0, dp, di) = (sh.e0, sh.delta_p(), sh.integral());
    let s = flight.schedule().at(t);
    let (frozen, g) = flight.frozen(t, x, &s);
    let lp = closed_loop(sc, &frozen, &flight.loop_state(x), None);
    let mut v = flight.parameters(&s, lp.axial_acceleration.max(1.0));
    v.u = flight.inputs(&lp, &g);
    let (qv, wv) = flight.model_state(x);
    let eq = flight.model().equations();
    let locked = flight.locked();
    let mut dx = vec![0.0; nq + nv];
    eq.accelerations(t, &qv, &wv, &v, locked, &mut dx)?;
    let acc = &dx[nq..];
    let chol = Cholesky::new(eq.mass(t, &qv, &wv, &v, locked))?;
    // M_ff⁻¹ g_f, the locked rows held at zero
    let solve = |mut g: DVector<f64>| {
        for (i, &l) in locked.iter().enumerate() {
            if l {
                g[i] = 0.0;
            }
        }
        chol.solve(&g)
    };
    let jt = eq.jacobian_terms(t, &qv, &wv, &v, acc)?;
    // ∂q̂/∂q
    let q = nalgebra::Vector4::new(x[e0], x[e0 + 1], x[e0 + 2], x[e0 + 3]);
    let qn = q.norm();
    let qh = q / qn;
    let dnorm = (nalgebra::Matrix4::identity() - qh * qh.transpose()) / qn;
    let zero_g = Vector3::zeros();
    let held = lp.delta_cmd.map(Dual64::from);
    let mut closed = DMatrix::zeros(nx, nx);
    let mut broken = DMatrix::zeros(nx, nx);
    let mut output = DMatrix::zeros(2, nx);
    let mut input = DMatrix::zeros(nx, 2);
    let loop_cols = loop_columns(sh);
    for k in 3..nx {
        // the model-state part of the columns
        let (mut rates, mut g_col) = (DVector::<f64>::zeros(nq), DVector::<f64>::zeros(nv));
        if (e0..e0 + 4).contains(&k) {
            for j in 0..4 {
                rates += jt.rates_x.column(e0 + j) * dnorm[(j, k - e0)];
                g_col += jt.accel_x.column(e0 + j) * dnorm[(j, k - e0)];
            }
        } else if k < nq + nv {
            rates += jt.rates_x.column(k);
            g_col += jt.accel_x.column(k);
        }
        // the loop's part
        let mut loop_rates = None;
        if loop_cols.contains(&k) {
            let d = derivative(&closed_loop(sc, &frozen, &dual_state(sh, x, k), Some(held)));
            let du = DVector::from_vec(flight.inputs(&d, &zero_g));
            rates += &jt.rates_u * &du;
            g_col += &jt.accel_u * &du;
            output[(0, k)] = d.delta_cmd[0];
            output[(1, k)] = d.delta_cmd[1];
            loop_rates = Some((d.delta_rate, d.integral_rate));
        }
        let a_col = solve(g_col);
        for i in 0..nq {
            closed[(i, k)] = rates[i];
        }
        for i in 0..nv {
            closed[(nq + i, k)] = a_col[i];
        }
        if let Some((dr, ir)) = loop_rates {
            closed[(dp, k)] = dr[0];
            closed[(dp + 1, k)] = dr[1];
            closed[(di, k)] = ir[0];
            closed[(di + 1, k)] = ir[1];
        }
    }
    // the actuator input's columns, and the closed loop's actuator rows
    broken.copy_from(&closed);
    for ch in 0..2 {
        let mut held = held;
        held[ch] = Dual64::new(lp.delta_cmd[ch], 1.0);
        let d = derivative(&closed_loop(sc, &frozen, &dual_state(sh, x, usize::MAX), Some(held)));
        input[(dp, ch)] = d.delta_rate[0];
        input[(dp + 1, ch)] = d.delta_rate[1];
    }
    let bc = &input * &output;
    closed += bc;
    Ok(Linearization { closed, broken, input, output })
}
