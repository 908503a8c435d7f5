//! Aerodynamics of the slender body: air data and the aerodynamic force.
//!
//! Body axes (x forward along the vehicle axis, y right, z down). With the
//! air-relative velocity `v_r = V − C W` in body axes (W the wind in NED, C
//! the NED → body rotation):
//!
//! * angle of attack `α = atan2(v_r,z, v_r,x)` (positive: the air comes
//!   from below, the nose is up relative to the air-relative velocity) and
//!   sideslip `β = atan2(v_r,y, v_r,x)` (the same construction in the yaw
//!   plane; for an axisymmetric body the two planes are alike);
//! * dynamic pressure `q̄ = ½ ρ |v_r|²`, Mach number `|v_r|/a`;
//! * force `F = q̄ S (−C_A(M), −C_Nα(M, α_t) β, −C_Nα(M, α_t) α)`: the
//!   axial coefficient from the scenario's table against Mach, the normal
//!   force along the cross flow with the secant slope `C_Nα = C_N/α_t`
//!   (1/rad; a constant, a table against Mach, or one against Mach and the
//!   total angle of attack `α_t = √(α² + β²)`), acting at the centre of
//!   pressure `X_cp(M, α_t)` (m from the aft end; tabulated alike);
//! * pitch damping (optional): the moment about the centre of mass
//!   `M = q̄ S d (d/2V) C_mq(M) (0, q, r)` = `¼ ρ V S d² C_mq (0, q, r)`
//!   (`d` the vehicle's diameter, `C_mq ≤ 0`; the same derivative in yaw
//!   for the axisymmetric body; roll damping left out).

//!
//! The functions are generic in the scalar (`f64` in flight, dual numbers
//! in the frozen-time linearization, `eom_studies::stability`).

use crate::environment::atmosphere::Air;
use crate::scenario::Aerodynamics;
use crate::table::interp;
use nalgebra::{RealField, Vector3};

/// Air data of the air-relative velocity.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AirData<T = f64> {
    /// Air-relative speed, m/s.
    pub speed: T,
    /// Mach number.
    pub mach: T,
    /// Dynamic pressure, Pa.
    pub qbar: T,
    /// Angle of attack, rad (see the module documentation).
    pub alpha: T,
    /// Sideslip angle, rad.
    pub beta: T,
}

/// Air data of the air-relative velocity `v_rel` (body axes, m/s) in `air`.
pub fn air_data<T: RealField + Copy>(v_rel: &Vector3<T>, air: &Air) -> AirData<T> {
    let speed = v_rel.norm();
    let c = |v: f64| -> T { nalgebra::convert(v) };
    AirData {
        speed,
        mach: speed / c(air.speed_of_sound),
        qbar: c(0.5) * c(air.density) * speed * speed,
        alpha: v_rel.z.atan2(v_rel.x),
        beta: v_rel.y.atan2(v_rel.x),
    }
}

/// The total angle of attack `α_t = √(α² + β²)`, rad: zero, with zero
/// derivatives, where `α² + β² < 1e-24` (the tables' angle dependence is
/// even in `α_t`, so the force's derivative there is the zero-angle
/// slope's, and dual numbers get no 0/0).
pub fn total_angle<T: RealField + Copy>(d: &AirData<T>) -> T {
    let a2 = d.alpha * d.alpha + d.beta * d.beta;
    if a2 < nalgebra::convert(1e-24) { T::zero() } else { a2.sqrt() }
}

/// The normal force's secant slope `C_Nα = C_N/α_t` at Mach `mach` and
/// total angle of attack `angle` (rad), 1/rad.
pub fn normal_slope<T: RealField + Copy>(a: &Aerodynamics, mach: T, angle: T) -> T {
    match (&a.normal_slope_by_mach_alpha, &a.alpha_deg, &a.normal_slope_by_mach) {
        (Some(t), Some(al), _) => by_mach_alpha(&a.mach, al, t, mach, angle),
        (_, _, Some(t)) => interp(&a.mach, t, mach),
        _ => nalgebra::convert(a.normal_slope),
    }
}

/// `X` of the centre of pressure at Mach `mach` and total angle of attack
/// `angle` (rad), m from the aft end.
pub fn center_of_pressure<T: RealField + Copy>(a: &Aerodynamics, mach: T, angle: T) -> T {
    match (&a.center_of_pressure_by_mach_alpha, &a.alpha_deg, &a.center_of_pressure_by_mach) {
        (Some(t), Some(al), _) => by_mach_alpha(&a.mach, al, t, mach, angle),
        (_, _, Some(t)) => interp(&a.mach, t, mach),
        _ => nalgebra::convert(a.center_of_pressure),
    }
}

