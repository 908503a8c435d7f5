//! The Boltzmann–Hamel equations: Lagrange's equations in quasi-velocities.
//!
//! The state velocities `w` are the declared quasi-velocities followed by the
//! ordinary velocities of the coordinates `kinematics` does not name. The
//! kinematics give `der(q) = B(q,t) w`, linear in `w`; `A` is a left inverse
//! of `B` (`A B = I`; for a tall `B`, such as quaternion attitude, valid on the
//! manifold the kinematics keep). With `T*(q,w,t)` the kinetic energy written
//! in `w`, `P = ∂T*/∂w`, and `b_r` the r-th column of `B`:
//!
//! ```text
//! d/dt(∂T*/∂w_r) − Σ_i B_ir ∂T*/∂q_i + Σ_l P_l (A g_r)_l
//!       = Q_r + Σ_i B_ir (Q_i − ∂U/∂q_i) − ∂D/∂w_r,
//! g_r = Σ_i (∂(B w)/∂q_i) B_ir − d/dt(b_r)
//! ```
//!
//! where `d/dt(b_r)` is along the motion (through `der(q) = B w`, explicit
//! time and time-varying parameters). In the usual notation (Greenwood,
//! *Advanced Dynamics*, §6) `g_r = Σ_s [b_r, b_s] w_s − ∂b_r/∂t` with the
//! vector-field bracket `[b_r, b_s] = (∂b_s/∂q) b_r − (∂b_r/∂q) b_s`, and
//! `Σ_l P_l (A g_r)_l = Σ_{l,s} γ^l_{rs} w_s ∂T*/∂w_l − Σ_l (A ∂b_r/∂t)_l P_l`
//! with the Hamel coefficients `γ^l_{rs} = (A [b_r, b_s])_l`. `Q_r` is the
//! force given for quasi-velocity `r` (already projected: body-axis force or
//! moment), `Q_i` a force given for a kinematic coordinate. The convention
//! is checked by the rigid body, whose equations must be Newton–Euler's
//! `m(V̇ + ω×V) = F` and `I ω̇ + ω×(I ω) = M` (tests/hamel.rs).
//!
//! Written as `M der(w) = f`: `M_rs = ∂²T*/∂w_r∂w_s` and `f` collects the
//! rest, with `d/dt(∂T*/∂w_r)` taken at zero accelerations.
//!
//! For ordinary coordinates only, `B = A = I`, `g_r = 0`, and these are
//! Lagrange's equations.

use crate::algebra::diff::{DiffMemo, derivative, partial};
use crate::algebra::expr::{ExprId, Pool, SymId, SymKind};
use crate::algebra::simplify::{ExpandMemo, expand};
use crate::elaborate::Model;
use crate::error::{Errors, Loc};
use crate::lower::tape::eval_expr;
use crate::mechanics::equations::{Equations, der_mask, momenta_and_mass, momentum_rate};
use crate::num::Num;
use rustc_hash::FxHashMap;

/// Largest square block of the kinematics inverted by cofactors; larger
/// blocks must have a diagonal Gram matrix `BᵀB` (rotation-like).
const MAX_COFACTOR_BLOCK: usize = 4;

