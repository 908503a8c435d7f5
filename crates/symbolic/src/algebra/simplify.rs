//! Simplification beyond the canonical constructors: expansion of products
//! of sums, and node-count measurements.
//!
//! The constructors of [`Pool`] already fold constants and collect like
//! terms and powers. What they cannot see is cancellation hidden inside
//! products of sums: `½m((L cos θ θ̇)² + (L sin θ θ̇)²)` becomes `½ m L² θ̇²`
//! only after the squares are multiplied out, when `sin²+cos² = 1` meets in
//! one sum. [`expand`] does that; the derivation expands the energies once,
//! before differentiating, so every derivative stays a collected polynomial
//! in the velocities.

use crate::algebra::expr::{ExprId, Node, Pool};
use crate::num::Num;
use rustc_hash::FxHashMap;

/// Largest integer power of a sum that [`expand`] multiplies out.
pub const MAX_EXPANDED_POWER: i128 = 8;

/// Memo and rewrite rules of [`expand`], valid for one pool.
#[derive(Clone, Debug, Default)]
pub struct ExpandMemo {
    map: FxHashMap<ExprId, ExprId>,
    square: FxHashMap<ExprId, ExprId>,
}

impl ExpandMemo {
    /// A memo that also rewrites `b^2 → rules[b]` for the given bases: the
    /// reduction modulo a constraint such as a unit quaternion's
    /// `e0² + e1² + e2² + e3² = 1` (`e0² → 1 − e1² − e2² − e3²`). Only valid
    /// where the constraint holds.
    pub fn with_square_rules(rules: FxHashMap<ExprId, ExprId>) -> ExpandMemo {
        ExpandMemo { map: FxHashMap::default(), square: rules }
    }
}

/// Multiplies out products and positive integer powers (up to
/// [`MAX_EXPANDED_POWER`]) of sums, everywhere in `e` (also inside function
/// arguments), and collects the result.
///
/// The result is also reduced to a canonical form modulo `sin²a + cos²a = 1`:
/// `sinⁿa` with `n ≥ 2` is rewritten `sin^(n mod 2)a · (1 − cos²a)^(n div 2)`,
/// so that every polynomial identity of sines and cosines of one argument
/// shows as cancellation (`cos²φ cos²θ + sin²φ cos²θ + sin²θ = 1`). With
/// square rules (see [`ExpandMemo::with_square_rules`]) the same is done
/// for the given bases.
pub fn expand(pool: &mut Pool, e: ExprId, memo: &mut ExpandMemo) -> ExprId {
    if let Some(&r) = memo.map.get(&e) {
        return r;
    }
    let r = match pool.node(e).clone() {
        Node::Num(_) | Node::Sym(_) => e,
        Node::Add(c, ts) => {
            let terms: Vec<(Num, ExprId)> = ts.iter().map(|&(ci, t)| (ci, expand(pool, t, memo))).collect();
            pool.add_terms(c, &terms)
        }
        Node::Mul(c, fs) => {
            let one = pool.one();
            // The product so far, as a sum of terms.
            let mut acc: Vec<(Num, ExprId)> = vec![(c, one)];
            for &(b, k) in fs.iter() {
                let b = expand(pool, b, memo);
                if let (Some(n), Some(rep)) = (k.as_int(), square_rule(pool, b, memo))
                    && n >= 2
                {
                    // b^n = b^(n mod 2) · (b²)^(n div 2), with b² rewritten.
                    for _ in 0..n / 2 {
                        acc = multiply_by_sum(pool, &acc, rep);
                    }
                    if n % 2 == 1 {
                        for t in acc.iter_mut() {
                            t.1 = pool.mul2(t.1, b);
                        }
                    }
                    continue;
                }
                let is_sum = matches!(pool.node(b), Node::Add(..));
                match k.as_int() {
                    Some(n) if is_sum && (1..=MAX_EXPANDED_POWER).contains(&n) => {
                        for _ in 0..n {
                            acc = multiply_by_sum(pool, &acc, b);
                        }
                    }
                    _ => {
                        let f = pool.mul_factors(Num::ONE, vec![(b, k)]);
                        if matches!(pool.node(f), Node::Add(..)) {
                            acc = multiply_by_sum(pool, &acc, f);
                        } else {
                            for t in acc.iter_mut() {
                                t.1 = pool.mul2(t.1, f);
                            }
                        }
                    }
                }
            }
            // Multiplying terms can meet a rewritable base again (e·e): reduce those terms.
            let needs = acc.iter().any(|&(_, t)| needs_rewrite(pool, t, memo));
            if needs {
                let mut reduced = Vec::with_capacity(acc.len());
                for (c, t) in acc {
                    let t = if needs_rewrite(pool, t, memo) { expand(pool, t, memo) } else { t };
                    reduced.push((c, t));
                }
                acc = reduced;
            }
            pool.add_terms(Num::ZERO, &acc)
        }
        Node::Pow(b, x) => {
            let b = expand(pool, b, memo);
            let x = expand(pool, x, memo);
            pool.pow(b, x)
        }
        Node::Fn(f, a) => {
            let a = expand(pool, a, memo);
            pool.func(f, a)
        }
        Node::Atan2(y, x) => {
            let y = expand(pool, y, memo);
            let x = expand(pool, x, memo);
            pool.atan2(y, x)
        }
    };
    memo.map.insert(e, r);
    r
}

