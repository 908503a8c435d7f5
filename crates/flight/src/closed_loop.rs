//! The flight's loop outside the launcher model: from the state components
//! that move on the time scale of the attitude dynamics (attitude, body
//! velocities and rates, bending at the thrust point, gimbal angles,
//! integrated errors) to the model's inputs (force, moment and modal
//! forces) and the controller's and actuator's rates.
//!
//! What depends only on time and position (the air, the wind in NED,
//! gravity, the thrust, the mass properties, the guidance command) is
//! evaluated once per evaluation as [`Frozen`]. [`closed_loop`] is generic in
//! the scalar: the flight evaluates it in `f64` ([`crate::sim::Flight`]),
//! the frozen-time linearization (`eom_studies::stability`) in dual numbers, so
//! that the derivatives are those of the code that flies.
//!
//! Conventions as in [`crate::sim`]: body axes x forward, y right, z down;
//! attitude body → NED; moments about the model's origin (the system's
//! centre of mass at equilibrium).

use crate::aerodynamics::{self, AirData};
use crate::control::{actuator_rate, attitude_error};
use crate::environment::atmosphere::Air;
use crate::environment::earth::Earth;
use crate::guidance::PitchCommand;
use crate::model::MAX_BENDING;
use crate::propulsion::{self, Thrust};
use crate::scenario::Scenario;
use nalgebra::{Quaternion, RealField, UnitQuaternion, Vector3};

/// Everything the loop holds fixed at one evaluation (SI units).
#[derive(Clone, Debug)]
pub struct Frozen {
    /// Geodetic altitude, m.
    pub altitude: f64,
    /// Centre of mass, m from the aft end.
    pub x_cm: f64,
    /// Total mass, kg.
    pub mass: f64,
    /// The air at the vehicle's altitude.
    pub air: Air,
    /// Wind, m/s, NED.
    pub wind_ned: Vector3<f64>,
    /// The Earth (for the Coriolis acceleration).
    pub earth: Earth,
    /// The engines' thrust at the ambient pressure, N.
    pub thrust: Thrust,
    /// Pitch command.
    pub command: PitchCommand,
    /// The gimbal law's gains at this time (the scenario's, or the
    /// designed schedule's).
    pub gains: crate::control::Gains,
    /// Launch azimuth, rad from north toward east.
    pub azimuth: f64,
    /// Bending modes a plane in use, `B` (the launcher model's; the
    /// arrays below hold `B` values, zeros after them).
    pub bending: usize,
    /// Mode shapes Φ_b at the thrust point (zero for a rigid case).
    pub shape_thrust: [f64; MAX_BENDING],
    /// Mode slopes Φ′_b at the thrust point, 1/m (zero for a rigid case).
    pub slope_thrust: [f64; MAX_BENDING],
    /// Mode shapes at the centre of pressure (zero for a rigid case).
    pub shape_cp: [f64; MAX_BENDING],
    /// Modal stiffness `k_b = M_b ω_b²`, N/m, of each mode treated
    /// quasi-statically ([`bending_in_effect`]); `None` for a dynamic mode
    /// (and every mode of a rigid case).
    pub static_stiffness: [Option<f64>; MAX_BENDING],
}

/// The state components the loop depends on.
#[derive(Clone, Copy, Debug)]
pub struct LoopState<T> {
    /// Attitude quaternion (body → NED, scalar first), not necessarily of
    /// unit norm (the loop uses it normalized).
    pub attitude: Quaternion<T>,
    /// Body velocity (u, v, w), m/s.
    pub velocity: Vector3<T>,
    /// Body rates (p, q, r), rad/s.
    pub omega: Vector3<T>,
    /// Bending coordinates η_y, m.
    pub eta_y: [T; MAX_BENDING],
    /// Bending coordinates η_z, m.
    pub eta_z: [T; MAX_BENDING],
    /// Gimbal angles (δp, δy), rad.
    pub delta: [T; 2],
    /// Integrated attitude errors (pitch, yaw), rad s.
    pub integral: [T; 2],
}

/// What the loop computes.
#[derive(Clone, Copy, Debug)]
pub struct LoopOutput<T> {
    /// Force on the vehicle, N, body axes (aerodynamics, engines, Coriolis).
    pub force: Vector3<T>,
    /// Moment about the model's origin, N m, body axes.
    pub moment: Vector3<T>,
    /// Modal forces of the lateral forces, N (per bending mode).
    pub modal_y: [T; MAX_BENDING],
    /// Bending coordinates in effect, m: the state's for a dynamic mode,
    /// the static deflection for a quasi-static one ([`bending_in_effect`]).
    pub eta_y: [T; MAX_BENDING],
    /// See `eta_y`.
    pub eta_z: [T; MAX_BENDING],
    /// See `modal_y`.
    pub modal_z: [T; MAX_BENDING],
    /// Axial specific force (thrust and drag over mass), m/s².
    pub axial_acceleration: T,
    /// Air data.
    pub air_data: AirData<T>,
    /// Wind, m/s, body axes.
    pub wind_body: Vector3<T>,
    /// Ground-relative velocity, m/s, NED.
    pub velocity_ned: Vector3<T>,
    /// Attitude error, rad, body axes ([`crate::control`]).
    pub attitude_error: Vector3<T>,
    /// Gimbal commands (δp,c, δy,c), rad.
    pub delta_cmd: [T; 2],
    /// Rates of the gimbal angles, rad/s, following `actuator_input`.
    pub delta_rate: [T; 2],
    /// Rates of the integrated errors, rad.
    pub integral_rate: [T; 2],
}

