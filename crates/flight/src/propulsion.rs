//! Propulsion: the thrust of the fixed main engine and of the gimballed
//! control engine, their force and moment on the vehicle.
//!
//! Thrust `F = F_vac − p A_e` for each engine (vacuum thrust less ambient
//! pressure times nozzle exit area). Both engines act at the thrust point
//! `X_E` (m from the aft end) on the vehicle axis, displaced laterally by
//! bending (`e_y, e_z` = Σ η Φ(X_E)). Bending also turns the nozzle axis by
//! the slopes `s_y, s_z` = Σ η Φ′(X_E), so the main thrust is
//! `F1 (1, s_y, s_z)`; the control engine's gimbal angles add
//! `F2 (cos δp cos δy, −sin δy, sin δp)` plus the same tilt. δp > 0 pushes
//! the tail toward +z: a nose-up (+q) moment; δy > 0 pushes it toward −y: a
//! nose-right (+r) moment. A misaligned main engine's thrust line is
//! turned the same way by its misalignment angles (εp, εy):
//! `F1 (cos εp cos εy, −sin εy, sin εp)`. The moment about the model's
//! origin is `r_E × F` with `r_E = (X_E − X_cm, o_y + e_y, o_z + e_z)`,
//! `(o_y, o_z)` the thrust point's offset from the axis.

use crate::scenario::{Propulsion, ThrustCurve};
use nalgebra::{RealField, Vector3};

/// Thrust of each engine, N, and the main engine's thrust line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Thrust {
    /// Main engine F1.
    pub main: f64,
    /// Control engine F2.
    pub control: f64,
    /// The main engine's thrust line in body axes before bending, a unit
    /// vector: `(cos εp cos εy, −sin εy, sin εp)` of its misalignment.
    pub main_direction: [f64; 3],
}

impl Default for Thrust {
    fn default() -> Thrust {
        Thrust { main: 0.0, control: 0.0, main_direction: [1.0, 0.0, 0.0] }
    }
}

/// The engines' thrust at time `t` (s) and ambient pressure `pressure`
/// (Pa): each engine's vacuum thrust (its curve at `t`, or its constant)
/// less `pressure` times its exit area, and not below zero (an engine
/// shut down, or over-expanded at sea level, pushes nothing).
pub fn thrust(p: &Propulsion, t: f64, pressure: f64) -> Thrust {
    let vacuum = |constant: f64, curve: &Option<ThrustCurve>| match curve {
        Some(c) => crate::table::interp(&c.times, &c.vacuum_thrust, t),
        None => constant,
    };
    let [ep, ey] = p.main.misalignment_deg.map(f64::to_radians);
    Thrust {
        main: (vacuum(p.main.vacuum_thrust, &p.main.thrust_curve) - pressure * p.main.exit_area).max(0.0),
        control: (vacuum(p.control.vacuum_thrust, &p.control.thrust_curve) - pressure * p.control.exit_area).max(0.0),
        main_direction: [ep.cos() * ey.cos(), -ey.sin(), ep.sin()],
    }
}

/// The control engine's gimbal angles `delta_p`, `delta_y` (rad) by their
/// cosines and sines, computed once for the several forces of one
/// evaluation ([`force`]).
#[derive(Clone, Copy, Debug)]
pub struct Gimbal<T> {
    cos_p: T,
    sin_p: T,
    cos_y: T,
    sin_y: T,
}

impl<T: RealField + Copy> Gimbal<T> {
    /// The gimbal at angles `delta_p`, `delta_y`, rad (signs as in the
    /// module's documentation).
    pub fn new(delta_p: T, delta_y: T) -> Gimbal<T> {
        Gimbal { cos_p: delta_p.cos(), sin_p: delta_p.sin(), cos_y: delta_y.cos(), sin_y: delta_y.sin() }
    }
}