/// The value of `b²` under the rewrite rules: `1 − cos²a` for `b = sin a`,
/// the square rule for `b`, or `None`.
fn square_rule(pool: &mut Pool, b: ExprId, memo: &ExpandMemo) -> Option<ExprId> {
    if let Some(&r) = memo.square.get(&b) {
        return Some(r);
    }
    if let Node::Fn(crate::algebra::expr::Func::Sin, a) = *pool.node(b) {
        let c = pool.func(crate::algebra::expr::Func::Cos, a);
        let c2 = pool.powi(c, 2);
        let one = pool.one();
        return Some(pool.sub(one, c2));
    }
    None
}

/// True if `t` (a product) has a rewritable base to a power ≥ 2.
fn needs_rewrite(pool: &Pool, t: ExprId, memo: &ExpandMemo) -> bool {
    let Node::Mul(_, fs) = pool.node(t) else { return false };
    fs.iter().any(|&(b, k)| {
        k.as_int().is_some_and(|n| n >= 2)
            && (memo.square.contains_key(&b) || matches!(pool.node(b), Node::Fn(crate::algebra::expr::Func::Sin, _)))
    })
}

fn multiply_by_sum(pool: &mut Pool, acc: &[(Num, ExprId)], sum: ExprId) -> Vec<(Num, ExprId)> {
    let Node::Add(k0, ts) = pool.node(sum).clone() else {
        return acc.iter().map(|&(c, t)| (c, pool.mul2(t, sum))).collect();
    };
    let mut out: FxHashMap<ExprId, Num> = FxHashMap::default();
    let mut order: Vec<ExprId> = Vec::new();
    let mut push = |t: ExprId, c: Num, out: &mut FxHashMap<ExprId, Num>| {
        let slot = out.entry(t).or_insert_with(|| {
            order.push(t);
            Num::ZERO
        });
        *slot = slot.add(c);
    };
    for &(ca, ta) in acc {
        if !k0.is_zero() {
            push(ta, ca.mul(k0), &mut out);
        }
        for &(cb, tb) in ts.iter() {
            let p = pool.mul2(ta, tb);
            let (k, t) = pool.split_coeff(p);
            push(t, ca.mul(cb).mul(k), &mut out);
        }
    }
    order.iter().map(|t| (out[t], *t)).collect()
}

/// Sizes of a set of expressions, as the derivation reports them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Sizes {
    /// Nodes if every expression were written out as a tree.
    pub tree: u64,
    /// Distinct nodes in the shared DAG.
    pub dag: usize,
}

/// Measures tree and DAG sizes of `roots`.
pub fn sizes(pool: &Pool, roots: &[ExprId]) -> Sizes {
    Sizes { tree: pool.tree_size(roots), dag: pool.dag_size(roots) }
}

/// Memo for [`factor`].
pub type FactorMemo = FxHashMap<ExprId, ExprId>;

/// Rewrites sums by pulling out common factors, greedily (a multivariate
/// Horner scheme): in `Σ cᵢ Πⱼ bᵢⱼ^kᵢⱼ` the base that occurs in the most
/// terms is factored out, `b·(Σ_with / b) + Σ_without`, and both parts are
/// factored again. The value is unchanged; the operation count of the tape
/// drops, and sub-sums that several entries share (`Σ_{k≥i} m_k` in a
/// chain's mass matrix) become one node. Used for code generation only: the
/// derived equations stay expanded, which is the form that comparisons and
/// truncations need.
pub fn factor(pool: &mut Pool, e: ExprId, memo: &mut FactorMemo) -> ExprId {
    if let Some(&r) = memo.get(&e) {
        return r;
    }
    let r = match pool.node(e).clone() {
        Node::Num(_) | Node::Sym(_) => e,
        Node::Add(c0, ts) => {
            let mut terms: Vec<(Num, Vec<(ExprId, Num)>)> = Vec::with_capacity(ts.len());
            for &(c, t) in ts.iter() {
                let fs: Vec<(ExprId, Num)> = match pool.node(t).clone() {
                    Node::Mul(k, fs) => {
                        debug_assert!(k.is_one());
                        fs.iter().map(|&(b, x)| (factor(pool, b, memo), x)).collect()
                    }
                    _ => vec![(factor(pool, t, memo), Num::ONE)],
                };
                terms.push((c, fs));
            }
            horner(pool, c0, terms)
        }
        Node::Mul(c, fs) => {
            let fs: Vec<(ExprId, Num)> = fs.iter().map(|&(b, x)| (factor(pool, b, memo), x)).collect();
            pool.mul_factors(c, fs)
        }
        Node::Pow(b, x) => {
            let (b, x) = (factor(pool, b, memo), factor(pool, x, memo));
            pool.pow(b, x)
        }
        Node::Fn(f, a) => {
            let a = factor(pool, a, memo);
            pool.func(f, a)
        }
        Node::Atan2(y, x) => {
            let (y, x) = (factor(pool, y, memo), factor(pool, x, memo));
            pool.atan2(y, x)
        }
    };
    memo.insert(e, r);
    r
}

