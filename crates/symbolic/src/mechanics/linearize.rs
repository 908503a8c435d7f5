//! Symbolic Jacobians of the first-order system.
//!
//! With the state `x = (q, w)` and inputs `u`, the equations are
//! `der(x) = F(x, u, t)` with `F_q = B(q,t) w` and `F_w = a = M⁻¹ f`.
//! Differentiating `M a = f`:
//!
//! ```text
//! ∂a/∂x_k = M⁻¹ (∂f/∂x_k − (∂M/∂x_k) a),   ∂a/∂u_j = M⁻¹ (∂f/∂u_j − (∂M/∂u_j) a)
//! ```
//!
//! so the Jacobians `A = ∂F/∂x`, `B = ∂F/∂u` are exact given the symbolic
//! partials of `B w`, `f` and `M`, which this module derives. The right
//! sides `g_k = ∂f/∂x_k − (∂M/∂x_k) a` are built with the accelerations `a`
//! as symbols (`der(u)`, `der(der(x))`): generated code (and the
//! interpreter) evaluates `M`, `f`, solves for `a`, evaluates `g` and solves
//! `M X = G` with the same factorization.

use crate::algebra::diff::{DiffMemo, partial};
use crate::algebra::expr::{ExprId, Pool, SymId, SymKind};
use crate::mechanics::equations::Equations;
use crate::num::Num;

/// Symbolic partial derivatives for `A = ∂F/∂x` and `B = ∂F/∂u`.
#[derive(Clone, Debug)]
pub struct Jacobians {
    /// Number of state components `nq + nv`.
    pub n: usize,
    /// Number of inputs (flattened).
    pub nu: usize,
    /// `∂(B w)/∂x`, row-major `nq × n`.
    pub rates_x: Vec<ExprId>,
    /// `∂(B w)/∂u`, row-major `nq × nu` (zero unless kinematics use inputs).
    pub rates_u: Vec<ExprId>,
    /// `g_k = ∂f/∂x_k − (∂M/∂x_k) a`, row-major `nv × n` (column `k`).
    pub accel_x: Vec<ExprId>,
    /// `∂f/∂u_j − (∂M/∂u_j) a`, row-major `nv × nu`.
    pub accel_u: Vec<ExprId>,
    /// The acceleration symbols `a`, one per velocity.
    pub accelerations: Vec<SymId>,
}

/// One of the four blocks of [`Jacobians::outputs`], row-major.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Block {
    /// The block's name: its field of [`Jacobians`] (and of the generated
    /// `JacobianTerms`).
    pub field: &'static str,
    /// Its first output.
    pub first: usize,
    /// Rows.
    pub rows: usize,
    /// Columns.
    pub cols: usize,
}

impl Block {
    /// The output at row `i`, column `k`.
    pub fn at(&self, i: usize, k: usize) -> usize {
        self.first + i * self.cols + k
    }
}

impl Jacobians {
    /// Every expression, in a fixed order: `rates_x`, `rates_u`, `accel_x`,
    /// `accel_u`.
    pub fn outputs(&self) -> Vec<ExprId> {
        let mut v = self.rates_x.clone();
        v.extend(&self.rates_u);
        v.extend(&self.accel_x);
        v.extend(&self.accel_u);
        v
    }

    /// Where each block lies in [`Jacobians::outputs`]: `rates_x` (`nq × n`),
    /// `rates_u` (`nq × nu`), `accel_x` (`nv × n`), `accel_u` (`nv × nu`).
    /// The generated `linearize` and the interpreter's read them so.
    pub fn blocks(&self) -> [Block; 4] {
        let (n, nu) = (self.n, self.nu);
        let (nq, nv) = (self.rates_x.len() / n.max(1), self.accel_x.len() / n.max(1));
        let base_x = nq * n + nq * nu;
        [
            Block { field: "rates_x", first: 0, rows: nq, cols: n },
            Block { field: "rates_u", first: nq * n, rows: nq, cols: nu },
            Block { field: "accel_x", first: base_x, rows: nv, cols: n },
            Block { field: "accel_u", first: base_x + nv * n, rows: nv, cols: nu },
        ]
    }
}

