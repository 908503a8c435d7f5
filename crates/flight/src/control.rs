//! Attitude control: the gimbal law and its actuator.
//!
//! Attitudes are unit quaternions of the body → NED rotation (the launcher
//! model's `(e0, e1, e2, e3)`, scalar first). Attitude error: `q_e = q_c⁻¹ q`
//! (commanded to actual, in body axes), as the rotation vector
//! `ε ≈ 2 sign(q_e,w) (q_e,x, q_e,y, q_e,z)`, rad. The control engine's
//! pitch gimbal angle δp > 0 makes a nose-up (+q) moment and its yaw angle
//! δy > 0 a nose-right (+r) one (see `propulsion`), so the law is
//! `δp,c = −(K_θ ε_y + K_q (q − q_c) + K_i ∫ε_y)`,
//! `δy,c = −(K_θ ε_z + K_q r + K_i ∫ε_z)` (the integral removes the steady
//! lag against the aerodynamic moment). Roll is not controlled (nothing
//! excites it in this axisymmetric model). The actuator follows the
//! command, limited in angle, as a first-order lag `δ̇ = (sat(δ_c) − δ)/τ`
//! limited in rate.

use nalgebra::{RealField, UnitQuaternion, Vector3};

/// The gimbal law's gains.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Gains {
    /// `K_θ`, rad of gimbal per rad of attitude error.
    pub attitude: f64,
    /// `K_q`, rad of gimbal per rad/s of rate error.
    pub rate: f64,
    /// `K_i`, rad of gimbal per rad s of integrated error.
    pub integral: f64,
}

/// Gains designed from the rigid short-period model of the vehicle at one
/// time: `θ̈ = μ_α α + μ_c δ`, with `μ_c = F₂ (X_cm − X_E) / I_y` (s⁻², the
/// control engine's moment per rad of gimbal) and `μ_α = q̄ S C_Nα (X_cp −
/// X_cm) / I_y` (s⁻², the aerodynamic moment per rad of angle of attack,
/// positive for a centre of pressure ahead of the centre of mass). With the
/// proportional and rate terms the attitude obeys `s² + μ_c K_q s + (μ_c K_θ
/// − μ_α) = 0` (angle of attack taken as attitude, the path's own turning
/// neglected against the attitude loop's), whose roots are at the natural
/// frequency `omega` (rad/s) and damping ratio `zeta` for
/// `K_θ = (ω² + μ_α)/μ_c`, `K_q = 2 ζ ω / μ_c`; the integral term follows
/// with the time constant `integral_time` (s), `K_i = K_θ / T_i`. `None`
/// where the vehicle has no control authority (`μ_c ≤ 0`: the engine at
/// or ahead of the centre of mass, or no thrust).
pub fn design(mu_c: f64, mu_alpha: f64, omega: f64, zeta: f64, integral_time: f64) -> Option<Gains> {
    if mu_c.is_nan() || mu_c <= 0.0 || !mu_alpha.is_finite() {
        return None;
    }
    let attitude = (omega * omega + mu_alpha) / mu_c;
    Some(Gains { attitude, rate: 2.0 * zeta * omega / mu_c, integral: attitude / integral_time })
}

/// Attitude error rotation vector, rad, of the actual attitude `q` from the
/// commanded `qc` (both body → NED), in body axes.
pub fn attitude_error<T: RealField + Copy>(qc: &UnitQuaternion<f64>, q: &UnitQuaternion<T>) -> Vector3<T> {
    let e = qc.cast::<T>().inverse() * q;
    let s: T = nalgebra::convert(if e.w < T::zero() { -2.0 } else { 2.0 });
    e.imag() * s
}

/// The actuator's angle rate, rad/s: command `cmd` saturated at `max`,
/// followed with time constant `tau`, rate-limited at `rate`.
pub fn actuator_rate<T: RealField + Copy>(angle: T, cmd: T, max: f64, rate: f64, tau: f64) -> T {
    let c = |v: f64| -> T { nalgebra::convert(v) };
    ((cmd.clamp(c(-max), c(max)) - angle) / c(tau)).clamp(c(-rate), c(rate))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The designed gains put the roots of `s² + μ_c K_q s + (μ_c K_θ − μ_α)`
    /// (found here by the quadratic formula) at `−ζω ± iω√(1 − ζ²)`; the
    /// paper's scenario's gains are this design at about 1.47 rad/s and 0.72.
    #[test]
    fn designed_gains_place_the_short_period_roots() {
        for (mu_c, mu_alpha, omega, zeta) in [(0.47, 0.2, 1.5, 0.7), (0.9, -0.1, 2.0, 0.5), (0.3, 0.5, 1.0, 0.9)] {
            let g = design(mu_c, mu_alpha, omega, zeta, 5.0).unwrap_or_else(|| panic!("authority"));
            let (b, c) = (mu_c * g.rate, mu_c * g.attitude - mu_alpha);
            let disc = b * b - 4.0 * c;
            assert!(disc < 0.0);
            let (re, im) = (-b / 2.0, (-disc).sqrt() / 2.0);
            assert!((re + zeta * omega).abs() < 1e-12 && (im - omega * (1.0 - zeta * zeta).sqrt()).abs() < 1e-12);
            assert!((g.integral - g.attitude / 5.0).abs() < 1e-15);
        }
        let paper =
            design(0.47, 0.2, (0.47f64 * 5.0 - 0.2).sqrt(), 0.47 * 4.5 / (2.0 * (0.47f64 * 5.0 - 0.2).sqrt()), 5.0);
        let paper = paper.unwrap_or_else(|| panic!("authority"));
        assert!((paper.attitude - 5.0).abs() < 1e-12 && (paper.rate - 4.5).abs() < 1e-12);
        assert_eq!(design(0.0, 0.2, 1.5, 0.7, 5.0), None);
        assert_eq!(design(-0.1, 0.2, 1.5, 0.7, 5.0), None);
    }

    #[test]
    fn error_of_a_small_pitch_offset() {
        let qc = UnitQuaternion::from_euler_angles(0.0, 1.2, 0.4);
        let q = UnitQuaternion::from_euler_angles(0.0, 1.2 + 0.01, 0.4);
        let e = attitude_error(&qc, &q);
        // the rotation vector's small-angle form: 2 sin(δ/2) for δ = 0.01,
        // about body y (a pitch offset is a rotation about the pitched y axis)
        let expected = 2.0 * 0.005f64.sin();
        assert!((e[1] - expected).abs() < 1e-12 && e[0].abs() < 1e-12 && e[2].abs() < 1e-12, "{e:?}");
        // and nalgebra's 3-2-1 angles are the runtime's quaternion (Stevens & Lewis)
        let ours = eom_runtime::attitude::quaternion_of_euler_321(0.3, 1.2, 0.4);
        let theirs = UnitQuaternion::from_euler_angles(0.3, 1.2, 0.4);
        assert!(
            (theirs.w - ours[0]).abs() < 1e-15
                && (theirs.imag() - Vector3::new(ours[1], ours[2], ours[3])).norm() < 1e-15
        );
    }

    #[test]
    fn actuator_limits() {
        assert_eq!(actuator_rate(0.0, 1.0, 0.2, 10.0, 0.05), 4.0);
        assert_eq!(actuator_rate(0.0, 1.0, 0.2, 1.0, 0.05), 1.0);
        assert_eq!(actuator_rate(0.2, 1.0, 0.2, 1.0, 0.05), 0.0);
    }
}
