//! Rust code generation for derived equations of motion.
//!
//! For a model `X` the generated code is: `XParameters` (every parameter,
//! indexed families as nested fixed-size arrays, serde-serializable),
//! `XRates` (the declared rates of time-varying parameters: a scalar for a
//! first-order rate, an array `[first, second, ...]` for higher orders),
//! `XInputs`, the unit struct `X`, and `impl eom::Model<NQ, NV> for X`.
//! The body of `dynamics` is the common-subexpression-eliminated tape of the
//! mass matrix, forces and kinematics: one temporary per shared node (a
//! `let`, or a slot of a scratch array in big functions: `Temps`),
//! structural zeros of `M` skipped, nalgebra static matrices, no
//! allocation; `solve_mass` is the LDLᵀ of [`solve`].
//!
//! With [`Options::linearize`] it also has the inherent `jacobian_terms`
//! and `linearize` (symbolic Jacobians): code for small models, and above
//! [`TAPE_OPS`] operations an evaluation of their tape, which the generated
//! function carries as text. Generated code refers to the
//! runtime only through `::eom::__private`.

pub mod jacobians;
pub mod laned;
pub mod solve;
pub mod tape;
pub mod temps;
#[cfg(test)]
mod tests;

use crate::lower::trig::*;
use jacobians::*;
use laned::*;
use tape::*;
use temps::*;

use crate::elaborate::{Family, Table};
use crate::mechanics::equations::Equations;
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};

/// What to generate besides the equations of motion.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Options {
    /// Emit `jacobian_terms` and `linearize` (the symbolic Jacobians of the
    /// whole right side: for a big model several times the operations of
    /// its evaluation, and so carried as a tape above [`TAPE_OPS`]). Asked
    /// for with `linearize` in the macro call.
    pub linearize: bool,
}

pub(crate) fn ident(name: &str) -> Ident {
    const KEYWORDS: [&str; 38] = [
        "as", "async", "await", "break", "const", "continue", "dyn", "else", "enum", "extern", "false", "fn", "for",
        "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut", "pub", "ref", "return", "static", "struct",
        "trait", "true", "type", "unsafe", "use", "where", "while", "abstract", "become", "box", "do",
    ];
    if KEYWORDS.contains(&name) { Ident::new_raw(name, Span::call_site()) } else { Ident::new(name, Span::call_site()) }
}

