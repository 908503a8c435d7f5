//! The launcher's equations against the paper's Eqs. (17)–(22).
//!
//! `hand` below is an independent first-order derivation of the launcher
//! model's equations (Newton–Euler for the whole system, the Lagrange
//! equation of each pendulum angle and of each bending mode), written out
//! here, not taken from the engine. The generated equations, truncated by the
//! engine to first order in the paper's small quantities (assumption 16: v,
//! p, r and their rates; the slosh angles; the bending coordinates), must
//! equal it coefficient by coefficient, and the full nonlinear equations
//! must differ from it by O(ε²). `printed` is the paper's Eqs. (17)–(22)
//! transcribed as printed; the coefficients in which it differs from `hand`
//! are listed in `PRINTED_DIFFERS`, one errata row each (docs/errata.md).
//!
//! Conventions (models/launcher.eom): body axes x forward, z down, origin at
//! the system centre of mass at equilibrium; bob j,k hinged at x0 on the x
//! axis, hanging aft (−x) with length L, angle ψ_z toward +z (pitch plane),
//! ψ_y toward +y (yaw plane); e_y, e_z the structure's elastic displacement
//! at the hinge, Σ_i Φ η_i. Every row is written as the engine writes it,
//! `M der(w) − f`, i.e. left side minus generalized force.
//!
//! Slosh parameters (ms, L, x0) and the rigid mass m are frozen at the
//! comparison points (their rates are zero), as in the paper's Eqs. (17)–(22);
//! the inertia rates der(Ixx), der(Iyy), der(Izz) are not (the paper's İ).

use crate::common::*;
use eom_symbolic::algebra::expr::{ExprId, Pool, SymKind};
use eom_symbolic::lower::tape::eval_expr;
use eom_symbolic::mechanics::equations::Equations;
use eom_symbolic::mechanics::truncate::truncated_equations;
use std::collections::HashMap;

const NJ: usize = 2;
const NK: usize = 3;
const NI: usize = 2;
const SMALL: [&str; 7] = ["v", "p", "r", "psi_z", "psi_y", "eta_y", "eta_z"];

/// Row names, in the model's velocity order.
fn row_names() -> Vec<String> {
    let mut rows: Vec<String> = ["u", "v", "w", "p", "q", "r"].iter().map(|s| s.to_string()).collect();
    for fam in ["psi_z", "psi_y"] {
        for j in 0..NJ {
            for k in 0..NK {
                rows.push(format!("{fam}[{j},{k}]"));
            }
        }
    }
    for fam in ["eta_y", "eta_z"] {
        for i in 0..NI {
            rows.push(format!("{fam}[{i}]"));
        }
    }
    rows
}

/// Symbol values by name.
struct At<'a> {
    index: &'a HashMap<String, usize>,
    x: &'a [f64],
}

impl At<'_> {
    fn v(&self, name: &str) -> f64 {
        self.x[*self.index.get(name).unwrap_or_else(|| panic!("no symbol {name}"))]
    }
    fn jk(&self, fam: &str, j: usize, k: usize) -> f64 {
        self.v(&format!("{fam}[{j},{k}]"))
    }
    /// `der` applied n times to a family element.
    fn d(&self, n: usize, name: &str) -> f64 {
        let mut s = name.to_string();
        for _ in 0..n {
            s = format!("der({s})");
        }
        self.v(&s)
    }
    /// Gravity in body axes, m/s², from the quaternion (NED → body).
    fn g_body(&self) -> [f64; 3] {
        let e = [self.v("e0"), self.v("e1"), self.v("e2"), self.v("e3")];
        let g = dcm_quat(&e) * nalgebra::Vector3::new(self.v("gN"), self.v("gE"), self.v("gD"));
        [g[0], g[1], g[2]]
    }
    /// Elastic displacement (n = 0), velocity (1), acceleration (2) of the
    /// structure at hinge j,k in y (`Phy`) or z (`Phz`).
    fn e(&self, n: usize, phi: &str, eta: &str, j: usize, k: usize) -> f64 {
        (0..NI).map(|i| self.v(&format!("{phi}[{j},{k},{i}]")) * self.d(n, &format!("{eta}[{i}]"))).sum()
    }
}

/// Sums over the bobs of the paper's slosh sums: with a = x0 − L,
/// `S = Σ ms L ψ` and `A = Σ ms a L ψ` for ψ (n = 0), ψ̇ (1), ψ̈ (2).
fn sums(s: &At, fam: &str, n: usize) -> (f64, f64) {
    let (mut sl, mut al) = (0.0, 0.0);
    for j in 0..NJ {
        for k in 0..NK {
            let (ms, l, a) = (s.jk("ms", j, k), s.jk("L", j, k), s.jk("x0", j, k) - s.jk("L", j, k));
            let psi = s.d(n, &format!("{fam}[{j},{k}]"));
            sl += ms * l * psi;
            al += ms * a * l * psi;
        }
    }
    (sl, al)
}

/// The system's mass and its pitch and yaw inertias about the origin (the
/// paper's m, I_y, I_z): the rigid part at c = −Σ ms a / m with its own
/// inertia, plus the bobs as point masses at x = a.
fn system_mass_properties(s: &At) -> (f64, f64, f64) {
    let m = s.v("m");
    let (mut total, mut first, mut second) = (m, 0.0, 0.0);
    for j in 0..NJ {
        for k in 0..NK {
            let (ms, a) = (s.jk("ms", j, k), s.jk("x0", j, k) - s.jk("L", j, k));
            total += ms;
            first += ms * a;
            second += ms * a * a;
        }
    }
    let c = -first / m;
    (total, s.v("Iyy") + m * c * c + second, s.v("Izz") + m * c * c + second)
}

