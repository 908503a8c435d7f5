//! Truncation to a given order in declared small quantities.
//!
//! Every small symbol `s` is scaled `s → ε s` and the expression expanded in
//! powers of `ε` up to `order` (truncated power-series arithmetic: products
//! by convolution, powers by the binomial series about the non-small part,
//! functions by their Taylor series about the non-small part of their
//! argument, with the derivatives computed symbolically). Setting `ε = 1`
//! and collecting gives the truncated expression: its terms are exactly the
//! monomials of total degree ≤ `order` in the small quantities.

use crate::algebra::diff::partial_once;
use crate::algebra::expr::{ExprId, Node, Pool, SymId, SymKind};
use crate::algebra::simplify::{ExpandMemo, expand};
use crate::algebra::subst::substitute;
use crate::num::Num;
use rustc_hash::{FxHashMap, FxHashSet};

/// Truncates `e` to total degree `order` in the symbols `small`.
pub fn truncate(pool: &mut Pool, e: ExprId, small: &FxHashSet<SymId>, order: usize) -> Result<ExprId, String> {
    let mut t = Truncator {
        small,
        order,
        mask: small.iter().fold(0u64, |m, s| m | 1u64 << (s.0 % 64)),
        memo: FxHashMap::default(),
    };
    let s = t.series(pool, e)?;
    let sum = pool.add(&s);
    Ok(expand(pool, sum, &mut ExpandMemo::default()))
}

struct Truncator<'a> {
    small: &'a FxHashSet<SymId>,
    order: usize,
    mask: u64,
    memo: FxHashMap<ExprId, Vec<ExprId>>,
}

