//! The generated factorization: `M a = f` solved by an LDLᵀ factorization
//! written out as straight-line code over `M`'s structural pattern.
//!
//! The order and the factor's pattern (fill included) are
//! [`eom_sparse::Pattern`]'s minimum-degree choice, made at derivation time.
//! With `A = P M Pᵀ` (step k eliminates velocity `order[k]`) and the
//! unscaled entries `c_ik = L_ik D_k`, column by column:
//!
//! ```text
//! D_k  = A_kk − Σ_j L_kj c_kj          (j < k with L_kj ≠ 0)
//! c_ik = A_ik − Σ_j L_ij c_kj          (i in the pattern below k; j with L_ij, L_kj ≠ 0)
//! L_ik = c_ik / D_k
//! y_i  = f_order[i] − Σ_k L_ik y_k     (forward)
//! x_k  = y_k / D_k − Σ_i L_ik x_i      (back, k descending);  a_order[k] = x_k
//! ```
//!
//! Structural zeros are never read or written, and no loop, index array or
//! square root is left at run time. Each pivot is tested as in the
//! runtime's Cholesky (`D_k > n ε |M_kk|`, false for NaN); the tests are
//! combined and checked once at the end, together with the finiteness of
//! the solution. On any failure the generated code calls the runtime's
//! solve (`eom_runtime::solve_planned`), which reports the same errors as
//! for interpreted models (a singular mass matrix, a non-finite entry of
//! `M` or `f`), or returns its result where rounding differed.

use eom_sparse::Pattern;
use proc_macro2::TokenStream;
use quote::{format_ident, quote};

/// Sums with more terms than this are emitted as statements (`s -= ...;`).
const LONG_SUM: usize = 16;

/// `first − Σ products` as an expression (a block of statements when long).
fn minus_sum(first: TokenStream, products: Vec<TokenStream>) -> TokenStream {
    if products.len() > LONG_SUM {
        quote!({ let mut s: f64 = #first; #(s -= #products;)* s })
    } else {
        let mut e = first;
        for p in products {
            e = quote!(#e - #p);
        }
        e
    }
}

/// The body of `solve_mass(mass, forces)` for an `n × n` mass matrix whose
/// lower-triangle structural non-zeros are `pairs` (`(row, column)`, row ≥
/// column). `fallback` is the expression evaluated on failure (it sees
/// `mass` and `forces`). The body reads `mass` and `forces` by index only.
pub fn solve_body(n: usize, pairs: &[(usize, usize)], fallback: TokenStream) -> TokenStream {
    let s = Pattern::new(n, pairs);
    let order = s.order();
    // M's entry at permuted (i, k), read from its lower triangle
    // (nalgebra's column-major storage: (r, c) at c n + r)
    let entry = |i: usize, k: usize| {
        let (a, b) = (order[i].max(order[k]), order[i].min(order[k]));
        let at = b * n + a;
        quote!(m[#at])
    };
    let tiny = n as f64 * f64::EPSILON;
    let mut body = quote! {
        let m = mass.as_slice();
        let f = forces.as_slice();
        let mut ok = true;
    };
    for k in 0..n {
        let d = format_ident!("d{}", k);
        let r = format_ident!("r{}", k);
        let akk = entry(k, k);
        let terms = s
            .updates(k, k)
            .into_iter()
            .map(|j| {
                let (l, c) = (format_ident!("l{}_{}", k, j), format_ident!("c{}_{}", k, j));
                quote!(#l * #c)
            })
            .collect();
        let dk = minus_sum(akk.clone(), terms);
        body.extend(quote! {
            let #d: f64 = #dk;
            ok &= #d > f64::abs(#akk) * #tiny;
            let #r: f64 = 1.0 / #d;
        });
        for &i in s.below(k) {
            let (c, l) = (format_ident!("c{}_{}", i, k), format_ident!("l{}_{}", i, k));
            let terms: Vec<TokenStream> = s
                .updates(i, k)
                .into_iter()
                .map(|j| {
                    let (lij, ckj) = (format_ident!("l{}_{}", i, j), format_ident!("c{}_{}", k, j));
                    quote!(#lij * #ckj)
                })
                .collect();
            let cik = if s.in_matrix(i, k) {
                minus_sum(entry(i, k), terms)
            } else if terms.is_empty() {
                quote!(0.0)
            } else {
                minus_sum(quote!(0.0), terms)
            };
            body.extend(quote! {
                let #c: f64 = #cik;
                let #l: f64 = #c * #r;
            });
        }
    }
    // forward: y_i = f_order[i] − Σ_k L_ik y_k
    let mut rows: Vec<Vec<usize>> = vec![Vec::new(); n];
    for k in 0..n {
        for &i in s.below(k) {
            rows[i].push(k);
        }
    }
    for (i, cols) in rows.iter().enumerate() {
        let y = format_ident!("y{}", i);
        let fi = order[i];
        let terms = cols
            .iter()
            .map(|&k| {
                let (l, yk) = (format_ident!("l{}_{}", i, k), format_ident!("y{}", k));
                quote!(#l * #yk)
            })
            .collect();
        let e = minus_sum(quote!(f[#fi]), terms);
        body.extend(quote!(let #y: f64 = #e;));
    }
    // back: x_k = y_k / D_k − Σ_i L_ik x_i
    for k in (0..n).rev() {
        let (x, y, r) = (format_ident!("x{}", k), format_ident!("y{}", k), format_ident!("r{}", k));
        let terms = s
            .below(k)
            .iter()
            .map(|&i| {
                let (l, xi) = (format_ident!("l{}_{}", i, k), format_ident!("x{}", i));
                quote!(#l * #xi)
            })
            .collect();
        let e = minus_sum(quote!(#y * #r), terms);
        body.extend(quote!(let #x: f64 = #e;));
    }
    let mut position = vec![0; n];
    for (k, &v) in order.iter().enumerate() {
        position[v] = k;
    }
    let out: Vec<_> = (0..n).map(|v| format_ident!("x{}", position[v])).collect();
    quote! {
        #body
        // NaN and ±∞ anywhere in the solution reach this sum
        let mut check: f64 = 0.0;
        #(check += #out;)*
        if ok && check.is_finite() {
            ::core::result::Result::Ok([#(#out),*].into())
        } else {
            #fallback
        }
    }
}
