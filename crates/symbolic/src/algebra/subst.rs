//! Substitution of symbols by expressions.

use crate::algebra::expr::{ExprId, Node, Pool, SymId};
use crate::num::Num;
use rustc_hash::FxHashMap;

/// `e` with every symbol `s` in `map` replaced by `map[s]` (simultaneously),
/// rebuilt through the canonical constructors.
pub fn substitute(pool: &mut Pool, e: ExprId, map: &FxHashMap<SymId, ExprId>) -> ExprId {
    let mask = map.keys().fold(0u64, |m, s| m | 1u64 << (s.0 % 64));
    let mut memo = FxHashMap::default();
    go(pool, e, map, mask, &mut memo)
}

fn go(
    pool: &mut Pool,
    e: ExprId,
    map: &FxHashMap<SymId, ExprId>,
    mask: u64,
    memo: &mut FxHashMap<ExprId, ExprId>,
) -> ExprId {
    if pool.mask(e) & mask == 0 {
        return e;
    }
    if let Some(&r) = memo.get(&e) {
        return r;
    }
    let r = match pool.node(e).clone() {
        Node::Num(_) => e,
        Node::Sym(s) => map.get(&s).copied().unwrap_or(e),
        Node::Add(c, ts) => {
            let terms: Vec<(Num, ExprId)> = ts.iter().map(|&(k, t)| (k, go(pool, t, map, mask, memo))).collect();
            pool.add_terms(c, &terms)
        }
        Node::Mul(c, fs) => {
            let fs: Vec<(ExprId, Num)> = fs.iter().map(|&(b, k)| (go(pool, b, map, mask, memo), k)).collect();
            pool.mul_factors(c, fs)
        }
        Node::Pow(b, x) => {
            let (b, x) = (go(pool, b, map, mask, memo), go(pool, x, map, mask, memo));
            pool.pow(b, x)
        }
        Node::Fn(f, a) => {
            let a = go(pool, a, map, mask, memo);
            pool.func(f, a)
        }
        Node::Atan2(y, x) => {
            let (y, x) = (go(pool, y, map, mask, memo), go(pool, x, map, mask, memo));
            pool.atan2(y, x)
        }
    };
    memo.insert(e, r);
    r
}