/// The first-order equations derived by hand (see the module comment).
///
/// Whole system, body axes (P = M V + ω × s + ṡ, s = Σ ms (l − l0)):
///   u: M(u̇ + q w) + q̇ S_z + 2 q Ṡ_z − F_x − M g_x
///   v: M(v̇ + r u − p w) + S̈_y − F_y − M g_y
///   w: M(ẇ − q u) + S̈_z − q² S_z − F_z − M g_z
/// Moments about the origin (H = J ω + s × V + Σ ms r_b × l̇; gravity moment s × g):
///   p: I_x ṗ + İ_x p + (I_z − I_y) q r − q̇ A_y + S_y (ẇ − q u − g_z) + S_z g_y − M_x
///   q: I_y q̇ + İ_y q − Ä_z + S_z (u̇ + q w − g_x) − M_y
///   r: I_z ṙ + İ_z r + (I_y − I_x) p q + Ä_y + q² A_y − S_y (u̇ + q w − g_x) − M_z
/// Pendulum j,k (bob acceleration a_b projected on ∂r_b/∂ψ ≈ L(ψ_z, 0, 1),
/// L(ψ_y, 1, 0); the hinge's elastic acceleration projected the same way):
///   ψ_z: ms L [L ψ̈_z + ψ_z (u̇ + q w − q² x0 − g_x) + ẇ − q u − q̇ (x0 − L) − g_z + ë_z − q² e_z] + c ψ̇_z
///   ψ_y: ms L [L ψ̈_y + ψ_y (u̇ + q w − q² (x0 − L) − g_x) + v̇ + r u − p w + (ṙ + p q)(x0 − L) − g_y + ë_y] + c ψ̇_y
/// Bending mode i (whole-system generalized mass M_b, mean axes):
///   η_y: M_b (η̈_y + 2 ζ ω η̇_y + ω² η_y) + Σ ms L Φ_y ψ̈_y − Q_y
///   η_z: M_b (η̈_z + 2 ζ ω η̇_z + ω² η_z) + Σ ms L Φ_z (ψ̈_z − q² ψ_z) − Q_z
fn hand(s: &At) -> Vec<f64> {
    let [gx, gy, gz] = s.g_body();
    let (u, w, p, q, r) = (s.v("u"), s.v("w"), s.v("p"), s.v("q"), s.v("r"));
    let (ud, vd, wd, pd, qd, rd) = (s.d(1, "u"), s.d(1, "v"), s.d(1, "w"), s.d(1, "p"), s.d(1, "q"), s.d(1, "r"));
    let (mt, iy, iz) = system_mass_properties(s);
    let ix = s.v("Ixx");
    let (sy, ay) = sums(s, "psi_y", 0);
    let (sz, _) = sums(s, "psi_z", 0);
    let (szd, _) = sums(s, "psi_z", 1);
    let (sydd, aydd) = sums(s, "psi_y", 2);
    let (szdd, azdd) = sums(s, "psi_z", 2);
    let mut rows = vec![
        mt * (ud + q * w) + qd * sz + 2.0 * q * szd - s.v("Fx") - mt * gx,
        mt * (vd + r * u - p * w) + sydd - s.v("Fy") - mt * gy,
        mt * (wd - q * u) + szdd - q * q * sz - s.v("Fz") - mt * gz,
        ix * pd + s.d(1, "Ixx") * p + (iz - iy) * q * r - qd * ay + sy * (wd - q * u - gz) + sz * gy - s.v("Mx"),
        iy * qd + s.d(1, "Iyy") * q - azdd + sz * (ud + q * w - gx) - s.v("My"),
        iz * rd + s.d(1, "Izz") * r + (iy - ix) * p * q + aydd + q * q * ay - sy * (ud + q * w - gx) - s.v("Mz"),
    ];
    for j in 0..NJ {
        for k in 0..NK {
            let (ms, l, x0, c) = (s.jk("ms", j, k), s.jk("L", j, k), s.jk("x0", j, k), s.jk("cs", j, k));
            let name = format!("psi_z[{j},{k}]");
            let (psi, psid, psidd) = (s.d(0, &name), s.d(1, &name), s.d(2, &name));
            let (ez, ezdd) = (s.e(0, "Phz", "eta_z", j, k), s.e(2, "Phz", "eta_z", j, k));
            rows.push(
                ms * l
                    * (l * psidd + psi * (ud + q * w - q * q * x0 - gx) + wd - q * u - qd * (x0 - l) - gz + ezdd
                        - q * q * ez)
                    + c * psid,
            );
        }
    }
    for j in 0..NJ {
        for k in 0..NK {
            let (ms, l, x0, c) = (s.jk("ms", j, k), s.jk("L", j, k), s.jk("x0", j, k), s.jk("cs", j, k));
            let name = format!("psi_y[{j},{k}]");
            let (psi, psid, psidd) = (s.d(0, &name), s.d(1, &name), s.d(2, &name));
            let eydd = s.e(2, "Phy", "eta_y", j, k);
            let a = x0 - l;
            rows.push(
                ms * l
                    * (l * psidd + psi * (ud + q * w - q * q * a - gx) + vd + r * u - p * w + (rd + p * q) * a - gy
                        + eydd)
                    + c * psid,
            );
        }
    }
    for (eta, phi, psi_fam, input) in [("eta_y", "Phy", "psi_y", "Qy"), ("eta_z", "Phz", "psi_z", "Qz")] {
        for i in 0..NI {
            let name = format!("{eta}[{i}]");
            let (mb, wb, zb) = (s.v(&format!("Mb[{i}]")), s.v(&format!("wb[{i}]")), s.v(&format!("zb[{i}]")));
            // the structure's rotation carries its elastic displacement:
            // T ∋ ½ Mb |ω × E|², whose ∂/∂η_z is Mb q² η_z to first order
            // (q is not small; the y mode's r², p² and q r terms are second order)
            let centrifugal_mode = if eta == "eta_z" { q * q * s.d(0, &name) } else { 0.0 };
            let modal =
                mb * (s.d(2, &name) + 2.0 * zb * wb * s.d(1, &name) + wb * wb * s.d(0, &name) - centrifugal_mode);
            let mut coupling = 0.0;
            for j in 0..NJ {
                for k in 0..NK {
                    let ps = format!("{psi_fam}[{j},{k}]");
                    let centrifugal = if psi_fam == "psi_z" { q * q * s.d(0, &ps) } else { 0.0 };
                    coupling += s.jk("ms", j, k)
                        * s.jk("L", j, k)
                        * s.v(&format!("{phi}[{j},{k},{i}]"))
                        * (s.d(2, &ps) - centrifugal);
                }
            }
            rows.push(modal + coupling - s.v(&format!("{input}[{i}]")));
        }
    }
    rows
}

