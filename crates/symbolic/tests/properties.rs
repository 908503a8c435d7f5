//! Identities that hold for all inputs, checked on random expressions:
//! canonical construction and expansion preserve the value, and symbolic
//! derivatives agree with central finite differences.

use eom_symbolic::algebra::diff::partial_once;
use eom_symbolic::algebra::expr::{ExprId, Func, Pool, SymKind};
use eom_symbolic::algebra::simplify::{ExpandMemo, FactorMemo, expand, factor};
use eom_symbolic::lower::tape::eval_expr;
use eom_symbolic::num::Num;
use proptest::prelude::*;

/// An expression tree evaluated independently of the engine.
#[derive(Clone, Debug)]
enum E {
    Var(usize),
    Const(i32, i32),
    Add(Box<E>, Box<E>),
    Sub(Box<E>, Box<E>),
    Mul(Box<E>, Box<E>),
    /// a / (1 + b²): never divides by zero
    Div(Box<E>, Box<E>),
    Pow(Box<E>, u8),
    Sin(Box<E>),
    Cos(Box<E>),
    /// exp(sin a): bounded
    Exp(Box<E>),
    /// sqrt(1 + a²)
    Sqrt(Box<E>),
}

fn tree() -> impl Strategy<Value = E> {
    let leaf = prop_oneof![(0usize..3).prop_map(E::Var), (-5i32..6, 1i32..4).prop_map(|(n, d)| E::Const(n, d))];
    leaf.prop_recursive(5, 40, 2, |inner| {
        prop_oneof![
            (inner.clone(), inner.clone()).prop_map(|(a, b)| E::Add(Box::new(a), Box::new(b))),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| E::Sub(Box::new(a), Box::new(b))),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| E::Mul(Box::new(a), Box::new(b))),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| E::Div(Box::new(a), Box::new(b))),
            (inner.clone(), 0u8..4).prop_map(|(a, n)| E::Pow(Box::new(a), n)),
            inner.clone().prop_map(|a| E::Sin(Box::new(a))),
            inner.clone().prop_map(|a| E::Cos(Box::new(a))),
            inner.clone().prop_map(|a| E::Exp(Box::new(a))),
            inner.prop_map(|a| E::Sqrt(Box::new(a))),
        ]
    })
}

fn value(e: &E, x: &[f64]) -> f64 {
    match e {
        E::Var(i) => x[*i],
        E::Const(n, d) => *n as f64 / *d as f64,
        E::Add(a, b) => value(a, x) + value(b, x),
        E::Sub(a, b) => value(a, x) - value(b, x),
        E::Mul(a, b) => value(a, x) * value(b, x),
        E::Div(a, b) => value(a, x) / (1.0 + value(b, x).powi(2)),
        E::Pow(a, n) => value(a, x).powi(*n as i32),
        E::Sin(a) => value(a, x).sin(),
        E::Cos(a) => value(a, x).cos(),
        E::Exp(a) => value(a, x).sin().exp(),
        E::Sqrt(a) => (1.0 + value(a, x).powi(2)).sqrt(),
    }
}

fn build(p: &mut Pool, e: &E, vars: &[ExprId]) -> ExprId {
    match e {
        E::Var(i) => vars[*i],
        E::Const(n, d) => p.num(Num::rat(*n as i128, *d as i128)),
        E::Add(a, b) => {
            let (a, b) = (build(p, a, vars), build(p, b, vars));
            p.add2(a, b)
        }
        E::Sub(a, b) => {
            let (a, b) = (build(p, a, vars), build(p, b, vars));
            p.sub(a, b)
        }
        E::Mul(a, b) => {
            let (a, b) = (build(p, a, vars), build(p, b, vars));
            p.mul2(a, b)
        }
        E::Div(a, b) => {
            let (a, b) = (build(p, a, vars), build(p, b, vars));
            let b2 = p.powi(b, 2);
            let one = p.one();
            let d = p.add2(one, b2);
            p.div(a, d)
        }
        E::Pow(a, n) => {
            let a = build(p, a, vars);
            p.powi(a, *n as i128)
        }
        E::Sin(a) => {
            let a = build(p, a, vars);
            p.func(Func::Sin, a)
        }
        E::Cos(a) => {
            let a = build(p, a, vars);
            p.func(Func::Cos, a)
        }
        E::Exp(a) => {
            let a = build(p, a, vars);
            let s = p.func(Func::Sin, a);
            p.func(Func::Exp, s)
        }
        E::Sqrt(a) => {
            let a = build(p, a, vars);
            let a2 = p.powi(a, 2);
            let one = p.one();
            let s = p.add2(one, a2);
            p.sqrt(s)
        }
    }
}