/// Derives the Boltzmann–Hamel equations (see the module documentation).
pub fn derive(mut model: Model) -> Result<Equations, Errors> {
    let mut errors = Errors::default();
    let mut pool_owned = std::mem::take(&mut model.pool);
    let pool = &mut pool_owned;
    let mut memo = ExpandMemo::default();
    let t = expand(pool, model.kinetic, &mut memo);
    let u = expand(pool, model.potential, &mut memo);
    let d = expand(pool, model.dissipation, &mut memo);
    let nq = model.coords.len();
    let nv = model.velocities.len();
    let vel: Vec<SymId> = model.velocities.iter().map(|v| v.sym).collect();
    let coord_syms: Vec<SymId> = model.coords.elements.iter().map(|c| c.sym).collect();
    let rates: Vec<ExprId> = model.kinematics.iter().map(|&r| expand(pool, r, &mut memo)).collect();
    model.kinematics = rates.clone();

    // B = ∂(der q)/∂w, and the kinematics must be linear in w.
    let mut vel_memos: Vec<DiffMemo> = vel.iter().map(|_| DiffMemo::default()).collect();
    let mut b = vec![pool.zero(); nq * nv];
    for i in 0..nq {
        for (r, &v) in vel.iter().enumerate() {
            b[i * nv + r] = partial(pool, rates[i], v, &mut vel_memos[r]);
        }
        // rate − Σ_r B_ir w_r vanishes only for a rate linear in w (Euler's
        // theorem: a homogeneous part of degree k leaves (1 − k)·part).
        let mut terms = Vec::with_capacity(nv);
        for r in 0..nv {
            let w = pool.sym(vel[r]);
            terms.push(pool.mul2(b[i * nv + r], w));
        }
        let recomposed = pool.add(&terms);
        let rest = pool.sub(rates[i], recomposed);
        let rest = expand(pool, rest, &mut memo);
        if !pool.is_zero(rest) {
            let loc = model.kinematics_loc[i].clone().unwrap_or(Loc::None);
            errors.push(
                &loc,
                format!(
                    "the kinematics of `{}` must be linear in the quasi-velocities (der(q) = B(q, t) w)",
                    model.coords.elements[i].name
                ),
            );
        }
    }
    if !errors.is_empty() {
        return Err(crate::mechanics::equations::with_fault(pool, &model, errors));
    }

    // Left inverse A, block by block, with singularity measures and norm groups.
    let kin = Kinematics::invert(pool, &model, &b, nq, nv, &mut errors);
    let Some(kin) = kin else { return Err(crate::mechanics::equations::with_fault(pool, &model, errors)) };

    // Momenta and mass matrix.
    let (momenta, mass) = momenta_and_mass(pool, &model, t, &mut vel_memos, &mut errors);

    // Forces.
    let mut constrained = ExpandMemo::with_square_rules(kin.rules.clone());
    let l_minus = pool.neg(u);
    let lagr = pool.add2(t, l_minus);
    let active = der_mask(pool);
    let mut der_memo = DiffMemo::default();
    let mut q_memos: Vec<DiffMemo> = coord_syms.iter().map(|_| DiffMemo::default()).collect();
    let dl_dq: Vec<ExprId> = (0..nq).map(|i| partial(pool, lagr, coord_syms[i], &mut q_memos[i])).collect();
    let mut forces = Vec::with_capacity(nv);
    for r in 0..nv {
        let mut terms: Vec<(Num, ExprId)> = vec![(Num::ONE, model.forces[r])];
        let dd = partial(pool, d, vel[r], &mut DiffMemo::default());
        terms.push((Num::MINUS_ONE, dd));
        for i in 0..nq {
            let bir = b[i * nv + r];
            if pool.is_zero(bir) {
                continue;
            }
            let proj = pool.add2(dl_dq[i], model.coord_forces[i]);
            terms.push((Num::ONE, pool.mul2(bir, proj)));
        }
        match momentum_rate(pool, &model, momenta[r], active, &mut der_memo) {
            Ok(e) => terms.push((Num::MINUS_ONE, e)),
            Err((loc, msg)) => errors.push(&loc, msg),
        }
        // − Σ_l P_l (A g_r)_l
        match kin.g(pool, &model, &b, &rates, r, active, &mut der_memo) {
            Ok(g) => {
                for (row, &p_l) in kin.a.chunks(nq).zip(&momenta) {
                    let mut h = Vec::new();
                    for (&a, &gi) in row.iter().zip(&g) {
                        if !pool.is_zero(a) && !pool.is_zero(gi) {
                            h.push(pool.mul2(a, gi));
                        }
                    }
                    if h.is_empty() {
                        continue;
                    }
                    let hl = pool.add(&h);
                    terms.push((Num::MINUS_ONE, pool.mul2(p_l, hl)));
                }
            }
            Err((loc, msg)) => errors.push(&loc, msg),
        }
        let f = pool.add_terms(Num::ZERO, &terms);
        // Reduced modulo the unit-norm constraints, which the integrators keep.
        forces.push(expand(pool, f, &mut constrained));
    }
    let errors = crate::mechanics::equations::with_fault(pool, &model, errors);
    model.pool = pool_owned;
    errors.finish(Equations {
        model,
        mass,
        forces,
        rates,
        kinetic: t,
        potential: u,
        dissipation: d,
        margins: kin.margins,
        norm_groups: kin.norm_groups,
        inverse_kinematics: kin.a,
    })
}