/// Eqs. (17)–(22) as printed, each row in the engine's normalization: (17)
/// with m the system mass; (18) with the paper's I_x, I_y, I_z the system
/// inertias and (φ, θ) the 3-2-1 Euler angles of the attitude; (19), (20)
/// multiplied by ms L (their damping term 2γωLψ̇ is c ψ̇ / (ms L) for the
/// model's c = 2γ ms L² ω); (21), (22) with λ the modal damping ratio, as the
/// paper defines it. Gravity is along the local vertical, g = |g|.
fn printed(s: &At) -> Vec<f64> {
    let [gx, gy, gz] = s.g_body();
    let g = (gx * gx + gy * gy + gz * gz).sqrt();
    let e = [s.v("e0"), s.v("e1"), s.v("e2"), s.v("e3")];
    let dcm = dcm_quat(&e);
    let (theta, phi) = ((-dcm[(0, 2)]).asin(), dcm[(1, 2)].atan2(dcm[(2, 2)]));
    let (u, v, w, p, q, r) = (s.v("u"), s.v("v"), s.v("w"), s.v("p"), s.v("q"), s.v("r"));
    let (ud, vd, wd, pd, qd, rd) = (s.d(1, "u"), s.d(1, "v"), s.d(1, "w"), s.d(1, "p"), s.d(1, "q"), s.d(1, "r"));
    let (mt, iy, iz) = system_mass_properties(s);
    let ix = s.v("Ixx");
    let sum = |f: &dyn Fn(f64, f64, f64, usize, usize) -> f64| -> f64 {
        let mut acc = 0.0;
        for j in 0..NJ {
            for k in 0..NK {
                acc += s.jk("ms", j, k) * f(s.jk("L", j, k), s.jk("x0", j, k), 0.0, j, k);
            }
        }
        acc
    };
    let psi = |fam: &str, n: usize, j: usize, k: usize| s.d(n, &format!("{fam}[{j},{k}]"));
    let mut rows = vec![
        // (17)
        mt * (ud + q * w - r * v) - mt * gx - s.v("Fx"),
        mt * (vd + r * u - p * w)
            + sum(&|l, _, _, j, k| l * psi("psi_y", 2, j, k))
            + sum(&|l, _, _, j, k| -l * (r * r + p * p) * psi("psi_y", 0, j, k))
            - mt * gy
            - s.v("Fy"),
        mt * (wd + p * v - q * u)
            + sum(&|l, _, _, j, k| l * psi("psi_z", 2, j, k))
            + sum(&|l, _, _, j, k| -l * q * q * psi("psi_z", 0, j, k))
            - mt * gz
            - s.v("Fz"),
        // (18)
        ix * pd + s.d(1, "Ixx") * p - s.v("Mx"),
        iy * qd
            + s.d(1, "Iyy") * q
            + sum(&|l, x0, _, j, k| l * (psi("psi_z", 1, j, k) - (x0 - l) * psi("psi_z", 2, j, k)))
            + sum(&|l, _, _, j, k| l * w * q * psi("psi_z", 0, j, k))
            + g * sum(&|l, _, _, j, k| l * psi("psi_z", 0, j, k) * phi.cos() * theta.sin())
            - s.v("My"),
        iz * rd
            + (iy - ix) * p * q
            + s.d(1, "Izz") * r
            + sum(&|l, x0, _, j, k| l * (-psi("psi_y", 1, j, k) + (x0 - l) * psi("psi_y", 2, j, k)))
            + sum(&|l, _, _, j, k| -l * w * q * psi("psi_y", 0, j, k))
            + g * sum(&|l, _, _, j, k| -l * psi("psi_y", 0, j, k) * phi.sin().powi(2) * theta.sin())
            + sum(&|l, _, _, j, k| l * q * s.e(0, "Phz", "eta_z", j, k) * psi("psi_y", 0, j, k))
            - s.v("Mz"),
    ];
    // (19)
    for j in 0..NJ {
        for k in 0..NK {
            let (ms, l, x0, c) = (s.jk("ms", j, k), s.jk("L", j, k), s.jk("x0", j, k), s.jk("cs", j, k));
            let (ez, ezd) = (s.e(0, "Phz", "eta_z", j, k), s.e(1, "Phz", "eta_z", j, k));
            let bracket_psi = 2.0 * q * ezd + qd * ez;
            rows.push(
                ms * l
                    * (l * psi("psi_z", 2, j, k)
                        + c / (ms * l) * psi("psi_z", 1, j, k)
                        + ((ud - gx) + (q * w - q * q * x0) - bracket_psi) * psi("psi_z", 0, j, k)
                        + ((wd - gz) - qd * (x0 - l) - q * u + (ezd - q * q * ez))),
            );
        }
    }
    // (20), the slosh equation (first of the two numbered (20))
    for j in 0..NJ {
        for k in 0..NK {
            let (ms, l, x0, c) = (s.jk("ms", j, k), s.jk("L", j, k), s.jk("x0", j, k), s.jk("cs", j, k));
            let (ez, ezd) = (s.e(0, "Phz", "eta_z", j, k), s.e(1, "Phz", "eta_z", j, k));
            rows.push(
                ms * l
                    * (l * psi("psi_y", 2, j, k)
                        + c / (ms * l) * psi("psi_y", 1, j, k)
                        + ((ud - gx) + q * w - q * q * (x0 + l) + (2.0 * q * ezd + qd * ez)) * psi("psi_y", 0, j, k)
                        + ((vd - gy) - r * u + rd * (x0 - l) + p * q * x0 + (ezd - 2.0 * p * ezd + r * q * ez))),
            );
        }
    }
    // (21), (22)
    for (eta, phi_name, psi_fam, input) in [("eta_y", "Phy", "psi_y", "Qy"), ("eta_z", "Phz", "psi_z", "Qz")] {
        for i in 0..NI {
            let name = format!("{eta}[{i}]");
            let (mb, wb, lambda) = (s.v(&format!("Mb[{i}]")), s.v(&format!("wb[{i}]")), s.v(&format!("zb[{i}]")));
            let modal = mb * s.d(2, &name) + mb * lambda * wb * s.d(1, &name) + mb * wb * wb * s.d(0, &name);
            let coupling = sum(&|l, _, _, j, k| l * psi(psi_fam, 2, j, k) * s.v(&format!("{phi_name}[{j},{k},{i}]")));
            rows.push(modal + coupling - s.v(&format!("{input}[{i}]")));
        }
    }
    rows
}