/// A table against Mach (rows) and angle in degrees (columns) at `angle`
/// in radians.
fn by_mach_alpha<T: RealField + Copy>(mach: &[f64], alpha_deg: &[f64], t: &[Vec<f64>], m: T, angle: T) -> T {
    let deg: T = nalgebra::convert(180.0 / std::f64::consts::PI);
    crate::table::interp2(mach, alpha_deg, t, m, angle * deg)
}

/// The pitch-damping derivative `C_mq` at Mach `mach`, 1/rad (0 without
/// one).
pub fn pitch_damping<T: RealField + Copy>(a: &Aerodynamics, mach: T) -> T {
    match (&a.pitch_damping_by_mach, a.pitch_damping) {
        (Some(t), _) => interp(&a.mach, t, mach),
        (None, d) => nalgebra::convert(d.unwrap_or(0.0)),
    }
}

/// The aerodynamic force, N, in body axes (acting at the centre of pressure).
pub fn force<T: RealField + Copy>(a: &Aerodynamics, d: &AirData<T>) -> Vector3<T> {
    let c = |v: f64| -> T { nalgebra::convert(v) };
    let qs = d.qbar * c(a.reference_area);
    let cn = normal_slope(a, d.mach, total_angle(d));
    Vector3::new(-qs * interp(&a.mach, &a.axial_coefficient, d.mach), -qs * cn * d.beta, -qs * cn * d.alpha)
}