/// The inverted kinematics.
struct Kinematics {
    /// `A`, row-major `nv × nq`.
    a: Vec<ExprId>,
    margins: Vec<ExprId>,
    norm_groups: Vec<Vec<usize>>,
    /// `q0² → 1 − q1² − ...` for each unit-norm group.
    rules: FxHashMap<ExprId, ExprId>,
    nq: usize,
    nv: usize,
}

impl Kinematics {
    /// Splits `B` into independent blocks (coordinates and quasi-velocities
    /// connected by non-zero entries) and inverts each: `A_b = G⁻¹ B_bᵀ` when
    /// the Gram matrix `G = B_bᵀ B_b` is diagonal (rotation matrices,
    /// quaternion rates), else by cofactors for a square block (Euler-angle
    /// rates) or `G⁻¹ B_bᵀ` for a tall one. Checks `A_b B_b = I`,
    /// symbolically or, where simplification cannot show it, numerically at
    /// sampled points.
    fn invert(
        pool: &mut Pool,
        model: &Model,
        b: &[ExprId],
        nq: usize,
        nv: usize,
        errors: &mut Errors,
    ) -> Option<Kinematics> {
        let zero = pool.zero();
        let one = pool.one();
        let mut a = vec![zero; nv * nq];
        // Ordinary velocities: identity rows.
        for (r, v) in model.velocities.iter().enumerate() {
            if let Some(c) = v.coord {
                a[r * nq + c] = one;
            }
        }
        let kin_rows: Vec<usize> = (0..nq).filter(|&i| model.kinematics_loc[i].is_some()).collect();
        let quasi_cols: Vec<usize> = (0..nv).filter(|&r| model.velocities[r].coord.is_none()).collect();
        // Connected components (union-find over rows and columns).
        let mut parent: Vec<usize> = (0..nq + nv).collect();
        fn find(p: &mut [usize], x: usize) -> usize {
            let mut x = x;
            while p[x] != x {
                p[x] = p[p[x]];
                x = p[x];
            }
            x
        }
        for &i in &kin_rows {
            for &r in &quasi_cols {
                if !pool.is_zero(b[i * nv + r]) {
                    let (x, y) = (find(&mut parent, i), find(&mut parent, nq + r));
                    parent[x] = y;
                }
            }
        }
        for &r in &quasi_cols {
            if kin_rows.iter().all(|&i| pool.is_zero(b[i * nv + r])) {
                let el = &model.quasi.elements[r];
                let loc = model.quasi.families[el.family].loc.clone();
                errors.push(
                    &loc,
                    format!("the quasi-velocity `{}` appears in no kinematics line: B is not invertible", el.name),
                );
            }
        }
        if !errors.is_empty() {
            return None;
        }
        let mut roots: Vec<usize> = kin_rows.iter().map(|&i| find(&mut parent, i)).collect();
        roots.sort_unstable();
        roots.dedup();
        let blocks: Vec<(Vec<usize>, Vec<usize>)> = roots
            .iter()
            .map(|&root| {
                let rows: Vec<usize> = kin_rows.iter().copied().filter(|&i| find(&mut parent, i) == root).collect();
                let cols: Vec<usize> =
                    quasi_cols.iter().copied().filter(|&r| find(&mut parent, nq + r) == root).collect();
                (rows, cols)
            })
            .collect();
        // Unit-norm groups first: one more coordinate than velocities and
        // Σ_i q_i B_ir = 0 for every r (the exact flow keeps |q|). On them
        // the Gram matrices and A are reduced modulo |q|² = 1.
        let mut norm_groups = Vec::new();
        for (rows, cols) in &blocks {
            if rows.len() != cols.len() + 1 {
                continue;
            }
            let keeps = cols.iter().all(|&r| {
                let t: Vec<ExprId> = rows
                    .iter()
                    .map(|&i| {
                        let q = pool.sym(model.coords.elements[i].sym);
                        pool.mul2(q, b[i * nv + r])
                    })
                    .collect();
                let s = pool.add(&t);
                let s = expand(pool, s, &mut ExpandMemo::default());
                pool.is_zero(s)
            });
            if keeps {
                norm_groups.push(rows.clone());
            }
        }
        let rules = unit_norm_rules(pool, model, &norm_groups);
        let mut margins = Vec::new();
        for (rows, cols) in &blocks {
            let loc = model.kinematics_loc[rows[0]].clone().unwrap_or(Loc::None);
            let names =
                || rows.iter().map(|&i| format!("`{}`", model.coords.elements[i].name)).collect::<Vec<_>>().join(", ");
            if rows.len() < cols.len() {
                errors.push(
                    &loc,
                    format!(
                        "the kinematics of {} use {} quasi-velocities for {} coordinates: B has no left inverse",
                        names(),
                        cols.len(),
                        rows.len()
                    ),
                );
                continue;
            }
            let (n, m) = (rows.len(), cols.len());
            let bb: Vec<ExprId> = rows.iter().flat_map(|&i| cols.iter().map(move |&r| b[i * nv + r])).collect();
            let mut memo = ExpandMemo::with_square_rules(rules.clone());
            match invert_block(pool, &bb, n, m, &mut memo) {
                Ok((ab, margin)) => {
                    if !check_left_inverse(pool, model, &ab, &bb, n, m, &norm_groups) {
                        errors.push(
                            &loc,
                            format!("could not invert the kinematics of {}: A·B ≠ I at sampled states", names()),
                        );
                        continue;
                    }
                    for (k, &r) in cols.iter().enumerate() {
                        for (c, &i) in rows.iter().enumerate() {
                            a[r * nq + i] = ab[k * n + c];
                        }
                    }
                    if let Some(mg) = margin {
                        margins.push(mg);
                    }
                }
                Err(msg) => errors.push(&loc, format!("the kinematics of {} are not invertible: {msg}", names())),
            }
        }
        if !errors.is_empty() {
            return None;
        }
        Some(Kinematics { a, margins, norm_groups, rules, nq, nv })
    }

