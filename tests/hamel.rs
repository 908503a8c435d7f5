//! The Boltzmann–Hamel equations against independent derivations: the
//! Newton–Euler equations of a rigid body, the same body by plain Lagrange
//! in Euler angles, and a planar body with a pendulum by Newton–Euler.

use crate::common::*;
use eom::interp::Interpreter;
use eom::state::Point;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// Accelerations `M⁻¹ f` of the interpreter at a point.
fn accelerations(it: &Interpreter, pt: &Point) -> DVector<f64> {
    let ev = eval(it, pt);
    eom::runtime::solve_spd(ev.mass, &ev.forces).unwrap_or_else(|e| panic!("{e}"))
}

/// A random rigid-body point with a physical inertia tensor.
fn rigid_point(it: &Interpreter, rng: &mut Rng) -> Point {
    let mut pt = unit_quaternions(it, random_point(it, rng));
    let ixz = it.eq.pool().find_symbol("Ixz").map(|s| s.0 as usize).unwrap_or(0);
    pt.values[ixz] *= 0.2;
    pt
}

/// Newton–Euler in body axes: m(V̇ + ω×V) = F + m C (0,0,g) and
/// I ω̇ + ω×(I ω) = M, with I = [[Ixx,0,−Ixz],[0,Iyy,0],[−Ixz,0,Izz]].
fn newton_euler(it: &Interpreter, pt: &Point, c: &Matrix3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let v = |n: &str| val(it, pt, n);
    let (m, g) = (v("m"), v("g"));
    let inertia = Matrix3::new(v("Ixx"), 0.0, -v("Ixz"), 0.0, v("Iyy"), 0.0, -v("Ixz"), 0.0, v("Izz"));
    let vel = Vector3::new(v("u"), v("v"), v("w"));
    let om = Vector3::new(v("p"), v("q"), v("r"));
    let f = Vector3::new(v("Fx"), v("Fy"), v("Fz"));
    let mo = Vector3::new(v("Mx"), v("My"), v("Mz"));
    let gb = c * Vector3::new(0.0, 0.0, g);
    let vdot = f / m + gb - om.cross(&vel);
    let wdot = inertia.try_inverse().unwrap_or_else(Matrix3::zeros) * (mo - om.cross(&(inertia * om)));
    (vdot, wdot)
}

#[test]
fn euler_angle_rigid_body_is_newton_euler() {
    let it = load("models/examples/rigid_body.eom");
    let mut rng = Rng::new(21);
    for _ in 0..30 {
        let pt = rigid_point(&it, &mut rng);
        let v = |n: &str| val(&it, &pt, n);
        let c = dcm_euler(v("phi"), v("theta"), v("psi"));
        let (vdot, wdot) = newton_euler(&it, &pt, &c);
        let a = accelerations(&it, &pt);
        for k in 0..3 {
            close(a[k], vdot[k], 1e-12, "V̇");
            close(a[3 + k], wdot[k], 1e-12, "ω̇");
        }
        // Kinematics: der(r) = Cᵀ V; Euler rates (Stevens & Lewis eq. 1.3-22).
        let ev = eval(&it, &pt);
        let rdot = c.transpose() * Vector3::new(v("u"), v("v"), v("w"));
        let (sf, cf, tt, ct) = (v("phi").sin(), v("phi").cos(), v("theta").tan(), v("theta").cos());
        let (p, q, r) = (v("p"), v("q"), v("r"));
        let euler = [p + (q * sf + r * cf) * tt, q * cf - r * sf, (q * sf + r * cf) / ct];
        for k in 0..3 {
            close(ev.rates[k], rdot[k], 1e-12, "der(r)");
            close(ev.rates[3 + k], euler[k], 1e-12, "Euler rates");
        }
    }
}

#[test]
fn quaternion_rigid_body_is_newton_euler() {
    let it = load("models/examples/rigid_body_quat.eom");
    assert_eq!(it.eq.norm_groups, vec![vec![3, 4, 5, 6]], "the quaternion is a unit-norm group");
    let mut rng = Rng::new(22);
    for _ in 0..30 {
        let pt = rigid_point(&it, &mut rng);
        let v = |n: &str| val(&it, &pt, n);
        let c = dcm_quat(&[v("e0"), v("e1"), v("e2"), v("e3")]);
        let (vdot, wdot) = newton_euler(&it, &pt, &c);
        let a = accelerations(&it, &pt);
        for k in 0..3 {
            close(a[k], vdot[k], 1e-12, "V̇");
            close(a[3 + k], wdot[k], 1e-12, "ω̇");
        }
    }
}

