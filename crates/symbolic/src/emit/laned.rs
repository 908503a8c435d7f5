//! A laned tape emitted as Rust: the operations an index family repeats
//! computed side by side, four lanes a vector (`eom_tape::lanes::Lanes`),
//! with the scalar code's values bit for bit.

use super::*;
use crate::algebra::expr::Func;
use crate::lower::tape::Op;
use crate::mechanics::equations::Equations;
use proc_macro2::TokenStream;
use quote::{format_ident, quote};

/// The statements of a laned tape ([`crate::lower::lanes::Laned`]) and, per
/// output, its expression: each family in one statement over
/// `eom_tape::lanes::Lanes`, four lanes a vector (a family of loads
/// gathers them; a sine family and the cosine family of its argument, one
/// `sin_cos_lanes` call), the scalar operations as [`emit_tape`] writes
/// them, reading lane `b` of family `f` as `ln[f·C + b/4].lane(b % 4)`
/// (`C` vectors a family). The families live in one scratch array `ln`,
/// the scalar temporaries in [`Temps`].
pub(crate) fn emit_laned(eq: &Equations, laned: &crate::lower::lanes::Laned) -> (TokenStream, Vec<TokenStream>) {
    let m = &eq.model;
    let (tape, n) = (&laned.tape, laned.lanes);
    let member = laned.member_of();
    let nf = laned.families.len();
    let scalar_ops = tape
        .ops
        .iter()
        .enumerate()
        .filter(|(i, op)| member[*i].is_none() && !matches!(op, Op::Const(_) | Op::Sym(_)))
        .count();
    let mut temps = Temps::new(scalar_ops, "tmp");
    let mut body = temps.declare();
    // vectors of four lanes a family
    let c = n.div_ceil(4);
    let nv = nf * c;
    body.extend(quote!(let mut ln = [::eom::__private::Lanes::default(); #nv];));
    let mut val: Vec<TokenStream> = vec![TokenStream::new(); tape.ops.len()];
    let mut skip_to = 0usize;
    for (i, op) in tape.ops.iter().enumerate() {
        if i < skip_to {
            continue;
        }
        if let Some((f, b)) = member[i] {
            debug_assert_eq!(b, 0, "a family starts at its lane 0");
            let vector = |f: usize, b: usize| f * c + b / 4;
            for b in 0..n {
                let (v, l) = (vector(f, b), b % 4);
                val[i + b] = quote!(ln[#v].lane(#l));
            }
            skip_to = i + n;
            let cosines = match op {
                Op::Fn(Func::Sin, _) => member.get(i + n).copied().flatten().filter(|&(g, _)| {
                    (0..n).all(|b| tape.ops[i + n + b] == Op::Fn(Func::Cos, tape.ops[i + b].operands()[0]))
                        && g == f + 1
                }),
                _ => None,
            };
            for k in 0..c {
                let v = vector(f, 4 * k);
                // the family's operands: a laned operand (of lane 0) stands for its family
                let arg = |x: usize| -> (TokenStream, bool) {
                    match member[x] {
                        Some((g, lane)) => {
                            debug_assert_eq!(lane, 0, "lane 0 reads lane 0 of its operands' families");
                            let w = vector(g, 4 * k);
                            (quote!(ln[#w]), true)
                        }
                        None => (val[x].clone(), false),
                    }
                };
                let stmt = match (op, cosines) {
                    (Op::Sym(_), _) => {
                        // lanes beyond the family repeat its first members
                        let loads = (0..4).map(|l| match tape.ops[i + (4 * k + l) % n] {
                            Op::Sym(s) => symbol_load(m, s),
                            _ => unreachable!("a family of loads"),
                        });
                        quote!(ln[#v] = ::eom::__private::Lanes::gather([#(#loads),*]);)
                    }
                    (Op::Fn(_, a), Some((g, _))) => {
                        // and the cosine family of the same argument, which follows
                        let (x, _) = arg(*a);
                        let w = vector(g, 4 * k);
                        quote!({ let (s, c) = ::eom::__private::sin_cos_lanes(#x); ln[#v] = s; ln[#w] = c; })
                    }
                    _ => {
                        let e = op_expr(op, &arg, true);
                        quote!(ln[#v] = #e;)
                    }
                };
                body.extend(stmt);
            }
            if let Some((g, _)) = cosines {
                for b in 0..n {
                    let (v, l) = (vector(g, b), b % 4);
                    val[i + n + b] = quote!(ln[#v].lane(#l));
                }
                skip_to = i + 2 * n;
            }
            continue;
        }
        match op {
            Op::Const(c) => val[i] = lit(*c),
            Op::Sym(s) => val[i] = symbol_load(m, *s),
            Op::Fn(_, a) if member.get(i + 1) == Some(&None) && sin_cos_pair(tape, i).is_some() => {
                let (stmt, [first, second]) = emit_sin_cos(&mut temps, tape, i, &val[*a]);
                body.extend(stmt);
                val[i] = first;
                val[i + 1] = second;
                skip_to = i + 2;
            }
            _ => {
                let e = op_expr(op, &|x| (val[x].clone(), false), false);
                let (stmt, value) = temps.bind(&format_ident!("v{}", i), e);
                body.extend(stmt);
                val[i] = value;
            }
        }
    }
    let outs = tape.outputs.iter().map(|&i| val[i].clone()).collect();
    (body, outs)
}