    /// `g_r = Σ_i (∂(B w)/∂q_i) B_ir − d/dt(b_r)`, length `nq`.
    #[allow(clippy::too_many_arguments)]
    fn g(
        &self,
        pool: &mut Pool,
        model: &Model,
        b: &[ExprId],
        rates: &[ExprId],
        r: usize,
        active: u64,
        der_memo: &mut DiffMemo,
    ) -> Result<Vec<ExprId>, (Loc, String)> {
        let (nq, nv) = (self.nq, self.nv);
        let col: Vec<ExprId> = (0..nq).map(|i| b[i * nv + r]).collect();
        let mut along: DiffMemo = DiffMemo::default();
        let mask = model.coords.elements.iter().fold(0u64, |m, c| m | 1u64 << (c.sym.0 % 64));
        let mut out = Vec::with_capacity(nq);
        for i in 0..nq {
            if model.kinematics_loc[i].is_none() {
                // Ordinary coordinate: der(q_i) = w_i, and column r of B is constant there.
                out.push(pool.zero());
                continue;
            }
            let r_i = rates[i];
            let col_ref = &col;
            let dir = derivative::<()>(
                pool,
                r_i,
                mask,
                &mut |p: &mut Pool, s: SymId| match p.symbol(s).kind {
                    SymKind::Coord(c) => Ok(col_ref[c]),
                    _ => Ok(p.zero()),
                },
                &mut along,
            )
            .unwrap_or_else(|()| pool.zero());
            let db = momentum_rate(pool, model, col[i], active, der_memo)?;
            out.push(pool.sub(dir, db));
        }
        Ok(out)
    }
}

