//! Rigid-body motion through the compiled Boltzmann–Hamel equations:
//! conservation, the intermediate-axis instability, gimbal lock, and
//! quaternion attitude through θ = 90°.

use crate::common::{dcm_euler, dcm_quat};
use eom::runtime::{Compiled, EvalError, Method, Options, SimErrorKind, System, integrate};
use nalgebra::{Matrix3, Vector3};

eom::model!(file = "models/examples/rigid_body.eom");
eom::model!(file = "models/examples/rigid_body_quat.eom");

fn no_drive<P, R, U>(_: f64, _: &[f64], _: &mut P, _: &mut R, _: &mut U) -> Result<(), String> {
    Ok(())
}

/// Torque-free, no gravity: principal inertia (Ixz = 0) unless given.
fn quat_body(ixx: f64, iyy: f64, izz: f64, ixz: f64) -> impl System {
    let p = RigidBodyQuatParameters { m: 10.0, Ixx: ixx, Iyy: iyy, Izz: izz, Ixz: ixz, g: 0.0 };
    Compiled::<RigidBodyQuat, _, 7, 6>::new(p, no_drive)
}

fn run(sys: &dyn System, x0: &[f64], tf: f64, opts: &Options) -> Result<Vec<(f64, Vec<f64>)>, eom::SimError> {
    let mut out = Vec::new();
    integrate(sys, 0.0, x0, tf, opts, &mut |t, x| {
        out.push((t, x.to_vec()));
        Ok(())
    })?;
    Ok(out)
}

/// Quaternion of 3-2-1 Euler angles (NED to body), scalar first.
fn quat_of_euler(phi: f64, th: f64, psi: f64) -> [f64; 4] {
    let (cf, sf, ct, st, cs, ss) = (
        (phi / 2.0).cos(),
        (phi / 2.0).sin(),
        (th / 2.0).cos(),
        (th / 2.0).sin(),
        (psi / 2.0).cos(),
        (psi / 2.0).sin(),
    );
    [cf * ct * cs + sf * st * ss, sf * ct * cs - cf * st * ss, cf * st * cs + sf * ct * ss, cf * ct * ss - sf * st * cs]
}

#[test]
fn torque_free_body_conserves_energy_and_angular_momentum_over_100_periods() {
    let (ixx, iyy, izz, ixz) = (1.0, 1.6, 2.2, 0.15);
    let sys = quat_body(ixx, iyy, izz, ixz);
    let q0 = quat_of_euler(0.3, -0.4, 1.1);
    let w0 = [0.2, 0.1, 1.0];
    let x0 = [0.0, 0.0, 0.0, q0[0], q0[1], q0[2], q0[3], 0.0, 0.0, 0.0, w0[0], w0[1], w0[2]];
    // Rotation period ≈ 2π/|ω| ≈ 6.1 s: 100 periods ≈ 620 s.
    let opts = Options { method: Method::dopri5(1e-13), output_step: Some(1.0), ..Options::default() };
    let out = run(&sys, &x0, 620.0, &opts).unwrap_or_else(|e| panic!("{e}"));
    let inertia = Matrix3::new(ixx, 0.0, -ixz, 0.0, iyy, 0.0, -ixz, 0.0, izz);
    let (mut e_drift, mut h_drift) = (0.0f64, 0.0f64);
    let om0 = Vector3::from_row_slice(&w0);
    let (e_0, h_0) = (0.5 * om0.dot(&(inertia * om0)), (inertia * om0).norm());
    for (_, x) in &out {
        let om = Vector3::new(x[10], x[11], x[12]);
        e_drift = e_drift.max(((0.5 * om.dot(&(inertia * om))) / e_0 - 1.0).abs());
        h_drift = h_drift.max(((inertia * om).norm() / h_0 - 1.0).abs());
        let norm = (x[3] * x[3] + x[4] * x[4] + x[5] * x[5] + x[6] * x[6]).sqrt();
        assert!((norm - 1.0).abs() < 1e-14, "quaternion norm {norm}");
    }
    assert!(e_drift < 1e-9, "energy drift {e_drift:e}");
    assert!(h_drift < 1e-9, "angular momentum drift {h_drift:e}");
    // Angular momentum is also fixed in inertial axes: Cᵀ I ω constant.
    let hi = |x: &[f64]| dcm_quat(&x[3..7]).transpose() * (inertia * Vector3::new(x[10], x[11], x[12]));
    let (h_first, h_last) = (hi(&out[0].1), hi(&out[out.len() - 1].1));
    assert!((h_last - h_first).norm() < 1e-8 * h_first.norm(), "inertial H moved by {:e}", (h_last - h_first).norm());
}

/// Largest and smallest value of ω_k over a torque-free spin about axis k.
fn spin(axis: usize) -> (f64, f64) {
    let sys = quat_body(1.0, 2.0, 3.0, 0.0);
    let mut w = [1e-3, 1e-3, 1e-3];
    w[axis] = 1.0;
    let x0 = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, w[0], w[1], w[2]];
    let opts = Options { method: Method::dopri5(1e-11), output_step: Some(0.05), ..Options::default() };
    let out = run(&sys, &x0, 100.0, &opts).unwrap_or_else(|e| panic!("{e}"));
    let ws: Vec<f64> = out.iter().map(|(_, x)| x[10 + axis]).collect();
    (ws.iter().copied().fold(f64::MIN, f64::max), ws.iter().copied().fold(f64::MAX, f64::min))
}