/// `ω(Θ, Θ̇)` and its time derivative for 3-2-1 Euler angles, written out.
fn body_rates(th: [f64; 3], thd: [f64; 3], thdd: [f64; 3]) -> (Vector3<f64>, Vector3<f64>) {
    let [phi, theta, _] = th;
    let [fd, td, sd] = thd;
    let [fdd, tdd, sdd] = thdd;
    let (sf, cf, st, ct) = (phi.sin(), phi.cos(), theta.sin(), theta.cos());
    let w = Vector3::new(fd - sd * st, td * cf + sd * sf * ct, -td * sf + sd * cf * ct);
    let wd = Vector3::new(
        fdd - sdd * st - sd * td * ct,
        tdd * cf - td * fd * sf + sdd * sf * ct + sd * (fd * cf * ct - td * sf * st),
        -tdd * sf - td * fd * cf + sdd * cf * ct + sd * (-fd * sf * ct - td * cf * st),
    );
    (w, wd)
}

#[test]
fn two_derivations_agree_lagrange_in_euler_angles_and_hamel_in_body_axes() {
    let hamel = load("models/examples/rigid_body.eom");
    let lagrange = load("models/bodies/rigid_body_lagrange.eom");
    let mut rng = Rng::new(23);
    for _ in 0..30 {
        let pt = rigid_point(&hamel, &mut rng);
        let v = |n: &str| val(&hamel, &pt, n);
        // The same physical state for the Lagrange model: Θ̇ and ṙ from the kinematics.
        let ev = eval(&hamel, &pt);
        let mut lp = Point { values: vec![0.0; lagrange.eq.pool().symbols().len()], t: pt.t };
        for s in lagrange.eq.pool().symbols() {
            let name = s.name.as_str();
            let value = match name {
                "der(xn)" => ev.rates[0],
                "der(yn)" => ev.rates[1],
                "der(zn)" => ev.rates[2],
                "der(phi)" => ev.rates[3],
                "der(theta)" => ev.rates[4],
                "der(psi)" => ev.rates[5],
                _ => v(name),
            };
            let id = lagrange.eq.pool().find_symbol(name).map(|s| s.0 as usize).unwrap_or(0);
            lp.values[id] = value;
        }
        let la = accelerations(&lagrange, &lp);
        // Transform to body axes: V̇ = C r̈ − ω×V, ω̇ = d/dt ω(Θ, Θ̇).
        let th = [v("phi"), v("theta"), v("psi")];
        let c = dcm_euler(th[0], th[1], th[2]);
        let vel = Vector3::new(v("u"), v("v"), v("w"));
        let (om, omd) = body_rates(th, [ev.rates[3], ev.rates[4], ev.rates[5]], [la[3], la[4], la[5]]);
        let vdot = c * Vector3::new(la[0], la[1], la[2]) - om.cross(&vel);
        let ha = accelerations(&hamel, &pt);
        for k in 0..3 {
            close(om[k], [v("p"), v("q"), v("r")][k], 1e-12, "ω round trip");
            close(ha[k], vdot[k], 1e-10, "V̇: Hamel vs Lagrange");
            close(ha[3 + k], omd[k], 1e-10, "ω̇: Hamel vs Lagrange");
        }
    }
}

