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
//! * force `F = q̄ S (−C_A(M), −C_Nα(M) β, −C_Nα(M) α)`: the axial
//!   coefficient from the scenario's table against Mach, the normal force
//!   linear in the angles with slope `C_Nα` (1/rad; a constant, or a table
//!   against Mach), acting at the centre of pressure `X_cp(M)` (m from the
//!   aft end; a constant, or a table against Mach).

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

/// The normal-force slope `C_Nα` at Mach `mach`, 1/rad.
pub fn normal_slope<T: RealField + Copy>(a: &Aerodynamics, mach: T) -> T {
    match &a.normal_slope_by_mach {
        Some(t) => interp(&a.mach, t, mach),
        None => nalgebra::convert(a.normal_slope),
    }
}

/// `X` of the centre of pressure at Mach `mach`, m from the aft end.
pub fn center_of_pressure<T: RealField + Copy>(a: &Aerodynamics, mach: T) -> T {
    match &a.center_of_pressure_by_mach {
        Some(t) => interp(&a.mach, t, mach),
        None => nalgebra::convert(a.center_of_pressure),
    }
}

/// The aerodynamic force, N, in body axes (acting at the centre of pressure).
pub fn force<T: RealField + Copy>(a: &Aerodynamics, d: &AirData<T>) -> Vector3<T> {
    let c = |v: f64| -> T { nalgebra::convert(v) };
    let qs = d.qbar * c(a.reference_area);
    let cn = normal_slope(a, d.mach);
    Vector3::new(-qs * interp(&a.mach, &a.axial_coefficient, d.mach), -qs * cn * d.beta, -qs * cn * d.alpha)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::environment::atmosphere::us76;

    #[test]
    fn angles_and_force_of_a_small_cross_flow() {
        let air = us76(0.0);
        let a = Aerodynamics {
            reference_area: 2.0,
            mach: vec![0.0, 1.0],
            axial_coefficient: vec![0.3, 0.5],
            normal_slope: 3.0,
            center_of_pressure: 10.0,
            normal_slope_by_mach: None,
            center_of_pressure_by_mach: None,
        };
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
        let mut a = Aerodynamics {
            reference_area: 2.0,
            mach: vec![0.5, 1.0, 2.0],
            axial_coefficient: vec![0.3, 0.5, 0.4],
            normal_slope: 3.0,
            center_of_pressure: 10.0,
            normal_slope_by_mach: None,
            center_of_pressure_by_mach: None,
        };
        assert_eq!((normal_slope(&a, 1.5), center_of_pressure(&a, 1.5)), (3.0, 10.0));
        a.normal_slope_by_mach = Some(vec![2.0, 3.0, 2.6]);
        a.center_of_pressure_by_mach = Some(vec![12.0, 11.0, 9.0]);
        assert_eq!(normal_slope(&a, 0.75), 2.5);
        assert!((normal_slope(&a, 1.5f64) - 2.8).abs() < 1e-15);
        assert_eq!(center_of_pressure(&a, 1.5), 10.0);
        assert_eq!((normal_slope(&a, 0.1), center_of_pressure(&a, 3.0)), (2.0, 9.0));
    }
}