/// The loop at state `x` with frozen quantities `f`. `actuator_input`
/// replaces the controller's command at the actuator (the loop broken
/// there, for frequency responses); `None` closes the loop.
///
/// Forces (body axes): aerodynamics `F_a` at the centre of pressure with
/// the air velocity `V − C W`; the engines `F_e` at `r_E = (X_E − X_cm,
/// o_y + Σ η_y Φ(X_E), o_z + Σ η_z Φ(X_E))` (`o` the thrust point's
/// offset), turned by the slopes Σ η Φ′(X_E) and the main engine's
/// misalignment;
/// Coriolis `−2 M C (Ω × v_NED)`. Moment `r_cp × F_a + r_E × F_e` and the
/// aerodynamic damping ([`aerodynamics::damping_moment`]); modal
/// forces `F_y,e Φ(X_E) + F_y,a Φ(X_cp)` (and z). Control law and actuator:
/// [`crate::control`].
pub fn closed_loop<T: RealField + Copy>(
    sc: &Scenario,
    f: &Frozen,
    x: &LoopState<T>,
    actuator_input: Option<[T; 2]>,
) -> LoopOutput<T> {
    let c = |v: f64| -> T { nalgebra::convert(v) };
    let att = UnitQuaternion::from_quaternion(x.attitude);
    let velocity_ned = att.transform_vector(&x.velocity);
    let wind_ned = f.wind_ned.cast::<T>();
    let wind_body = att.inverse_transform_vector(&wind_ned);
    let air_data = aerodynamics::air_data(&(x.velocity - wind_body), &f.air);
    let a = &sc.aerodynamics;
    let f_aero = aerodynamics::force(a, &air_data);
    let x_cp = aerodynamics::center_of_pressure(a, air_data.mach, aerodynamics::total_angle(&air_data));
    let r_cp = Vector3::new(x_cp - c(f.x_cm), T::zero(), T::zero());
    let damping = aerodynamics::damping_moment(a, &air_data, f.air.density, sc.vehicle.diameter, &x.omega);
    let pr = &sc.propulsion;
    let gimbal = propulsion::Gimbal::new(x.delta[0], x.delta[1]);
    let [eta_y, eta_z] = bending_in_effect(f, x, &gimbal, &f_aero);
    let (mut e_y, mut e_z, mut s_y, mut s_z) = (T::zero(), T::zero(), T::zero(), T::zero());
    for b in 0..f.bending {
        e_y += eta_y[b] * c(f.shape_thrust[b]);
        e_z += eta_z[b] * c(f.shape_thrust[b]);
        s_y += eta_y[b] * c(f.slope_thrust[b]);
        s_z += eta_z[b] * c(f.slope_thrust[b]);
    }
    let f_eng = propulsion::force(&f.thrust, &gimbal, (s_y, s_z));
    let r_e = Vector3::new(c(pr.position - f.x_cm), c(pr.offset[0]) + e_y, c(pr.offset[1]) + e_z);
    let coriolis = att.inverse_transform_vector(&f.earth.coriolis_ned(&velocity_ned));
    let force = f_aero + f_eng + coriolis * c(f.mass);
    let moment = r_cp.cross(&f_aero) + r_e.cross(&f_eng) + damping;
    let axial_acceleration = (f_eng.x + f_aero.x) / c(f.mass);
    let (mut modal_y, mut modal_z) = ([T::zero(); MAX_BENDING], [T::zero(); MAX_BENDING]);
    for b in 0..f.bending {
        modal_y[b] = f_eng.y * c(f.shape_thrust[b]) + f_aero.y * c(f.shape_cp[b]);
        modal_z[b] = f_eng.z * c(f.shape_thrust[b]) + f_aero.z * c(f.shape_cp[b]);
    }
    // guidance and control
    let qc = UnitQuaternion::from_euler_angles(0.0, f.command.theta, f.azimuth);
    let err = attitude_error(&qc, &att);
    let (kp, kq, ki) = (c(f.gains.attitude), c(f.gains.rate), c(f.gains.integral));
    let delta_cmd = [
        -(kp * err.y + kq * (x.omega.y - c(f.command.rate)) + ki * x.integral[0]),
        -(kp * err.z + kq * x.omega.z + ki * x.integral[1]),
    ];
    let input = actuator_input.unwrap_or(delta_cmd);
    let act = &pr.control;
    let (max, rate) = (act.max_angle_deg.to_radians(), act.max_rate_deg.to_radians());
    let delta_rate = [0, 1].map(|k| actuator_rate(x.delta[k], input[k], max, rate, act.time_constant));
    LoopOutput {
        force,
        moment,
        modal_y,
        modal_z,
        eta_y,
        eta_z,
        axial_acceleration,
        air_data,
        wind_body,
        velocity_ned,
        attitude_error: err,
        delta_cmd,
        delta_rate,
        integral_rate: [err.y, err.z],
    }
}