struct Setup {
    eq: Equations,
    trunc: Vec<ExprId>,
    full: Vec<ExprId>,
    index: HashMap<String, usize>,
    /// Symbols that are small (v, p, r, the angles, the bending coordinates
    /// and their velocities and accelerations), by family.
    small: Vec<(usize, String)>,
}

fn setup() -> Setup {
    setup_with(&SMALL)
}

/// The launcher truncated to first order in the families `small_families`.
fn setup_with(small_families: &[&str]) -> Setup {
    let mut eq = load("models/launcher.eom").eq;
    let small: Vec<String> = small_families.iter().map(|s| s.to_string()).collect();
    let trunc = truncated_equations(&mut eq, &small, 1).unwrap_or_else(|e| panic!("{e}"));
    let full = full_equations(&mut eq);
    let pool = eq.pool();
    let index: HashMap<String, usize> = pool.symbols().iter().enumerate().map(|(i, s)| (s.name.clone(), i)).collect();
    let small = pool
        .symbols()
        .iter()
        .enumerate()
        .filter_map(|(i, s)| {
            let mut base = s.name.as_str();
            while let Some(inner) = base.strip_prefix("der(").and_then(|b| b.strip_suffix(')')) {
                base = inner;
            }
            let fam = base.split('[').next().unwrap_or(base);
            small_families.contains(&fam).then(|| (i, s.name.clone()))
        })
        .collect();
    Setup { eq, trunc, full, index, small }
}

/// A random comparison point: parameters positive, unit quaternion, slosh
/// parameter and rigid-mass rates zero (frozen), inertia rates free.
/// `vertical_gravity` puts g along the local vertical (for the printed
/// equations, whose gravity terms are written in Euler angles).
fn random_values(pool: &Pool, index: &HashMap<String, usize>, rng: &mut Rng, vertical_gravity: bool) -> Vec<f64> {
    let mut x: Vec<f64> = pool
        .symbols()
        .iter()
        .map(|s| match s.kind {
            SymKind::Param(_) => rng.range(0.5, 2.0),
            _ => rng.range(-1.0, 1.0),
        })
        .collect();
    for (name, &i) in index {
        let frozen = ["der(m)", "der(ms[", "der(der(ms[", "der(L[", "der(der(L[", "der(x0[", "der(der(x0["];
        if frozen.iter().any(|f| name.starts_with(f)) {
            x[i] = 0.0;
        }
    }
    let n = ["e0", "e1", "e2", "e3"].iter().map(|e| x[index[*e]].powi(2)).sum::<f64>().sqrt();
    for e in ["e0", "e1", "e2", "e3"] {
        x[index[e]] /= n;
    }
    if vertical_gravity {
        x[index["gN"]] = 0.0;
        x[index["gE"]] = 0.0;
        x[index["gD"]] = 9.81;
    }
    x
}

/// The first-order coefficients of `f` at `x`: its value with every small
/// symbol zero, then for each small symbol s the central difference
/// (f(x0 + s) − f(x0 − s)) / 2 about that point, which is exactly the
/// coefficient of s for the polynomials compared here (each at most
/// quadratic in any one small symbol, products of two small symbols vanish
/// when only one is non-zero).
fn coefficients(x: &[f64], small: &[(usize, String)], f: &dyn Fn(&[f64]) -> Vec<f64>) -> Vec<Vec<f64>> {
    let mut base = x.to_vec();
    for (i, _) in small {
        base[*i] = 0.0;
    }
    let mut out = vec![f(&base)];
    for (i, _) in small {
        let mut plus = base.clone();
        let mut minus = base.clone();
        plus[*i] = 1.0;
        minus[*i] = -1.0;
        let (fp, fm) = (f(&plus), f(&minus));
        out.push(fp.iter().zip(&fm).map(|(a, b)| (a - b) / 2.0).collect());
    }
    out
}

fn scale(rows: &[Vec<f64>]) -> f64 {
    rows.iter().flatten().fold(1.0f64, |m, v| m.max(v.abs()))
}

