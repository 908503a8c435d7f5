//! (e) The stability machinery on a model with a known answer: the cart
//! pendulum (models/examples/cart_pole.eom) hanging in the specific force g
//! (gravity, or the axial acceleration of a thrusting vehicle), its cart
//! under PD position control F = −k_p x − k_d ẋ. Hand derivation, small
//! angles about the hanging equilibrium:
//!
//! ```text
//! (m_c + m_p) ẍ + m_p l θ̈ + c_c ẋ = F
//! m_p l ẍ + m_p l² θ̈ + c_p θ̇ + m_p g l θ = 0
//! ```
//!
//! so the closed loop's characteristic polynomial is
//! `[(m_c+m_p) s² + (c_c+k_d) s + k_p][m_p l² s² + c_p s + m_p g l] − m_p² l² s⁴`
//! and the loop broken at the force is `L(s) = (k_p + k_d s) X/F` with
//! `X/F = (m_p l² s² + c_p s + m_p g l) / D₀(s)`,
//! `D₀ = [(m_c+m_p) s² + c_c s][m_p l² s² + c_p s + m_p g l] − m_p² l² s⁴`.

use eom::studies::stability::modes::eigen;
use eom::studies::stability::plane::{Group, Plane, PlaneSystem};
use eom::studies::stability::response::{LoopTransfer, grid, margins, response};
use nalgebra::{Complex, DMatrix, DVector, RowDVector, SVector};

mod m {
    eom::model!(file = "models/examples/cart_pole.eom", linearize);
}
use m::{CartPole, CartPoleInputs, CartPoleParameters, CartPoleRates};

const MC: f64 = 2.0;
const MP: f64 = 0.5;
const L: f64 = 0.8;
const G: f64 = 19.6; // twice gravity: an accelerating cart
const CC: f64 = 0.3;
const CP: f64 = 0.02;
const KP: f64 = 12.0;
const KD: f64 = 6.0;

/// The plane system of the PD-controlled cart pendulum from the model's own
/// linearization (state x, th, der(x), der(th)).
fn system() -> PlaneSystem {
    let p = CartPoleParameters { mc: MC, mp: MP, l: L, g: G, c_cart: CC, c_pivot: CP };
    let (a, b) = CartPole::linearize(
        0.0,
        &SVector::<f64, 2>::zeros(),
        &SVector::<f64, 2>::zeros(),
        &p,
        &CartPoleRates {},
        &CartPoleInputs { F: 0.0 },
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let broken = DMatrix::from_fn(4, 4, |i, j| a[(i, j)]);
    let input = DVector::from_fn(4, |i, _| b[(i, 0)]);
    let output = RowDVector::from_vec(vec![-KP, 0.0, -KD, 0.0]);
    let closed = &broken + &input * &output;
    PlaneSystem {
        plane: Plane::Pitch,
        names: vec!["x".into(), "th".into(), "der(x)".into(), "der(th)".into()],
        groups: vec![
            Group { name: "rigid".into(), states: vec![0, 2] },
            Group { name: "slosh 0 0".into(), states: vec![1, 3] },
        ],
        closed,
        broken,
        input,
        output,
        embed: DMatrix::identity(4, 4),
        controller: usize::MAX,
    }
}

fn poly(c: &[f64], s: Complex<f64>) -> Complex<f64> {
    c.iter().fold(Complex::new(0.0, 0.0), |acc, &k| acc * s + k)
}

fn mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    out
}

#[test]
fn closed_loop_eigenvalues_are_the_roots_of_the_hand_polynomial() {
    let sys = system();
    let cart = [MC + MP, CC + KD, KP];
    let pend = [MP * L * L, CP, MP * G * L];
    let mut c = mul(&cart, &pend);
    c[0] -= MP * MP * L * L; // − m_p² l² s⁴
    let modes = eigen(&sys.closed, &sys.groups, "pitch", None).unwrap_or_else(|e| panic!("{e}"));
    let scale = c.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for md in &modes {
        let r = poly(&c, md.eigenvalue).norm();
        assert!(r < 1e-10 * scale * (1.0 + md.eigenvalue.norm()).powi(4), "{:?}: residual {r}", md.eigenvalue);
        // and its conjugate is a root too
        assert!(poly(&c, md.eigenvalue.conj()).norm() < 1e-10 * scale * (1.0 + md.eigenvalue.norm()).powi(4));
    }
    assert_eq!(modes.iter().map(|m| if m.eigenvalue.im > 0.0 { 2 } else { 1 }).sum::<usize>(), 4);
    // labels: the mode near the pendulum's frequency √(g/l)·√(1 + m_p/m_c)
    // (the cart-coupled pendulum) is dominated by the angle
    let wp = (G / L * (1.0 + MP / MC)).sqrt();
    let pend_mode = modes
        .iter()
        .min_by(|a, b| (a.eigenvalue.im - wp).abs().total_cmp(&(b.eigenvalue.im - wp).abs()))
        .unwrap_or_else(|| panic!("no modes"));
    assert_eq!(pend_mode.label, "slosh 0 0 pitch", "{modes:?}");
}

#[test]
fn loop_transfer_and_margins_match_the_hand_transfer_function() {
    let sys = system();
    let pend = [MP * L * L, CP, MP * G * L];
    let mut d0 = mul(&[MC + MP, CC, 0.0], &pend);
    d0[0] -= MP * MP * L * L;
    let hand = |f: f64| {
        let s = Complex::new(0.0, 2.0 * std::f64::consts::PI * f);
        (Complex::new(KP, 0.0) + s * KD) * poly(&pend, s) / poly(&d0, s)
    };
    let l = LoopTransfer::new(&sys).unwrap_or_else(|e| panic!("{e}"));
    for f in grid(0.01, 10.0, 37) {
        let (a, b) = (l.at(f), hand(f));
        assert!((a - b).norm() < 1e-9 * b.norm(), "f {f}: {a} against {b}");
    }
    // the gain crossover and phase margin, by bisection on the hand |L|
    let freqs = grid(0.01, 10.0, 800);
    let r = response(&l, &freqs);
    let m = margins(&l, &r, &[]);
    let (mut lo, mut hi) = (0.01f64, 10.0f64);
    // |L| falls through 1 once here (PD on a double integrator with a notch)
    for _ in 0..100 {
        let mid = (lo * hi).sqrt();
        if hand(mid).norm() > 1.0 { lo = mid } else { hi = mid }
    }
    let fc = (lo * hi).sqrt();
    let pm = 180.0 + hand(fc).arg().to_degrees();
    let pm = (pm + 180.0).rem_euclid(360.0) - 180.0;
    let (got_fc, got_pm) = (m.crossover_hz.unwrap_or(f64::NAN), m.phase_margin_deg.unwrap_or(f64::NAN));
    assert!((got_fc - fc).abs() < 1e-9 * fc, "crossover {got_fc} against {fc}");
    assert!((got_pm - pm).abs() < 1e-6, "phase margin {got_pm} against {pm}");
}
