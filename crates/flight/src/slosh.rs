//! Slosh loads: what the liquid's pendulums exert on the structure, and its
//! split into the part that exists because the liquid sloshes and the part
//! it would exert frozen.
//!
//! Body axes about the model's origin (the system's centre of mass at
//! equilibrium); for bob j,k: mass `m`, length `L`, hinge at `x0 e_x + e`
//! (`x0`, `L` and their rates from the mass schedule; `e` the structure's
//! elastic displacement at the hinge, zero for a rigid vehicle), unit
//! vector hinge → bob `l̂ = (−cos ψ_y cos ψ_z, sin ψ_y, cos ψ_y sin ψ_z)`,
//! swing `d = L l̂ + L e_x` (zero when hanging), hanging position
//! `r0 = (x0 − L) e_x + e`, bob `b = r0 + d`. With `a_B = V̇ + ω × V` the
//! acceleration of the origin:
//!
//! * `a_0 = a_B + ω̇ × r0 + ω × (ω × r0) + 2 ω × ṙ0 + r̈0`: the acceleration
//!   of the hanging position (moving along x as the tank drains);
//! * `a_s = ω̇ × d + ω × (ω × d) + 2 ω × ḋ + d̈`: the swing's share, so that
//!   the bob's acceleration is `a = a_0 + a_s`.
//!
//! The rod (massless) pulls the bob with `R = T l̂ + R_⊥`: the tension
//! `T = m (a − g) · l̂` and the damper's force `R_⊥ = −c ψ̇_z b_z/|b_z|² −
//! c ψ̇_y b_y/|b_y|²` (`b_z`, `b_y` = ∂b/∂ψ: the rotary dashpot's generalized
//! force `−c ψ̇`); with the pendulums locked the lock transmits everything,
//! `R = m (a − g)`. The three quantities, N m, summed over the bobs:
//!
//! * **hinge load** `M_h = −Σ b × R`: the moment of the hinge force `−R`
//!   about the origin plus the dashpot's couple `−l × R`;
//! * **frozen-liquid reaction** `M_f = Σ r0 × m (g − a_0)`: what the same
//!   masses would exert held at their hanging positions (it exists with or
//!   without sloshing: a lateral acceleration of the vehicle loads the tank
//!   through it);
//! * **sloshing part** `M_s = Σ m [d × (g − a) − r0 × a_s]`: the slosh terms
//!   of the moment equation with the system inertia including the bobs.
//!   To first order in the angles it is the paper's Eq. (18) slosh terms
//!   (corrected, `docs/errata.md`), e.g. in pitch
//!   `M_s,y = Σ m L [ψ_z (g_x − u̇ − q w) + (x0 − L) ψ̈_z] + …`, and
//!   Eq. (30)'s `(u̇ + g) Σ m L ψ − Σ m L (x0 − L) ψ̈` in the planar case.
//!
//! `M_h = M_f + M_s` whenever the bob obeys its pendulum equation (Newton's
//! law with the tension and the dashpot): the identity checks the dynamics,
//! it is not built in. The hinge force `F_h = −Σ R` is the lateral load on
//! the tanks.

use eom_tape::trig::{cos, sin};
use nalgebra::Vector3;

/// A value with its first and second time derivative.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Rates {
    /// Value.
    pub value: f64,
    /// First derivative.
    pub rate: f64,
    /// Second derivative.
    pub rate2: f64,
}

/// One pendulum's state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Bob {
    /// Mass, kg.
    pub mass: f64,
    /// Length L, m.
    pub length: Rates,
    /// Hinge position x0, m.
    pub hinge: Rates,
    /// Dashpot constant c, N m s/rad.
    pub damping: f64,
    /// ψ_z (pitch plane), rad, with its rate and acceleration.
    pub psi_z: Rates,
    /// ψ_y (yaw plane), rad, with its rate and acceleration.
    pub psi_y: Rates,
    /// The structure's elastic displacement at the hinge `e`, m, its rate
    /// and acceleration (body-axes components).
    pub elastic: [Vector3<f64>; 3],
}

/// The rigid motion of the body axes and gravity, in body axes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BodyMotion {
    /// Velocity of the origin V, m/s.
    pub velocity: Vector3<f64>,
    /// Angular velocity ω, rad/s.
    pub omega: Vector3<f64>,
    /// V̇ (body-axes rate), m/s².
    pub velocity_rate: Vector3<f64>,
    /// ω̇, rad/s².
    pub omega_rate: Vector3<f64>,
    /// Gravity g, m/s².
    pub gravity: Vector3<f64>,
}

/// The slosh loads on the structure (see the module documentation).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SloshLoads {
    /// Hinge force on the structure F_h, N.
    pub hinge_force: Vector3<f64>,
    /// Hinge load M_h, N m.
    pub hinge_moment: Vector3<f64>,
    /// Frozen-liquid reaction M_f, N m.
    pub frozen_moment: Vector3<f64>,
    /// Sloshing part M_s, N m.
    pub sloshing_moment: Vector3<f64>,
}

