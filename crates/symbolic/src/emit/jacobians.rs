//! The generated Jacobians (`linearize`): `jacobian_terms` as code for
//! small models and, above [`TAPE_OPS`] operations, as an evaluation of
//! their tape carried as text; `linearize` solving for `A` and `B`.

use super::*;
use crate::algebra::expr::{ExprId, SymId};
use crate::lower::tape::{Op, Tape};
use crate::mechanics::equations::Equations;
use crate::mechanics::linearize::Block;
use proc_macro2::TokenStream;
use quote::{format_ident, quote};

/// The inherent `jacobian_terms` and `linearize` methods and the input
/// names (see [`crate::mechanics::linearize`]).
pub(crate) fn linearize_fn(eq: &Equations) -> TokenStream {
    let mut eq = eq.clone();
    let jac = crate::mechanics::linearize::jacobians(&mut eq);
    let (nq, nv, n, nu) = (eq.nq(), eq.nv(), jac.n, jac.nu);
    let n_names = names(&eq.model.name);
    let mn = &n_names.model;
    let pr = quote!(::eom::__private);
    let args = point_args(&eq);
    let terms_args = quote!(#args, a: &#pr::nalgebra::SVector<f64, #nv>);
    let outputs = jac.outputs();
    let tape = crate::lower::tape::compile(&eq.model.pool, &outputs);
    let blocks = jac.blocks();
    let terms_body = if tape.op_count() > TAPE_OPS {
        jacobian_terms_from_tape(&eq, tape, &blocks)
    } else {
        jacobian_terms_compiled(&eq, &tape, &outputs, &blocks)
    };
    let zero = |e: ExprId| eq.model.pool.is_zero(e);
    // The acceleration columns that are not zero by structure: one solve each.
    let nonzero = |b: &Block, k: usize| (0..b.rows).any(|i| !zero(outputs[b.at(i, k)]));
    let [_, _, accel_x, accel_u] = &blocks;
    let cols_x: Vec<usize> = (0..n).filter(|&k| nonzero(accel_x, k)).collect();
    let cols_u: Vec<usize> = (0..nu).filter(|&c| nonzero(accel_u, c)).collect();
    let input_names = eq.model.inputs.elements.iter().map(|e| e.name.as_str());
    let terms = quote!(#pr::JacobianTerms<#nq, #nv, #n, #nu>);
    let terms_new = quote!(#pr::JacobianTerms::<#nq, #nv, #n, #nu>);
    quote! {
        /// Number of inputs (flattened, in declaration order).
        pub const NU: usize = #nu;
        /// Input names, in the column order of the `B` of [`Self::linearize`].
        pub const INPUTS: [&'static str; #nu] = [#(#input_names),*];
        /// The un-solved Jacobian terms at the accelerations `a` (see
        /// the runtime's `JacobianTerms`): `∂(B w)/∂x`, `∂(B w)/∂u` and
        /// `∂f/∂x − (∂M/∂x) a`, `∂f/∂u − (∂M/∂u) a`, from the symbolic
        /// partials.
        #[allow(unused_variables, unused_mut, clippy::all)]
        pub fn jacobian_terms(#terms_args) -> #terms {
            let mut j = #terms_new {
                rates_x: #pr::nalgebra::SMatrix::zeros(),
                rates_u: #pr::nalgebra::SMatrix::zeros(),
                accel_x: #pr::nalgebra::SMatrix::zeros(),
                accel_u: #pr::nalgebra::SMatrix::zeros(),
            };
            #terms_body
            j
        }
        /// The Jacobians `A = ∂F/∂x` (`(nq+nv)²`) and `B = ∂F/∂u` of
        /// `der(x) = F(x, u, t)`, `x = (q, w)`, from the symbolic partials of
        /// `B w`, `f` and `M` (one Cholesky factorization of `M`).
        #[allow(unused_variables, unused_mut, clippy::all)]
        pub fn linearize(#args) -> ::core::result::Result<(#pr::nalgebra::SMatrix<f64, #n, #n>, #pr::nalgebra::SMatrix<f64, #n, #nu>), #pr::EvalError> {
            let d = <#mn as #pr::Model<#nq, #nv>>::dynamics(t, q, w, p, r, u);
            let chol = #pr::Cholesky::new(d.mass)?;
            let a = chol.solve(&d.forces);
            let j = Self::jacobian_terms(t, q, w, p, r, u, &a);
            let mut ja = #pr::nalgebra::SMatrix::<f64, #n, #n>::zeros();
            let mut jb = #pr::nalgebra::SMatrix::<f64, #n, #nu>::zeros();
            ja.fixed_rows_mut::<#nq>(0).copy_from(&j.rates_x);
            jb.fixed_rows_mut::<#nq>(0).copy_from(&j.rates_u);
            for k in [#(#cols_x),*] {
                let s = chol.solve(&j.accel_x.column(k).into_owned());
                ja.fixed_view_mut::<#nv, 1>(#nq, k).copy_from(&s);
            }
            for c in [#(#cols_u),*] {
                let s = chol.solve(&j.accel_u.column(c).into_owned());
                jb.fixed_view_mut::<#nv, 1>(#nq, c).copy_from(&s);
            }
            Ok((ja, jb))
        }
    }
}

/// Operations above which a model's Jacobians are evaluated from their
/// tape instead of compiled (`jacobian_terms_from_tape`).
///
/// rustc's time grows with the code it compiles, and the Jacobians are most
/// of a big model's code: the launcher 2×3×2's are 11 270 operations
/// against 4 478 for its `dynamics`, and were 25 s of the 34 s its crate
/// took to compile in release (`-Z time-passes`, docs/notes/speed-history.md "Build
/// times"). They are called once per point of a frozen-time analysis, not
/// once per step, where an interpreted tape costs little; small models keep
/// compiled Jacobians.
pub const TAPE_OPS: usize = 8000;

/// The body of a compiled `jacobian_terms`: its tape as straight-line code,
/// each structurally non-zero entry stored into `j`.
pub(crate) fn jacobian_terms_compiled(
    eq: &Equations,
    tape: &Tape,
    outputs: &[ExprId],
    blocks: &[Block; 4],
) -> TokenStream {
    let (mut body, outs) = emit_tape(eq, tape);
    for b in blocks {
        let field = format_ident!("{}", b.field);
        for i in 0..b.rows {
            for k in 0..b.cols {
                let idx = b.at(i, k);
                if !eq.model.pool.is_zero(outputs[idx]) {
                    let v = &outs[idx];
                    body.extend(quote!(j.#field[(#i, #k)] = #v;));
                }
            }
        }
    }
    body
}

/// The body of a `jacobian_terms` that evaluates its tape (for Jacobians
/// of more than [`TAPE_OPS`] operations): the tape, its symbols renumbered
/// in the order they are first read, is a string constant in
/// [`Tape::to_text`]'s form, read once per process; the body loads those
/// symbols' values from the arguments, evaluates the tape
/// ([`eom_tape::Program::eval`], the interpreter's arithmetic) and copies
/// its outputs, block by block, into `j`.
pub(crate) fn jacobian_terms_from_tape(eq: &Equations, mut tape: Tape, blocks: &[Block; 4]) -> TokenStream {
    let pr = quote!(::eom::__private);
    let mut loads = Vec::new();
    let mut index = std::collections::HashMap::new();
    for op in &mut tape.ops {
        if let Op::Sym(s) = op {
            let k = *index.entry(*s).or_insert_with(|| {
                let k = loads.len();
                loads.push(symbol_load(&eq.model, *s));
                k
            });
            *s = SymId(k as u32);
        }
    }
    let ns = loads.len();
    let stores = loads.iter().enumerate().map(|(k, l)| quote!(x[#k] = #l;));
    let text = tape.to_text();
    let copies = blocks.iter().map(|b| {
        let (field, base, rows, cols) = (format_ident!("{}", b.field), b.first, b.rows, b.cols);
        quote! {
            for i in 0..#rows {
                for k in 0..#cols {
                    j.#field[(i, k)] = o[#base + i * #cols + k];
                }
            }
        }
    });
    quote! {
        static TAPE: ::std::sync::OnceLock<#pr::Program> = ::std::sync::OnceLock::new();
        let tape = TAPE.get_or_init(|| {
            #pr::Tape::from_text(#text, #ns).expect("the tape the macro wrote reads back").program()
        });
        let mut x = [0.0f64; #ns];
        #(#stores)*
        let o = tape.eval(&x, &mut ::std::vec::Vec::new());
        #(#copies)*
    }
}
