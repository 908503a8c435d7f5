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