/// Derives the Jacobians of the equations (adds their nodes to the pool).
pub fn jacobians(eq: &mut Equations) -> Jacobians {
    let state: Vec<SymId> =
        eq.model.coords.elements.iter().map(|c| c.sym).chain(eq.model.velocities.iter().map(|v| v.sym)).collect();
    let inputs: Vec<SymId> = eq.model.inputs.elements.iter().map(|e| e.sym).collect();
    let (n, nu) = (state.len(), inputs.len());
    let pool = &mut eq.model.pool;
    let mut memos: Vec<DiffMemo> = (0..n + nu).map(|_| DiffMemo::default()).collect();
    let vars: Vec<SymId> = state.iter().chain(&inputs).copied().collect();
    let mut d = |pool: &mut crate::algebra::expr::Pool, e: ExprId, k: usize| partial(pool, e, vars[k], &mut memos[k]);
    let mut rates_x = Vec::new();
    let mut rates_u = Vec::new();
    for &r in &eq.rates {
        rates_x.extend((0..n).map(|k| d(pool, r, k)));
        rates_u.extend((0..nu).map(|j| d(pool, r, n + j)));
    }
    // Acceleration symbols, one per velocity.
    let names: Vec<String> = eq.model.velocities.iter().map(|v| format!("der({})", pool.symbol(v.sym).name)).collect();
    let accelerations: Vec<SymId> = names
        .iter()
        .enumerate()
        .map(|(j, name)| {
            let e = pool.symbol_expr(name, SymKind::Acc(j));
            pool.as_sym(e).unwrap_or(SymId(0))
        })
        .collect();
    let acc: Vec<ExprId> = accelerations.iter().map(|&s| pool.sym(s)).collect();
    let nv = acc.len();
    let mut column = |pool: &mut Pool, k: usize, out: &mut Vec<Vec<ExprId>>| {
        let col: Vec<ExprId> = (0..nv)
            .map(|i| {
                let df = d(pool, eq.forces[i], k);
                let mut terms = vec![(Num::ONE, df)];
                for (j, &aj) in acc.iter().enumerate() {
                    let dm = d(pool, eq.mass[i * nv + j], k);
                    if !pool.is_zero(dm) {
                        terms.push((Num::MINUS_ONE, pool.mul2(dm, aj)));
                    }
                }
                pool.add_terms(Num::ZERO, &terms)
            })
            .collect();
        out.push(col);
    };
    let mut cols_x = Vec::new();
    for k in 0..n {
        column(pool, k, &mut cols_x);
    }
    let mut cols_u = Vec::new();
    for j in 0..nu {
        column(pool, n + j, &mut cols_u);
    }
    let accel_x = (0..nv).flat_map(|i| cols_x.iter().map(move |c| c[i])).collect();
    let accel_u = (0..nv).flat_map(|i| cols_u.iter().map(move |c| c[i])).collect();
    Jacobians { n, nu, rates_x, rates_u, accel_x, accel_u, accelerations }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_blocks_tile_the_outputs_in_order() {
        // the cart-pole: q = (x, θ), w = their rates, one input (the force)
        let src = include_str!("../../../../models/examples/cart_pole.eom");
        let ast = crate::syntax::parse::parse_text(src).unwrap_or_else(|e| panic!("{e:?}"));
        let model = crate::elaborate::elaborate(&ast).unwrap_or_else(|e| panic!("{e:?}"));
        let mut eq = crate::mechanics::derive(model).unwrap_or_else(|e| panic!("{e:?}"));
        let jac = jacobians(&mut eq);
        let (nq, nv, n, nu) = (2, 2, 4, 1);
        assert_eq!((jac.n, jac.nu), (n, nu));
        let blocks = jac.blocks();
        let sizes = [(nq, n), (nq, nu), (nv, n), (nv, nu)];
        let fields = [&jac.rates_x, &jac.rates_u, &jac.accel_x, &jac.accel_u];
        let mut next = 0;
        for ((b, (rows, cols)), field) in blocks.iter().zip(sizes).zip(fields) {
            assert_eq!((b.first, b.rows, b.cols), (next, rows, cols), "{b:?}");
            assert_eq!(field.len(), rows * cols, "{b:?}");
            // the last entry of the block is the field's last expression
            assert_eq!(jac.outputs()[b.at(rows - 1, cols - 1)], field[rows * cols - 1], "{b:?}");
            next += rows * cols;
        }
        assert_eq!(next, jac.outputs().len());
        assert_eq!(blocks.map(|b| b.field), ["rates_x", "rates_u", "accel_x", "accel_u"]);
    }
}