/// The engines' force, N, in body axes, with the gimbal `g` and bending
/// slopes `slope = (s_y, s_z)` at the thrust point (rad).
pub fn force<T: RealField + Copy>(th: &Thrust, g: &Gimbal<T>, slope: (T, T)) -> Vector3<T> {
    let (f1, f2): (T, T) = (nalgebra::convert(th.main), nalgebra::convert(th.control));
    let d = th.main_direction.map(|v| -> T { nalgebra::convert(v) });
    Vector3::new(
        f1 * d[0] + f2 * g.cos_p * g.cos_y,
        f1 * d[1] + (f1 + f2) * slope.0 - f2 * g.sin_y,
        f1 * d[2] + (f1 + f2) * slope.1 + f2 * g.sin_p,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The paper's Eq. (27) against the virtual work of the engine force.
    ///
    /// In the planar case (x–z plane) a virtual pitch rotation δθ about body
    /// y moves the thrust point `r_E = (x_E, 0, e_z)` by `δθ e_y × r_E =
    /// δθ (e_z, 0, −x_E)`, so the force `F = (F, 0, F s + F2 β)` does the
    /// work `δθ (F e_z − x_E (F s + F2 β))`: `Q_q = F e_z − x_E (F s + F2 β)`
    /// and, with the paper's `φ̇ = −q`, `Q_φ = −Q_q = x_E F s + F2 x_E β − F e_z`.
    /// The printed (27) has `+ F Σ η Φ(x_E)` for the last term: its sign is
    /// wrong (docs/errata.md); the flight's moment `r_E × F` agrees with the
    /// virtual work.
    #[test]
    fn engine_moment_is_the_virtual_work_and_eq_27_has_a_sign_error() {
        let th = Thrust { main: 300e3, control: 60e3, ..Thrust::default() };
        let (x_e, e_z, s, beta) = (-9.4, 0.013, 0.004, 0.03);
        let f = force(&th, &Gimbal::new(beta, 0.0), (0.0, s));
        let r = Vector3::new(x_e, 0.0, e_z);
        // the work of F over a small rotation about body y, by central differences
        let rot = |a: f64| nalgebra::Rotation3::from_axis_angle(&Vector3::y_axis(), a);
        let h = 1e-6;
        let q_q = f.dot(&(rot(h) * r - rot(-h) * r)) / (2.0 * h);
        assert!((r.cross(&f).y - q_q).abs() < 1e-7 * q_q.abs(), "{} {q_q}", r.cross(&f).y);
        let q_phi = -q_q;
        // Eq. (27) in the paper's symbols: F the axial thrust, F2 β the
        // control force's lateral part, η Φ′ = s, η Φ = e_z
        let (big_f, f2_beta) = (f.x, th.control * beta.sin());
        let printed = big_f * (x_e * s + e_z) + f2_beta * x_e;
        let corrected = big_f * (x_e * s - e_z) + f2_beta * x_e;
        // equal up to the gimbal's second-order F2 (1 − cos β) s
        assert!((q_phi - corrected).abs() < th.control * (1.0 - beta.cos()) * s.abs() * x_e.abs() * 1.01 + 1e-6);
        // the printed sign is off by exactly twice the e_z term
        assert!(((printed - q_phi) - 2.0 * big_f * e_z).abs() < 1e-3 * big_f * e_z, "{printed} {q_phi}");
    }

    #[test]
    fn thrust_falls_with_ambient_pressure() {
        use crate::scenario::{ControlEngine, MainEngine};
        let p = Propulsion {
            position: 0.5,
            main: MainEngine {
                vacuum_thrust: 340e3,
                exit_area: 0.25,
                thrust_curve: None,
                mass_flow_curve: None,
                specific_impulse_s: None,
                misalignment_deg: [0.0; 2],
            },
            offset: [0.0; 2],
            mass_flow: None,
            mixture_ratio: None,
            control: ControlEngine {
                vacuum_thrust: 60e3,
                exit_area: 0.05,
                thrust_curve: None,
                mass_flow_curve: None,
                specific_impulse_s: None,
                max_angle_deg: 10.0,
                max_rate_deg: 20.0,
                time_constant: 0.05,
            },
        };
        let t = thrust(&p, 5.0, 101_325.0);
        assert!((t.main - (340e3 - 25_331.25)).abs() < 1e-9 && (t.control - (60e3 - 5066.25)).abs() < 1e-9);
        assert_eq!(thrust(&p, 5.0, 0.0), Thrust { main: 340e3, control: 60e3, ..Thrust::default() });
        // a curve: a 1 s rise, a plateau, a shutdown at 110 s
        let mut p = p;
        p.main.thrust_curve =
            Some(ThrustCurve { times: vec![0.0, 1.0, 109.0, 110.0], vacuum_thrust: vec![0.0, 3.4e5, 3.4e5, 0.0] });
        assert_eq!(thrust(&p, 0.25, 0.0).main, 0.85e5);
        assert_eq!(thrust(&p, 50.0, 0.0).main, 3.4e5);
        assert_eq!(thrust(&p, 109.5, 0.0).main, 1.7e5);
        // past the shutdown, nothing, whatever the ambient pressure
        assert_eq!(thrust(&p, 115.0, 0.0).main, 0.0);
        assert_eq!(thrust(&p, 115.0, 5000.0).main, 0.0);
    }
}