/// The loads of `bobs` on a body in motion `body`; `locked`: the
/// pendulums are locked (the lock carries the whole force).
pub fn loads(bobs: impl IntoIterator<Item = Bob>, body: &BodyMotion, locked: bool) -> SloshLoads {
    let ex = Vector3::x();
    let om = body.omega;
    let a_b = body.velocity_rate + om.cross(&body.velocity);
    let mut out = SloshLoads::default();
    for b in bobs {
        let (len, x0) = (b.length, b.hinge);
        let (z, y) = (b.psi_z, b.psi_y);
        // the model's sine and cosine (eom_tape::trig), as its equations
        let (sz, cz) = (sin(z.value), cos(z.value));
        let (sy, cy) = (sin(y.value), cos(y.value));
        let lhat = Vector3::new(-cy * cz, sy, cy * sz);
        let dz = Vector3::new(cy * sz, 0.0, cy * cz); // ∂l̂/∂ψ_z
        let dy = Vector3::new(sy * cz, cy, -sy * sz); // ∂l̂/∂ψ_y
        let dzz = Vector3::new(cy * cz, 0.0, -cy * sz);
        let dzy = Vector3::new(-sy * sz, 0.0, -sy * cz);
        let dyy = Vector3::new(cy * cz, -sy, -cy * sz);
        let lhat_rate = dz * z.rate + dy * y.rate;
        let lhat_rate2 = dz * z.rate2
            + dy * y.rate2
            + dzz * (z.rate * z.rate)
            + dzy * (2.0 * z.rate * y.rate)
            + dyy * (y.rate * y.rate);
        let d = (lhat + ex) * len.value;
        let d_rate = (lhat + ex) * len.rate + lhat_rate * len.value;
        let d_rate2 = (lhat + ex) * len.rate2 + lhat_rate * (2.0 * len.rate) + lhat_rate2 * len.value;
        let [e, e_rate, e_rate2] = b.elastic;
        let r0 = ex * (x0.value - len.value) + e;
        let r0_rate = ex * (x0.rate - len.rate) + e_rate;
        let r0_rate2 = ex * (x0.rate2 - len.rate2) + e_rate2;
        let a0 = a_b + body.omega_rate.cross(&r0) + om.cross(&om.cross(&r0)) + 2.0 * om.cross(&r0_rate) + r0_rate2;
        let a_s = body.omega_rate.cross(&d) + om.cross(&om.cross(&d)) + 2.0 * om.cross(&d_rate) + d_rate2;
        let a = a0 + a_s;
        let g = body.gravity;
        let m = b.mass;
        let rod = if locked {
            m * (a - g)
        } else {
            let (bz, by) = (dz * len.value, dy * len.value);
            let tension = m * (a - g).dot(&lhat);
            lhat * tension
                - bz * (b.damping * z.rate / bz.norm_squared())
                - by * (b.damping * y.rate / by.norm_squared())
        };
        let bob = r0 + d;
        out.hinge_force -= rod;
        out.hinge_moment -= bob.cross(&rod);
        out.frozen_moment += r0.cross(&(m * (g - a0)));
        out.sloshing_moment += m * (d.cross(&(g - a)) - r0.cross(&a_s));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pendulum in a vertically accelerating, non-rotating body, pulled
    /// by its tension alone (undamped), swung to ψ_z with the acceleration
    /// its own equation gives: the hinge load is the frozen reaction plus
    /// the sloshing part, and the sloshing part is the planar pendulum's
    /// reaction `m L [ψ (g_x − u̇) + (x0 − L) ψ̈]` to first order.
    #[test]
    fn planar_pendulum_by_hand() {
        let (m, len, x0, ud, gx) = (300.0, 0.35, 5.0, 3.0, -9.8);
        let psi: f64 = 0.01;
        // pendulum equation in the planar case: L ψ̈ + (u̇ − g_x) sin ψ = 0
        let psidd = -(ud - gx) * psi.sin() / len;
        let body = BodyMotion {
            velocity_rate: Vector3::new(ud, 0.0, 0.0),
            gravity: Vector3::new(gx, 0.0, 0.0),
            ..Default::default()
        };
        let bob = Bob {
            mass: m,
            length: Rates { value: len, ..Default::default() },
            hinge: Rates { value: x0, ..Default::default() },
            psi_z: Rates { value: psi, rate: 0.0, rate2: psidd },
            ..Default::default()
        };
        let l = loads([bob], &body, false);
        let sum = l.frozen_moment + l.sloshing_moment;
        assert!((l.hinge_moment - sum).norm() < 1e-9 * l.hinge_moment.norm(), "{:?} {sum:?}", l.hinge_moment);
        // frozen: nothing lateral, so no moment
        assert!(l.frozen_moment.norm() < 1e-12);
        let first_order = m * len * (psi * (gx - ud) + (x0 - len) * psidd);
        assert!((l.sloshing_moment.y - first_order).abs() < 2.0 * psi * first_order.abs(), "{}", l.sloshing_moment.y);
        // the hinge pulls the tank toward the bob's side, aft of the origin…
        assert!(l.hinge_force.z > 0.0);
    }

    /// A lateral acceleration with the liquid locked: the whole load is the
    /// frozen reaction, `−m (x0 − L) a_z` in pitch for a bob at x0 − L.
    #[test]
    fn locked_liquid_under_lateral_acceleration() {
        let (m, len, x0) = (500.0, 0.3, -2.0);
        let body = BodyMotion { velocity_rate: Vector3::new(0.0, 0.0, 1.5), ..Default::default() };
        let bob = Bob {
            mass: m,
            length: Rates { value: len, ..Default::default() },
            hinge: Rates { value: x0, ..Default::default() },
            ..Default::default()
        };
        let l = loads([bob], &body, true);
        // r0 × m(−a): (x0 − L) e_x × (0, 0, −m a_z) = (0, m a_z (x0 − L), 0)
        assert!((l.frozen_moment.y - m * 1.5 * (x0 - len)).abs() < 1e-9);
        assert_eq!(l.sloshing_moment, Vector3::zeros());
        assert!((l.hinge_moment - l.frozen_moment).norm() < 1e-9);
        assert!((l.hinge_force.z + m * 1.5).abs() < 1e-9);
    }
}
