//! Truncation of the equations to first order in small quantities, against
//! a linearization done by hand, and the ε² behaviour of what it drops.

use crate::common::*;
use eom_symbolic::algebra::expr::SymKind;
use eom_symbolic::lower::tape::eval_expr;
use eom_symbolic::mechanics::truncate::truncated_equations;

const SMALL: [&str; 4] = ["psi", "w", "q", "theta"];

/// Random values of every symbol of a pool (coordinates and velocities in
/// [−1, 1], parameters and the rest in [0.5, 2]).
fn random_values(pool: &eom_symbolic::algebra::expr::Pool, rng: &mut Rng) -> Vec<f64> {
    pool.symbols()
        .iter()
        .map(|s| match s.kind {
            SymKind::Param(_) => rng.range(0.5, 2.0),
            _ => rng.range(-1.0, 1.0),
        })
        .collect()
}

#[test]
fn planar_pendulum_first_order_equals_the_hand_linearization() {
    // By hand, from Newton–Euler (tests/hamel.rs) to first order in ψ, θ, w, q
    // and their rates (u and u̇ are not small):
    //   a_bob ≈ (u̇, ẇ − q u − q̇ (x0 − L) + L ψ̈),  g_B ≈ g (−θ, 1),  r ≈ (x0 − L, L ψ)
    //   E_u = (m0 + mp)(u̇ + g θ) − Fx
    //   E_w = (m0 + mp)(ẇ − q u − g) + mp (L ψ̈ − q̇ (x0 − L)) − Fz
    //   E_q = Iyy q̇ + mp [L ψ u̇ − (x0 − L)(ẇ − q u − q̇ (x0 − L) + L ψ̈ − g)] − My
    //   E_ψ = mp L [ψ u̇ + ẇ − q u − q̇ (x0 − L) + L ψ̈ − g]
    // (E_q: moment of body and bob about the body's centre of mass; E_ψ: the
    // bob's equation along ∂r/∂ψ ≈ L (ψ, 1).)
    let mut eq = load("models/bodies/planar_pendulum.eom").eq;
    let small: Vec<String> = SMALL.iter().map(|s| s.to_string()).collect();
    let trunc = truncated_equations(&mut eq, &small, 1).unwrap_or_else(|e| panic!("{e}"));
    let pool = eq.pool();
    let id = |n: &str| pool.find_symbol(n).unwrap_or_else(|| panic!("{n}")).0 as usize;
    let mut rng = Rng::new(60);
    for _ in 0..20 {
        let x = random_values(pool, &mut rng);
        let v = |n: &str| x[id(n)];
        let (m0, mp, iyy, l, x0, g) = (v("m0"), v("mp"), v("Iyy"), v("L"), v("x0"), v("g"));
        let (th, psi, u, q) = (v("theta"), v("psi"), v("u"), v("q"));
        let (ud, wd, qd, psidd) = (v("der(u)"), v("der(w)"), v("der(q)"), v("der(der(psi))"));
        let (fx, fz, my) = (v("Fx"), v("Fz"), v("My"));
        let az = wd - q * u - qd * (x0 - l) + l * psidd;
        let expected = [
            (m0 + mp) * (ud + g * th) - fx,
            (m0 + mp) * (wd - q * u - g) + mp * (l * psidd - qd * (x0 - l)) - fz,
            iyy * qd + mp * (l * psi * ud - (x0 - l) * (az - g)) - my,
            mp * l * (psi * ud + az - g),
        ];
        for (r, e) in trunc.iter().zip(expected) {
            // Both are polynomials in the small quantities with the same
            // coefficients iff they agree at random points (Schwartz–Zippel).
            close(eval_expr(pool, *r, &x), e, 1e-12, "truncated equation");
        }
    }
}

#[test]
fn what_truncation_drops_shrinks_as_epsilon_squared() {
    let mut eq = load("models/bodies/planar_pendulum.eom").eq;
    let small: Vec<String> = SMALL.iter().map(|s| s.to_string()).collect();
    let trunc = truncated_equations(&mut eq, &small, 1).unwrap_or_else(|e| panic!("{e}"));
    let nv = eq.nv();
    // The full equations M der(w) − f with the same acceleration symbols.
    let full = full_equations(&mut eq);
    let pool = eq.pool();
    let small_ids: Vec<usize> = ["psi", "der(psi)", "der(der(psi))", "w", "der(w)", "q", "der(q)", "theta"]
        .iter()
        .map(|n| pool.find_symbol(n).unwrap_or_else(|| panic!("{n}")).0 as usize)
        .collect();
    let mut rng = Rng::new(61);
    let base = random_values(pool, &mut rng);
    let gap = |eps: f64| -> f64 {
        let mut x = base.clone();
        for &i in &small_ids {
            x[i] *= eps;
        }
        (0..nv).map(|r| (eval_expr(pool, full[r], &x) - eval_expr(pool, trunc[r], &x)).abs()).fold(0.0, f64::max)
    };
    let gaps: Vec<f64> = [1e-1, 1e-2, 1e-3, 1e-4].iter().map(|&e| gap(e)).collect();
    for w in gaps.windows(2) {
        let slope = (w[0] / w[1]).log10();
        assert!((slope - 2.0).abs() < 0.1, "slope {slope} (gaps {gaps:?})");
    }
}