fn setup(e: &E) -> (Pool, ExprId, Vec<ExprId>) {
    let mut p = Pool::new();
    let vars: Vec<ExprId> = (0..3).map(|i| p.symbol_expr(&format!("x{i}"), SymKind::Free(i))).collect();
    let r = build(&mut p, e, &vars);
    (p, r, vars)
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn construction_preserves_value(e in tree(), x in prop::array::uniform3(-2.0f64..2.0)) {
        let (p, r, _) = setup(&e);
        let direct = value(&e, &x);
        prop_assume!(direct.is_finite() && direct.abs() < 1e8);
        let v = eval_expr(&p, r, &x);
        prop_assert!(close(v, direct, 1e-9), "{} vs {}", v, direct);
    }

    #[test]
    fn expansion_preserves_value(e in tree(), x in prop::array::uniform3(-2.0f64..2.0)) {
        let (mut p, r, _) = setup(&e);
        let direct = value(&e, &x);
        prop_assume!(direct.is_finite() && direct.abs() < 1e8);
        let ex = expand(&mut p, r, &mut ExpandMemo::default());
        let v = eval_expr(&p, ex, &x);
        prop_assert!(close(v, direct, 1e-8), "{} vs {}", v, direct);
    }

    #[test]
    fn factoring_preserves_value(e in tree(), x in prop::array::uniform3(-2.0f64..2.0)) {
        let (mut p, r, _) = setup(&e);
        let direct = value(&e, &x);
        prop_assume!(direct.is_finite() && direct.abs() < 1e8);
        let ex = expand(&mut p, r, &mut ExpandMemo::default());
        let f = factor(&mut p, ex, &mut FactorMemo::default());
        let v = eval_expr(&p, f, &x);
        prop_assert!(close(v, direct, 1e-8), "{} vs {}", v, direct);
    }

    #[test]
    fn derivative_matches_central_difference(e in tree(), x in prop::array::uniform3(-2.0f64..2.0), k in 0usize..3) {
        let (mut p, r, vars) = setup(&e);
        let s = p.as_sym(vars[k]).unwrap_or_else(|| unreachable!());
        let d = partial_once(&mut p, r, s);
        let sym = eval_expr(&p, d, &x);
        let fd = |h: f64| {
            let (mut xp, mut xm) = (x, x);
            xp[k] += h;
            xm[k] -= h;
            (value(&e, &xp) - value(&e, &xm)) / (2.0 * h)
        };
        // Central differences at h and h/2: their truncation errors are
        // h² f‴/6 and a quarter of it, so their gap is 3/4 of the first's.
        // Where the gap is not small the differences do not resolve the
        // function (cos(19683/x²) near x = 1 turns faster than h), and the
        // case says nothing; elsewhere the Richardson value (4 d(h/2) − d(h))/3
        // is the derivative to O(h⁴) plus rounding ε f/h.
        let (d1, d2) = (fd(1e-5), fd(5e-6));
        prop_assume!(d1.is_finite() && d2.is_finite() && sym.is_finite() && sym.abs() < 1e4);
        let scale = 1.0 + value(&e, &x).abs();
        prop_assume!((d1 - d2).abs() <= 1e-6 * (scale + sym.abs()));
        let fd = (4.0 * d2 - d1) / 3.0;
        prop_assert!((sym - fd).abs() <= 1e-5 * (scale + sym.abs()), "{} vs {}", sym, fd);
    }
}
