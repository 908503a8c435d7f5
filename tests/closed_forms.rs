//! Derived equations against closed forms derived by hand, written out here.
//! Each model is evaluated at random states; `M` and `f` must match the
//! hand derivation to rounding.

use crate::common::*;

const TOL: f64 = 1e-12;

#[test]
fn simple_pendulum() {
    // T = ½ m L² θ̇², U = −m g L cos θ  ⇒  m L² θ̈ = −m g L sin θ
    let it = load_text(
        "model Pendulum { parameters { m, L, g } coordinates { th }
           let bob = vec(L*sin(th), -L*cos(th), 0);
           kinetic = 1/2*m*norm2(der(bob)); potential = m*g*bob.y; }",
    );
    let mut rng = Rng::new(1);
    for _ in 0..20 {
        let pt = random_point(&it, &mut rng);
        let (m, l, g, th) = (val(&it, &pt, "m"), val(&it, &pt, "L"), val(&it, &pt, "g"), val(&it, &pt, "th"));
        let ev = eval(&it, &pt);
        close(ev.mass[(0, 0)], m * l * l, TOL, "M");
        close(ev.forces[0], -m * g * l * th.sin(), TOL, "f");
    }
}

#[test]
fn double_pendulum() {
    // M11 = (m1+m2) l1², M12 = m2 l1 l2 cos(θ1−θ2), M22 = m2 l2²
    // f1 = −m2 l1 l2 θ̇2² sin(θ1−θ2) − (m1+m2) g l1 sin θ1
    // f2 =  m2 l1 l2 θ̇1² sin(θ1−θ2) − m2 g l2 sin θ2
    let it = load("models/examples/double_pendulum.eom");
    let mut rng = Rng::new(2);
    for _ in 0..20 {
        let pt = random_point(&it, &mut rng);
        let v = |n: &str| val(&it, &pt, n);
        let (m1, m2, l1, l2, g) = (v("m1"), v("m2"), v("l1"), v("l2"), v("g"));
        let (t1, t2, w1, w2) = (v("th1"), v("th2"), v("der(th1)"), v("der(th2)"));
        let ev = eval(&it, &pt);
        close(ev.mass[(0, 0)], (m1 + m2) * l1 * l1, TOL, "M11");
        close(ev.mass[(0, 1)], m2 * l1 * l2 * (t1 - t2).cos(), TOL, "M12");
        close(ev.mass[(1, 0)], m2 * l1 * l2 * (t1 - t2).cos(), TOL, "M21");
        close(ev.mass[(1, 1)], m2 * l2 * l2, TOL, "M22");
        close(ev.forces[0], -m2 * l1 * l2 * w2 * w2 * (t1 - t2).sin() - (m1 + m2) * g * l1 * t1.sin(), TOL, "f1");
        close(ev.forces[1], m2 * l1 * l2 * w1 * w1 * (t1 - t2).sin() - m2 * g * l2 * t2.sin(), TOL, "f2");
    }
}

#[test]
fn cart_pole_with_damping() {
    // M = [[mc+mp, mp l cos θ], [mp l cos θ, mp l²]]
    // f_x = F − c_cart ẋ + mp l θ̇² sin θ,  f_θ = −c_pivot θ̇ − mp g l sin θ
    let it = load("models/examples/cart_pole.eom");
    let mut rng = Rng::new(3);
    for _ in 0..20 {
        let pt = random_point(&it, &mut rng);
        let v = |n: &str| val(&it, &pt, n);
        let (mc, mp, l, g, cc, cp, f) = (v("mc"), v("mp"), v("l"), v("g"), v("c_cart"), v("c_pivot"), v("F"));
        let (th, xd, thd) = (v("th"), v("der(x)"), v("der(th)"));
        let ev = eval(&it, &pt);
        close(ev.mass[(0, 0)], mc + mp, TOL, "Mxx");
        close(ev.mass[(0, 1)], mp * l * th.cos(), TOL, "Mxθ");
        close(ev.mass[(1, 1)], mp * l * l, TOL, "Mθθ");
        close(ev.forces[0], f - cc * xd + mp * l * thd * thd * th.sin(), TOL, "f_x");
        close(ev.forces[1], -cp * thd - mp * g * l * th.sin(), TOL, "f_θ");
        close(ev.energy.dissipation, 0.5 * cc * xd * xd + 0.5 * cp * thd * thd, TOL, "D");
    }
}

#[test]
fn reel_pendulum() {
    // m L² θ̈ + 2 m L L̇ θ̇ + m g L sin θ = 0 (the comment of the example file)
    let it = load("models/examples/reel_pendulum.eom");
    let mut rng = Rng::new(4);
    for _ in 0..20 {
        let pt = random_point(&it, &mut rng);
        let v = |n: &str| val(&it, &pt, n);
        let (m, g, l, ld, th, thd) = (v("m"), v("g"), v("L"), v("der(L)"), v("th"), v("der(th)"));
        let ev = eval(&it, &pt);
        close(ev.mass[(0, 0)], m * l * l, TOL, "M");
        close(ev.forces[0], -2.0 * m * l * ld * thd - m * g * l * th.sin(), TOL, "f");
        // T = ½ m (L̇² + L² θ̇²) includes the reeling speed.
        close(ev.energy.kinetic, 0.5 * m * (ld * ld + l * l * thd * thd), TOL, "T");
    }
}