/// (row, term) pairs in which two equation sets differ at first order;
/// term "1" is the part without small quantities, family names stand for
/// the symbol of any element (`psi_z`, `der(psi_z)`, `der(der(eta_y))`, ...).
fn differences(a: &[Vec<f64>], b: &[Vec<f64>], small: &[(usize, String)]) -> Vec<(String, String)> {
    let rows = row_names();
    let family = |name: &str| -> String {
        let open = name.find('[');
        match open {
            Some(o) => {
                let close = name[o..].find(']').map(|c| o + c + 1).unwrap_or(name.len());
                format!("{}{}", &name[..o], &name[close..])
            }
            None => name.to_string(),
        }
    };
    let row_family = |r: &str| family(r);
    let tol = 1e-9 * scale(a).max(scale(b));
    let mut out: Vec<(String, String)> = Vec::new();
    for (c, (ca, cb)) in a.iter().zip(b).enumerate() {
        let term = if c == 0 { "1".to_string() } else { family(&small[c - 1].1) };
        for (r, (va, vb)) in ca.iter().zip(cb).enumerate() {
            if (va - vb).abs() > tol {
                let pair = (row_family(&rows[r]), term.clone());
                if !out.contains(&pair) {
                    out.push(pair);
                }
            }
        }
    }
    out.sort();
    out
}

fn evaluator<'a>(pool: &'a Pool, exprs: &'a [ExprId]) -> impl Fn(&[f64]) -> Vec<f64> + 'a {
    move |x: &[f64]| exprs.iter().map(|&e| eval_expr(pool, e, x)).collect()
}

fn by_hand<'a>(index: &'a HashMap<String, usize>) -> impl Fn(&[f64]) -> Vec<f64> + 'a {
    move |x: &[f64]| hand(&At { index, x })
}

#[test]
fn generated_first_order_equations_equal_the_hand_derivation_term_by_term() {
    let s = setup();
    let pool = s.eq.pool();
    assert_eq!(s.trunc.len(), row_names().len());
    let mut rng = Rng::new(170);
    for _ in 0..6 {
        let x = random_values(pool, &s.index, &mut rng, false);
        let generated = coefficients(&x, &s.small, &evaluator(pool, &s.trunc));
        let expected = coefficients(&x, &s.small, &by_hand(&s.index));
        let diff = differences(&generated, &expected, &s.small);
        assert!(diff.is_empty(), "generated first-order terms that differ from the hand derivation: {diff:?}");
        // The truncation is affine in the small symbols: its value at the
        // point itself is the sum of its coefficients times the values.
        let at = evaluator(pool, &s.trunc)(&x);
        let hand_at = by_hand(&s.index)(&x);
        for (a, b) in at.iter().zip(&hand_at) {
            close(*a, *b, 1e-10 * scale(&generated), "truncated equation at the point");
        }
    }
}

#[test]
fn full_equations_differ_from_the_hand_first_order_set_as_epsilon_squared() {
    let s = setup();
    let pool = s.eq.pool();
    let mut rng = Rng::new(171);
    let base = random_values(pool, &s.index, &mut rng, false);
    let full = evaluator(pool, &s.full);
    let hand = by_hand(&s.index);
    let gap = |eps: f64| -> f64 {
        let mut x = base.clone();
        for (i, _) in &s.small {
            x[*i] *= eps;
        }
        full(&x).iter().zip(hand(&x)).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max)
    };
    let eps = [1e-1, 1e-2, 1e-3, 1e-4];
    let gaps: Vec<f64> = eps.iter().map(|&e| gap(e)).collect();
    for w in gaps.windows(2) {
        let slope = (w[0] / w[1]).log10();
        assert!((slope - 2.0).abs() < 0.05, "slope {slope} per decade (gaps {gaps:?})");
    }
}

/// Where the printed Eqs. (17)–(22) differ from the derivation at first
/// order, each an errata row in docs/errata.md.
const PRINTED_DIFFERS: [(&str, &str); 20] = [
    // (17) x: the Coriolis and tangential terms Σ ms L (2 q ψ̇_z + q̇ ψ_z) are missing.
    ("u", "der(psi_z)"),
    ("u", "psi_z"),
    // (18) x: the roll equation lacks (I_z − I_y) q r and the yaw-slosh terms
    // −q̇ A_y + S_y (ẇ − q u − g_z) + S_z g_y.
    ("p", "psi_y"),
    ("p", "psi_z"),
    ("p", "r"),
    // (18) y: "ψ̇_z" is u̇ ψ_z, and cos φ sin θ g is −g_x = g sin θ.
    ("q", "der(psi_z)"),
    ("q", "psi_z"),
    // (18) z: "−ψ̇_y" is −u̇ ψ_y, sin²φ sin θ g is −g_x, and q² Σ ms (x0 − L) L ψ_y is missing.
    ("r", "der(psi_y)"),
    ("r", "psi_y"),
    // (19): ė_z is ë_z (the hinge's elastic acceleration).
    ("psi_z", "der(der(eta_z))"),
    ("psi_z", "der(eta_z)"),
    // (20): x0 + L is x0 − L, −r u is +r u, p q x0 is p q (x0 − L) − p w,
    // and ė_z is ë_y.
    ("psi_y", "der(der(eta_y))"),
    ("psi_y", "der(eta_z)"),
    ("psi_y", "p"),
    ("psi_y", "psi_y"),
    ("psi_y", "r"),
    // (21), (22): the modal damping is 2 ζ ω, not λ ω with λ the ratio.
    ("eta_y", "der(eta_y)"),
    ("eta_z", "der(eta_z)"),
    // (22): the centrifugal coupling −q² Σ ms L Φ_z ψ_z, reciprocal of the
    // −q² e_z of (19), is missing.
    ("eta_z", "psi_z"),
    // (22): the mode's centrifugal softening −q² M_z η_z (the structure's
    // rotation carrying its elastic displacement) is missing.
    ("eta_z", "eta_z"),
];