impl Truncator<'_> {
    fn constant(&self, pool: &mut Pool, e: ExprId) -> Vec<ExprId> {
        let mut v = vec![pool.zero(); self.order + 1];
        v[0] = e;
        v
    }

    /// Coefficients of ε⁰ … ε^order.
    fn series(&mut self, pool: &mut Pool, e: ExprId) -> Result<Vec<ExprId>, String> {
        if pool.mask(e) & self.mask == 0 {
            return Ok(self.constant(pool, e));
        }
        if let Some(v) = self.memo.get(&e) {
            return Ok(v.clone());
        }
        let n = self.order + 1;
        let r = match pool.node(e).clone() {
            Node::Num(_) => self.constant(pool, e),
            Node::Sym(s) => {
                let mut v = vec![pool.zero(); n];
                if self.small.contains(&s) {
                    if self.order >= 1 {
                        v[1] = e;
                    }
                } else {
                    v[0] = e;
                }
                v
            }
            Node::Add(c0, ts) => {
                let mut acc: Vec<Vec<(Num, ExprId)>> = vec![Vec::new(); n];
                let k0 = pool.num(c0);
                acc[0].push((Num::ONE, k0));
                for &(c, t) in ts.iter() {
                    let s = self.series(pool, t)?;
                    for (slot, x) in acc.iter_mut().zip(s) {
                        slot.push((c, x));
                    }
                }
                acc.iter().map(|terms| pool.add_terms(Num::ZERO, terms)).collect()
            }
            Node::Mul(c, fs) => {
                let k = pool.num(c);
                let mut acc = self.constant(pool, k);
                for &(b, x) in fs.iter() {
                    let s = self.series(pool, b)?;
                    let p = self.power(pool, &s, x)?;
                    acc = self.product(pool, &acc, &p);
                }
                acc
            }
            Node::Fn(f, a) => {
                let s = self.series(pool, a)?;
                // f(a0 + δ) = Σ f⁽ᵏ⁾(a0) δᵏ / k!
                let a0 = s[0];
                let mut delta = s.clone();
                delta[0] = pool.zero();
                let x = pool.symbol_expr("%x", SymKind::Free(usize::MAX));
                let xs = pool.as_sym(x).unwrap_or(SymId(0));
                let mut deriv = pool.func(f, x);
                let mut power = self.one_series(pool);
                let mut out = vec![pool.zero(); n];
                let mut fact = Num::ONE;
                let mut map = FxHashMap::default();
                map.insert(xs, a0);
                for k in 0..n {
                    if k > 0 {
                        deriv = partial_once(pool, deriv, xs);
                        power = self.product(pool, &power, &delta);
                        fact = fact.mul(Num::int(k as i128));
                    }
                    let at = substitute(pool, deriv, &map);
                    let coef = pool.scale(fact.recip().unwrap_or(Num::ONE), at);
                    for (o, &p) in out.iter_mut().zip(&power) {
                        let t = pool.mul2(coef, p);
                        *o = pool.add2(*o, t);
                    }
                }
                out
            }
            Node::Pow(..) | Node::Atan2(..) => {
                return Err(format!(
                    "cannot expand `{}` in the small quantities",
                    crate::algebra::print::text(pool, e)
                ));
            }
        };
        self.memo.insert(e, r.clone());
        Ok(r)
    }

    fn one_series(&self, pool: &mut Pool) -> Vec<ExprId> {
        let one = pool.one();
        self.constant(pool, one)
    }

    fn product(&self, pool: &mut Pool, a: &[ExprId], b: &[ExprId]) -> Vec<ExprId> {
        let mut out = Vec::with_capacity(self.order + 1);
        for k in 0..=self.order {
            let mut terms = Vec::new();
            for i in 0..=k {
                if !pool.is_zero(a[i]) && !pool.is_zero(b[k - i]) {
                    terms.push(pool.mul2(a[i], b[k - i]));
                }
            }
            out.push(pool.add(&terms));
        }
        out
    }

    /// `s^x` for a numeric exponent.
    fn power(&self, pool: &mut Pool, s: &[ExprId], x: Num) -> Result<Vec<ExprId>, String> {
        if let Some(k) = x.as_int().filter(|&k| k >= 0) {
            let mut acc = self.one_series(pool);
            for _ in 0..k {
                acc = self.product(pool, &acc, s);
            }
            return Ok(acc);
        }
        if pool.is_zero(s[0]) {
            return Err("a negative or fractional power of a small quantity has no expansion".to_string());
        }
        // s^x = s0^x (1 + δ)^x, δ = (s − s0)/s0, by the binomial series.
        let inv = pool.powi(s[0], -1);
        let mut delta: Vec<ExprId> = s.iter().map(|&c| pool.mul2(c, inv)).collect();
        delta[0] = pool.zero();
        let mut out = vec![pool.zero(); self.order + 1];
        let mut power = self.one_series(pool);
        let mut binom = Num::ONE;
        for k in 0..=self.order {
            if k > 0 {
                power = self.product(pool, &power, &delta);
                binom = binom.mul(x.add(Num::int(1 - k as i128))).mul(Num::rat(1, k as i128));
            }
            for (o, &p) in out.iter_mut().zip(&power) {
                let t = pool.scale(binom, p);
                *o = pool.add2(*o, t);
            }
        }
        let lead = pool.mul_factors(Num::ONE, vec![(s[0], x)]);
        Ok(out.into_iter().map(|c| pool.mul2(lead, c)).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algebra::expr::Func;

    #[test]
    fn first_order_of_a_pendulum_force() {
        // −m g L sin(ψ) + c ψ̇ ψ²  →  −m g L ψ (to first order in ψ, ψ̇)
        let mut p = Pool::new();
        let psi = p.symbol_expr("psi", SymKind::Coord(0));
        let psid = p.symbol_expr("der(psi)", SymKind::Vel(0));
        let mgl = p.symbol_expr("mgl", SymKind::Param(0));
        let s = p.func(Func::Sin, psi);
        let a = p.mul2(mgl, s);
        let psi2 = p.powi(psi, 2);
        let b = p.mul2(psid, psi2);
        let e = p.sub(b, a);
        let small: FxHashSet<SymId> = [p.as_sym(psi), p.as_sym(psid)].into_iter().flatten().collect();
        let t = truncate(&mut p, e, &small, 1).unwrap_or_else(|m| panic!("{m}"));
        let expected = p.mul2(mgl, psi);
        assert_eq!(t, p.neg(expected));
        // Second order keeps nothing more (sin has no ψ² term), third adds ψ³/6 and ψ̇ψ².
        let t3 = truncate(&mut p, e, &small, 3).unwrap_or_else(|m| panic!("{m}"));
        let psi3 = p.powi(psi, 3);
        let sixth = p.num(Num::rat(1, 6));
        let cubic = p.mul(&[sixth, mgl, psi3]);
        let linear = p.neg(expected);
        assert_eq!(t3, p.add(&[b, linear, cubic]));
    }

    #[test]
    fn cosine_of_a_sum_with_a_small_part() {
        // cos(θ + ψ) ≈ cos θ − ψ sin θ
        let mut p = Pool::new();
        let th = p.symbol_expr("th", SymKind::Coord(0));
        let psi = p.symbol_expr("psi", SymKind::Coord(1));
        let arg = p.add2(th, psi);
        let e = p.func(Func::Cos, arg);
        let small: FxHashSet<SymId> = p.as_sym(psi).into_iter().collect();
        let t = truncate(&mut p, e, &small, 1).unwrap_or_else(|m| panic!("{m}"));
        let c = p.func(Func::Cos, th);
        let s = p.func(Func::Sin, th);
        let ps = p.mul2(psi, s);
        assert_eq!(t, p.sub(c, ps));
    }
}
