//! The WGS-84 Earth: ellipsoid, gravitation with J2, rotation, and the local
//! north-east-down (NED) frame of the launch site (NIMA TR8350.2).
//!
//! The flight's reference frame is the launch site's NED frame, fixed to the
//! rotating Earth: its origin at the site on the ellipsoid, x north, y east,
//! z down along the ellipsoid normal. The launcher model treats it as
//! inertial; the Earth's rotation enters as the centrifugal acceleration
//! (folded into [`Earth::gravity_ned`], i.e. gravity = gravitation +
//! centrifugal) and the Coriolis acceleration `−2 Ω × v` ([`Earth::coriolis_ned`]),
//! both applied at the vehicle's centre of mass.

use nalgebra::{Matrix3, RealField, Vector3};

/// Semi-major axis, m.
pub const A: f64 = 6_378_137.0;
/// Flattening.
pub const F: f64 = 1.0 / 298.257_223_563;
/// Gravitational parameter GM, m³/s².
pub const GM: f64 = 3.986_004_418e14;
/// Rotation rate, rad/s.
pub const OMEGA: f64 = 7.292_115e-5;
/// Second zonal harmonic (C̄20 = −4.84166774985e-4, J2 = −√5 C̄20).
pub const J2: f64 = 1.082_629_8e-3;

/// First eccentricity squared.
pub fn e2() -> f64 {
    F * (2.0 - F)
}

/// Earth-centred Earth-fixed position, m, of geodetic latitude `lat`,
/// longitude `lon` (rad) and height `h` (m) above the ellipsoid.
pub fn geodetic_to_ecef(lat: f64, lon: f64, h: f64) -> Vector3<f64> {
    let n = A / (1.0 - e2() * lat.sin().powi(2)).sqrt();
    Vector3::new((n + h) * lat.cos() * lon.cos(), (n + h) * lat.cos() * lon.sin(), (n * (1.0 - e2()) + h) * lat.sin())
}

/// Geodetic latitude (rad) and height (m) of an ECEF position, by Bowring's
/// closed form (parametric latitude from the ellipse, one correction):
/// below 1e-11 rad and 1e-5 m for heights up to 100 km (see the tests;
/// longitude is not needed by the flight).
pub fn ecef_to_geodetic(r: &Vector3<f64>) -> (f64, f64) {
    let (y, x, h) = bowring(r);
    (y.atan2(x), h)
}

/// Bowring's step at ECEF position `r`: `tan φ = y / x` with
/// `y = z + e′² b sin³u`, `x = p − e² a cos³u` for the parametric latitude
/// `tan u = z a / (p b)`, and the height along the normal
/// `h = p cos φ + z sin φ − a² / N(φ)`, well conditioned at any latitude.
/// The sines and cosines are the legs over the hypotenuse, so that the
/// flight's altitude (every evaluation) takes no trigonometric function.
fn bowring(r: &Vector3<f64>) -> (f64, f64, f64) {
    let p = r.xy().norm();
    let e2 = e2();
    let b = A * (1.0 - F);
    let ep2 = e2 / (1.0 - e2);
    let unit = |y: f64, x: f64| {
        let hyp = (y * y + x * x).sqrt();
        (y / hyp, x / hyp)
    };
    let (su, cu) = unit(r[2] * A, p * b);
    let (y, x) = (r[2] + ep2 * b * su * su * su, p - e2 * A * cu * cu * cu);
    let (sl, cl) = unit(y, x);
    let n = A / (1.0 - e2 * sl * sl).sqrt();
    (y, x, p * cl + r[2] * sl - A * A / n)
}

/// Gravitation of the Earth with J2, m/s², at ECEF position `r`:
/// `g = −GM r/|r|³ [1 + (3/2) J2 (a/|r|)² (1 − 5 z²/|r|²)]` for x and y,
/// and `[1 + (3/2) J2 (a/|r|)² (3 − 5 z²/|r|²)]` for z.
pub fn gravitation_ecef(r: &Vector3<f64>) -> Vector3<f64> {
    let rr = r.norm();
    let k = 1.5 * J2 * (A / rr).powi(2);
    let s = 5.0 * r.z * r.z / (rr * rr);
    let c = -GM / (rr * rr * rr);
    Vector3::new(c * r.x * (1.0 + k * (1.0 - s)), c * r.y * (1.0 + k * (1.0 - s)), c * r.z * (1.0 + k * (3.0 - s)))
}

/// Gravitation plus the centrifugal acceleration of the Earth's rotation,
/// m/s², at ECEF position `r` (what a plumb line measures).
pub fn gravity_ecef(r: &Vector3<f64>) -> Vector3<f64> {
    gravitation_ecef(r) + OMEGA * OMEGA * Vector3::new(r.x, r.y, 0.0)
}

/// The launch site and its NED frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Earth {
    /// Site's geodetic latitude, rad.
    pub latitude: f64,
    /// Site's ECEF position, m (longitude 0: nothing here depends on it).
    site: Vector3<f64>,
    /// Rows: north, east, down in ECEF components (ECEF → NED).
    ned: Matrix3<f64>,
}

impl Earth {
    /// The NED frame at geodetic latitude `latitude` (rad) on the ellipsoid.
    pub fn at(latitude: f64) -> Earth {
        let (s, c) = latitude.sin_cos();
        let ned = Matrix3::new(-s, 0.0, c, 0.0, 1.0, 0.0, -c, 0.0, -s);
        Earth { latitude, site: geodetic_to_ecef(latitude, 0.0, 0.0), ned }
    }

