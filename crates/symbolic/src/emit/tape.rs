//! A tape emitted as straight-line Rust: one temporary per operation that
//! is used more than once, symbols loaded from the generated structs,
//! sines and cosines of one argument taken together, powers as products.

use super::*;
use crate::algebra::expr::{Func, SymId, SymKind};
use crate::lower::tape::{Op, Tape};
use crate::mechanics::equations::Equations;
use crate::num::Num;
use proc_macro2::TokenStream;
use quote::{format_ident, quote};

/// The expression that reads symbol `s` in a generated function (whose
/// arguments are `t, q, w, p, r, u` and, for the Jacobians, `a`).
pub(crate) fn symbol_load(m: &crate::elaborate::Model, s: SymId) -> TokenStream {
    match m.pool.symbol(s).kind {
        SymKind::Time => quote!(t),
        SymKind::Param(k) => element_access(&quote!(p), family_of(&m.params, k), k, None),
        SymKind::ParamRate(k, order) => {
            let fam = family_of(&m.params, k);
            let extra = (fam.varying.unwrap_or(1) > 1).then_some(order as usize - 1);
            element_access(&quote!(r), fam, k, extra)
        }
        SymKind::Input(k) => element_access(&quote!(u), family_of(&m.inputs, k), k, None),
        SymKind::Coord(k) => quote!(q[#k]),
        SymKind::Vel(k) => quote!(w[#k]),
        SymKind::Acc(k) => quote!(a[#k]),
        SymKind::Free(_) => quote!(0.0),
    }
}

/// Emits one temporary per arithmetic operation of the tape (see
/// [`Temps`]); returns the body and, per output, the expression (a
/// temporary, a literal or a load).
pub(crate) fn emit_tape(eq: &Equations, tape: &Tape) -> (TokenStream, Vec<TokenStream>) {
    let (mut body, rest, outs) = emit_tape_cut(eq, tape, 0);
    body.extend(rest);
    (body, outs)
}

/// [`emit_tape`] in two parts: the operations up to the last one that the
/// first `cut` outputs need (with the temporaries' declaration), and the
/// rest.
pub(crate) fn emit_tape_cut(eq: &Equations, tape: &Tape, cut: usize) -> (TokenStream, TokenStream, Vec<TokenStream>) {
    let m = &eq.model;
    let tape = &pair_sin_cos(tape);
    let last = tape.outputs[..cut].iter().max().map_or(0, |&i| i + 1);
    let mut val: Vec<TokenStream> = Vec::with_capacity(tape.ops.len());
    let count = tape.ops.iter().filter(|op| !matches!(op, Op::Const(_) | Op::Sym(_))).count();
    let mut temps = Temps::new(count, "tmp");
    let mut first = temps.declare();
    let mut body = TokenStream::new();
    let mut skip = false;
    // a small tape's leading pairs in batches of two to TRIG_BATCH, all
    // emitted at the first pair; the ops they cover are skipped
    let lead = if tape.op_count() <= INLINE_OPS { leading_pairs(tape) } else { Vec::new() };
    let batches: Vec<&[(usize, usize)]> = lead.chunks(TRIG_BATCH).filter(|b| b.len() >= 2).collect();
    let batched: usize = batches.iter().map(|b| b.len()).sum();
    let covered = lead.first().map_or(0..0, |&(i, _)| i..i + 2 * batched);
    for (i, op) in tape.ops.iter().enumerate() {
        if i == last {
            first.extend(std::mem::take(&mut body));
        }
        if i == covered.start && !covered.is_empty() {
            for batch in &batches {
                // one call of eom_tape::trig::sin_cos_array for the
                // batch's angles (coordinates, mostly)
                let k = batch.len();
                let args = batch.iter().map(|&(_, a)| &val[a]);
                body.extend(quote!(let (trig_s, trig_c): ([f64; #k], [f64; #k]) = ::eom::__private::sin_cos_array([#(#args),*]);));
                for (n, &(j, _)) in batch.iter().enumerate() {
                    let (v, w) = (format_ident!("v{}", j), format_ident!("v{}", j + 1));
                    let (stmt, [sv, cv]) = temps.bind_pair([&v, &w], quote!((trig_s[#n], trig_c[#n])));
                    body.extend(stmt);
                    let sine_first = matches!(tape.ops[j], Op::Fn(Func::Sin, _));
                    let (a, b) = if sine_first { (sv, cv) } else { (cv, sv) };
                    val.push(a);
                    val.push(b);
                }
            }
        }
        if std::mem::take(&mut skip) || covered.contains(&i) {
            continue;
        }
        let v = format_ident!("v{}", i);
        if let Some(a) = sin_cos_pair(tape, i) {
            let (stmt, [first, second]) = emit_sin_cos(&mut temps, tape, i, &val[a]);
            body.extend(stmt);
            val.push(first);
            val.push(second);
            skip = true;
            continue;
        }
        let expr = match op {
            Op::Const(c) => {
                val.push(lit(*c));
                continue;
            }
            Op::Sym(s) => {
                let load = symbol_load(m, *s);
                val.push(load);
                continue;
            }
            _ => op_expr(op, &|x| (val[x].clone(), false), false),
        };
        let (stmt, value) = temps.bind(&v, expr);
        body.extend(stmt);
        val.push(value);
    }
    if last >= tape.ops.len() {
        first.extend(std::mem::take(&mut body));
    }
    let outs = tape.outputs.iter().map(|&i| val[i].clone()).collect();
    (first, body, outs)
}

/// The argument's slot where slots `i` and `i + 1` of `tape` are the sine
/// and cosine (either order) of one argument, for one call of both.
pub(crate) fn sin_cos_pair(tape: &Tape, i: usize) -> Option<usize> {
    match (tape.ops.get(i)?, tape.ops.get(i + 1)?) {
        (Op::Fn(f, a), Op::Fn(g, b)) if a == b && matches!((f, g), (Func::Sin, Func::Cos) | (Func::Cos, Func::Sin)) => {
            Some(*a)
        }
        _ => None,
    }
}

/// One call of `eom_tape::trig::sin_cos` (out of line) of `x` for the
/// pair at slots `i`, `i + 1` ([`sin_cos_pair`]): its statement and the
/// two values in the slots' order.
pub(crate) fn emit_sin_cos(
    temps: &mut Temps,
    tape: &Tape,
    i: usize,
    x: &TokenStream,
) -> (TokenStream, [TokenStream; 2]) {
    let (v, w) = (format_ident!("v{}", i), format_ident!("v{}", i + 1));
    let (stmt, [sv, cv]) = temps.bind_pair([&v, &w], quote!(::eom::__private::sin_cos(#x)));
    let sine_first = matches!(tape.ops[i], Op::Fn(Func::Sin, _));
    (stmt, if sine_first { [sv, cv] } else { [cv, sv] })
}

/// The expression of an arithmetic operation (not a constant or a load)
/// whose operand slot `x` reads `arg(x)`: its expression, and whether it
/// is laned (an `eom_tape::lanes::Lanes` of [`emit_laned`]; `lanes` for
/// an operation of a lane family). The same tokens serve both: the lanes'
/// operators take a scalar on either side, and what has no operator (a
/// call, a power other than the square) maps each lane through the scalar
/// expression.
pub(crate) fn op_expr(op: &Op, arg: &dyn Fn(usize) -> (TokenStream, bool), lanes: bool) -> TokenStream {
    let val = |x: &usize| arg(*x).0;
    // a call `f(x)` of one operand, lane by lane where it is laned
    let call1 = |x: usize, f: &dyn Fn(&TokenStream) -> TokenStream| -> TokenStream {
        let (e, laned) = arg(x);
        if laned {
            let y = quote!(y);
            let body = f(&y);
            quote!(#e.map(|y: f64| #body))
        } else {
            f(&e)
        }
    };
    let call2 = |a: usize, b: usize, f: &dyn Fn(&TokenStream, &TokenStream) -> TokenStream| -> TokenStream {
        let ((ea, la), (eb, lb)) = (arg(a), arg(b));
        if la || lb {
            let splat = |e: TokenStream, l: bool| if l { e } else { quote!(::eom::__private::Lanes::splat(#e)) };
            let (ya, yb) = (quote!(ya), quote!(yb));
            let body = f(&ya, &yb);
            let (ea, eb) = (splat(ea, la), splat(eb, lb));
            quote!(#ea.zip_map(#eb, |ya: f64, yb: f64| #body))
        } else {
            f(&ea, &eb)
        }
    };
    match op {
        Op::Add(c0, ts) if ts.len() > LONG_SUM => {
            // Long sums as statements: a chain `a + b + ...` of thousands of
            // terms nests deeply enough to overflow rustc's stack.
            let init = lit(*c0);
            let steps = ts.iter().map(|(c, x)| {
                let x = &val(x);
                match *c {
                    1.0 => quote!(s += #x;),
                    -1.0 => quote!(s -= #x;),
                    c => {
                        let l = lit(c);
                        quote!(s += #l * #x;)
                    }
                }
            });
            if lanes {
                quote!({ let mut s = ::eom::__private::Lanes::splat(#init); #(#steps)* s })
            } else {
                quote!({ let mut s: f64 = #init; #(#steps)* s })
            }
        }
        Op::Add(c0, ts) => {
            let mut e = if *c0 == 0.0 { TokenStream::new() } else { lit(*c0) };
            for (k, (c, x)) in ts.iter().enumerate() {
                let x = &val(x);
                let first = e.is_empty() && k == 0;
                e = match (*c, first) {
                    (1.0, true) => quote!(#x),
                    (-1.0, true) => quote!(-#x),
                    (c, true) => {
                        let l = lit(c);
                        quote!(#l * #x)
                    }
                    (1.0, false) => quote!(#e + #x),
                    (-1.0, false) => quote!(#e - #x),
                    (c, false) if c < 0.0 => {
                        let l = lit(-c);
                        quote!(#e - #l * #x)
                    }
                    (c, false) => {
                        let l = lit(c);
                        quote!(#e + #l * #x)
                    }
                };
            }
            e
        }
        Op::Mul(c, fs) => {
            let mut num: Vec<TokenStream> = Vec::new();
            let mut den: Vec<TokenStream> = Vec::new();
            for (x, k) in fs {
                let (x, laned) = arg(*x);
                let (neg, k) = if k.is_negative() { (true, k.neg()) } else { (false, *k) };
                let f = match k.as_int() {
                    Some(1 | 2) => power(&x, k),
                    _ if laned => {
                        let y = quote!(y);
                        let p = power(&y, k);
                        quote!(#x.map(|y: f64| #p))
                    }
                    _ => power(&x, k),
                };
                if neg { den.push(f) } else { num.push(f) }
            }
            let mut e = match num.split_first() {
                None => lit(c.abs()),
                Some((first, rest)) => {
                    let mut e = quote!(#first);
                    for f in rest {
                        e = quote!(#e * #f);
                    }
                    if c.abs() != 1.0 {
                        let l = lit(c.abs());
                        e = quote!(#l * #e);
                    }
                    e
                }
            };
            if !den.is_empty() {
                let mut d = den[0].clone();
                for f in &den[1..] {
                    d = quote!(#d * #f);
                }
                e = if den.len() == 1 { quote!(#e / #d) } else { quote!(#e / (#d)) };
            }
            if *c < 0.0 { quote!(-(#e)) } else { e }
        }
        Op::Pow(a, b) => call2(*a, *b, &|a, b| quote!(f64::powf(#a, #b))),
        Op::Fn(f, a) => {
            let name = format_ident!("{}", f.name());
            match f {
                // eom's kernel for small angles (eom_tape::trig), as the interpreter
                Func::Sin | Func::Cos => call1(*a, &|a| quote!(::eom::__private::#name(#a))),
                _ => call1(*a, &|a| quote!(f64::#name(#a))),
            }
        }
        Op::Atan2(a, b) => call2(*a, *b, &|a, b| quote!(f64::atan2(#a, #b))),
        Op::Const(_) | Op::Sym(_) => unreachable!("loads have no expression"),
    }
}

/// `x^k` for `k > 0`, as generated code computes it (see [`crate::lower::tape::pow_num`]).
pub(crate) fn power(x: &TokenStream, k: Num) -> TokenStream {
    if let Some(n) = k.as_int() {
        return match n {
            1 => quote!(#x),
            2 => quote!((#x * #x)),
            _ => {
                let n = n as i32;
                quote!(f64::powi(#x, #n))
            }
        };
    }
    if k == Num::rat(1, 2) {
        return quote!(f64::sqrt(#x));
    }
    if let Num::Rat(n, 2) = k {
        let n = n as i32;
        return quote!(f64::powi(f64::sqrt(#x), #n));
    }
    let l = lit(k.to_f64());
    quote!(f64::powf(#x, #l))
}
