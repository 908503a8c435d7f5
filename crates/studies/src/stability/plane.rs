//! The pitch-plane and yaw-plane systems of a linearization.
//!
//! The analysis state of a plane (pitch; yaw in brackets):
//!
//! * rigid: the attitude perturbation `φ_y` (`φ_z`), rad, the small rotation
//!   about body y (z) from the nominal attitude `q₀` (`q = q₀ ⊗ (1, φ/2)`,
//!   body axes), the lateral velocity `w` (`v`), m/s, and the body rate `q`
//!   (`r`), rad/s;
//! * each free pendulum's angle `ψ_z[j,k]` (`ψ_y[j,k]`) and its rate;
//! * each free bending mode's `η_z[b]` (`η_y[b]`) and its rate;
//! * the gimbal angle `δp` (`δy`) and the integrated attitude error.
//!
//! Kept out: position (slowly varying; gravity, air and wind change over
//! kilometres, far slower than the attitude modes), the axial velocity `u`
//! (the speed along the path, changed by thrust over tens of seconds), and
//! roll (uncontrolled, and decoupled at first order about the roll-free
//! nominal of this axisymmetric vehicle: the roll rows and columns of the
//! Jacobian vanish there except through the Earth's rotation). The
//! coupling between the planes is the Earth's rotation (Coriolis) and the
//! nominal pendulum angles, at least four orders of magnitude below the
//! in-plane terms along the paper's flight ([`cross_coupling`]); the planes
//! are analysed apart, which keeps the pitch and yaw modes apart where the
//! axisymmetric vehicle makes them degenerate.
//!
//! With `φ = 2 vec(q₀* ⊗ q)`, `δq = ½ q₀ ⊗ (0, φ)` and `der(φ) = 2 vec(q₀* ⊗
//! der(δq)) − ½ ω₀ × φ`; the last term has no in-plane part.

use super::linearize::Linearization;
use eom_flight::sim::Flight;
use nalgebra::{DMatrix, DVector, Matrix4, RowDVector, Vector4};

/// The attitude plane.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Plane {
    /// Pitch: body x–z plane (rotation about y).
    Pitch,
    /// Yaw: body x–y plane (rotation about z).
    Yaw,
}

impl Plane {
    /// `"pitch"` or `"yaw"`.
    pub fn name(self) -> &'static str {
        match self {
            Plane::Pitch => "pitch",
            Plane::Yaw => "yaw",
        }
    }
}

/// A group of analysis states that one mode label names.
#[derive(Clone, Debug, PartialEq)]
pub struct Group {
    /// `rigid`, `slosh j k`, `bending b`, `actuator`, `controller`.
    pub name: String,
    /// Indices into the plane's states.
    pub states: Vec<usize>,
}

/// One plane's linear system `der(z) = A z`, and its loop broken at the
/// actuator command: `der(z) = A_b z + b δ_in`, `δ_c = c z`.
#[derive(Clone, Debug)]
pub struct PlaneSystem {
    /// The plane.
    pub plane: Plane,
    /// State names (see the module documentation).
    pub names: Vec<String>,
    /// The groups, in a fixed order: rigid, slosh j k, bending b, actuator,
    /// controller (only those with free states).
    pub groups: Vec<Group>,
    /// Closed-loop `A`.
    pub closed: DMatrix<f64>,
    /// Broken-loop `A_b`.
    pub broken: DMatrix<f64>,
    /// `b`.
    pub input: DVector<f64>,
    /// `c`.
    pub output: RowDVector<f64>,
    /// The map of plane states to flight-state perturbations, `δx = E z`
    /// (`nx × n`; the attitude through `δq = ½ q₀ ⊗ (0, φ)`).
    pub embed: DMatrix<f64>,
    /// Index of the integrated attitude error among the states (the
    /// controller, left out of the open loop).
    pub controller: usize,
}

/// Where a plane state sits in the flight state: a component, or the
/// attitude about body axis 1 (y) or 2 (z) through the quaternion.
#[derive(Clone, Copy, Debug)]
enum Slot {
    State(usize),
    Attitude(usize),
}

/// Left-multiplication matrix of a quaternion (scalar first): `a ⊗ b = L(a) b`.
fn left(a: &Vector4<f64>) -> Matrix4<f64> {
    Matrix4::new(a[0], -a[1], -a[2], -a[3], a[1], a[0], -a[3], a[2], a[2], a[3], a[0], -a[1], a[3], -a[2], a[1], a[0])
}