#[test]
fn intermediate_axis_is_unstable_and_the_others_are_stable() {
    // Intermediate axis (Iyy = 2 between 1 and 3): the spin reverses.
    let (_, min_y) = spin(1);
    assert!(min_y < -0.9, "spin about the intermediate axis should flip (min ω_y = {min_y})");
    for axis in [0, 2] {
        let (max, min) = spin(axis);
        assert!(min > 0.999 && max < 1.001, "spin about axis {axis} should stay put: [{min}, {max}]");
    }
}

#[test]
fn euler_angles_stop_at_gimbal_lock_with_a_clear_error() {
    let p = RigidBodyParameters { m: 10.0, Ixx: 1.0, Iyy: 1.0, Izz: 1.0, Ixz: 0.0, g: 0.0 };
    let sys = Compiled::<RigidBody, _, 6, 6>::new(p, no_drive);
    // Pitching up at 0.5 rad/s from θ = 80°: θ reaches 90° at t = 0.349 s.
    let th0 = 80f64.to_radians();
    let x0 = [0.0, 0.0, 0.0, 0.0, th0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.5, 0.0];
    let opts = Options { method: Method::dopri5(1e-10), output_step: Some(0.01), ..Options::default() };
    let e = run(&sys, &x0, 1.0, &opts).err().unwrap_or_else(|| panic!("Euler angles must not pass θ = 90°"));
    assert!(matches!(e.kind, SimErrorKind::Eval(EvalError::KinematicSingularity { .. })), "{e}");
    let theta = e.state[4];
    assert!((theta - std::f64::consts::FRAC_PI_2).abs() < 2e-4, "stopped at θ = {theta}");
    assert!((e.t - 10f64.to_radians() / 0.5).abs() < 1e-3, "stopped at t = {}", e.t);
    let msg = e.to_string();
    assert!(msg.contains("gimbal lock") && msg.contains("theta = "), "{msg}");
}

#[test]
fn quaternion_attitude_tumbles_through_vertical_and_matches_euler_angles_away_from_it() {
    // Pitch about the major axis (stable), with a little roll and yaw.
    let (ixx, iyy, izz) = (1.0, 2.2, 1.6);
    let quat = quat_body(ixx, iyy, izz, 0.0);
    let pe = RigidBodyParameters { m: 10.0, Ixx: ixx, Iyy: iyy, Izz: izz, Ixz: 0.0, g: 0.0 };
    let euler = Compiled::<RigidBody, _, 6, 6>::new(pe, no_drive);
    // Mostly pitching: θ goes through ±90° repeatedly.
    let (phi0, th0, psi0) = (0.0, 1.2, 0.0);
    let q0 = quat_of_euler(phi0, th0, psi0);
    let w0 = [0.002, 0.8, 0.001];
    let x0 = [0.0, 0.0, 0.0, q0[0], q0[1], q0[2], q0[3], 0.0, 0.0, 0.0, w0[0], w0[1], w0[2]];
    let opts = Options { method: Method::dopri5(1e-12), output_step: Some(0.01), ..Options::default() };
    let out = run(&quat, &x0, 20.0, &opts).unwrap_or_else(|e| panic!("quaternion run failed: {e}"));
    // θ from the quaternion's DCM: C13 = −sin θ.
    let theta = |x: &[f64]| (-dcm_quat(&x[3..7])[(0, 2)]).clamp(-1.0, 1.0).asin();
    let max_theta = out.iter().map(|(_, x)| theta(x).abs()).fold(0.0, f64::max);
    assert!(max_theta > 89.9f64.to_radians(), "the run passes vertical (max |θ| = {})", max_theta.to_degrees());
    // Restart the Euler model at times where it is regular and compare 0.3 s of motion.
    let mut compared = 0;
    for (k, (t, x)) in out.iter().enumerate().step_by(50) {
        if theta(x).cos() < 0.3 || k + 30 >= out.len() {
            continue;
        }
        let c = dcm_quat(&x[3..7]);
        let (phi, th, psi) = (c[(1, 2)].atan2(c[(2, 2)]), theta(x), c[(0, 1)].atan2(c[(0, 0)]));
        let xe = [x[0], x[1], x[2], phi, th, psi, x[7], x[8], x[9], x[10], x[11], x[12]];
        let seg = run(&euler, &xe, 0.3, &opts).unwrap_or_else(|e| panic!("Euler segment at t = {t}: {e}"));
        let (_, xe_end) = &seg[seg.len() - 1];
        let (_, xq_end) = &out[k + 30];
        let diff = (dcm_euler(xe_end[3], xe_end[4], xe_end[5]) - dcm_quat(&xq_end[3..7])).norm();
        assert!(diff < 1e-8, "attitude differs by {diff:e} after a segment from t = {t}");
        for i in 0..3 {
            assert!((xe_end[9 + i] - xq_end[10 + i]).abs() < 1e-9, "ω differs");
        }
        compared += 1;
    }
    assert!(compared >= 10, "compared {compared} segments");
}

