//! Rust code generation for derived equations of motion.
//!
//! For a model `X` the generated code is: `XParameters` (every parameter,
//! indexed families as nested fixed-size arrays, serde-serializable),
//! `XRates` (the declared rates of time-varying parameters: a scalar for a
//! first-order rate, an array `[first, second, ...]` for higher orders),
//! `XInputs`, the unit struct `X`, and `impl eom::Model<NQ, NV> for X`.
//! The body of `dynamics` is the common-subexpression-eliminated tape of the
//! mass matrix, forces and kinematics: one temporary per shared node (a
//! `let`, or a slot of a scratch array in big functions: [`Temps`]),
//! structural zeros of `M` skipped, nalgebra static matrices, no
//! allocation; `solve_mass` is the LDLᵀ of [`crate::factor`].
//!
//! With [`Options::linearize`] it also has the inherent `jacobian_terms`
//! and `linearize` (symbolic Jacobians): code for small models, and above
//! [`TAPE_OPS`] operations an evaluation of their tape, which the generated
//! function carries as text. Generated code refers to the
//! runtime only through `::eom::__private`.

use crate::ast;
use crate::equations::Equations;
use crate::error::{Error, Errors, Loc};
use crate::expr::{ExprId, Func, SymId, SymKind};
use crate::linearize::Block;
use crate::model::{Family, Table};
use crate::num::Num;
use crate::tape::{Op, Tape};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};

/// A failed expansion: the errors, and stub items to emit beside them so
/// that code using the model does not fail a second time.
#[derive(Debug)]
pub struct Failure {
    /// Every error found.
    pub errors: Errors,
    /// Stub items (structs and an impl whose bodies are never run).
    pub stub: TokenStream,
}

/// What to generate besides the equations of motion.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Options {
    /// Emit `jacobian_terms` and `linearize` (the symbolic Jacobians of the
    /// whole right side: for a big model several times the operations of
    /// its evaluation, and so carried as a tape above [`TAPE_OPS`]). Asked
    /// for with `linearize` in the macro call.
    pub linearize: bool,
}

/// Expands an inline model (the tokens inside `eom::model! { ... }`).
pub fn expand_tokens(ts: TokenStream, opts: Options) -> Result<TokenStream, Failure> {
    let ast = crate::parse::parse_tokens(ts).map_err(|errors| Failure { errors, stub: TokenStream::new() })?;
    expand_ast(&ast, opts)
}

/// Expands a model file's text.
pub fn expand_text(src: &str, opts: Options) -> Result<TokenStream, Failure> {
    let ast = crate::parse::parse_text(src).map_err(|errors| Failure { errors, stub: TokenStream::new() })?;
    expand_ast(&ast, opts)
}

fn expand_ast(ast: &ast::Model, opts: Options) -> Result<TokenStream, Failure> {
    let derived = crate::model::elaborate(ast).and_then(crate::equations::derive);
    match derived {
        Ok(eq) => Ok(generate(&eq, opts)),
        Err(errors) => Err(Failure { errors, stub: stub(ast) }),
    }
}

fn ident(name: &str) -> Ident {
    const KEYWORDS: [&str; 38] = [
        "as", "async", "await", "break", "const", "continue", "dyn", "else", "enum", "extern", "false", "fn", "for",
        "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut", "pub", "ref", "return", "static", "struct",
        "trait", "true", "type", "unsafe", "use", "where", "while", "abstract", "become", "box", "do",
    ];
    if KEYWORDS.contains(&name) { Ident::new_raw(name, Span::call_site()) } else { Ident::new(name, Span::call_site()) }
}