fn slots(flight: &Flight, plane: Plane) -> (Vec<String>, Vec<Slot>, Vec<Group>) {
    let locked = flight.locked();
    let sh = flight.shape();
    let free = |c: usize| !locked[sh.velocity_of(c)];
    let u = sh.u_state();
    let (axis, vel, rate, psi, eta, s) = match plane {
        Plane::Pitch => (1, u + 2, u + 4, sh.psi_z, sh.eta_z, ("theta", "w", "q", "psi_z", "eta_z")),
        Plane::Yaw => (2, u + 1, u + 5, sh.psi_y, sh.eta_y, ("yaw", "v", "r", "psi_y", "eta_y")),
    };
    let k = match plane {
        Plane::Pitch => 0,
        Plane::Yaw => 1,
    };
    let mut names = vec![s.0.to_string(), s.1.to_string(), s.2.to_string()];
    let mut slot = vec![Slot::Attitude(axis), Slot::State(vel), Slot::State(rate)];
    let mut groups = vec![Group { name: "rigid".into(), states: vec![0, 1, 2] }];
    let mut pair = |name: String, label: String, c: usize, names: &mut Vec<String>, slot: &mut Vec<Slot>| {
        let i = names.len();
        names.push(name.clone());
        names.push(format!("der({name})"));
        slot.push(Slot::State(c));
        slot.push(Slot::State(sh.nq + sh.velocity_of(c)));
        groups.push(Group { name: label, states: vec![i, i + 1] });
    };
    for j in 0..sh.tanks {
        for m in 0..sh.modes {
            let c = psi + sh.bob(j, m);
            if free(c) {
                pair(format!("{}[{j},{m}]", s.3), format!("slosh {j} {m}"), c, &mut names, &mut slot);
            }
        }
    }
    for b in 0..sh.bending {
        let c = eta + b;
        if free(c) {
            pair(format!("{}[{b}]", s.4), format!("bending {b}"), c, &mut names, &mut slot);
        }
    }
    let i = names.len();
    names.push(if k == 0 { "delta_p" } else { "delta_y" }.into());
    slot.push(Slot::State(sh.delta_p() + k));
    names.push(if k == 0 { "integral_pitch_error" } else { "integral_yaw_error" }.into());
    slot.push(Slot::State(sh.integral() + k));
    groups.push(Group { name: "actuator".into(), states: vec![i] });
    groups.push(Group { name: "controller".into(), states: vec![i + 1] });
    (names, slot, groups)
}

/// The row and column maps of the plane's states: `z → δx` (`nx × n`) and
/// `δẋ → ż` (`n × nx`).
fn maps(sh: &eom_flight::model::Shape, x: &[f64], slot: &[Slot]) -> (DMatrix<f64>, DMatrix<f64>) {
    let e0 = sh.e0;
    let q0 = Vector4::new(x[e0], x[e0 + 1], x[e0 + 2], x[e0 + 3]).normalize();
    let (lq, lc) = (left(&q0), left(&Vector4::new(q0[0], -q0[1], -q0[2], -q0[3])));
    let n = slot.len();
    let mut e = DMatrix::zeros(sh.nx(), n);
    let mut r = DMatrix::zeros(n, sh.nx());
    for (i, s) in slot.iter().enumerate() {
        match *s {
            Slot::State(c) => {
                e[(c, i)] = 1.0;
                r[(i, c)] = 1.0;
            }
            Slot::Attitude(axis) => {
                for m in 0..4 {
                    e[(e0 + m, i)] = 0.5 * lq[(m, axis + 1)];
                    r[(i, e0 + m)] = 2.0 * lc[(axis + 1, m)];
                }
            }
        }
    }
    (e, r)
}

/// The plane system of `lin` (the linearization of `flight` at state `x`).
pub fn plane_system(lin: &Linearization, flight: &Flight, x: &[f64], plane: Plane) -> PlaneSystem {
    let (names, slot, groups) = slots(flight, plane);
    let (e, r) = maps(flight.shape(), x, &slot);
    let k = if plane == Plane::Pitch { 0 } else { 1 };
    let controller = names.len() - 1;
    PlaneSystem {
        plane,
        closed: &r * &lin.closed * &e,
        broken: &r * &lin.broken * &e,
        input: &r * lin.input.column(k),
        output: lin.output.row(k) * &e,
        embed: e,
        names,
        groups,
        controller,
    }
}

/// Both planes' states together (pitch first, then yaw): the closed-loop
/// matrix with the cross-plane terms kept.
pub fn joint_closed(lin: &Linearization, flight: &Flight, x: &[f64]) -> DMatrix<f64> {
    let (_, mut sp, _) = slots(flight, Plane::Pitch);
    let (_, sy, _) = slots(flight, Plane::Yaw);
    sp.extend(sy);
    let (e, r) = maps(flight.shape(), x, &sp);
    &r * &lin.closed * &e
}

/// The largest entry of the Jacobian coupling the two planes (pitch rows
/// from yaw columns and back), relative to the largest in-plane entry, both
/// in the planes' own units.
pub fn cross_coupling(lin: &Linearization, flight: &Flight, x: &[f64]) -> f64 {
    let (_, sp, _) = slots(flight, Plane::Pitch);
    let (_, sy, _) = slots(flight, Plane::Yaw);
    let (ep, rp) = maps(flight.shape(), x, &sp);
    let (ey, ry) = maps(flight.shape(), x, &sy);
    let inner = (&rp * &lin.closed * &ep).amax().max((&ry * &lin.closed * &ey).amax());
    let cross = (&rp * &lin.closed * &ey).amax().max((&ry * &lin.closed * &ep).amax());
    cross / inner
}