/// Inverts one block `B_b` (`n × m`, `n ≥ m`): returns `A_b` (`m × n`) and,
/// for a square block whose determinant is not constant, `det(A_b)`.
fn invert_block(
    pool: &mut Pool,
    bb: &[ExprId],
    n: usize,
    m: usize,
    memo: &mut ExpandMemo,
) -> Result<(Vec<ExprId>, Option<ExprId>), String> {
    // Gram matrix G = Bᵀ B.
    let mut g = vec![pool.zero(); m * m];
    for k in 0..m {
        for l in 0..m {
            let t: Vec<ExprId> = (0..n).map(|c| pool.mul2(bb[c * m + k], bb[c * m + l])).collect();
            let s = pool.add(&t);
            g[k * m + l] = expand(pool, s, memo);
        }
    }
    let diagonal = (0..m).all(|k| (0..m).all(|l| k == l || pool.is_zero(g[k * m + l])));
    if diagonal {
        if let Some(k) = (0..m).find(|&k| pool.is_zero(g[k * m + k])) {
            return Err(format!("column {} of B is zero", k + 1));
        }
        // A = G⁻¹ Bᵀ
        let mut a = vec![pool.zero(); m * n];
        for k in 0..m {
            let inv = pool.powi(g[k * m + k], -1);
            for c in 0..n {
                let e = pool.mul2(inv, bb[c * m + k]);
                a[k * n + c] = expand(pool, e, memo);
            }
        }
        let margin = if n == m { det_margin(pool, bb, m, memo)? } else { None };
        return Ok((a, margin));
    }
    if m > MAX_COFACTOR_BLOCK {
        return Err(format!(
            "a {n}×{m} block with a non-diagonal BᵀB is larger than {MAX_COFACTOR_BLOCK}×{MAX_COFACTOR_BLOCK}"
        ));
    }
    if n == m {
        let det = determinant(pool, bb, m);
        let det = expand(pool, det, memo);
        if pool.is_zero(det) {
            return Err("det B = 0".to_string());
        }
        let inv_det = pool.powi(det, -1);
        let adj = adjugate(pool, bb, m);
        let a: Vec<ExprId> = adj
            .iter()
            .map(|&e| {
                let x = pool.mul2(e, inv_det);
                expand(pool, x, memo)
            })
            .collect();
        let margin = if pool.as_num(det).is_some() { None } else { Some(expand(pool, inv_det, memo)) };
        return Ok((a, margin));
    }
    // Tall, non-diagonal Gram matrix: A = G⁻¹ Bᵀ.
    let det = determinant(pool, &g, m);
    let det = expand(pool, det, memo);
    if pool.is_zero(det) {
        return Err("det(BᵀB) = 0".to_string());
    }
    let inv_det = pool.powi(det, -1);
    let adj = adjugate(pool, &g, m);
    let mut a = vec![pool.zero(); m * n];
    for k in 0..m {
        for c in 0..n {
            let t: Vec<ExprId> = (0..m).map(|l| pool.mul(&[adj[k * m + l], inv_det, bb[c * m + l]])).collect();
            let s = pool.add(&t);
            a[k * n + c] = expand(pool, s, memo);
        }
    }
    Ok((a, None))
}

/// `det(A_b) = 1/det(B_b)` for a square block, unless it is a constant.
fn det_margin(pool: &mut Pool, bb: &[ExprId], m: usize, memo: &mut ExpandMemo) -> Result<Option<ExprId>, String> {
    if m > MAX_COFACTOR_BLOCK {
        return Ok(None);
    }
    let det = determinant(pool, bb, m);
    let det = expand(pool, det, memo);
    if pool.is_zero(det) {
        return Err("det B = 0".to_string());
    }
    if pool.as_num(det).is_some() {
        return Ok(None);
    }
    let inv = pool.powi(det, -1);
    Ok(Some(expand(pool, inv, memo)))
}

/// `q0² → 1 − q1² − ... − qk²` for each unit-norm group `(q0, ..., qk)`.
fn unit_norm_rules(pool: &mut Pool, model: &Model, groups: &[Vec<usize>]) -> FxHashMap<ExprId, ExprId> {
    let mut rules = FxHashMap::default();
    for g in groups {
        let syms: Vec<ExprId> = g.iter().map(|&i| pool.sym(model.coords.elements[i].sym)).collect();
        let mut terms = vec![(Num::ONE, pool.one())];
        for &q in &syms[1..] {
            terms.push((Num::MINUS_ONE, pool.powi(q, 2)));
        }
        let rest = pool.add_terms(Num::ZERO, &terms);
        rules.insert(syms[0], rest);
    }
    rules
}

