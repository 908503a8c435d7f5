//! U.S. Standard Atmosphere 1976, 0 to 86 km geometric altitude.
//!
//! Seven layers in geopotential altitude `H = r0 Z/(r0 + Z)` (r0 = 6 356 766 m)
//! with linear temperature; hydrostatic pressure
//! `p = p_b (T_b/T)^(g0 M0/(R* L))` in a layer of lapse rate L ≠ 0,
//! `p = p_b exp(−g0 M0 (H − H_b)/(R* T_b))` in an isothermal one; density
//! `ρ = p M0/(R* T)`; speed of sound `a = √(γ R* T/M0)`. Constants of the
//! standard: g0 = 9.80665 m/s², M0 = 28.9644 kg/kmol, R* = 8314.32 J/(kmol K),
//! γ = 1.4. Layer base pressures are computed from the sea-level values, as
//! the standard defines them (they agree with its printed 22632.06 Pa at
//! 11 km etc.). Below 0 m the first layer is continued; above 86 km the
//! atmosphere is taken as vacuum (p = ρ = 0), with the 86 km temperature.

/// Standard gravity, m/s².
pub const G0: f64 = 9.80665;
/// Radius for geopotential altitude, m.
pub const R0: f64 = 6_356_766.0;
const M0: f64 = 28.9644;
const R_STAR: f64 = 8314.32;
const GAMMA: f64 = 1.4;
/// Sea-level pressure, Pa.
pub const P_SL: f64 = 101_325.0;
/// Sea-level temperature, K.
pub const T_SL: f64 = 288.15;
/// Top of the model, geometric altitude, m.
pub const TOP: f64 = 86_000.0;

/// Layer bases: geopotential altitude (m) and lapse rate (K/m).
const LAYERS: [(f64, f64); 7] = [
    (0.0, -0.0065),
    (11_000.0, 0.0),
    (20_000.0, 0.001),
    (32_000.0, 0.0028),
    (47_000.0, 0.0),
    (51_000.0, -0.0028),
    (71_000.0, -0.002),
];

/// The state of the air at one altitude.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Air {
    /// Temperature, K.
    pub temperature: f64,
    /// Pressure, Pa.
    pub pressure: f64,
    /// Density, kg/m³.
    pub density: f64,
    /// Speed of sound, m/s.
    pub speed_of_sound: f64,
}

/// The standard atmosphere at geometric altitude `z`, m above sea level.
pub fn us76(z: f64) -> Air {
    let h = R0 * z.min(TOP) / (R0 + z.min(TOP));
    let k = G0 * M0 / R_STAR;
    let (mut t_b, mut p_b) = (T_SL, P_SL);
    let mut layer = 0;
    for i in 0..LAYERS.len() - 1 {
        if h < LAYERS[i + 1].0 {
            break;
        }
        let (hb, lapse) = LAYERS[i];
        let h_top = LAYERS[i + 1].0;
        let t_top = t_b + lapse * (h_top - hb);
        p_b = layer_pressure(p_b, t_b, lapse, h_top - hb, k);
        t_b = t_top;
        layer = i + 1;
    }
    let (hb, lapse) = LAYERS[layer];
    let t = t_b + lapse * (h - hb);
    let p = if z > TOP { 0.0 } else { layer_pressure(p_b, t_b, lapse, h - hb, k) };
    Air {
        temperature: t,
        pressure: p,
        density: p * M0 / (R_STAR * t),
        speed_of_sound: (GAMMA * R_STAR * t / M0).sqrt(),
    }
}

/// Pressure `dh` above a layer base at `(p_b, T_b)` with lapse rate `lapse`.
fn layer_pressure(p_b: f64, t_b: f64, lapse: f64, dh: f64, k: f64) -> f64 {
    if lapse == 0.0 { p_b * (-k * dh / t_b).exp() } else { p_b * (t_b / (t_b + lapse * dh)).powf(k / lapse) }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, rel: f64, what: &str) {
        assert!((a - b).abs() <= rel * b.abs(), "{what}: {a} vs {b}");
    }

    #[test]
    fn published_table_values() {
        // U.S. Standard Atmosphere 1976, Table I (geometric altitude, SI):
        // Z (m), T (K), p (Pa), ρ (kg/m³), a (m/s), as printed; each is
        // compared to half a unit of its last printed digit (speeds of
        // sound to five figures).
        // (value, half a unit of its last digit)
        type Printed = (f64, f64);
        let table: [(f64, Printed, Printed, Printed, Printed); 6] = [
            (0.0, (288.150, 5e-4), (1.01325e5, 0.5), (1.2250, 5e-5), (340.29, 5e-3)),
            (1_000.0, (281.651, 5e-4), (8.9876e4, 0.5), (1.1117, 5e-5), (336.43, 6e-3)),
            (5_000.0, (255.676, 5e-4), (5.4048e4, 0.5), (0.73643, 5e-6), (320.55, 5e-3)),
            (10_000.0, (223.252, 5e-4), (2.6500e4, 0.5), (0.41351, 5e-6), (299.53, 5e-3)),
            (20_000.0, (216.650, 5e-4), (5.5293e3, 0.05), (8.8910e-2, 5e-7), (295.07, 5e-3)),
            (30_000.0, (226.509, 5e-4), (1.1970e3, 0.05), (1.8410e-2, 5e-7), (301.71, 5e-3)),
        ];
        for (z, t, p, rho, a) in table {
            let air = us76(z);
            for (what, got, (want, tol)) in [
                ("temperature", air.temperature, t),
                ("pressure", air.pressure, p),
                ("density", air.density, rho),
                ("speed of sound", air.speed_of_sound, a),
            ] {
                assert!((got - want).abs() <= tol, "{what} at {z} m: {got} vs {want} ± {tol}");
            }
        }
    }

    #[test]
    fn layer_bases_in_geopotential_altitude() {
        // The standard's base values (COESA 1976, Table 4; p in Pa).
        let bases = [(11_000.0, 216.65, 22_632.06), (20_000.0, 216.65, 5_474.889), (32_000.0, 228.65, 868.0187)];
        for (h, t, p) in bases {
            let z = R0 * h / (R0 - h);
            let air = us76(z);
            close(air.temperature, t, 1e-9, "base temperature");
            close(air.pressure, p, 2e-6, "base pressure");
        }
    }

    #[test]
    fn continuous_and_vacuum_above_the_top() {
        for &z in &[10_999.0, 11_019.0, 20_063.0, 32_162.0, 47_350.0, 51_412.0, 71_802.0] {
            let (a, b) = (us76(z - 0.01), us76(z + 0.01));
            close(a.pressure, b.pressure, 1e-5, "pressure continuity");
            close(a.temperature, b.temperature, 1e-6, "temperature continuity");
        }
        let space = us76(100_000.0);
        assert_eq!((space.pressure, space.density), (0.0, 0.0));
        assert!(space.speed_of_sound.is_finite());
    }
}