#[test]
fn printed_equations_differ_from_the_derivation_exactly_where_the_errata_say() {
    let s = setup();
    let pool = s.eq.pool();
    let mut rng = Rng::new(172);
    let mut expected: Vec<(String, String)> =
        PRINTED_DIFFERS.iter().map(|(a, b)| (a.to_string(), b.to_string())).collect();
    expected.sort();
    let printed_f = |x: &[f64]| printed(&At { index: &s.index, x });
    for _ in 0..4 {
        let x = random_values(pool, &s.index, &mut rng, true);
        let derived = coefficients(&x, &s.small, &by_hand(&s.index));
        let as_printed = coefficients(&x, &s.small, &printed_f);
        assert_eq!(differences(&as_printed, &derived, &s.small), expected);
    }
}

#[test]
fn corrected_printed_equations_equal_the_derivation() {
    // Applying each errata correction to the printed set gives the
    // derivation: the errata are complete at first order.
    let s = setup();
    let pool = s.eq.pool();
    let mut rng = Rng::new(173);
    let corrected = |x: &[f64]| -> Vec<f64> {
        let at = At { index: &s.index, x };
        let mut rows = printed(&at);
        let [gx, _, _] = at.g_body();
        let g = 9.81;
        let e = [at.v("e0"), at.v("e1"), at.v("e2"), at.v("e3")];
        let dcm = dcm_quat(&e);
        let (theta, phi) = ((-dcm[(0, 2)]).asin(), dcm[(1, 2)].atan2(dcm[(2, 2)]));
        let (u, w, p, q, r) = (at.v("u"), at.v("w"), at.v("p"), at.v("q"), at.v("r"));
        let (ud, wd, qd) = (at.d(1, "u"), at.d(1, "w"), at.d(1, "q"));
        let (sy, ay) = sums(&at, "psi_y", 0);
        let (sz, _) = sums(&at, "psi_z", 0);
        let (syd, _) = sums(&at, "psi_y", 1);
        let (szd, _) = sums(&at, "psi_z", 1);
        let (_, iy, iz) = system_mass_properties(&at);
        let [_, gy, gz] = at.g_body();
        rows[0] += qd * sz + 2.0 * q * szd;
        rows[3] += (iz - iy) * q * r - qd * ay + sy * (wd - q * u - gz) + sz * gy;
        rows[4] += -szd + ud * sz + g * sz * theta.sin() * (1.0 - phi.cos());
        rows[5] += syd - ud * sy - g * sy * theta.sin() * (1.0 - phi.sin().powi(2)) + q * q * ay;
        let _ = gx;
        for j in 0..NJ {
            for k in 0..NK {
                let ms_l = at.jk("ms", j, k) * at.jk("L", j, k);
                let a = at.jk("x0", j, k) - at.jk("L", j, k);
                let rz = 6 + j * NK + k;
                let ry = 6 + NJ * NK + j * NK + k;
                rows[rz] += ms_l * (at.e(2, "Phz", "eta_z", j, k) - at.e(1, "Phz", "eta_z", j, k));
                let psi = at.d(0, &format!("psi_y[{j},{k}]"));
                rows[ry] += ms_l
                    * (psi * (q * q * (at.jk("x0", j, k) + at.jk("L", j, k)) - q * q * a)
                        + 2.0 * r * u
                        + p * q * (a - at.jk("x0", j, k))
                        - p * w
                        + at.e(2, "Phy", "eta_y", j, k)
                        - at.e(1, "Phz", "eta_z", j, k));
            }
        }
        for (n, (eta, psi_fam)) in [("eta_y", "psi_y"), ("eta_z", "psi_z")].iter().enumerate() {
            for i in 0..NI {
                let name = format!("{eta}[{i}]");
                let row = 6 + 2 * NJ * NK + n * NI + i;
                let (mb, wb, zb) = (at.v(&format!("Mb[{i}]")), at.v(&format!("wb[{i}]")), at.v(&format!("zb[{i}]")));
                rows[row] += mb * zb * wb * at.d(1, &name);
                if *psi_fam == "psi_z" {
                    rows[row] -= mb * q * q * at.d(0, &name);
                    for j in 0..NJ {
                        for k in 0..NK {
                            rows[row] -= at.jk("ms", j, k)
                                * at.jk("L", j, k)
                                * at.v(&format!("Phz[{j},{k},{i}]"))
                                * q
                                * q
                                * at.d(0, &format!("psi_z[{j},{k}]"));
                        }
                    }
                }
            }
        }
        rows
    };
    for _ in 0..4 {
        let x = random_values(pool, &s.index, &mut rng, true);
        let derived = coefficients(&x, &s.small, &by_hand(&s.index));
        let fixed = coefficients(&x, &s.small, &corrected);
        assert_eq!(differences(&fixed, &derived, &s.small), Vec::<(String, String)>::new());
    }
}

// ---------------------------------------------------------------------------
// The planar reduction (the paper's consistency section, Eqs. 24–34).
//
// Dodge's assumptions: (1) motion in the x–z plane: v = p = r = 0, no yaw
// slosh or bending; (2) centrifugal and Coriolis terms dropped; (3) small
// disturbances: w, q and the slosh and bending coordinates first order;
// (4) g = −g i_B; (5) a slender vehicle. In the paper's variables φ̇ = −q,
// Q_φ = −Q_q (Fig. 3).