fn horner(pool: &mut Pool, c0: Num, terms: Vec<(Num, Vec<(ExprId, Num)>)>) -> ExprId {
    // Iterative over the terms left without the pulled factor (their number
    // can be in the thousands); recursive only into the terms with it, whose
    // depth is bounded by the factors of one term.
    let mut parts: Vec<ExprId> = Vec::new();
    let mut terms = terms;
    loop {
        // The base with a positive exponent in the most terms (ties: lowest id).
        let mut count: FxHashMap<ExprId, usize> = FxHashMap::default();
        for (_, fs) in &terms {
            for &(b, k) in fs {
                if !k.is_negative() {
                    *count.entry(b).or_insert(0) += 1;
                }
            }
        }
        let best =
            count.iter().filter(|&(_, &n)| n >= 2).max_by(|a, b| a.1.cmp(b.1).then(b.0.cmp(a.0))).map(|(&b, _)| b);
        let Some(b) = best else {
            let built: Vec<(Num, ExprId)> =
                terms.into_iter().map(|(c, fs)| (c, pool.mul_factors(Num::ONE, fs))).collect();
            parts.push(pool.add_terms(c0, &built));
            break;
        };
        // Pull out b^k with k the smallest positive exponent among the terms that have b.
        let k = terms
            .iter()
            .filter_map(|(_, fs)| fs.iter().find(|&&(x, k)| x == b && !k.is_negative()).map(|&(_, k)| k))
            .fold(None, |m: Option<Num>, k| {
                Some(match m {
                    Some(m) if m.to_f64() <= k.to_f64() => m,
                    _ => k,
                })
            })
            .unwrap_or(Num::ONE);
        let (mut with, mut without) = (Vec::new(), Vec::new());
        for (c, mut fs) in terms {
            if let Some(pos) = fs.iter().position(|&(x, e)| x == b && !e.is_negative()) {
                fs[pos].1 = fs[pos].1.add(k.neg());
                if fs[pos].1.is_zero() {
                    fs.remove(pos);
                }
                with.push((c, fs));
            } else {
                without.push((c, fs));
            }
        }
        let inner = horner(pool, Num::ZERO, with);
        parts.push(pool.mul_factors(Num::ONE, vec![(b, k), (inner, Num::ONE)]));
        if without.is_empty() {
            if !c0.is_zero() {
                parts.push(pool.num(c0));
            }
            break;
        }
        terms = without;
    }
    pool.add(&parts)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algebra::expr::{Func, SymKind};

    #[test]
    fn expansion_reveals_pythagoras() {
        let mut p = Pool::new();
        let th = p.symbol_expr("th", SymKind::Coord(0));
        let w = p.symbol_expr("w", SymKind::Vel(0));
        let l = p.symbol_expr("L", SymKind::Param(0));
        let c = p.func(Func::Cos, th);
        let s = p.func(Func::Sin, th);
        let a = p.mul(&[l, c, w]);
        let b = p.mul(&[l, s, w]);
        let a2 = p.powi(a, 2);
        let b2 = p.powi(b, 2);
        let sum = p.add2(a2, b2);
        let mut memo = ExpandMemo::default();
        let e = expand(&mut p, sum, &mut memo);
        let l2 = p.powi(l, 2);
        let w2 = p.powi(w, 2);
        assert_eq!(e, p.mul2(l2, w2));
    }

    #[test]
    fn binomial_square() {
        let mut p = Pool::new();
        let x = p.symbol_expr("x", SymKind::Free(0));
        let y = p.symbol_expr("y", SymKind::Free(1));
        let s = p.add2(x, y);
        let s2 = p.powi(s, 2);
        let mut memo = ExpandMemo::default();
        let e = expand(&mut p, s2, &mut memo);
        let x2 = p.powi(x, 2);
        let y2 = p.powi(y, 2);
        let xy = p.mul2(x, y);
        let two = p.int(2);
        let xy2 = p.mul2(two, xy);
        assert_eq!(e, p.add(&[x2, xy2, y2]));
        let sz = sizes(&p, &[s2]);
        assert_eq!(sz.dag, 4);
    }
}
