//! Symbolic Jacobians against central finite differences of the equations,
//! for every example model, interpreted and compiled.

use crate::common::*;
use eom::interp::{Interpreter, Linearizer};
use eom::state::Point;
use nalgebra::{DMatrix, DVector, SVector};

/// F(x, u) = (der q, M⁻¹ f) at a point with the state and inputs replaced.
fn rhs(it: &Interpreter, pt: &Point, x: &[f64], u: &[f64]) -> DVector<f64> {
    let m = &it.eq.model;
    let mut p = pt.clone();
    let state = m.coords.elements.iter().map(|c| c.sym).chain(m.velocities.iter().map(|v| v.sym));
    for (s, v) in state.zip(x) {
        p.values[s.0 as usize] = *v;
    }
    for (e, v) in m.inputs.elements.iter().zip(u) {
        p.values[e.sym.0 as usize] = *v;
    }
    let ev = eval(it, &p);
    let a = eom::runtime::solve_spd(ev.mass, &ev.forces).unwrap_or_else(|e| panic!("{e}"));
    let mut out = ev.rates.as_slice().to_vec();
    out.extend(a.iter());
    DVector::from_vec(out)
}

fn finite_differences(it: &Interpreter, pt: &Point) -> (DMatrix<f64>, DMatrix<f64>) {
    let x0 = pt.state(&it.eq);
    let u0: Vec<f64> = it.eq.model.inputs.elements.iter().map(|e| pt.values[e.sym.0 as usize]).collect();
    let n = x0.len();
    let h = 1e-6;
    let mut a = DMatrix::zeros(n, n);
    for k in 0..n {
        let (mut xp, mut xm) = (x0.clone(), x0.clone());
        xp[k] += h;
        xm[k] -= h;
        a.set_column(k, &((rhs(it, pt, &xp, &u0) - rhs(it, pt, &xm, &u0)) / (2.0 * h)));
    }
    let mut b = DMatrix::zeros(n, u0.len());
    for j in 0..u0.len() {
        let (mut up, mut um) = (u0.clone(), u0.clone());
        up[j] += h;
        um[j] -= h;
        b.set_column(j, &((rhs(it, pt, &x0, &up) - rhs(it, pt, &x0, &um)) / (2.0 * h)));
    }
    (a, b)
}

/// |J − J_fd| ≤ 1e-6 (1 + |J|) entry by entry: central differences with
/// h = 1e-6 are good to about h² f''' + ε f / h ≈ 1e-9 here.
fn assert_jacobian(j: &DMatrix<f64>, fd: &DMatrix<f64>, what: &str) {
    for ((a, b), k) in j.iter().zip(fd.iter()).zip(0..) {
        assert!((a - b).abs() <= 1e-6 * (1.0 + b.abs()), "{what}[{k}]: symbolic {a} vs difference {b}");
    }
}

const MODELS: [&str; 9] = [
    "models/examples/cart_pole.eom",
    "models/examples/double_pendulum.eom",
    "models/examples/reel_pendulum.eom",
    "models/examples/slosh_cart.eom",
    "models/examples/rigid_body.eom",
    "models/examples/rigid_body_quat.eom",
    "models/bodies/planar_pendulum.eom",
    "models/bodies/rigid_body_lagrange.eom",
    "models/chain/chain4.eom",
];

#[test]
fn interpreted_jacobians_match_finite_differences() {
    for (i, file) in MODELS.iter().enumerate() {
        let it = load(file);
        let lin = Linearizer::new(&it.eq);
        let mut rng = Rng::new(40 + i as u64);
        for _ in 0..5 {
            let mut pt = unit_quaternions(&it, random_point(&it, &mut rng));
            if let Some(s) = it.eq.pool().find_symbol("Ixz") {
                pt.values[s.0 as usize] *= 0.2;
            }
            let (a, b) = lin.linearize(&pt.values).unwrap_or_else(|e| panic!("{file}: {e}"));
            let (fa, fb) = finite_differences(&it, &pt);
            assert_jacobian(&a, &fa, &format!("{file} A"));
            assert_jacobian(&b, &fb, &format!("{file} B"));
        }
    }
}

eom::model!(file = "models/examples/cart_pole.eom", linearize);
eom::model!(file = "models/bodies/planar_pendulum.eom", linearize);

#[test]
fn compiled_jacobians_match_finite_differences() {
    let it = load("models/bodies/planar_pendulum.eom");
    let mut rng = Rng::new(50);
    for _ in 0..5 {
        let pt = random_point(&it, &mut rng);
        let (pj, rj, uj, q, w) = struct_values(&it, &pt);
        let p: PlanarPendulumParameters = serde_json::from_value(pj).unwrap_or_else(|e| panic!("{e}"));
        let r: PlanarPendulumRates = serde_json::from_value(rj).unwrap_or_else(|e| panic!("{e}"));
        let u: PlanarPendulumInputs = serde_json::from_value(uj).unwrap_or_else(|e| panic!("{e}"));
        let (a, b) = PlanarPendulum::linearize(
            pt.t,
            &SVector::from_column_slice(&q),
            &SVector::from_column_slice(&w),
            &p,
            &r,
            &u,
        )
        .unwrap_or_else(|e| panic!("{e}"));
        let (fa, fb) = finite_differences(&it, &pt);
        assert_jacobian(&DMatrix::from_column_slice(8, 8, a.as_slice()), &fa, "compiled A");
        assert_jacobian(&DMatrix::from_column_slice(8, 3, b.as_slice()), &fb, "compiled B");
    }
    assert_eq!(PlanarPendulum::INPUTS, ["Fx", "Fz", "My"]);
    assert_eq!(CartPole::NU, 1);
}