const DODGE_SMALL: [&str; 9] = ["v", "p", "r", "w", "q", "psi_z", "psi_y", "eta_y", "eta_z"];
const PLANAR_OFF: [&str; 5] = ["v", "p", "r", "psi_y", "eta_y"];

fn family_of(name: &str) -> &str {
    let mut base = name;
    while let Some(inner) = base.strip_prefix("der(").and_then(|b| b.strip_suffix(')')) {
        base = inner;
    }
    base.split('[').next().unwrap_or(base)
}

/// A point satisfying Dodge's assumptions: standing vertical (pitch 90°, so
/// that g_B = (−g, 0, 0) exactly), planar, u = 0 (with w and q first order,
/// the only first-order centrifugal or Coriolis term is −q u, in the w and
/// pendulum rows: assumption 2 is u = 0 at first order), constant inertia.
fn dodge_point(s: &Setup, rng: &mut Rng) -> Vec<f64> {
    let mut x = random_values(s.eq.pool(), &s.index, rng, true);
    let h = std::f64::consts::FRAC_1_SQRT_2;
    for (e, v) in [("e0", h), ("e1", 0.0), ("e2", h), ("e3", 0.0), ("u", 0.0)] {
        x[s.index[e]] = v;
    }
    for (i, name) in &s.small {
        if PLANAR_OFF.contains(&family_of(name)) {
            x[*i] = 0.0;
        }
    }
    for r in ["der(Ixx)", "der(Iyy)", "der(Izz)"] {
        x[s.index[r]] = 0.0;
    }
    x
}

/// The rows the planar model has: u, w, q, the pitch pendulums, the z modes.
fn planar_rows() -> Vec<usize> {
    let mut rows = vec![0, 2, 4];
    rows.extend(6..6 + NJ * NK);
    rows.extend(6 + 2 * NJ * NK + NI..6 + 2 * NJ * NK + 2 * NI);
    rows
}

/// Eqs. (29)–(32) as printed, in the engine's rows and variables (φ̈ = −q̇,
/// Q_φ = −M_y; (30) multiplied by −1, (31) by ms L, (32) by M_i), with
/// g = −g_x, λ the modal damping ratio and the model's c = 2γ ms L² ω.
fn printed_planar(s: &At) -> Vec<f64> {
    let g = -s.g_body()[0];
    let (ud, wd, qd) = (s.d(1, "u"), s.d(1, "w"), s.d(1, "q"));
    let (mt, iy, _) = system_mass_properties(s);
    let (sz, _) = sums(s, "psi_z", 0);
    let (szd, azd) = sums(s, "psi_z", 1);
    let mut rows = vec![0.0; row_names().len()];
    rows[0] = mt * (ud + g) - s.v("Fx");
    rows[2] = mt * wd + szd - s.v("Fz");
    rows[4] = iy * qd + (ud + g) * sz - azd - s.v("My");
    for j in 0..NJ {
        for k in 0..NK {
            let (ms, l, x0, c) = (s.jk("ms", j, k), s.jk("L", j, k), s.jk("x0", j, k), s.jk("cs", j, k));
            let name = format!("psi_z[{j},{k}]");
            let phidd = -qd;
            rows[6 + j * NK + k] = ms
                * l
                * (l * s.d(2, &name) + (ud + g) * s.d(0, &name) + wd + phidd * (x0 - l) + s.e(2, "Phz", "eta_z", j, k))
                + c * s.d(1, &name);
        }
    }
    for i in 0..NI {
        let name = format!("eta_z[{i}]");
        let (mb, wb, lambda) = (s.v(&format!("Mb[{i}]")), s.v(&format!("wb[{i}]")), s.v(&format!("zb[{i}]")));
        let mut coupling = 0.0;
        for j in 0..NJ {
            for k in 0..NK {
                coupling += s.jk("ms", j, k)
                    * s.jk("L", j, k)
                    * s.d(1, &format!("psi_z[{j},{k}]"))
                    * s.v(&format!("Phz[{j},{k},{i}]"));
            }
        }
        rows[6 + 2 * NJ * NK + NI + i] = mb * (s.d(2, &name) + lambda * wb * s.d(1, &name) + wb * wb * s.d(0, &name))
            - s.v(&format!("Qz[{i}]"))
            + coupling;
    }
    rows
}

/// Keeps the planar rows and the perturbations of the planar small symbols.
fn planar(coeffs: &[Vec<f64>], small: &[(usize, String)]) -> (Vec<Vec<f64>>, Vec<(usize, String)>) {
    let rows = planar_rows();
    let mut keep = vec![0usize];
    let mut names = Vec::new();
    for (c, (i, n)) in small.iter().enumerate() {
        if !PLANAR_OFF.contains(&family_of(n)) {
            keep.push(c + 1);
            names.push((*i, n.clone()));
        }
    }
    let reduced = keep
        .iter()
        .map(|&c| {
            let mut all = vec![0.0; row_names().len()];
            for &r in &rows {
                all[r] = coeffs[c][r];
            }
            all
        })
        .collect();
    (reduced, names)
}

/// Where the printed Eqs. (29)–(32) differ from the planar reduction of the
/// derivation: in (29), (30) and (32) the slosh coupling is written with ψ̇
/// where the derivation (and the paper's own Eqs. 17, 18, 22) has ψ̈; (32)'s
/// damping is λω for 2ζω.
const PRINTED_PLANAR_DIFFERS: [(&str, &str); 7] = [
    ("eta_z", "der(der(psi_z))"),
    ("eta_z", "der(eta_z)"),
    ("eta_z", "der(psi_z)"),
    ("q", "der(der(psi_z))"),
    ("q", "der(psi_z)"),
    ("w", "der(der(psi_z))"),
    ("w", "der(psi_z)"),
];