/// Determinant by cofactor expansion along the first row (small `m`).
fn determinant(pool: &mut Pool, a: &[ExprId], m: usize) -> ExprId {
    match m {
        0 => pool.one(),
        1 => a[0],
        _ => {
            let mut terms = Vec::with_capacity(m);
            for j in 0..m {
                if pool.is_zero(a[j]) {
                    continue;
                }
                let minor = minor(a, m, 0, j);
                let d = determinant(pool, &minor, m - 1);
                let t = pool.mul2(a[j], d);
                terms.push((if j % 2 == 0 { Num::ONE } else { Num::MINUS_ONE }, t));
            }
            pool.add_terms(Num::ZERO, &terms)
        }
    }
}

fn minor(a: &[ExprId], m: usize, row: usize, col: usize) -> Vec<ExprId> {
    let mut out = Vec::with_capacity((m - 1) * (m - 1));
    for i in 0..m {
        for j in 0..m {
            if i != row && j != col {
                out.push(a[i * m + j]);
            }
        }
    }
    out
}

/// The adjugate (transposed cofactor matrix), row-major.
fn adjugate(pool: &mut Pool, a: &[ExprId], m: usize) -> Vec<ExprId> {
    if m == 1 {
        return vec![pool.one()];
    }
    let mut adj = vec![pool.zero(); m * m];
    for i in 0..m {
        for j in 0..m {
            let mn = minor(a, m, i, j);
            let d = determinant(pool, &mn, m - 1);
            adj[j * m + i] = if (i + j) % 2 == 0 { d } else { pool.neg(d) };
        }
    }
    adj
}

/// `A B = I`: symbolically after expansion, or else numerically at sampled
/// values of every symbol (coordinates in [−1, 1], others in [0.5, 2]).
fn check_left_inverse(
    pool: &mut Pool,
    model: &Model,
    a: &[ExprId],
    b: &[ExprId],
    n: usize,
    m: usize,
    norm_groups: &[Vec<usize>],
) -> bool {
    let mut memo = ExpandMemo::default();
    let mut products = Vec::with_capacity(m * m);
    let mut symbolic = true;
    for k in 0..m {
        for l in 0..m {
            let t: Vec<ExprId> = (0..n).map(|c| pool.mul2(a[k * n + c], b[c * m + l])).collect();
            let s = pool.add(&t);
            let s = expand(pool, s, &mut memo);
            let want = if k == l { Num::ONE } else { Num::ZERO };
            if pool.as_num(s) != Some(want) {
                symbolic = false;
            }
            products.push(s);
        }
    }
    if symbolic {
        return true;
    }
    let mut seed = 0x2545_F491_4F6C_DD1Du64;
    for _ in 0..5 {
        let mut vals: Vec<f64> = pool
            .symbols()
            .iter()
            .map(|s| {
                seed ^= seed << 13;
                seed ^= seed >> 7;
                seed ^= seed << 17;
                let u = (seed >> 11) as f64 / (1u64 << 53) as f64;
                match s.kind {
                    SymKind::Coord(_) => 2.0 * u - 1.0,
                    _ => 0.5 + 1.5 * u,
                }
            })
            .collect();
        // Unit-norm groups are sampled on their unit sphere.
        for g in norm_groups {
            let syms: Vec<usize> = g.iter().map(|&i| model.coords.elements[i].sym.0 as usize).collect();
            let norm = syms.iter().map(|&s| vals[s] * vals[s]).sum::<f64>().sqrt();
            for s in syms {
                vals[s] /= norm;
            }
        }
        for k in 0..m {
            for l in 0..m {
                let v = eval_expr(pool, products[k * m + l], &vals);
                let want = if k == l { 1.0 } else { 0.0 };
                if !v.is_finite() || (v - want).abs() > 1e-9 {
                    return false;
                }
            }
        }
    }
    true
}