#[test]
fn quaternion_norm_stays_unit_over_a_long_run() {
    let sys = quat_body(1.0, 1.5, 2.5, 0.1);
    let q0 = quat_of_euler(0.5, 1.5, 2.0);
    let x0 = [0.0, 0.0, 0.0, q0[0], q0[1], q0[2], q0[3], 0.0, 0.0, 0.0, 0.7, -1.3, 0.4];
    let opts = Options { method: Method::dopri5(1e-9), output_step: Some(5.0), ..Options::default() };
    let out = run(&sys, &x0, 5000.0, &opts).unwrap_or_else(|e| panic!("{e}"));
    let worst = out
        .iter()
        .map(|(_, x)| ((x[3] * x[3] + x[4] * x[4] + x[5] * x[5] + x[6] * x[6]).sqrt() - 1.0).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-14, "norm drift {worst:e} over 5000 s");
    // Renormalizing does not feed energy in: T drifts only at the tolerance.
    let energy = |x: &[f64]| sys.energy(0.0, x).map(|e| e.kinetic).unwrap_or(f64::NAN);
    let e0 = energy(&out[0].1);
    let drift = out.iter().map(|(_, x)| (energy(x) / e0 - 1.0).abs()).fold(0.0, f64::max);
    assert!(drift < 1e-6, "energy drift {drift:e} over 5000 s at tolerance 1e-9");
    // and the attitude stays a rotation: C Cᵀ = I.
    let (_, last) = &out[out.len() - 1];
    let c = dcm_quat(&last[3..7]);
    assert!((c * c.transpose() - Matrix3::identity()).norm() < 1e-14);
}

/// The compiled model as it was projected before: back to unit norm after
/// every step, which restarts Dormand–Prince each time.
struct ProjectEveryStep<S>(S);

impl<S: System> System for ProjectEveryStep<S> {
    fn nq(&self) -> usize {
        self.0.nq()
    }
    fn nv(&self) -> usize {
        self.0.nv()
    }
    fn state_names(&self) -> Vec<String> {
        self.0.state_names()
    }
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), EvalError> {
        self.0.rhs(t, x, dx)
    }
    fn energy(&self, t: f64, x: &[f64]) -> Result<eom::Energy, EvalError> {
        self.0.energy(t, x)
    }
    fn project(&self, x: &mut [f64]) -> bool {
        eom::runtime::normalize_groups(x, <RigidBodyQuat as eom::Model<7, 6>>::NORM_GROUPS)
    }
}

#[test]
fn projection_past_a_drift_threshold_keeps_the_motion_and_saves_the_restarts() {
    // An asymmetric tumble with products of inertia, 60 s (about ten turns).
    let lazy = quat_body(1.0, 1.6, 2.2, 0.15);
    let eager = ProjectEveryStep(quat_body(1.0, 1.6, 2.2, 0.15));
    let q0 = quat_of_euler(0.3, -0.4, 1.1);
    let x0 = [0.0, 0.0, 0.0, q0[0], q0[1], q0[2], q0[3], 0.0, 0.0, 0.0, 0.2, 0.1, 1.0];
    let opts = Options { method: Method::dopri5(1e-10), output_step: Some(0.5), ..Options::default() };
    let mut outs = Vec::new();
    let mut stats = Vec::new();
    for sys in [&lazy as &dyn System, &eager] {
        let mut out = Vec::new();
        let st = integrate(sys, 0.0, &x0, 60.0, &opts, &mut |t, x| {
            out.push((t, x.to_vec()));
            Ok(())
        })
        .unwrap_or_else(|e| panic!("{e}"));
        outs.push(out);
        stats.push(st);
    }
    let (l, e) = (stats[0], stats[1]);
    eprintln!("projected past the drift threshold: {l:?}\nprojected after every step: {e:?}");
    // the old way restarted after every step whose rounding left the norm
    // off 1 (about half of them); the new one not once (its drift stays far
    // below the threshold at this tolerance)
    assert!(e.restarts * 4 > e.accepted, "{e:?}");
    assert_eq!(l.restarts, 0, "{l:?}");
    assert!(l.rhs_evals * 10 < e.rhs_evals * 9, "lazy {l:?} vs every step {e:?}");
    // the same motion: attitude and rates within the integration error
    assert_eq!(outs[0].len(), outs[1].len());
    for ((t, a), (_, b)) in outs[0].iter().zip(&outs[1]) {
        let diff = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        assert!(diff < 1e-7, "t = {t}: trajectories differ by {diff:e}");
        let norm = (a[3] * a[3] + a[4] * a[4] + a[5] * a[5] + a[6] * a[6]).sqrt();
        assert!((norm - 1.0).abs() < 1e-15, "t = {t}: output quaternion norm {norm}");
    }
}