#[test]
fn planar_reduction_of_the_generated_equations_is_eqs_29_to_32_up_to_the_errata() {
    let s = setup_with(&DODGE_SMALL);
    let pool = s.eq.pool();
    let mut rng = Rng::new(174);
    let mut expected: Vec<(String, String)> =
        PRINTED_PLANAR_DIFFERS.iter().map(|(a, b)| (a.to_string(), b.to_string())).collect();
    expected.sort();
    let printed_f = |x: &[f64]| printed_planar(&At { index: &s.index, x });
    for _ in 0..4 {
        let x = dodge_point(&s, &mut rng);
        let (generated, names) = planar(&coefficients(&x, &s.small, &evaluator(pool, &s.trunc)), &s.small);
        let (derived, _) = planar(&coefficients(&x, &s.small, &by_hand(&s.index)), &s.small);
        let (as_printed, _) = planar(&coefficients(&x, &s.small, &printed_f), &s.small);
        assert_eq!(differences(&generated, &derived, &names), Vec::<(String, String)>::new());
        assert_eq!(differences(&as_printed, &derived, &names), expected);
    }
}

#[test]
fn in_dodges_inertial_lateral_velocity_the_planar_equations_need_26_and_33() {
    // Test of the paper's claim that (33) accounts for Dodge's body axes not
    // being mean axes. Write the generated (full, nonlinear) planar equations
    // with u ≠ 0, the attitude tilted from vertical by φ (φ̇ = −q, so that
    // g_z = g sin φ) and the Coriolis term −q u kept, in the lateral inertial
    // velocity W = w + u φ that Dodge uses (Ẇ = ẇ + u̇ φ − u q). To first
    // order in φ, w, q, ψ, η they are the corrected Eqs. (29)–(32) with
    //   Q_w = F_z + F φ            (the F φ of Eq. 26, F = F_x = M (u̇ + g)),
    //   and −(u̇ + g) φ on the left of the pendulum equation (31): (33)'s φ term,
    // with nothing left of assumption 2: −q u is absorbed in Ẇ. So (26) and
    // (33)'s φ term are the coordinate change to W, not a mean-axis effect,
    // and (31) as printed, with (26), mixes the two coordinates.
    let s = setup();
    let pool = s.eq.pool();
    let full = evaluator(pool, &s.full);
    let mut rng = Rng::new(175);
    let base = random_values(pool, &s.index, &mut rng, true);
    let planar_small: Vec<usize> =
        s.small.iter().filter(|(_, n)| ["psi_z", "eta_z"].contains(&family_of(n))).map(|(i, _)| *i).collect();
    let off: Vec<usize> = s.small.iter().filter(|(_, n)| PLANAR_OFF.contains(&family_of(n))).map(|(i, _)| *i).collect();
    let g = 9.81;
    let (phi0, w0, wdot0, q0, qd0) = (0.8, -0.6, 0.7, 0.5, -0.9);
    let gap = |eps: f64| -> f64 {
        let mut x = base.clone();
        for &i in &planar_small {
            x[i] *= eps;
        }
        for &i in &off {
            x[i] = 0.0;
        }
        for r in ["der(Ixx)", "der(Iyy)", "der(Izz)"] {
            x[s.index[r]] = 0.0;
        }
        let (phi, q, qd, big_wd) = (phi0 * eps, q0 * eps, qd0 * eps, wdot0 * eps);
        let theta = std::f64::consts::FRAC_PI_2 - phi;
        for (e, v) in [("e0", (theta / 2.0).cos()), ("e1", 0.0), ("e2", (theta / 2.0).sin()), ("e3", 0.0)] {
            x[s.index[e]] = v;
        }
        let u = 3.0;
        let at = At { index: &s.index, x: &x };
        let (mt, iy, _) = system_mass_properties(&at);
        let fx = at.v("Fx");
        let ud = fx / mt - g;
        let wd = big_wd - ud * phi + u * q;
        for (n, v) in [("u", u), ("w", w0 * eps), ("q", q), ("der(u)", ud), ("der(w)", wd), ("der(q)", qd)] {
            x[s.index[n]] = v;
        }
        let at = At { index: &s.index, x: &x };
        let rows = full(&x);
        let (sz, _) = sums(&at, "psi_z", 0);
        let (szdd, azdd) = sums(&at, "psi_z", 2);
        let mut expected = vec![(0usize, 0.0); 0];
        expected.push((2, mt * big_wd + szdd - (at.v("Fz") + fx * phi)));
        expected.push((4, iy * qd + (ud + g) * sz - azdd - at.v("My")));
        for j in 0..NJ {
            for k in 0..NK {
                let (ms, l, x0, c) = (at.jk("ms", j, k), at.jk("L", j, k), at.jk("x0", j, k), at.jk("cs", j, k));
                let name = format!("psi_z[{j},{k}]");
                let pendulum = ms
                    * l
                    * (l * at.d(2, &name) + (ud + g) * at.d(0, &name) + big_wd - qd * (x0 - l)
                        + at.e(2, "Phz", "eta_z", j, k)
                        - (ud + g) * phi)
                    + c * at.d(1, &name);
                expected.push((6 + j * NK + k, pendulum));
            }
        }
        expected.iter().map(|&(r, e)| (rows[r] - e).abs()).fold(0.0, f64::max)
    };
    let eps = [1e-1, 1e-2, 1e-3, 1e-4];
    let gaps: Vec<f64> = eps.iter().map(|&e| gap(e)).collect();
    // What is left is of higher order: in the plane the first terms
    // neglected are cubic (q w ψ, φ² ψ, q² e_z), so the gap falls as ε³.
    for w in gaps.windows(2) {
        let slope = (w[0] / w[1]).log10();
        assert!((slope - 3.0).abs() < 0.05, "slope {slope} per decade (gaps {gaps:?})");
    }
}