/// The pitch- and yaw-damping moment about the centre of mass, N m, body
/// axes: `¼ ρ V S d² C_mq (0, q, r)` with the air density `density`
/// (kg/m³), the reference length `length` (m) and the body rates `omega`
/// (rad/s); zero at rest (it is `q̄ S d · (q d/2V) C_mq`).
pub fn damping_moment<T: RealField + Copy>(
    a: &Aerodynamics,
    d: &AirData<T>,
    density: f64,
    length: f64,
    omega: &Vector3<T>,
) -> Vector3<T> {
    if a.pitch_damping.is_none() && a.pitch_damping_by_mach.is_none() {
        return Vector3::zeros();
    }
    let c = |v: f64| -> T { nalgebra::convert(v) };
    let k = c(0.25 * density * a.reference_area * length * length) * d.speed * pitch_damping(a, d.mach);
    Vector3::new(T::zero(), k * omega.y, k * omega.z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::environment::atmosphere::us76;

    /// A slender body's aerodynamics of slope 3/rad and centre of
    /// pressure 10 m, with no other table.
    fn aero(reference_area: f64, mach: Vec<f64>, axial_coefficient: Vec<f64>) -> Aerodynamics {
        Aerodynamics {
            reference_area,
            mach,
            axial_coefficient,
            normal_slope: 3.0,
            center_of_pressure: 10.0,
            normal_slope_by_mach: None,
            center_of_pressure_by_mach: None,
            alpha_deg: None,
            normal_slope_by_mach_alpha: None,
            center_of_pressure_by_mach_alpha: None,
            pitch_damping: None,
            pitch_damping_by_mach: None,
        }
    }

    #[test]
    fn angles_and_force_of_a_small_cross_flow() {
        let air = us76(0.0);
        let a = aero(2.0, vec![0.0, 1.0], vec![0.3, 0.5]);
        // 100 m/s along x, 2 m/s from below (air-relative w > 0)
        let d = air_data(&Vector3::new(100.0, 0.0, 2.0), &air);
        assert!((d.alpha - 0.02f64.atan()).abs() < 1e-15 && d.beta == 0.0);
        let q = 0.5 * air.density * (100.0f64.powi(2) + 4.0);
        assert!((air.density - 1.225).abs() < 1e-4);
        assert!((d.qbar - q).abs() < 1e-9 && (d.speed - (10_004.0f64).sqrt()).abs() < 1e-12);
        let f = force(&a, &d);
        let cd = 0.3 + 0.2 * d.mach;
        assert!((f.x + q * 2.0 * cd).abs() < 1e-9);
        // the normal force pushes the nose back toward the air flow (−z)
        assert!((f.z + q * 2.0 * 3.0 * d.alpha).abs() < 1e-9 && f.z < 0.0);
    }

    /// The tables against Mach, by hand between their points, and the
    /// constants when there is no table.
    #[test]
    fn normal_slope_and_centre_of_pressure_follow_their_tables() {
        let mut a = aero(2.0, vec![0.5, 1.0, 2.0], vec![0.3, 0.5, 0.4]);
        assert_eq!((normal_slope(&a, 1.5, 0.0), center_of_pressure(&a, 1.5, 0.0)), (3.0, 10.0));
        a.normal_slope_by_mach = Some(vec![2.0, 3.0, 2.6]);
        a.center_of_pressure_by_mach = Some(vec![12.0, 11.0, 9.0]);
        assert_eq!(normal_slope(&a, 0.75, 0.0), 2.5);
        assert!((normal_slope(&a, 1.5f64, 0.0) - 2.8).abs() < 1e-15);
        assert_eq!(center_of_pressure(&a, 1.5, 0.0), 10.0);
        assert_eq!((normal_slope(&a, 0.1, 0.0), center_of_pressure(&a, 3.0, 0.0)), (2.0, 9.0));
        // against Mach and angle: the secant slope rising with the angle
        // (body vortex lift), the centre of pressure moving aft
        a.alpha_deg = Some(vec![0.0, 10.0]);
        a.normal_slope_by_mach_alpha = Some(vec![vec![2.0, 4.0], vec![3.0, 5.0], vec![2.6, 4.6]]);
        a.center_of_pressure_by_mach_alpha = Some(vec![vec![12.0, 11.0], vec![11.0, 10.0], vec![9.0, 8.0]]);
        let five = 5f64.to_radians();
        assert!((normal_slope(&a, 0.75, five) - 3.5).abs() < 1e-12);
        assert!((center_of_pressure(&a, 1.5, five) - 9.5).abs() < 1e-12);
        assert_eq!(normal_slope(&a, 1.0, 0.0), 3.0);
    }

    /// The normal force of a total angle over both planes: along the cross
    /// flow with the secant slope at `α_t`; and the total angle's
    /// derivative at zero is zero (no NaN for dual numbers).
    #[test]
    fn the_normal_force_follows_the_total_angle() {
        let air = us76(0.0);
        let mut a = Aerodynamics {
            alpha_deg: Some(vec![0.0, 20.0]),
            normal_slope_by_mach_alpha: Some(vec![vec![3.0, 7.0], vec![3.0, 7.0]]),
            ..aero(2.0, vec![0.0, 1.0], vec![0.3, 0.3])
        };
        // α = atan(3/100), β = atan(4/100)
        let d = air_data(&Vector3::new(100.0f64, 4.0, 3.0), &air);
        let at = (d.alpha * d.alpha + d.beta * d.beta).sqrt();
        let cn = 3.0 + 4.0 * at.to_degrees() / 20.0;
        let f = force(&a, &d);
        let qs = d.qbar * 2.0;
        assert!((f.z + qs * cn * d.alpha).abs() < 1e-9 && (f.y + qs * cn * d.beta).abs() < 1e-9);
        let dual = air_data(
            &Vector3::new(
                num_dual::Dual64::from(100.0),
                num_dual::Dual64::from(0.0),
                num_dual::Dual64::from(0.0).derivative(),
            ),
            &air,
        );
        let g = total_angle(&dual);
        assert!(g.re == 0.0 && g.eps == 0.0);
        // F_z's derivative with respect to w at zero angle: −q̄ S C_Nα(0)/V
        let fz = force(&a, &dual).z;
        assert!((fz.eps + dual.qbar.re * 2.0 * 3.0 / 100.0).abs() < 1e-9, "{}", fz.eps);
        a.normal_slope_by_mach_alpha = None;
        assert_eq!(normal_slope(&a, 0.5, 0.3), 3.0);
    }

    /// Pitch damping: `¼ ρ V S d² C_mq (0, q, r)`, by hand; none without a
    /// derivative, and zero at rest.
    #[test]
    fn pitch_damping_opposes_the_rates() {
        let air = us76(0.0);
        let mut a = aero(1.3273, vec![0.0, 1.0], vec![0.3, 0.3]);
        let d = air_data(&Vector3::new(200.0f64, 0.0, 0.0), &air);
        let om = Vector3::new(0.3f64, 0.02, -0.01);
        assert_eq!(damping_moment(&a, &d, air.density, 1.3, &om), Vector3::zeros());
        a.pitch_damping = Some(-40.0);
        let m = damping_moment(&a, &d, air.density, 1.3, &om);
        // q̄ S d (q d / 2V) C_mq
        let by_hand = d.qbar * 1.3273 * 1.3 * (0.02 * 1.3 / 400.0) * -40.0;
        assert!((m.y - by_hand).abs() < 1e-9 * by_hand.abs() && m.x == 0.0 && m.y < 0.0 && m.z > 0.0);
        assert!((m.z / m.y + 0.5).abs() < 1e-12);
        a.pitch_damping_by_mach = Some(vec![-20.0, -60.0]);
        let m2 = damping_moment(&a, &d, air.density, 1.3, &om);
        let cmq = -20.0 - 40.0 * d.mach;
        assert!((m2.y - by_hand * cmq / -40.0).abs() < 1e-9 * by_hand.abs());
        let rest = air_data(&Vector3::<f64>::zeros(), &air);
        assert_eq!(damping_moment(&a, &rest, air.density, 1.3, &om), Vector3::zeros());
    }
}
