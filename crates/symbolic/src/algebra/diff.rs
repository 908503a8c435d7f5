//! Differentiation: partial derivatives and the total time derivative.
//!
//! Both are one forward-mode pass over the DAG, memoized per node, that
//! applies the chain rule and asks a *leaf rule* what the derivative of each
//! symbol is: for `∂/∂x` it is 1 for `x` and 0 for every other symbol; for
//! the total time derivative `d/dt` it is the velocity of a coordinate, the
//! rate of a time-varying parameter, 1 for `t`, and so on (see
//! [`total_derivative`]). Sub-expressions whose symbol mask shows they
//! cannot depend on any symbol with a non-zero leaf are skipped.

use crate::algebra::expr::{ExprId, Func, Node, Pool, SymId};
use crate::num::Num;
use rustc_hash::FxHashMap;

/// Memo of one derivative operator (valid for one pool and one leaf rule).
pub type DiffMemo = FxHashMap<ExprId, ExprId>;

/// `∂e/∂x`.
pub fn partial(pool: &mut Pool, e: ExprId, x: SymId, memo: &mut DiffMemo) -> ExprId {
    let mask = 1u64 << (x.0 % 64);
    let one = pool.one();
    let zero = pool.zero();
    let r: Result<ExprId, std::convert::Infallible> =
        derivative(pool, e, mask, &mut |_, s| Ok(if s == x { one } else { zero }), memo);
    match r {
        Ok(v) => v,
        Err(never) => match never {},
    }
}

/// `∂e/∂x` without a memo to keep (convenience for one-off derivatives).
pub fn partial_once(pool: &mut Pool, e: ExprId, x: SymId) -> ExprId {
    partial(pool, e, x, &mut DiffMemo::default())
}

/// The derivative of `e` along a direction given by a leaf rule:
/// `Σ_s ∂e/∂s · leaf(s)`. `active` is a symbol mask (bit `s % 64`) covering
/// every symbol whose leaf may be non-zero; nodes outside it are constant.
pub fn derivative<E>(
    pool: &mut Pool,
    e: ExprId,
    active: u64,
    leaf: &mut dyn FnMut(&mut Pool, SymId) -> Result<ExprId, E>,
    memo: &mut DiffMemo,
) -> Result<ExprId, E> {
    if pool.mask(e) & active == 0 {
        return Ok(pool.zero());
    }
    if let Some(&r) = memo.get(&e) {
        return Ok(r);
    }
    let r = match pool.node(e).clone() {
        Node::Num(_) => pool.zero(),
        Node::Sym(s) => leaf(pool, s)?,
        Node::Add(_, ts) => {
            let mut terms = Vec::with_capacity(ts.len());
            for &(c, t) in ts.iter() {
                let dt = derivative(pool, t, active, leaf, memo)?;
                terms.push((c, dt));
            }
            pool.add_terms(Num::ZERO, &terms)
        }
        Node::Mul(c, fs) => {
            let mut terms = Vec::new();
            for i in 0..fs.len() {
                let (b, k) = fs[i];
                let db = derivative(pool, b, active, leaf, memo)?;
                if pool.is_zero(db) {
                    continue;
                }
                let mut factors: Vec<(ExprId, Num)> = fs.to_vec();
                factors[i].1 = k.add(Num::MINUS_ONE);
                factors.push((db, Num::ONE));
                let term = pool.mul_factors(c.mul(k), factors);
                terms.push((Num::ONE, term));
            }
            pool.add_terms(Num::ZERO, &terms)
        }
        Node::Pow(b, x) => {
            // d(b^x) = b^x (x' ln b + x b'/b)
            let db = derivative(pool, b, active, leaf, memo)?;
            let dx = derivative(pool, x, active, leaf, memo)?;
            let lnb = pool.func(Func::Ln, b);
            let t1 = pool.mul2(dx, lnb);
            let t2 = pool.mul(&[x, db]);
            let t2 = pool.div(t2, b);
            let s = pool.add2(t1, t2);
            pool.mul2(e, s)
        }
        Node::Fn(f, a) => {
            let da = derivative(pool, a, active, leaf, memo)?;
            if pool.is_zero(da) {
                pool.zero()
            } else {
                let fp = func_derivative(pool, f, a, e);
                pool.mul2(fp, da)
            }
        }
        Node::Atan2(y, x) => {
            // d atan2(y, x) = (x dy - y dx) / (x² + y²)
            let dy = derivative(pool, y, active, leaf, memo)?;
            let dx = derivative(pool, x, active, leaf, memo)?;
            let a = pool.mul2(x, dy);
            let b = pool.mul2(y, dx);
            let num = pool.sub(a, b);
            let x2 = pool.powi(x, 2);
            let y2 = pool.powi(y, 2);
            let den = pool.add2(x2, y2);
            pool.div(num, den)
        }
    };
    memo.insert(e, r);
    Ok(r)
}

/// `f'(a)`, where `fa` is the node `f(a)` itself.
fn func_derivative(pool: &mut Pool, f: Func, a: ExprId, fa: ExprId) -> ExprId {
    match f {
        Func::Sin => pool.func(Func::Cos, a),
        Func::Cos => {
            let s = pool.func(Func::Sin, a);
            pool.neg(s)
        }
        Func::Tan => {
            // 1 + tan²
            let t2 = pool.powi(fa, 2);
            let one = pool.one();
            pool.add2(one, t2)
        }
        Func::Asin | Func::Acos => {
            let a2 = pool.powi(a, 2);
            let one = pool.one();
            let d = pool.sub(one, a2);
            let r = pool.mul_factors(Num::ONE, vec![(d, Num::rat(-1, 2))]);
            if f == Func::Acos { pool.neg(r) } else { r }
        }
        Func::Atan => {
            let a2 = pool.powi(a, 2);
            let one = pool.one();
            let d = pool.add2(one, a2);
            pool.powi(d, -1)
        }
        Func::Sinh => pool.func(Func::Cosh, a),
        Func::Cosh => pool.func(Func::Sinh, a),
        Func::Tanh => {
            let t2 = pool.powi(fa, 2);
            let one = pool.one();
            pool.sub(one, t2)
        }
        Func::Exp => fa,
        Func::Ln => pool.powi(a, -1),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algebra::expr::SymKind;

    #[test]
    fn product_and_chain_rules() {
        let mut p = Pool::new();
        let x = p.symbol_expr("x", SymKind::Free(0));
        let y = p.symbol_expr("y", SymKind::Free(1));
        let xs = p.as_sym(x).unwrap();
        // d/dx (x^3 y) = 3 x^2 y
        let x3 = p.powi(x, 3);
        let e = p.mul2(x3, y);
        let d = partial_once(&mut p, e, xs);
        let x2 = p.powi(x, 2);
        let three = p.int(3);
        assert_eq!(d, p.mul(&[three, x2, y]));
        // d/dx sin(x y) = y cos(x y)
        let xy = p.mul2(x, y);
        let s = p.func(Func::Sin, xy);
        let d = partial_once(&mut p, s, xs);
        let c = p.func(Func::Cos, xy);
        assert_eq!(d, p.mul2(y, c));
        // does not depend: zero
        let ys = p.as_sym(y).unwrap();
        let d = partial_once(&mut p, x3, ys);
        assert!(p.is_zero(d));
    }
}