fn lit(x: f64) -> TokenStream {
    let l = Literal::f64_unsuffixed(x.abs());
    if x < 0.0 { quote!((-#l)) } else { quote!(#l) }
}

/// `f64`, `[f64; n]`, `[[f64; m]; n]` ... for a family, with `extra` as the
/// innermost dimension (rates of order > 1).
fn field_type(dims: &[usize], extra: Option<usize>) -> TokenStream {
    let mut ty = quote!(f64);
    if let Some(n) = extra {
        ty = quote!([#ty; #n]);
    }
    for &d in dims.iter().rev() {
        ty = quote!([#ty; #d]);
    }
    ty
}

fn field_default(dims: &[usize], extra: Option<usize>) -> TokenStream {
    let mut v = quote!(0.0);
    if let Some(n) = extra {
        v = quote!([#v; #n]);
    }
    for &d in dims.iter().rev() {
        v = quote!([#v; #d]);
    }
    v
}

/// `base.name[i][j]` for flat element `k` of a family.
fn element_access(base: &TokenStream, fam: &Family, k: usize, extra: Option<usize>) -> TokenStream {
    let name = ident(&fam.name);
    let idx = fam.unflatten(k - fam.start);
    let mut out = quote!(#base.#name);
    for (d, v) in idx.iter().enumerate() {
        let i = (v - fam.lows[d]) as usize;
        out = quote!(#out[#i]);
    }
    if let Some(e) = extra {
        out = quote!(#out[#e]);
    }
    out
}

fn family_of(table: &Table, k: usize) -> &Family {
    &table.families[table.elements[k].family]
}

struct Names {
    params: Ident,
    rates: Ident,
    inputs: Ident,
    model: Ident,
}

fn names(model: &str) -> Names {
    Names {
        params: format_ident!("{}Parameters", model),
        rates: format_ident!("{}Rates", model),
        inputs: format_ident!("{}Inputs", model),
        model: format_ident!("{}", model),
    }
}

fn data_struct(name: &Ident, doc: &str, fields: &[(String, TokenStream, TokenStream)]) -> TokenStream {
    let decl = fields.iter().map(|(n, ty, _)| {
        let id = ident(n);
        quote!(pub #id: #ty,)
    });
    let init = fields.iter().map(|(n, _, d)| {
        let id = ident(n);
        quote!(#id: #d,)
    });
    quote! {
        #[doc = #doc]
        #[derive(Clone, Debug, PartialEq, ::eom::__private::serde::Serialize, ::eom::__private::serde::Deserialize)]
        #[serde(crate = "::eom::__private::serde", deny_unknown_fields)]
        #[allow(non_snake_case)]
        pub struct #name { #(#decl)* }
        impl ::core::default::Default for #name {
            fn default() -> Self { Self { #(#init)* } }
        }
    }
}

/// Largest evaluation (operations after CSE) whose `dynamics` and
/// `solve_mass` are marked `#[inline]`. A small model's evaluation costs
/// tens of nanoseconds, where the call and the copies of its result are
/// worth removing (the 16-link cart: 1 283 operations, `eom derive`); a
/// large one (the 2×3×2 launcher: 4 478) would only be compiled again in
/// every crate that calls it, as the launcher's was in three builds of
/// the test suite (docs/speed.md "Test suite").
pub const INLINE_OPS: usize = 2000;

/// Generates the Rust items for derived equations.
pub fn generate(eq: &Equations, opts: Options) -> TokenStream {
    let lin = if opts.linearize { linearize_fn(eq) } else { inputs_consts(eq) };
    let m = &eq.model;
    let n = names(&m.name);
    let (nq, nv) = (eq.nq(), eq.nv());
    let param_fields: Vec<_> = m
        .params
        .families
        .iter()
        .map(|f| (f.name.clone(), field_type(&f.dims, None), field_default(&f.dims, None)))
        .collect();
    let rate_fields: Vec<_> = m
        .params
        .families
        .iter()
        .filter_map(|f| {
            let order = f.varying? as usize;
            let extra = (order > 1).then_some(order);
            Some((f.name.clone(), field_type(&f.dims, extra), field_default(&f.dims, extra)))
        })
        .collect();
    let input_fields: Vec<_> = m
        .inputs
        .families
        .iter()
        .map(|f| (f.name.clone(), field_type(&f.dims, None), field_default(&f.dims, None)))
        .collect();
    let doc_p = format!("Parameters of the `{}` model (SI units, as declared in the model file).", m.name);
    let doc_r = format!(
        "Rates of the time-varying parameters of `{}`: the first time derivative, or `[first, second, ...]` for a parameter declared `(t, n)`.",
        m.name
    );
    let doc_u = format!("Inputs of the `{}` model, supplied at every evaluation.", m.name);
    let ps = data_struct(&n.params, &doc_p, &param_fields);
    let rs = data_struct(&n.rates, &doc_r, &rate_fields);
    let us = data_struct(&n.inputs, &doc_u, &input_fields);

    let tape = crate::tape::compile(&m.pool, &{
        let mut v = eq.mass.clone();
        v.extend(&eq.forces);
        v.extend(&eq.rates);
        v.extend(&eq.margins);
        v
    });
    // the evaluation's statements, cut after M's last entry for the fused
    // `accelerations` (one pass for both functions)
    // (a large tape's repeated operations side by side, crate::lanes; it
    // has no fused `accelerations`, so no cut)
    let laned = if tape.op_count() > INLINE_OPS { crate::lanes::arrange(m, &pair_sin_cos(&tape)) } else { None };
    let (head, tail, outs) = match &laned {
        Some(laned) => {
            let (body, outs) = emit_laned(eq, laned);
            (body, TokenStream::new(), outs)
        }
        None => emit_tape_cut(eq, &tape, nv * nv),
    };
    let body = quote!(#head #tail);
    let inline = if tape.op_count() <= INLINE_OPS { quote!(#[inline]) } else { quote!() };
    let pr = quote!(::eom::__private);
    let args = point_args(eq);
    let mut m_sets = Vec::new();
    for i in 0..nv {
        for j in 0..nv {
            let e = eq.mass[i * nv + j];
            if m.pool.is_zero(e) {
                continue;
            }
            let v = &outs[i * nv + j];
            m_sets.push(quote!(mass[(#i, #j)] = #v;));
        }
    }
    // Structural non-zeros of M's lower triangle, for the elimination that
    // follows them (eom_runtime::Elimination).
    let pairs: Vec<(usize, usize)> = (0..nv)
        .flat_map(|i| (0..=i).map(move |j| (i, j)))
        .filter(|&(i, j)| !m.pool.is_zero(eq.mass[i * nv + j]))
        .collect();
    let pattern: Vec<TokenStream> = pairs.iter().map(|(i, j)| quote!((#i, #j))).collect();
    let solve = crate::factor::solve_body(
        nv,
        &pairs,
        quote!(#pr::solve_planned(<Self as #pr::Model<#nq, #nv>>::elimination(), mass, forces)),
    );
    let margin_of = |vals: Vec<&TokenStream>| -> TokenStream {
        // Smallest magnitude, with the sign of the product.
        if vals.is_empty() {
            return quote!(f64::INFINITY);
        }
        let mag = vals.iter().fold(quote!(f64::INFINITY), |acc, v| quote!(f64::min(#acc, f64::abs(#v))));
        let sign = vals.iter().fold(quote!(1.0f64), |acc, v| quote!(#acc * f64::signum(#v)));
        quote!((#sign) * (#mag))
    };
    let fused = if tape.op_count() <= INLINE_OPS {
        fused_accelerations(eq, (&head, &tail, &outs), &pairs, &margin_of)
    } else {
        TokenStream::new()
    };
    let f_vals = (0..nv).map(|i| &outs[nv * nv + i]);
    let q_vals = (0..nq).map(|i| &outs[nv * nv + nv + i]);
    let margin = margin_of((0..eq.margins.len()).map(|k| &outs[nv * nv + nv + nq + k]).collect());
    let mtape = crate::tape::compile(&m.pool, &eq.margins);
    let (mbody, mouts) = emit_tape(eq, &mtape);
    let margin_only = margin_of(mouts.iter().collect());
    let groups = eq.norm_groups.iter().map(|g| quote!(&[#(#g),*]));

    let etape = crate::tape::compile(&m.pool, &[eq.kinetic, eq.potential, eq.dissipation]);
    let (ebody, eouts) = emit_tape(eq, &etape);
    let (ek, ep, ed) = (&eouts[0], &eouts[1], &eouts[2]);

    let coord_names = m.coords.elements.iter().map(|c| c.name.as_str());
    let vel_names = m.velocities.iter().map(|v| v.name.as_str());
    let model_name = &m.name;
    let (pn, rn, un, mn) = (&n.params, &n.rates, &n.inputs, &n.model);
    let counts = eq.counts();
    let doc_model = format!(
        "The `{}` model: {} coordinates, {} velocities. Derived equations: {} distinct nodes, {} operations after CSE.",
        m.name, nq, nv, counts.equations.dag, counts.cse_ops
    );
    quote! {
        #ps
        #rs
        #us
        #[doc = #doc_model]
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
        pub struct #mn;
        impl #mn {
            /// Number of coordinates.
            pub const NQ: usize = #nq;
            /// Number of velocities.
            pub const NV: usize = #nv;
            #lin
        }
        impl #pr::Model<#nq, #nv> for #mn {
            type Parameters = #pn;
            type Rates = #rn;
            type Inputs = #un;
            const NAME: &'static str = #model_name;
            const COORDINATES: [&'static str; #nq] = [#(#coord_names),*];
            const VELOCITIES: [&'static str; #nv] = [#(#vel_names),*];
            const NORM_GROUPS: &'static [&'static [usize]] = &[#(#groups),*];
            const MASS_PATTERN: ::core::option::Option<&'static [(usize, usize)]> = ::core::option::Option::Some(&[#(#pattern),*]);
            fn elimination() -> ::core::option::Option<&'static #pr::Elimination> {
                static PLAN: ::std::sync::OnceLock<::core::option::Option<#pr::Elimination>> = ::std::sync::OnceLock::new();
                let pattern = <Self as #pr::Model<#nq, #nv>>::MASS_PATTERN.unwrap_or(&[]);
                PLAN.get_or_init(|| {
                    let plan = #pr::Elimination::new(#nv, pattern);
                    plan.saves_work().then_some(plan)
                })
                .as_ref()
            }
            #[allow(unused_variables, clippy::all)]
            #inline
            fn dynamics(#args) -> #pr::Dynamics<#nq, #nv> {
                #body
                let mut mass = #pr::nalgebra::SMatrix::<f64, #nv, #nv>::zeros();
                #(#m_sets)*
                let forces = #pr::nalgebra::SVector::<f64, #nv>::from([#(#f_vals),*]);
                let rates = #pr::nalgebra::SVector::<f64, #nq>::from([#(#q_vals),*]);
                #pr::Dynamics { mass, forces, rates, margin: #margin }
            }
            #fused
            /// `M a = f` by the LDLᵀ factorization over `MASS_PATTERN`,
            /// written out at derivation time (`eom_symbolic::factor`).
            #[allow(unused_variables, unused_mut, clippy::all)]
            #inline
            fn solve_mass(
                mass: &#pr::nalgebra::SMatrix<f64, #nv, #nv>,
                forces: &#pr::nalgebra::SVector<f64, #nv>,
            ) -> ::core::result::Result<#pr::nalgebra::SVector<f64, #nv>, #pr::EvalError> {
                #solve
            }
            #[allow(unused_variables, clippy::all)]
            fn kinematic_margin(t: f64, q: &#pr::nalgebra::SVector<f64, #nq>, p: &#pn, r: &#rn) -> f64 {
                #mbody
                #margin_only
            }
            #[allow(unused_variables, clippy::all)]
            fn energy(#args) -> #pr::Energy {
                #ebody
                #pr::Energy { kinetic: #ek, potential: #ep, dissipation: #ed }
            }
        }
    }
}

/// A small model's `accelerations` (tapes up to [`INLINE_OPS`]
/// operations) in one body: the tape up to M's last entry, the
/// factorization of [`crate::factor::steps`], the rest of the tape (the
/// forces, which the processor computes while the pivots' divisions are
/// in flight), then the solves; M is never stored. The same arithmetic as
/// `dynamics` then `solve_mass`, so the same values bit for bit. Measured
/// (`cargo bench --bench rhs`, docs/speed.md "One body for the evaluation
/// and the solve"): the n-link cart's evaluation and solve 109 → 94 ns
/// (4 links), 264 → 235 ns (8), 1 461 → 1 205 ns (16). Larger models keep
/// the trait's `dynamics` then `solve_mass`: a second copy of their
/// evaluation doubles their build (the launcher's rebuild 8.7 → 18 s, for
/// 2 601 → 2 480 ns).
fn fused_accelerations(
    eq: &Equations,
    (head, tail, aouts): (&TokenStream, &TokenStream, &[TokenStream]),
    pairs: &[(usize, usize)],
    margin_of: &dyn Fn(Vec<&TokenStream>) -> TokenStream,
) -> TokenStream {
    let (nq, nv) = (eq.nq(), eq.nv());
    let pr = quote!(::eom::__private);
    let args = point_args(eq);
    let steps = crate::factor::steps(nv, pairs, &|i, j| aouts[i * nv + j].clone(), &|i| aouts[nv * nv + i].clone());
    let (afactor, asolve, aout) = (steps.factor, steps.solve, steps.out);
    let (acheck, acond) = crate::factor::accepted(&aout);
    let a_rates = (0..nq).map(|i| &aouts[nv * nv + nv + i]);
    let a_margin = margin_of((0..eq.margins.len()).map(|k| &aouts[nv * nv + nv + nq + k]).collect());
    quote! {
        /// `der(q)` and `der(w) = M⁻¹ f` in one body: the evaluation,
        /// with `solve_mass`'s factorization placed after M's last
        /// entry and before the forces, and M never stored; the same
        /// arithmetic as `dynamics` then `solve_mass`, bit for bit.
        #[allow(unused_variables, unused_mut, clippy::all)]
        #[inline]
        fn accelerations(#args) -> ::core::result::Result<(#pr::nalgebra::SVector<f64, #nq>, #pr::nalgebra::SVector<f64, #nv>), #pr::EvalError> {
            #head
            #afactor
            #tail
            #asolve
            #pr::kinematic_check(#a_margin)?;
            #acheck
            if #acond {
                ::core::result::Result::Ok((#pr::nalgebra::SVector::<f64, #nq>::from([#(#a_rates),*]), [#(#aout),*].into()))
            } else {
                #pr::accelerations_planned::<Self, #nq, #nv>(t, q, w, p, r, u)
            }
        }
    }
}

/// The evaluation point, as every generated function of the model takes
/// it: `t: f64, q, w, p, r, u` (time, coordinates, velocities, parameters,
/// their rates, inputs).
fn point_args(eq: &Equations) -> TokenStream {
    let (nq, nv) = (eq.nq(), eq.nv());
    let n = names(&eq.model.name);
    let (pn, rn, un) = (&n.params, &n.rates, &n.inputs);
    let pr = quote!(::eom::__private);
    quote! {
        t: f64,
        q: &#pr::nalgebra::SVector<f64, #nq>,
        w: &#pr::nalgebra::SVector<f64, #nv>,
        p: &#pn,
        r: &#rn,
        u: &#un
    }
}

/// The input count and names (inherent constants).
fn inputs_consts(eq: &Equations) -> TokenStream {
    let nu = eq.model.inputs.elements.len();
    let input_names = eq.model.inputs.elements.iter().map(|e| e.name.as_str());
    quote! {
        /// Number of inputs (flattened, in declaration order).
        pub const NU: usize = #nu;
        /// Input names, in declaration order (arrays flattened).
        pub const INPUTS: [&'static str; #nu] = [#(#input_names),*];
    }
}

/// The inherent `jacobian_terms` and `linearize` methods and the input
/// names (see [`crate::linearize`]).
fn linearize_fn(eq: &Equations) -> TokenStream {
    let mut eq = eq.clone();
    let jac = crate::linearize::jacobians(&mut eq);
    let (nq, nv, n, nu) = (eq.nq(), eq.nv(), jac.n, jac.nu);
    let n_names = names(&eq.model.name);
    let mn = &n_names.model;
    let pr = quote!(::eom::__private);
    let args = point_args(&eq);
    let terms_args = quote!(#args, a: &#pr::nalgebra::SVector<f64, #nv>);
    let outputs = jac.outputs();
    let tape = crate::tape::compile(&eq.model.pool, &outputs);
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
/// took to compile in release (`-Z time-passes`, docs/speed.md "Build
/// times"). They are called once per point of a frozen-time analysis, not
/// once per step, where an interpreted tape costs little; small models keep
/// compiled Jacobians.
pub const TAPE_OPS: usize = 8000;

/// The body of a compiled `jacobian_terms`: its tape as straight-line code,
/// each structurally non-zero entry stored into `j`.
fn jacobian_terms_compiled(eq: &Equations, tape: &Tape, outputs: &[ExprId], blocks: &[Block; 4]) -> TokenStream {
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
fn jacobian_terms_from_tape(eq: &Equations, mut tape: Tape, blocks: &[Block; 4]) -> TokenStream {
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

/// Sums with more terms than this are emitted as a block of `+=` statements
/// (here and in [`crate::factor`]).
pub(crate) const LONG_SUM: usize = 16;

/// Temporaries of one generated function: `let` bindings up to
/// [`MAX_LETS`] of them, slots of one scratch array beyond.
///
/// Every `let` opens a lexical scope nested in the previous one, and
/// LLVM's debug-information writer recurses once per nesting level: a
/// function of thousands of `let`s overflows rustc's default 8 MiB stack in
/// builds with debug information (the test profile). Array slots at
/// constant indices nest nothing, and the optimizer keeps them in registers
/// or on the stack as it would the `let`s.
pub(crate) struct Temps {
    scratch: Option<Ident>,
    count: usize,
    next: usize,
}

/// The most `let` temporaries a generated function uses (see [`Temps`]).
pub(crate) const MAX_LETS: usize = 200;

impl Temps {
    /// Temporaries for a function that needs `count` of them; `name` names
    /// the scratch array (unique within the function).
    pub(crate) fn new(count: usize, name: &str) -> Temps {
        Temps { scratch: (count > MAX_LETS).then(|| format_ident!("{}", name)), count, next: 0 }
    }

    /// The declaration of the scratch array, if any.
    pub(crate) fn declare(&self) -> TokenStream {
        let count = self.count;
        match &self.scratch {
            Some(a) => quote!(let mut #a = [0.0f64; #count];),
            None => TokenStream::new(),
        }
    }

    /// Binds the two values of `pair`, an expression of type `(f64, f64)`,
    /// to two new temporaries: the statement and the temporaries'
    /// expressions. `hints` name `let` bindings.
    pub(crate) fn bind_pair(&mut self, hints: [&Ident; 2], pair: TokenStream) -> (TokenStream, [TokenStream; 2]) {
        let k = self.next;
        self.next += 2;
        let [a, b] = hints;
        match &self.scratch {
            Some(s) => {
                let k1 = k + 1;
                (quote!({ let (a, b) = #pair; #s[#k] = a; #s[#k1] = b; }), [quote!(#s[#k]), quote!(#s[#k1])])
            }
            None => (quote!(let (#a, #b): (f64, f64) = #pair;), [quote!(#a), quote!(#b)]),
        }
    }

    /// Binds `expr` to a new temporary: the statement and the temporary's
    /// expression. `hint` names a `let` binding.
    pub(crate) fn bind(&mut self, hint: &Ident, expr: TokenStream) -> (TokenStream, TokenStream) {
        let k = self.next;
        self.next += 1;
        match &self.scratch {
            Some(a) => (quote!(#a[#k] = #expr;), quote!(#a[#k])),
            None => (quote!(let #hint: f64 = #expr;), quote!(#hint)),
        }
    }
}

/// The expression that reads symbol `s` in a generated function (whose
/// arguments are `t, q, w, p, r, u` and, for the Jacobians, `a`).
fn symbol_load(m: &crate::model::Model, s: SymId) -> TokenStream {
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
fn emit_tape(eq: &Equations, tape: &Tape) -> (TokenStream, Vec<TokenStream>) {
    let (mut body, rest, outs) = emit_tape_cut(eq, tape, 0);
    body.extend(rest);
    (body, outs)
}

/// [`emit_tape`] in two parts: the operations up to the last one that the
/// first `cut` outputs need (with the temporaries' declaration), and the
/// rest.
fn emit_tape_cut(eq: &Equations, tape: &Tape, cut: usize) -> (TokenStream, TokenStream, Vec<TokenStream>) {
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

/// The statements of a laned tape ([`crate::lanes::Laned`]) and, per
/// output, its expression: each family in one statement over
/// `eom_tape::lanes::Lanes`, four lanes a vector (a family of loads
/// gathers them; a sine family and the cosine family of its argument, one
/// `sin_cos_lanes` call), the scalar operations as [`emit_tape`] writes
/// them, reading lane `b` of family `f` as `ln[f·C + b/4].lane(b % 4)`
/// (`C` vectors a family). The families live in one scratch array `ln`,
/// the scalar temporaries in [`Temps`].
fn emit_laned(eq: &Equations, laned: &crate::lanes::Laned) -> (TokenStream, Vec<TokenStream>) {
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

/// The argument's slot where slots `i` and `i + 1` of `tape` are the sine
/// and cosine (either order) of one argument, for one call of both.
fn sin_cos_pair(tape: &Tape, i: usize) -> Option<usize> {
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
fn emit_sin_cos(temps: &mut Temps, tape: &Tape, i: usize, x: &TokenStream) -> (TokenStream, [TokenStream; 2]) {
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
fn op_expr(op: &Op, arg: &dyn Fn(usize) -> (TokenStream, bool), lanes: bool) -> TokenStream {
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

/// The most angles of one `sin_cos_array` call. Measured with batches of
/// 2, 4, 8 and 16 (a scratch timing loop of the n-link carts'
/// `accelerations`, the binaries alternated, docs/speed.md "Sines and
/// cosines four angles at a time"): 4 was as fast as the best on each
/// cart, where 16 made the 16-link cart slower than one call an angle.
/// Tapes over [`INLINE_OPS`] operations keep one `sin_cos` call an angle:
/// batched, the launcher's evaluation took 2 348 ns instead of 2 115 (the
/// smallest of six criterion runs each, alternated).
const TRIG_BATCH: usize = 4;

/// The sine–cosine pairs of a symbol (`(Sin x, Cos x)` or `(Cos x, Sin
/// x)` at `i, i + 1`) that follow the tape's loads and constants, one after
/// the other, where [`pair_sin_cos`] puts them: each as its position `i`
/// and the slot of its argument `x`.
fn leading_pairs(tape: &Tape) -> Vec<(usize, usize)> {
    let ops = &tape.ops;
    let mut i = ops.iter().position(|op| !matches!(op, Op::Const(_) | Op::Sym(_))).unwrap_or(ops.len());
    let mut out = Vec::new();
    while let (Some(Op::Fn(f, a)), Some(Op::Fn(g, b))) = (ops.get(i), ops.get(i + 1)) {
        let pair = matches!((f, g), (Func::Sin, Func::Cos) | (Func::Cos, Func::Sin));
        if !(pair && a == b && matches!(ops[*a], Op::Sym(_))) {
            break;
        }
        out.push((i, *a));
        i += 2;
    }
    out
}

/// The tape reordered for one call of `eom_tape::trig::sin_cos` an angle
/// (in a small tape, those of the leading symbols four angles a call,
/// [`leading_pairs`], [`TRIG_BATCH`]):
/// the sine and the cosine of a symbol (a coordinate, mostly) first, in
/// pairs, where no other value is live across the calls; the sine and
/// cosine of a computed argument together where the first of them was.
/// Each operation still follows its operands (an operation moved earlier
/// goes just after another of the same operand, or to the front with a
/// symbol operand); the slots are renumbered.
///
/// Measured against the platform's `sin` and `cos`, which LLVM merged into
/// one `sincos` call at the first use (`cargo bench --bench rhs` and
/// `--bench fly`, docs/speed.md "Sine and cosine"): the n-link cart's
/// evaluation and solve 132 → 112 ns (4 links), 321 → 277 ns (8),
/// 1 597 → 1 533 ns (16); the launcher model's 2.77 → 2.71 µs. The kernels
/// inlined instead cost the launcher 2.6 % in spills, and its calls left in
/// place 3.9 %.
fn pair_sin_cos(tape: &Tape) -> Tape {
    let ops = &tape.ops;
    let mut partner: Vec<Option<usize>> = vec![None; ops.len()];
    let mut first_of: rustc_hash::FxHashMap<(usize, bool), usize> = rustc_hash::FxHashMap::default();
    for (i, op) in ops.iter().enumerate() {
        if let Op::Fn(f @ (Func::Sin | Func::Cos), a) = op {
            let sine = *f == Func::Sin;
            match first_of.get(&(*a, !sine)) {
                Some(&j) if partner[j].is_none() => {
                    partner[j] = Some(i);
                    partner[i] = Some(j);
                }
                Some(_) => {}
                None => {
                    first_of.entry((*a, sine)).or_insert(i);
                }
            }
        }
    }
    let loads = |i: usize| matches!(ops[i], Op::Const(_) | Op::Sym(_));
    let of_symbol = |i: usize| matches!(ops[i], Op::Fn(_, a) if matches!(ops[a], Op::Sym(_)));
    let mut order: Vec<usize> = (0..ops.len()).filter(|&i| loads(i)).collect();
    // pairs of a symbol first, where no other value is live across the calls
    for (i, p) in partner.iter().enumerate() {
        if let Some(p) = *p
            && p > i
            && of_symbol(i)
        {
            order.extend([i, p]);
        }
    }
    // the rest in order, a pair where the first of the two was
    for (i, p) in partner.iter().enumerate() {
        match *p {
            _ if loads(i) => {}
            None => order.push(i),
            Some(_) if of_symbol(i) => {}
            Some(p) if p > i => order.extend([i, p]),
            Some(_) => {}
        }
    }
    tape.reordered(&order)
}

/// `x^k` for `k > 0`, as generated code computes it (see [`crate::tape::pow_num`]).
fn power(x: &TokenStream, k: Num) -> TokenStream {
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

/// Stub items for a model that failed: the structs and an impl with the
/// sizes the syntax tree gives, bodies unreachable (the crate does not
/// compile, so they never run).
fn stub(ast: &ast::Model) -> TokenStream {
    let Some(name) = &ast.name else { return TokenStream::new() };
    let n = names(&name.text);
    let size = |d: &ast::Decl| -> Vec<usize> {
        d.indices
            .iter()
            .map(|ix| {
                ast.indices.iter().find(|i| i.name.text == ix.text).map(|i| (i.hi - i.lo).max(0) as usize).unwrap_or(1)
            })
            .collect()
    };
    let fields = |ds: &[ast::Decl]| -> Vec<(String, TokenStream, TokenStream)> {
        let mut seen = std::collections::HashSet::new();
        ds.iter()
            .filter(|d| seen.insert(d.name.text.clone()))
            .map(|d| {
                let s = size(d);
                (d.name.text.clone(), field_type(&s, None), field_default(&s, None))
            })
            .collect()
    };
    let nq: usize = ast.coordinates.iter().map(|d| size(d).iter().product::<usize>()).sum();
    let quasi: usize = ast
        .quasi_velocities
        .as_ref()
        .map(|(_, q)| q.iter().map(|d| size(d).iter().product::<usize>()).sum())
        .unwrap_or(0);
    let nv = if ast.quasi_velocities.is_some() { quasi } else { nq };
    let ps = data_struct(&n.params, "Stub: the model has errors.", &fields(&ast.parameters));
    let rs = data_struct(&n.rates, "Stub: the model has errors.", &[]);
    let us = data_struct(&n.inputs, "Stub: the model has errors.", &fields(&ast.inputs));
    let (pn, rn, un, mn) = (&n.params, &n.rates, &n.inputs, &n.model);
    let model_name = &name.text;
    let pr = quote!(::eom::__private);
    let cn = vec![""; nq];
    let vn = vec![""; nv];
    quote! {
        #ps
        #rs
        #us
        /// Stub: the model has errors.
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
        pub struct #mn;
        impl #mn {
            /// Number of coordinates.
            pub const NQ: usize = #nq;
            /// Number of velocities.
            pub const NV: usize = #nv;
        }
        impl #pr::Model<#nq, #nv> for #mn {
            type Parameters = #pn;
            type Rates = #rn;
            type Inputs = #un;
            const NAME: &'static str = #model_name;
            const COORDINATES: [&'static str; #nq] = [#(#cn),*];
            const VELOCITIES: [&'static str; #nv] = [#(#vn),*];
            const NORM_GROUPS: &'static [&'static [usize]] = &[];
            fn dynamics(
                _: f64, _: &#pr::nalgebra::SVector<f64, #nq>, _: &#pr::nalgebra::SVector<f64, #nv>, _: &#pn, _: &#rn, _: &#un,
            ) -> #pr::Dynamics<#nq, #nv> {
                ::core::unreachable!("the model failed to compile")
            }
            fn kinematic_margin(_: f64, _: &#pr::nalgebra::SVector<f64, #nq>, _: &#pn, _: &#rn) -> f64 {
                ::core::unreachable!("the model failed to compile")
            }
            fn energy(
                _: f64, _: &#pr::nalgebra::SVector<f64, #nq>, _: &#pr::nalgebra::SVector<f64, #nv>, _: &#pn, _: &#rn, _: &#un,
            ) -> #pr::Energy {
                ::core::unreachable!("the model failed to compile")
            }
        }
    }
}

/// The error of a model file that could not be read.
pub fn unreadable(path: &str, why: &str) -> Error {
    Error::new(&Loc::None, format!("cannot read model file `{path}`: {why}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The generated code of the model file `path` (below the workspace's
    /// root) and the text of its `fn NAME`, up to the next function.
    fn function(path: &str, linearize: bool, name: &str) -> String {
        let file = format!("{}/../../{path}", env!("CARGO_MANIFEST_DIR"));
        let src = std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{file}: {e}"));
        let eq = crate::equations::derive_text(&src).unwrap_or_else(|_| panic!("{file} derives"));
        let code = generate(&eq, Options { linearize }).to_string();
        let at = code.find(&format!("fn {name} (")).unwrap_or_else(|| panic!("{path}: no fn {name}"));
        let rest = &code[at + 4..];
        let end = rest.find("fn ").unwrap_or(rest.len());
        rest[..end].to_string()
    }

    /// Sines and cosines paired for one `sin_cos` call each: of a symbol at
    /// the front, of a computed argument where the first of the two was;
    /// every operand still before its use, and the values the same bit for
    /// bit (the interpreter evaluates the reordered tape).
    #[test]
    fn sines_and_cosines_are_paired() {
        use crate::expr::Pool;
        let mut p = Pool::new();
        let x = p.symbol_expr("x", SymKind::Free(0));
        let y = p.symbol_expr("y", SymKind::Free(1));
        let xy = p.mul2(x, y);
        let sx = p.func(Func::Sin, x);
        let a = p.add2(xy, sx);
        let sa = p.func(Func::Sin, a);
        let ca = p.func(Func::Cos, a);
        let cx = p.func(Func::Cos, x);
        let cy = p.func(Func::Cos, y);
        let out1 = p.mul2(sa, cx);
        let out2 = p.add2(ca, cy);
        let tape = crate::tape::build(&p, &[out1, out2]);
        let paired = pair_sin_cos(&tape);
        let ops = &paired.ops;
        for (i, op) in ops.iter().enumerate() {
            assert!(op.operands().iter().all(|&a| a < i), "operation {i} before its operands: {ops:?}");
        }
        let arg = |i: usize| match ops[i] {
            Op::Fn(f, a) => Some((f, a)),
            _ => None,
        };
        let first_fn = ops.iter().position(|o| matches!(o, Op::Fn(..))).unwrap();
        // sin x and cos x first, then sin a and cos a side by side
        assert!(ops[..first_fn].iter().all(|o| matches!(o, Op::Sym(_) | Op::Const(_))));
        let (f0, a0) = arg(first_fn).unwrap();
        let (f1, a1) = arg(first_fn + 1).unwrap();
        assert_eq!((a0, [f0, f1].contains(&Func::Sin) && [f0, f1].contains(&Func::Cos)), (a1, true));
        let sa_at = ops.iter().position(|o| matches!(o, Op::Fn(Func::Sin, a) if *a != a0)).unwrap();
        assert!(matches!(ops[sa_at + 1], Op::Fn(Func::Cos, b) if Some(b) == arg(sa_at).map(|(_, a)| a)));
        let at = [0.7, -1.3];
        let (before, after) = (tape.eval(&at, &mut Vec::new()), paired.eval(&at, &mut Vec::new()));
        assert_eq!(
            before.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            after.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
        );
    }

    /// The launcher's evaluation takes the sines and cosines of its 12
    /// slosh angles as lane families of its three modes (`psi_z[j, k]` and
    /// `psi_y[j, k]` of each tank `j`), one vector of four lanes each: four
    /// calls of `sin_cos_lanes`, no scalar call, nothing else trigonometric.
    #[test]
    fn the_launcher_takes_its_angles_in_lanes() {
        let dynamics = function("models/launcher.eom", false, "dynamics");
        assert_eq!(dynamics.matches("sin_cos_lanes (").count(), 4);
        assert_eq!(dynamics.matches("sin_cos (").count(), 0);
        assert!(!dynamics.contains("sin_cos_array"));
        assert!(!dynamics.contains("f64 :: sin") && !dynamics.contains("f64 :: cos"));
    }

    /// The 16-link cart's evaluation takes the sines and cosines of its 16
    /// link angles in four calls of `sin_cos_array`, four angles each, and
    /// nothing else trigonometric; each angle's two values are read from
    /// its lane.
    #[test]
    fn a_small_model_takes_its_angles_four_at_a_time() {
        let dynamics = function("models/chain/cart16.eom", false, "dynamics");
        assert_eq!(dynamics.matches("sin_cos_array (").count(), 4);
        assert_eq!(dynamics.matches("[f64 ; 4usize]").count(), 8);
        assert_eq!(dynamics.matches("sin_cos").count(), 4);
        for n in 0..4 {
            assert_eq!(dynamics.matches(&format!("(trig_s [{n}usize] , trig_c [{n}usize])")).count(), 4);
        }
        assert!(!dynamics.contains("f64 :: sin") && !dynamics.contains("f64 :: cos"));
    }

    /// The leading pairs are the launcher's 12 slosh angles, one pair an
    /// angle, each of a symbol; a model with one angle keeps the scalar
    /// `sin_cos` (a batch is two angles or more).
    #[test]
    fn leading_pairs_are_the_symbols_sines_and_cosines() {
        let file = format!("{}/../../models/launcher.eom", env!("CARGO_MANIFEST_DIR"));
        let src = std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{file}: {e}"));
        let eq = crate::equations::derive_text(&src).unwrap_or_else(|_| panic!("{file} derives"));
        let tape = pair_sin_cos(&crate::tape::compile(&eq.model.pool, &eq.mass));
        let lead = leading_pairs(&tape);
        assert_eq!(lead.len(), 12);
        let mut angles: Vec<usize> = lead
            .iter()
            .map(|&(i, x)| match (&tape.ops[i], &tape.ops[i + 1]) {
                (Op::Fn(_, a), Op::Fn(_, b)) if *a == x && *b == x => x,
                other => panic!("not a pair of slot {x} at {i}: {other:?}"),
            })
            .collect();
        angles.sort_unstable();
        angles.dedup();
        assert_eq!(angles.len(), 12, "one pair an angle");
        assert!(angles.iter().all(|&a| matches!(tape.ops[a], Op::Sym(_))));
        let cart = function("models/examples/cart_pole.eom", false, "dynamics");
        assert!(!cart.contains("sin_cos_array") && cart.matches("sin_cos").count() <= 1, "{cart}");
    }

    /// A small model's `accelerations` is one body: the first pivot after
    /// M's entries and before the forces' last operation, M never stored,
    /// the runtime's path only on failure. The launcher keeps the trait's
    /// (no second copy of its evaluation).
    #[test]
    fn small_models_evaluate_and_solve_in_one_body() {
        let acc = function("models/chain/cart4.eom", false, "accelerations");
        let pivot = acc.find("let d0 : f64 =").unwrap_or_else(|| panic!("no first pivot: {acc}"));
        let last_op = acc.rfind("let v").unwrap_or_else(|| panic!("no tape: {acc}"));
        assert!(pivot < last_op, "the factorization after the whole tape");
        // M's entries read where the tape computed them: the last one (the
        // cart's 4 × 4 entry, m[3] l[3]²) is a temporary, not `mass [`
        assert!(!acc.contains("mass") && !acc.contains("zeros"));
        assert!(acc.contains("ok &=") && acc.contains("accelerations_planned"));
        let file = format!("{}/../../models/launcher.eom", env!("CARGO_MANIFEST_DIR"));
        let src = std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{file}: {e}"));
        let eq = crate::equations::derive_text(&src).unwrap_or_else(|_| panic!("{file} derives"));
        assert!(!generate(&eq, Options { linearize: false }).to_string().contains("fn accelerations ("));
    }

    #[test]
    fn large_jacobians_are_a_tape_and_small_ones_code() {
        // the 2×3×2 launcher: its Jacobians (11 270 operations) are read
        // from their tape, and its evaluation is code
        let paper = function("models/launcher.eom", true, "jacobian_terms");
        assert!(paper.contains("Tape :: from_text"), "{}", &paper[..400]);
        assert!(!paper.contains("tmp ["));
        let dynamics = function("models/launcher.eom", true, "dynamics");
        assert!(dynamics.contains("tmp [") && !dynamics.contains("Tape"));
        // a small model's Jacobians are compiled: the 16-link chain's
        let small = function("models/chain/chain16.eom", true, "jacobian_terms");
        assert!(!small.contains("Tape") && small.contains("j . accel_x"), "{}", &small[..400]);
    }
}
