//! Attitude conversions for output: the unit quaternion of the models
//! (scalar first, from the local north-east-down frame to body axes, as
//! `quat_dcm` in the model language) to the direction-cosine matrix and to
//! 3-2-1 Euler angles (yaw ψ about down, pitch θ about the new east, roll φ
//! about body x; the paper's φ^Eu, θ^Eu, ψ^Eu).

/// The direction-cosine matrix `C` (rows: body axes in NED components) of
/// the unit quaternion `e = (e0, e1, e2, e3)`, so that `v_body = C v_ned`
/// (Stevens & Lewis, eq. 1.3-33).
pub fn quaternion_dcm(e: [f64; 4]) -> [[f64; 3]; 3] {
    let [e0, e1, e2, e3] = e;
    [
        [e0 * e0 + e1 * e1 - e2 * e2 - e3 * e3, 2.0 * (e1 * e2 + e0 * e3), 2.0 * (e1 * e3 - e0 * e2)],
        [2.0 * (e1 * e2 - e0 * e3), e0 * e0 - e1 * e1 + e2 * e2 - e3 * e3, 2.0 * (e2 * e3 + e0 * e1)],
        [2.0 * (e1 * e3 + e0 * e2), 2.0 * (e2 * e3 - e0 * e1), e0 * e0 - e1 * e1 - e2 * e2 + e3 * e3],
    ]
}

/// The unit quaternion (NED → body, scalar first) of 3-2-1 Euler angles
/// `(φ, θ, ψ)`, rad (Stevens & Lewis eq. 1.3-32); the inverse of
/// [`euler_321`] away from θ = ±π/2.
pub fn quaternion_of_euler_321(phi: f64, theta: f64, psi: f64) -> [f64; 4] {
    let (cf, sf) = ((phi / 2.0).cos(), (phi / 2.0).sin());
    let (ct, st) = ((theta / 2.0).cos(), (theta / 2.0).sin());
    let (cp, sp) = ((psi / 2.0).cos(), (psi / 2.0).sin());
    [cf * ct * cp + sf * st * sp, sf * ct * cp - cf * st * sp, cf * st * cp + sf * ct * sp, cf * ct * sp - sf * st * cp]
}

/// 3-2-1 Euler angles `(φ, θ, ψ)`, rad, of the unit quaternion `e`: roll φ
/// in (−π, π], pitch θ in [−π/2, π/2] (positive nose up: a launcher on the
/// pad has θ = π/2), yaw ψ in (−π, π] from north toward east. Within about
/// 1.4e-6 rad of θ = ±π/2 roll and yaw are not separable; the angles are
/// then returned with φ = 0 and ψ the one rotation about the vertical
/// (ψ − φ at θ = π/2, ψ + φ at θ = −π/2), so that a launcher standing on
/// the pad reads its heading in ψ.
pub fn euler_321(e: [f64; 4]) -> (f64, f64, f64) {
    let c = quaternion_dcm(e);
    let s = (-c[0][2]).clamp(-1.0, 1.0);
    let theta = s.asin();
    if c[0][2].abs() < 1.0 - 1e-12 {
        let phi = c[1][2].atan2(c[2][2]);
        let psi = c[0][1].atan2(c[0][0]);
        (phi, theta, psi)
    } else {
        // θ = ±π/2: the second row of C is (−sin ψ′, cos ψ′, 0) with ψ′
        // the rotation about the vertical.
        let psi = (-c[1][0]).atan2(c[1][1]);
        (0.0, theta, psi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The DCM of 3-2-1 angles written out (Stevens & Lewis eq. 1.3-20).
    fn dcm_euler(phi: f64, th: f64, psi: f64) -> [[f64; 3]; 3] {
        let (sf, cf, st, ct, ss, cs) = (phi.sin(), phi.cos(), th.sin(), th.cos(), psi.sin(), psi.cos());
        [
            [ct * cs, ct * ss, -st],
            [sf * st * cs - cf * ss, sf * st * ss + cf * cs, sf * ct],
            [cf * st * cs + sf * ss, cf * st * ss - sf * cs, cf * ct],
        ]
    }

    #[test]
    fn round_trip_through_the_quaternion() {
        for &(phi, th, psi) in &[(0.3, -0.4, 2.0), (-2.5, 1.2, -0.7), (0.0, 0.0, 0.0), (3.0, -1.5, 3.1)] {
            let e = quaternion_of_euler_321(phi, th, psi);
            let c = quaternion_dcm(e);
            let d = dcm_euler(phi, th, psi);
            for i in 0..3 {
                for j in 0..3 {
                    assert!((c[i][j] - d[i][j]).abs() < 1e-14, "{phi} {th} {psi}");
                }
            }
            let (a, b, g) = euler_321(e);
            assert!((a - phi).abs() < 1e-12 && (b - th).abs() < 1e-12 && (g - psi).abs() < 1e-12, "{a} {b} {g}");
        }
    }

    #[test]
    fn a_vertical_launcher_reads_its_heading_in_yaw() {
        // pitch +90° after a yaw of 30°: body x up, body z toward the heading's back
        let e = quaternion_of_euler_321(0.0, std::f64::consts::FRAC_PI_2, 0.5);
        let (phi, th, psi) = euler_321(e);
        assert!((th - std::f64::consts::FRAC_PI_2).abs() < 1e-7);
        assert!(phi.abs() < 1e-12 && (psi - 0.5).abs() < 1e-7, "{phi} {psi}");
    }
}