pub(crate) fn lit(x: f64) -> TokenStream {
    let l = Literal::f64_unsuffixed(x.abs());
    if x < 0.0 { quote!((-#l)) } else { quote!(#l) }
}

/// `f64`, `[f64; n]`, `[[f64; m]; n]` ... for a family, with `extra` as the
/// innermost dimension (rates of order > 1).
pub(crate) fn field_type(dims: &[usize], extra: Option<usize>) -> TokenStream {
    let mut ty = quote!(f64);
    if let Some(n) = extra {
        ty = quote!([#ty; #n]);
    }
    for &d in dims.iter().rev() {
        ty = quote!([#ty; #d]);
    }
    ty
}

pub(crate) fn field_default(dims: &[usize], extra: Option<usize>) -> TokenStream {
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
pub(crate) fn element_access(base: &TokenStream, fam: &Family, k: usize, extra: Option<usize>) -> TokenStream {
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

pub(crate) fn family_of(table: &Table, k: usize) -> &Family {
    &table.families[table.elements[k].family]
}

pub(crate) struct Names {
    pub(crate) params: Ident,
    pub(crate) rates: Ident,
    pub(crate) inputs: Ident,
    pub(crate) model: Ident,
}

pub(crate) fn names(model: &str) -> Names {
    Names {
        params: format_ident!("{}Parameters", model),
        rates: format_ident!("{}Rates", model),
        inputs: format_ident!("{}Inputs", model),
        model: format_ident!("{}", model),
    }
}

pub(crate) fn data_struct(name: &Ident, doc: &str, fields: &[(String, TokenStream, TokenStream)]) -> TokenStream {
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

/// `impl Flat for name`: the struct from the flat list of its elements
/// (`eom_runtime::layout::Flat`), for `families` with their rate counts
/// (`None`: one value an element; `Some(n)`: `n` rates an element, the
/// innermost dimension when `n > 1`).
pub(crate) fn flat_impl(name: &Ident, families: &[(&Family, Option<usize>)]) -> TokenStream {
    let pr = quote!(::eom::__private);
    let mut sets = Vec::new();
    let mut at = 0usize;
    for (fam, rates) in families {
        for k in fam.start..fam.start + fam.len() {
            match rates {
                None => {
                    let e = element_access(&quote!(s), fam, k, None);
                    sets.push(quote!(#e = v[#at];));
                    at += 1;
                }
                Some(n) => {
                    for o in 0..*n {
                        let e = element_access(&quote!(s), fam, k, (*n > 1).then_some(o));
                        sets.push(quote!(#e = v[#at];));
                        at += 1;
                    }
                }
            }
        }
    }
    quote! {
        impl #pr::Flat for #name {
            const LEN: usize = #at;
            #[allow(unused_variables, unused_mut)]
            fn from_flat(v: &[f64]) -> Self {
                assert!(v.len() >= #at, "a flat list of {} values for {} elements", v.len(), #at);
                let mut s = <Self as ::core::default::Default>::default();
                #(#sets)*
                s
            }
        }
    }
}

/// Largest evaluation (operations after CSE) whose `dynamics` and
/// `solve_mass` are marked `#[inline]`. A small model's evaluation costs
/// tens of nanoseconds, where the call and the copies of its result are
/// worth removing (the 16-link cart: 1 283 operations, `eom derive`); a
/// large one (the 2×3×2 launcher: 4 478) would only be compiled again in
/// every crate that calls it, as the launcher's was in three builds of
/// the test suite (docs/notes/speed-history.md "Test suite").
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
    let p_flat: Vec<_> = m.params.families.iter().map(|f| (f, None)).collect();
    let r_flat: Vec<_> = m.params.families.iter().filter_map(|f| Some((f, Some(f.varying? as usize)))).collect();
    let u_flat: Vec<_> = m.inputs.families.iter().map(|f| (f, None)).collect();
    let flats = [flat_impl(&n.params, &p_flat), flat_impl(&n.rates, &r_flat), flat_impl(&n.inputs, &u_flat)];

    let tape = crate::lower::tape::compile(&m.pool, &{
        let mut v = eq.mass.clone();
        v.extend(&eq.forces);
        v.extend(&eq.rates);
        v.extend(&eq.margins);
        v
    });
    // the evaluation's statements, cut after M's last entry for the fused
    // `accelerations` (one pass for both functions)
    // (a large tape's repeated operations side by side, crate::lower::lanes; it
    // has no fused `accelerations`, so no cut)
    let laned = if tape.op_count() > INLINE_OPS { crate::lower::lanes::arrange(m, &pair_sin_cos(&tape)) } else { None };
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
    let solve = crate::emit::solve::solve_body(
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
    let mtape = crate::lower::tape::compile(&m.pool, &eq.margins);
    let (mbody, mouts) = emit_tape(eq, &mtape);
    let margin_only = margin_of(mouts.iter().collect());
    let groups = eq.norm_groups.iter().map(|g| quote!(&[#(#g),*]));

    let etape = crate::lower::tape::compile(&m.pool, &[eq.kinetic, eq.potential, eq.dissipation]);
    let (ebody, eouts) = emit_tape(eq, &etape);
    let (ek, ep, ed) = (&eouts[0], &eouts[1], &eouts[2]);

    let coord_names = m.coords.elements.iter().map(|c| c.name.as_str());
    let vel_names = m.velocities.iter().map(|v| v.name.as_str());
    let model_name = &m.name;
    let (pn, rn, un, mn) = (&n.params, &n.rates, &n.inputs, &n.model);
    let layout = layout_consts(m);
    let counts = eq.counts();
    let doc_model = format!(
        "The `{}` model: {} coordinates, {} velocities. Derived equations: {} distinct nodes, {} operations after CSE.",
        m.name, nq, nv, counts.equations.dag, counts.cse_ops
    );
    quote! {
        #ps
        #rs
        #us
        #(#flats)*
        #[doc = #doc_model]
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
        pub struct #mn;
        impl #mn {
            /// Number of coordinates.
            pub const NQ: usize = #nq;
            /// Number of velocities.
            pub const NV: usize = #nv;
            #layout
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
            /// written out at derivation time (`eom_symbolic::emit::solve`).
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
/// factorization of [`crate::emit::solve::steps`], the rest of the tape (the
/// forces, which the processor computes while the pivots' divisions are
/// in flight), then the solves; M is never stored. The same arithmetic as
/// `dynamics` then `solve_mass`, so the same values bit for bit. Measured
/// (`cargo bench --bench rhs`, docs/notes/speed-history.md "One body for the evaluation
/// and the solve"): the n-link cart's evaluation and solve 109 → 94 ns
/// (4 links), 264 → 235 ns (8), 1 461 → 1 205 ns (16). Larger models keep
/// the trait's `dynamics` then `solve_mass`: a second copy of their
/// evaluation doubles their build (the launcher's rebuild 8.7 → 18 s, for
/// 2 601 → 2 480 ns).
pub(crate) fn fused_accelerations(
    eq: &Equations,
    (head, tail, aouts): (&TokenStream, &TokenStream, &[TokenStream]),
    pairs: &[(usize, usize)],
    margin_of: &dyn Fn(Vec<&TokenStream>) -> TokenStream,
) -> TokenStream {
    let (nq, nv) = (eq.nq(), eq.nv());
    let pr = quote!(::eom::__private);
    let args = point_args(eq);
    let steps =
        crate::emit::solve::steps(nv, pairs, &|i, j| aouts[i * nv + j].clone(), &|i| aouts[nv * nv + i].clone());
    let (afactor, asolve, aout) = (steps.factor, steps.solve, steps.out);
    let (acheck, acond) = crate::emit::solve::accepted(&aout);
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
pub(crate) fn point_args(eq: &Equations) -> TokenStream {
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
pub(crate) fn inputs_consts(eq: &Equations) -> TokenStream {
    let nu = eq.model.inputs.elements.len();
    let input_names = eq.model.inputs.elements.iter().map(|e| e.name.as_str());
    quote! {
        /// Number of inputs (flattened, in declaration order).
        pub const NU: usize = #nu;
        /// Input names, in declaration order (arrays flattened).
        pub const INPUTS: [&'static str; #nu] = [#(#input_names),*];
    }
}

/// The model's layout as associated constants: `LAYOUT` (every family by
/// kind, `eom_runtime::layout::Layout`) and one constant per family,
/// `Q_NAME` (coordinates: offsets into `q`), `W_NAME` (velocities: into
/// `w`), `P_NAME` (parameters) and `U_NAME` (inputs), the family's name in
/// upper case. Where two families of one kind have the same upper-case
/// name, neither gets a constant of its own (`LAYOUT` has both).
pub(crate) fn layout_consts(m: &crate::elaborate::Model) -> TokenStream {
    let pr = quote!(::eom::__private);
    let velocities = m.velocity_table();
    let kinds: [(&str, &str, &[Family]); 4] = [
        ("Q", "coordinate", &m.coords.families),
        ("W", "velocity", &velocities.families),
        ("P", "parameter", &m.params.families),
        ("U", "input", &m.inputs.families),
    ];
    let mut lists = Vec::new();
    let mut consts = TokenStream::new();
    for (prefix, what, families) in kinds {
        let entries: Vec<TokenStream> = families
            .iter()
            .map(|f| {
                let (name, offset, dims, lows) = (&f.name, f.start, &f.dims, &f.lows);
                let rates = f.varying.unwrap_or(0) as usize;
                quote!(#pr::LayoutFamily { name: #name, offset: #offset, dims: &[#(#dims),*], lows: &[#(#lows),*], rates: #rates })
            })
            .collect();
        for (f, e) in families.iter().zip(&entries) {
            let upper = f.name.to_uppercase();
            if families.iter().filter(|g| g.name.to_uppercase() == upper).count() > 1 {
                continue;
            }
            let id = format_ident!("{prefix}_{upper}");
            let doc = format!("The {what} family `{}`: its offset and index ranges.", f.name);
            consts.extend(quote!(#[doc = #doc] pub const #id: #pr::LayoutFamily = #e;));
        }
        lists.push(entries);
    }
    let [q, w, p, u] = [&lists[0], &lists[1], &lists[2], &lists[3]];
    quote! {
        /// Every declared family by kind, with its offset and index ranges.
        pub const LAYOUT: #pr::Layout = #pr::Layout {
            coordinates: &[#(#q),*],
            velocities: &[#(#w),*],
            parameters: &[#(#p),*],
            inputs: &[#(#u),*],
        };
        #consts
    }
}
