//! The `eom::model!` procedural macro. Thin by design: it reads its input
//! (inline model tokens, or `file = "path"`), calls the symbolic engine
//! (`eom-symbolic`), and turns the engine's errors into compile errors that
//! point at the offending token (inline) or name `file:line:column` (file).
//! On error it also emits stub items so that one mistake gives one error.

use eom_symbolic::emit::Options;
use eom_symbolic::error::{Errors, Loc};
use eom_symbolic::expand::{Failure, expand_text_sized, expand_tokens};
use proc_macro2::{Span, TokenStream};
use quote::quote;

/// Derives equations of motion from a model and emits Rust code for them.
///
/// ```ignore
/// eom::model!(file = "models/cart_pole.eom");   // relative to CARGO_MANIFEST_DIR, else to this file's folder
/// eom::model!(file = "models/cart_pole.eom", linearize);   // also the Jacobians
/// eom::model!(file = "models/launcher.eom", sizes(j = 3, k = 2));   // index ranges resized
/// eom::model! { model Pendulum { parameters { m, l, g } coordinates { th } ... } }
/// eom::model! { #[linearize] model Pendulum { ... } }
/// ```
///
/// `linearize` asks for the inherent `jacobian_terms` and `linearize`
/// (symbolic Jacobians of the right side); without it they are not
/// generated. Jacobians of more than `eom_symbolic::emit::jacobians::TAPE_OPS`
/// operations (the launcher's) are not compiled: the generated function
/// evaluates their tape, which the macro writes as a string constant.
///
/// `sizes(j = 3, ...)` (file form) compiles the model with index `j`
/// ranging over 3 values from its declared first one: one model file at
/// several sizes, each call in a module of its own.
#[proc_macro]
pub fn model(input: proc_macro::TokenStream) -> proc_macro::TokenStream {
    expand(input.into()).into()
}

struct FileArg {
    path: syn::LitStr,
    opts: Options,
    sizes: Vec<(String, usize)>,
}

impl syn::parse::Parse for FileArg {
    fn parse(input: syn::parse::ParseStream<'_>) -> syn::Result<Self> {
        let key: syn::Ident = input.parse()?;
        if key != "file" {
            return Err(syn::Error::new(key.span(), "expected `file = \"path\"`"));
        }
        input.parse::<syn::Token![=]>()?;
        let path: syn::LitStr = input.parse()?;
        let mut opts = Options::default();
        let mut sizes = Vec::new();
        while !input.is_empty() {
            input
                .parse::<syn::Token![,]>()
                .map_err(|_| input.error("expected `,` or the end after the model file path"))?;
            if input.is_empty() {
                break;
            }
            let opt: syn::Ident = input.parse()?;
            if opt == "linearize" {
                opts.linearize = true;
            } else if opt == "sizes" {
                let inner;
                syn::parenthesized!(inner in input);
                let list = inner.parse_terminated(
                    |p: syn::parse::ParseStream<'_>| {
                        let name: syn::Ident = p.parse()?;
                        p.parse::<syn::Token![=]>()?;
                        let n: syn::LitInt = p.parse()?;
                        Ok((name.to_string(), n.base10_parse::<usize>()?))
                    },
                    syn::Token![,],
                )?;
                sizes.extend(list);
            } else {
                return Err(syn::Error::new(
                    opt.span(),
                    format!("unknown option `{opt}`: expected `linearize` or `sizes(index = n, ...)`"),
                ));
            }
        }
        Ok(FileArg { path, opts, sizes })
    }
}

