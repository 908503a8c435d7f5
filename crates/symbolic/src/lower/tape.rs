//! Common-subexpression elimination: a DAG turned into a straight-line
//! program ("tape") that computes each shared node once.
//!
//! The same tape serves the interpreter ([`Program::eval`], used by `eom eval`
//! and `eom simulate`) and the code generator (one `let` per operation), so
//! the compiled and interpreted equations are the same arithmetic.

use crate::algebra::expr::{ExprId, Node, Pool};
use rustc_hash::FxHashMap;

pub use eom_tape::Program;
pub use eom_tape::tape::{Op, TEXT_HEADER, Tape, pow_num};

/// Builds the tape of `roots`, each distinct node once, in dependency order.
pub fn build(pool: &Pool, roots: &[ExprId]) -> Tape {
    let mut slot: FxHashMap<ExprId, usize> = FxHashMap::default();
    let mut ops = Vec::new();
    let mut outputs = Vec::with_capacity(roots.len());
    for &r in roots {
        // Iterative post-order traversal.
        let mut stack: Vec<(ExprId, bool)> = vec![(r, false)];
        while let Some((e, done)) = stack.pop() {
            if slot.contains_key(&e) {
                continue;
            }
            if !done {
                stack.push((e, true));
                for c in pool.children(e) {
                    if !slot.contains_key(&c) {
                        stack.push((c, false));
                    }
                }
                continue;
            }
            let s = |x: &ExprId| slot[x];
            let op = match pool.node(e) {
                Node::Num(c) => Op::Const(c.to_f64()),
                Node::Sym(y) => Op::Sym(*y),
                Node::Add(c, ts) => Op::Add(c.to_f64(), ts.iter().map(|(k, t)| (k.to_f64(), s(t))).collect()),
                Node::Mul(c, fs) => Op::Mul(c.to_f64(), fs.iter().map(|(b, k)| (s(b), *k)).collect()),
                Node::Pow(a, b) => Op::Pow(s(a), s(b)),
                Node::Fn(f, a) => Op::Fn(*f, s(a)),
                Node::Atan2(a, b) => Op::Atan2(s(a), s(b)),
            };
            slot.insert(e, ops.len());
            ops.push(op);
        }
        outputs.push(slot[&r]);
    }
    Tape { ops, outputs }
}

/// The tape that generated code and the interpreter run: the roots with
/// common factors pulled out of their sums ([`crate::algebra::simplify::factor`], on
/// a copy of the pool), common-subexpression eliminated, then each sum
/// written over the partial sums it contains ([`crate::lower::subsum::share`]).
pub fn compile(pool: &Pool, roots: &[ExprId]) -> Tape {
    let mut p = pool.clone();
    let mut memo = crate::algebra::simplify::FactorMemo::default();
    let factored: Vec<ExprId> = roots.iter().map(|&r| crate::algebra::simplify::factor(&mut p, r, &mut memo)).collect();
    crate::lower::subsum::share(build(&p, &factored))
}

/// Evaluates one expression directly (for tests and one-off values).
pub fn eval_expr(pool: &Pool, e: ExprId, syms: &[f64]) -> f64 {
    build(pool, &[e]).eval(syms, &mut Vec::new())[0]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algebra::expr::{Func, SymKind};
    use crate::num::Num;

    #[test]
    fn shared_nodes_computed_once() {
        let mut p = Pool::new();
        let x = p.symbol_expr("x", SymKind::Free(0));
        let y = p.symbol_expr("y", SymKind::Free(1));
        let s = p.add2(x, y);
        let c = p.func(Func::Cos, s);
        let a = p.mul2(c, x);
        let b = p.mul2(c, y);
        let tape = build(&p, &[a, b]);
        // add, cos, two products
        assert_eq!(tape.op_count(), 4);
        let out = tape.eval(&[0.3, 0.4], &mut Vec::new());
        assert!((out[0] - 0.7f64.cos() * 0.3).abs() < 1e-15);
        assert!((out[1] - 0.7f64.cos() * 0.4).abs() < 1e-15);
    }

    #[test]
    fn text_form_reads_back_bit_for_bit() {
        let mut p = Pool::new();
        let x = p.symbol_expr("x", SymKind::Free(0));
        let y = p.symbol_expr("y", SymKind::Free(1));
        let third = p.num(Num::rat(1, 3));
        let s = p.add2(x, third);
        let c = p.func(Func::Cos, s);
        let k = p.num(Num::rat(-3, 2));
        let h = p.pow(x, k);
        let a = p.mul2(c, h);
        let t = p.atan2(a, y);
        let w = p.pow(y, x);
        let tape = build(&p, &[a, t, w]);
        let back = Tape::from_text(&tape.to_text(), 2).unwrap();
        assert_eq!(back, tape);
        assert_eq!(back.eval(&[0.7, 1.3], &mut Vec::new()), tape.eval(&[0.7, 1.3], &mut Vec::new()));
    }

    #[test]
    fn text_form_errors_name_the_line() {
        let e = Tape::from_text("eom-tape 1\ns 0\na 1.0 2.0 1\nout 1\n", 1).unwrap_err();
        assert!(e.starts_with("line 3:") && e.contains("slot 1"), "{e}");
        let e = Tape::from_text("eom-tape 1\ns 5\nout 0\n", 2).unwrap_err();
        assert!(e.starts_with("line 2:") && e.contains("symbol"), "{e}");
        let e = Tape::from_text("eom-tape 1\nc 1.0\n", 0).unwrap_err();
        assert!(e.contains("ends without"), "{e}");
        assert!(Tape::from_text("junk", 0).unwrap_err().starts_with("line 1:"));
    }
}