/// Slosh cart with n modes: bob_k = (x + L_k sin ψ_k, h_k − L_k cos ψ_k).
/// M_xx = m0 + Σ m_k, M_xψk = m_k L_k cos ψ_k, M_ψkψk = m_k L_k², M_ψjψk = 0,
/// f_x = F + Σ m_k L_k ψ̇_k² sin ψ_k, f_ψk = −c_k ψ̇_k − m_k g L_k sin ψ_k.
fn check_slosh_cart(it: &eom::interp::Interpreter, n: usize, seed: u64) {
    let mut rng = Rng::new(seed);
    for _ in 0..20 {
        let pt = random_point(it, &mut rng);
        let v = |s: &str| val(it, &pt, s);
        let k = |s: &str, i: usize| val(it, &pt, &format!("{s}[{i}]"));
        let ev = eval(it, &pt);
        let mut mxx = v("m0");
        let mut fx = v("F");
        for i in 0..n {
            let (m, l, c, psi, psid) = (k("m", i), k("L", i), k("c", i), k("psi", i), v(&format!("der(psi[{i}])")));
            mxx += m;
            fx += m * l * psid * psid * psi.sin();
            close(ev.mass[(0, 1 + i)], m * l * psi.cos(), TOL, "M_xψ");
            close(ev.mass[(1 + i, 1 + i)], m * l * l, TOL, "M_ψψ");
            for j in 0..n {
                if j != i {
                    assert_eq!(ev.mass[(1 + i, 1 + j)], 0.0, "pendulums do not couple directly");
                }
            }
            close(ev.forces[1 + i], -c * psid - m * v("g") * l * psi.sin(), TOL, "f_ψ");
        }
        close(ev.mass[(0, 0)], mxx, TOL, "M_xx");
        close(ev.forces[0], fx, TOL, "f_x");
    }
}

#[test]
fn slosh_cart_three_modes() {
    let it = load("models/examples/slosh_cart.eom");
    assert_eq!(it.eq.nv(), 4);
    check_slosh_cart(&it, 3, 5);
}

#[test]
fn slosh_cart_one_mode_by_editing_the_range_only() {
    let src = std::fs::read_to_string(model_path("models/examples/slosh_cart.eom")).unwrap_or_default();
    let one = src.replace("index k in 0..3;", "index k in 0..1;");
    assert_ne!(one, src, "the example declares k in 0..3");
    let it = load_text(&one);
    assert_eq!(it.eq.nv(), 2);
    check_slosh_cart(&it, 1, 6);
}

/// A pendulum hanging from a support that moves horizontally, x0(t):
/// bob = (x0 + L sin θ, −L cos θ) ⇒ m L² θ̈ + m L cos θ ẍ0 + m g L sin θ = 0,
/// so M = m L² and f = −m L cos θ ẍ0 − m g L sin θ.
const MOVING_SUPPORT: &str = "model Support {
    parameters { m, L, g, x0(t, 2) }
    coordinates { th }
    let bob = vec(x0 + L*sin(th), -L*cos(th), 0);
    kinetic = 1/2*m*norm2(der(bob));
    potential = m*g*bob.y;
}";

#[test]
fn prescribed_support_motion_through_a_second_rate() {
    let it = load_text(MOVING_SUPPORT);
    let mut rng = Rng::new(8);
    for _ in 0..20 {
        let pt = random_point(&it, &mut rng);
        let v = |n: &str| val(&it, &pt, n);
        let (m, l, g, th, x0dd) = (v("m"), v("L"), v("g"), v("th"), v("der(der(x0))"));
        let ev = eval(&it, &pt);
        close(ev.mass[(0, 0)], m * l * l, TOL, "M");
        close(ev.forces[0], -m * l * th.cos() * x0dd - m * g * l * th.sin(), TOL, "f");
    }
}

#[test]
fn an_undeclared_second_rate_is_an_error_naming_the_parameter() {
    let src = MOVING_SUPPORT.replace("x0(t, 2)", "x0(t)");
    let e = eom::interp::Interpreter::from_text(&src).err().map(|e| e.to_string()).unwrap_or_default();
    assert!(e.contains("need rate 2 of parameter `x0`") && e.contains("`x0(t, 2)`"), "{e}");
    assert!(e.starts_with("2:27:"), "points at the declaration: {e}");
}

#[test]
fn explicit_time_in_a_prescribed_motion() {
    // The same support written with t: x0 = A sin(Ω t), ẍ0 = −A Ω² sin(Ω t).
    let it = load_text(
        "model Shaken { parameters { m, L, g, A, W } coordinates { th }
           let bob = vec(A*sin(W*t) + L*sin(th), -L*cos(th), 0);
           kinetic = 1/2*m*norm2(der(bob)); potential = m*g*bob.y; }",
    );
    let mut rng = Rng::new(9);
    for _ in 0..20 {
        let pt = random_point(&it, &mut rng);
        let v = |n: &str| val(&it, &pt, n);
        let (m, l, g, a, w, th, t) = (v("m"), v("L"), v("g"), v("A"), v("W"), v("th"), pt.t);
        let x0dd = -a * w * w * (w * t).sin();
        let ev = eval(&it, &pt);
        close(ev.mass[(0, 0)], m * l * l, TOL, "M");
        close(ev.forces[0], -m * l * th.cos() * x0dd - m * g * l * th.sin(), TOL, "f");
    }
}