    /// ECEF position of a point given in NED components from the site.
    pub fn ecef(&self, ned: &Vector3<f64>) -> Vector3<f64> {
        self.site + self.ned.tr_mul(ned)
    }

    /// Height above the ellipsoid, m, of a point in NED components.
    pub fn altitude(&self, ned: &Vector3<f64>) -> f64 {
        bowring(&self.ecef(ned)).2
    }

    fn gravity_at(&self, r: &Vector3<f64>) -> Vector3<f64> {
        self.ned * gravity_ecef(r)
    }

    /// Gravity (gravitation + centrifugal), m/s², in NED components, at a
    /// point given in NED components.
    pub fn gravity_ned(&self, ned: &Vector3<f64>) -> Vector3<f64> {
        self.gravity_at(&self.ecef(ned))
    }

    /// [`Earth::altitude`] and [`Earth::gravity_ned`] together (one
    /// transformation to ECEF).
    pub fn altitude_and_gravity(&self, ned: &Vector3<f64>) -> (f64, Vector3<f64>) {
        let r = self.ecef(ned);
        (bowring(&r).2, self.gravity_at(&r))
    }

    /// The Coriolis acceleration `−2 Ω × v`, m/s², for a velocity `v` in
    /// NED components relative to the Earth.
    /// (Generic in the scalar, for the frozen-time linearization.)
    pub fn coriolis_ned<T: RealField + Copy>(&self, v: &Vector3<T>) -> Vector3<T> {
        let w = (self.ned * Vector3::new(0.0, 0.0, OMEGA)).cast::<T>();
        -(w.cross(v) * nalgebra::convert::<f64, T>(2.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gravity_at_the_equator_and_the_pole() {
        // Point mass + J2 at r = a on the equator: GM/a² (1 + 3/2 J2) = 9.814197;
        // minus ω² a: 9.780282, against Somigliana's γ_e = 9.7803253359
        // (the difference, 4.3e-5, is the higher harmonics); at the pole
        // (r = b): GM/b² (1 − 3 J2 (a/b)²) = 9.832067, γ_p = 9.8321849378.
        let eq = Vector3::new(A, 0.0, 0.0);
        assert!((gravitation_ecef(&eq).norm() - 9.814_197).abs() < 2e-6);
        assert!((gravity_ecef(&eq).norm() - 9.780_282).abs() < 2e-6);
        assert!((gravity_ecef(&eq).norm() - 9.780_325_335_9).abs() < 2e-4);
        let b = A * (1.0 - F);
        let pole = Vector3::new(0.0, 0.0, b);
        assert!((gravity_ecef(&pole).norm() - 9.832_067).abs() < 2e-6);
        assert!((gravity_ecef(&pole).norm() - 9.832_184_937_8).abs() < 2e-4);
    }

    #[test]
    fn plumb_line_is_nearly_the_ellipsoid_normal() {
        // At 35° N the site's gravity points down the normal to within the
        // deflection J2 leaves (a few arc-seconds at most for this model).
        let earth = Earth::at(35f64.to_radians());
        let g = earth.gravity_ned(&Vector3::zeros());
        assert!(g[2] > 9.79 && g[2] < 9.80, "{g:?}");
        assert!(g[0].abs() / g[2] < 1e-4 && g[1].abs() < 1e-12, "{g:?}");
    }

    #[test]
    fn geodetic_round_trip_and_altitude() {
        for &(lat, h) in &[(0.0, 0.0), (0.6, 12_345.0), (-1.2, 80_000.0), (1.5, 100.0)] {
            let (lat2, h2) = ecef_to_geodetic(&geodetic_to_ecef(lat, 0.3, h));
            assert!((lat2 - lat).abs() < 1e-11 && (h2 - h).abs() < 1e-5, "{lat} {h}: {lat2} {h2}");
        }
        let earth = Earth::at(0.6);
        assert!((earth.altitude(&Vector3::new(0.0, 0.0, -1000.0)) - 1000.0).abs() < 1e-6);
        // 100 km downrange the ground falls away by about d²/2R
        let h = earth.altitude(&Vector3::new(100_000.0, 0.0, 0.0));
        assert!((h - 100_000f64.powi(2) / (2.0 * 6.36e6)).abs() < 30.0, "{h}");
    }

    #[test]
    fn coriolis_deflects_a_northbound_body_east_in_the_north() {
        let earth = Earth::at(0.6);
        let c = earth.coriolis_ned(&Vector3::new(100.0, 0.0, 0.0));
        assert!(c[1] > 0.0 && (c[1] - 2.0 * OMEGA * 0.6f64.sin() * 100.0).abs() < 1e-12, "{c:?}");
        // a vertical climb (v_D < 0) is deflected west
        let up = earth.coriolis_ned(&Vector3::new(0.0, 0.0, -100.0));
        assert!(up[1] < 0.0);
        // an eastward body is pushed south (out of an eastward pitch plane)
        // by 2 Ω sin φ v_E, and not at all at the equator
        let east = earth.coriolis_ned(&Vector3::new(0.0, 100.0, 0.0));
        assert!((east[0] + 2.0 * OMEGA * 0.6f64.sin() * 100.0).abs() < 1e-12, "{east:?}");
        assert!(Earth::at(0.0).coriolis_ned(&Vector3::new(0.0, 100.0, -50.0f64))[0].abs() < 1e-18);
    }
}
