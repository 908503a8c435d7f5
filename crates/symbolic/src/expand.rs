//! The model macro's work, from input to tokens: a model's text or tokens
//! parsed ([`crate::syntax`]), elaborated ([`crate::elaborate`]), derived
//! ([`crate::mechanics`]) and emitted as Rust ([`crate::emit`]); on failure
//! the errors with stub items, so that code using the model does not fail
//! a second time.

use crate::emit::*;
use crate::error::{Error, Errors, Loc};
use crate::syntax::ast;
use proc_macro2::TokenStream;
use quote::quote;

/// A failed expansion: the errors, and stub items to emit beside them so
/// that code using the model does not fail a second time.
#[derive(Debug)]
pub struct Failure {
    /// Every error found.
    pub errors: Errors,
    /// Stub items (structs and an impl whose bodies are never run).
    pub stub: TokenStream,
}

/// Expands an inline model (the tokens inside `eom::model! { ... }`).
pub fn expand_tokens(ts: TokenStream, opts: Options) -> Result<TokenStream, Failure> {
    let ast = crate::syntax::parse::parse_tokens(ts).map_err(|errors| Failure { errors, stub: TokenStream::new() })?;
    expand_ast(&ast, opts)
}

/// Expands a model file's text.
pub fn expand_text(src: &str, opts: Options) -> Result<TokenStream, Failure> {
    expand_text_sized(src, &[], opts)
}

/// Expands a model file's text with new sizes for its index ranges
/// ([`crate::syntax::resize::resize`]; the macro's `sizes(j = 3, ...)`).
pub fn expand_text_sized(src: &str, sizes: &[(String, usize)], opts: Options) -> Result<TokenStream, Failure> {
    let mut ast =
        crate::syntax::parse::parse_text(src).map_err(|errors| Failure { errors, stub: TokenStream::new() })?;
    crate::syntax::resize::resize(&mut ast, sizes).map_err(|errors| Failure { errors, stub: TokenStream::new() })?;
    expand_ast(&ast, opts)
}

pub(crate) fn expand_ast(ast: &ast::Model, opts: Options) -> Result<TokenStream, Failure> {
    let derived = crate::elaborate::elaborate(ast).and_then(crate::mechanics::derive);
    match derived {
        Ok(eq) => Ok(generate(&eq, opts)),
        Err(errors) => Err(Failure { errors, stub: stub(ast) }),
    }
}

/// Stub items for a model that failed: the structs and an impl with the
/// sizes the syntax tree gives, bodies unreachable (the crate does not
/// compile, so they never run).
pub(crate) fn stub(ast: &ast::Model) -> TokenStream {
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
    let flat = [pn, rn, un].map(|t| {
        quote! {
            impl #pr::Flat for #t {
                const LEN: usize = 0;
                fn from_flat(_: &[f64]) -> Self {
                    ::core::unreachable!("the model failed to compile")
                }
            }
        }
    });
    quote! {
        #ps
        #rs
        #us
        #(#flat)*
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