/// The bending coordinates in effect, m, (η_y, η_z): the state's `x` for
/// a dynamic mode; for a quasi-static mode `b` (`k_b` =
/// `f.static_stiffness[b]`), the static deflection of the free–free
/// structure under its modal force, with inertia relief (mean axes):
///
/// `k_b η_b = Q_b = F_e,⊥ Φ_b(X_E) + F_a,⊥ Φ_b(X_cp)`
///
/// in each plane, with `F_a` the aerodynamic force `f_aero`. The engines'
/// lateral force is affine in the slope of the thrust line at the thrust
/// point ([`propulsion::force`]): `F_e,⊥ = F_d + T σ_q`, where `F_d` holds
/// the dynamic modes' slope and `σ_q = Σ_q Φ′_b(X_E) η_b` is the
/// quasi-static modes' (a follower force). So `σ_q = A / (1 − T G)` with
/// `A = Σ_q Φ′_b (F_d Φ_b(X_E) + F_a Φ_b(X_cp)) / k_b` and
/// `G = Σ_q Φ′_b Φ_b(X_E) / k_b`, and then each `η_b = Q_b / k_b`: closed
/// form, so dual numbers carry its derivatives. Near the aft end `Φ Φ′ < 0`
/// and `T > 0`, so `1 − T G > 1`; where `1 − T G ≤ 0` (static divergence)
/// the quasi-static coordinates are NaN, which the flight reports.
/// `gimbal` is the control engine's at `x.delta`.
pub fn bending_in_effect<T: RealField + Copy>(
    f: &Frozen,
    x: &LoopState<T>,
    gimbal: &propulsion::Gimbal<T>,
    f_aero: &Vector3<T>,
) -> [[T; MAX_BENDING]; 2] {
    let c = |v: f64| -> T { nalgebra::convert(v) };
    let mut eta = [x.eta_y, x.eta_z];
    if f.static_stiffness.iter().all(Option::is_none) {
        return eta;
    }
    let quasi = |b: usize| f.static_stiffness[b].map(|k| (b, k));
    let qs = || (0..f.bending).filter_map(quasi);
    // the dynamic modes' slope, and the engines' force there and at unit slope more
    let mut slope = [T::zero(); 2];
    for b in (0..f.bending).filter(|&b| f.static_stiffness[b].is_none()) {
        for (p, s) in slope.iter_mut().enumerate() {
            *s += eta[p][b] * c(f.slope_thrust[b]);
        }
    }
    let f_d = propulsion::force(&f.thrust, gimbal, (slope[0], slope[1]));
    let f_1 = propulsion::force(&f.thrust, gimbal, (slope[0] + T::one(), slope[1] + T::one()));
    let g: T = qs().map(|(b, k)| c(f.slope_thrust[b] * f.shape_thrust[b] / k)).fold(T::zero(), |a, v| a + v);
    for (p, axis) in [(0, 1), (1, 2)] {
        let (fd, t, fa) = (f_d[axis], f_1[axis] - f_d[axis], f_aero[axis]);
        let load = |b: usize| fd * c(f.shape_thrust[b]) + fa * c(f.shape_cp[b]);
        let a: T = qs().map(|(b, k)| load(b) * c(f.slope_thrust[b] / k)).fold(T::zero(), |acc, v| acc + v);
        let denominator = T::one() - t * g;
        let sigma = if denominator > T::zero() { a / denominator } else { c(f64::NAN) };
        for (b, k) in qs() {
            eta[p][b] = ((fd + t * sigma) * c(f.shape_thrust[b]) + fa * c(f.shape_cp[b])) / c(k);
        }
    }
    eta
}

impl<T: Copy> LoopOutput<T> {
    /// Every quantity mapped through `f` (for dual numbers: the value or a
    /// derivative part).
    pub fn map<U: nalgebra::Scalar + Copy>(&self, f: impl Fn(T) -> U) -> LoopOutput<U>
    where
        T: nalgebra::Scalar,
    {
        let a = &self.air_data;
        LoopOutput {
            force: self.force.map(&f),
            moment: self.moment.map(&f),
            modal_y: self.modal_y.map(&f),
            modal_z: self.modal_z.map(&f),
            eta_y: self.eta_y.map(&f),
            eta_z: self.eta_z.map(&f),
            axial_acceleration: f(self.axial_acceleration),
            air_data: AirData {
                speed: f(a.speed),
                mach: f(a.mach),
                qbar: f(a.qbar),
                alpha: f(a.alpha),
                beta: f(a.beta),
            },
            wind_body: self.wind_body.map(&f),
            velocity_ned: self.velocity_ned.map(&f),
            attitude_error: self.attitude_error.map(&f),
            delta_cmd: self.delta_cmd.map(&f),
            delta_rate: self.delta_rate.map(&f),
            integral_rate: self.integral_rate.map(&f),
        }
    }
}