#[test]
fn planar_body_with_pendulum_is_newton_euler() {
    // Hand derivation (Newton–Euler, body axes x forward, z down, pitch rate q):
    //   body origin acceleration  a = (u̇ + q w, ẇ − q u)
    //   bob at r = (x0 − L cos ψ, L sin ψ) (x, z components), rod ℓ = r − (x0, 0)
    //   a_bob = a + q̇ (r_z, −r_x) − q² r + 2 q (v_z, −v_x) + a_rel,
    //   v_rel = L ψ̇ (sin ψ, cos ψ), a_rel = L ψ̈ (sin ψ, cos ψ) + L ψ̇² (cos ψ, −sin ψ)
    //   g_B = g (−sin θ, cos θ)
    //   (1) m0 a + mp a_bob = F + (m0 + mp) g_B
    //   (2) Iyy q̇ = My − [h × mp (a_bob − g_B)]_y,  h = (x0, 0)
    //   (3) [ℓ × (a_bob − g_B)]_y = 0              (massless rod, free hinge)
    // with [a × b]_y = a_z b_x − a_x b_z. Linear in (u̇, ẇ, q̇, ψ̈): solved here.
    let it = load("models/bodies/planar_pendulum.eom");
    let mut rng = Rng::new(24);
    for _ in 0..30 {
        let pt = random_point(&it, &mut rng);
        let v = |n: &str| val(&it, &pt, n);
        let (m0, iyy, mp, l, x0, g) = (v("m0"), v("Iyy"), v("mp"), v("L"), v("x0"), v("g"));
        let (th, psi, u, w, q, psid) = (v("theta"), v("psi"), v("u"), v("w"), v("q"), v("der(psi)"));
        let (fx, fz, my) = (v("Fx"), v("Fz"), v("My"));
        let cross_y = |a: [f64; 2], b: [f64; 2]| a[1] * b[0] - a[0] * b[1];
        let residual = |acc: [f64; 4]| -> [f64; 4] {
            let [ud, wd, qd, psidd] = acc;
            let a = [ud + q * w, wd - q * u];
            let r = [x0 - l * psi.cos(), l * psi.sin()];
            let vrel = [l * psid * psi.sin(), l * psid * psi.cos()];
            let arel = [
                l * psidd * psi.sin() + l * psid * psid * psi.cos(),
                l * psidd * psi.cos() - l * psid * psid * psi.sin(),
            ];
            let ab = [
                a[0] + qd * r[1] - q * q * r[0] + 2.0 * q * vrel[1] + arel[0],
                a[1] - qd * r[0] - q * q * r[1] - 2.0 * q * vrel[0] + arel[1],
            ];
            let gb = [-g * th.sin(), g * th.cos()];
            let rel = [ab[0] - gb[0], ab[1] - gb[1]];
            [
                m0 * a[0] + mp * ab[0] - fx - (m0 + mp) * gb[0],
                m0 * a[1] + mp * ab[1] - fz - (m0 + mp) * gb[1],
                iyy * qd - my + mp * cross_y([x0, 0.0], rel),
                cross_y([r[0] - x0, r[1]], rel),
            ]
        };
        // The residual is affine in the accelerations: J acc = −residual(0).
        let r0 = residual([0.0; 4]);
        let mut j = DMatrix::zeros(4, 4);
        for k in 0..4 {
            let mut e = [0.0; 4];
            e[k] = 1.0;
            let rk = residual(e);
            for i in 0..4 {
                j[(i, k)] = rk[i] - r0[i];
            }
        }
        let expected = j.lu().solve(&(-DVector::from_row_slice(&r0))).unwrap_or_else(|| DVector::zeros(4));
        let a = accelerations(&it, &pt);
        for k in 0..4 {
            close(a[k], expected[k], 1e-10, &format!("acceleration {k}"));
        }
    }
}

#[test]
fn time_varying_inertia_enters_through_its_rate() {
    // T* = ½ ωᵀ I(t) ω with principal I(t): d/dt(∂T*/∂ω) = I ω̇ + İ ω, so
    // I ω̇ = M − ω×(I ω) − İ ω (the paper's İ terms, Eq. 18).
    let it = load_text(
        "model Draining {
            parameters { Ixx(t), Iyy(t), Izz(t) }
            inputs { Mx, My, Mz }
            coordinates { e0, e1, e2, e3 }
            quasi_velocities { p, q, r }
            kinematics {
                der(e0) = -1/2*(e1*p + e2*q + e3*r);
                der(e1) =  1/2*(e0*p + e2*r - e3*q);
                der(e2) =  1/2*(e0*q + e3*p - e1*r);
                der(e3) =  1/2*(e0*r + e1*q - e2*p);
            }
            kinetic = 1/2*(Ixx*p^2 + Iyy*q^2 + Izz*r^2);
            forces { p: Mx, q: My, r: Mz }
        }",
    );
    let mut rng = Rng::new(25);
    for _ in 0..20 {
        let pt = unit_quaternions(&it, random_point(&it, &mut rng));
        let v = |n: &str| val(&it, &pt, n);
        let i = Vector3::new(v("Ixx"), v("Iyy"), v("Izz"));
        let idot = Vector3::new(v("der(Ixx)"), v("der(Iyy)"), v("der(Izz)"));
        let om = Vector3::new(v("p"), v("q"), v("r"));
        let m = Vector3::new(v("Mx"), v("My"), v("Mz"));
        let expected = m - om.cross(&i.component_mul(&om)) - idot.component_mul(&om);
        let ev = eval(&it, &pt);
        for k in 0..3 {
            close(ev.forces[k], expected[k], 1e-12, "f with İ");
            close(ev.mass[(k, k)], i[k], 1e-12, "M");
        }
    }
}