/// A leading `#[linearize]` of an inline model: the options and the rest.
fn inline_options(input: TokenStream) -> Result<(Options, TokenStream), syn::Error> {
    let mut it = input.clone().into_iter();
    match (it.next(), it.next()) {
        (Some(proc_macro2::TokenTree::Punct(p)), Some(proc_macro2::TokenTree::Group(g)))
            if p.as_char() == '#' && g.delimiter() == proc_macro2::Delimiter::Bracket =>
        {
            let inner = g.stream().to_string();
            if inner.trim() != "linearize" {
                return Err(syn::Error::new(g.span(), format!("unknown option `{inner}`: expected `#[linearize]`")));
            }
            Ok((Options { linearize: true }, it.collect()))
        }
        _ => Ok((Options::default(), input)),
    }
}

fn is_file_form(input: &TokenStream) -> bool {
    let mut it = input.clone().into_iter();
    matches!(
        (it.next(), it.next()),
        (Some(proc_macro2::TokenTree::Ident(i)), Some(proc_macro2::TokenTree::Punct(p))) if i == "file" && p.as_char() == '='
    )
}

fn expand(input: TokenStream) -> TokenStream {
    if is_file_form(&input) {
        match syn::parse2::<FileArg>(input) {
            Ok(arg) => expand_file(&arg.path, &arg.sizes, arg.opts),
            Err(e) => e.to_compile_error(),
        }
    } else {
        let (opts, input) = match inline_options(input) {
            Ok(v) => v,
            Err(e) => return e.to_compile_error(),
        };
        match expand_tokens(input, opts) {
            Ok(ts) => ts,
            Err(Failure { errors, stub }) => {
                let e = to_syn(&errors, None, Span::call_site());
                let ce = e.to_compile_error();
                quote!(#ce #stub)
            }
        }
    }
}

/// The model file `rel`: relative to the invoking crate's directory
/// (`CARGO_MANIFEST_DIR`) or, if it is not there, to the directory of the
/// source file that invokes the macro (as `include_str!` resolves).
fn expand_file(lit: &syn::LitStr, sizes: &[(String, usize)], opts: Options) -> TokenStream {
    let rel = lit.value();
    let base = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_else(|_| ".".into());
    let in_crate = std::path::Path::new(&base).join(&rel);
    let beside = lit.span().unwrap().local_file().and_then(|f| Some(f.parent()?.join(&rel)));
    let read = std::fs::read_to_string(&in_crate).map(|s| (s, in_crate.clone())).or_else(|e| match &beside {
        Some(p) => std::fs::read_to_string(p).map(|s| (s, p.clone())),
        None => Err(e),
    });
    let (src, path) = match read {
        Ok(v) => v,
        Err(e) => {
            // the two places as the user names them: the absolute paths
            // depend on where cargo builds
            return syn::Error::new(
                lit.span(),
                format!(
                    "cannot read model file `{rel}`, relative to the crate's directory (CARGO_MANIFEST_DIR) \
                     or to the directory of this source file: {e}"
                ),
            )
            .to_compile_error();
        }
    };
    let abs = path.to_string_lossy().to_string();
    // Makes cargo rebuild the crate when the model file changes.
    let track = quote!(
        const _: &[u8] = ::core::include_bytes!(#abs);
    );
    match expand_text_sized(&src, sizes, opts) {
        Ok(ts) => quote!(#track #ts),
        Err(Failure { errors, stub }) => {
            let ce = to_syn(&errors, Some(&rel), lit.span()).to_compile_error();
            quote!(#track #ce #stub)
        }
    }
}

fn to_syn(errors: &Errors, file: Option<&str>, fallback: Span) -> syn::Error {
    let mut out: Option<syn::Error> = None;
    for e in &errors.0 {
        let (span, msg) = match (&e.loc, file) {
            (Loc::Span(s), _) => (*s, e.msg.clone()),
            (_, Some(f)) => (fallback, e.with_file(f)),
            (_, None) => (fallback, e.msg.clone()),
        };
        let err = syn::Error::new(span, msg);
        match &mut out {
            Some(o) => o.combine(err),
            None => out = Some(err),
        }
    }
    out.unwrap_or_else(|| syn::Error::new(fallback, "the model has errors"))
}
