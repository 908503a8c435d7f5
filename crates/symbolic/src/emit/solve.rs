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

use super::temps::{LONG_SUM, Temps};
use eom_sparse::Pattern;
use proc_macro2::TokenStream;
use quote::{format_ident, quote};
use std::collections::HashMap;

/// The named quantities of the factorization (`d3`, `l5_2`, ...) as
/// temporaries of the generated function.
struct Vars {
    temps: Temps,
    map: HashMap<String, TokenStream>,
    body: TokenStream,
}

impl Vars {
    fn def(&mut self, name: String, expr: TokenStream) {
        let (stmt, value) = self.temps.bind(&format_ident!("{}", name), expr);
        self.body.extend(stmt);
        self.map.insert(name, value);
    }
    /// A quantity defined before (by construction every one used is; a
    /// missing one would be a defect here, made a compile error, not a
    /// silent zero).
    fn get(&self, name: &str) -> TokenStream {
        self.map.get(name).cloned().unwrap_or_else(|| {
            let msg = format!("eom: internal error: the factorization uses `{name}` before defining it");
            quote!(::core::compile_error!(#msg))
        })
    }
}

/// `first − Σ products` as an expression (a block of statements when
/// longer than [`LONG_SUM`], as the tape's sums).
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

/// The factorization and solves of `M a = f` for an `n × n` mass matrix
/// whose lower-triangle structural non-zeros are `pairs` (`(row, column)`,
/// row ≥ column), reading M's entry `(row, column)` (row ≥ column) as
/// `m_at(row, column)` and `f`'s entry `i` as `f_at(i)`.
pub struct Steps {
    /// Declares `ok` and the temporaries, then computes `D` and `L`: reads
    /// M only.
    pub factor: TokenStream,
    /// The forward and back solves: reads `f` and the factor.
    pub solve: TokenStream,
    /// The solution's entries, in the velocities' order.
    pub out: Vec<TokenStream>,
}

/// The factorization and solves (see [`Steps`] and the module
/// documentation).
pub fn steps(
    n: usize,
    pairs: &[(usize, usize)],
    m_at: &dyn Fn(usize, usize) -> TokenStream,
    f_at: &dyn Fn(usize) -> TokenStream,
) -> Steps {
    let s = Pattern::new(n, pairs);
    let order = s.order();
    // M's entry at permuted (i, k), from its lower triangle
    let entry = |i: usize, k: usize| m_at(order[i].max(order[k]), order[i].min(order[k]));
    let tiny = n as f64 * f64::EPSILON;
    let stored: usize = (0..n).map(|k| s.below(k).len()).sum();
    let count = 4 * n + 2 * stored;
    let temps = Temps::new(count, "fac");
    let declare = temps.declare();
    let mut v = Vars { body: quote!(#declare let mut ok = true;), temps, map: HashMap::new() };
    let product = |v: &Vars, a: String, b: String| {
        let (a, b) = (v.get(&a), v.get(&b));
        quote!(#a * #b)
    };
    for k in 0..n {
        let akk = entry(k, k);
        let terms =
            s.updates(k, k).into_iter().map(|j| product(&v, format!("l{k}_{j}"), format!("c{k}_{j}"))).collect();
        v.def(format!("d{k}"), minus_sum(akk.clone(), terms));
        let d = v.get(&format!("d{k}"));
        v.body.extend(quote!(ok &= #d > f64::abs(#akk) * #tiny;));
        v.def(format!("r{k}"), quote!(1.0 / #d));
        let r = v.get(&format!("r{k}"));
        for &i in s.below(k) {
            let terms: Vec<TokenStream> =
                s.updates(i, k).into_iter().map(|j| product(&v, format!("l{i}_{j}"), format!("c{k}_{j}"))).collect();
            let cik = if s.in_matrix(i, k) {
                minus_sum(entry(i, k), terms)
            } else if terms.is_empty() {
                quote!(0.0)
            } else {
                minus_sum(quote!(0.0), terms)
            };
            v.def(format!("c{i}_{k}"), cik);
            let c = v.get(&format!("c{i}_{k}"));
            v.def(format!("l{i}_{k}"), quote!(#c * #r));
        }
    }
    let factor = std::mem::take(&mut v.body);
    // forward: y_i = f_order[i] − Σ_k L_ik y_k
    let mut rows: Vec<Vec<usize>> = vec![Vec::new(); n];
    for k in 0..n {
        for &i in s.below(k) {
            rows[i].push(k);
        }
    }
    for (i, cols) in rows.iter().enumerate() {
        let fi = f_at(order[i]);
        let terms = cols.iter().map(|&k| product(&v, format!("l{i}_{k}"), format!("y{k}"))).collect();
        v.def(format!("y{i}"), minus_sum(fi, terms));
    }
    // back: x_k = y_k / D_k − Σ_i L_ik x_i
    for k in (0..n).rev() {
        let first = product(&v, format!("y{k}"), format!("r{k}"));
        let terms = s.below(k).iter().map(|&i| product(&v, format!("l{i}_{k}"), format!("x{i}"))).collect();
        v.def(format!("x{k}"), minus_sum(first, terms));
    }
    let mut position = vec![0; n];
    for (k, &v) in order.iter().enumerate() {
        position[v] = k;
    }
    let out = (0..n).map(|u| v.get(&format!("x{}", position[u]))).collect();
    Steps { factor, solve: v.body, out }
}

/// `ok && check`, with `check` whether every entry of the solution `out`
/// is finite: the statements that define `check` and the condition. Each
/// entry is tested on its own (a sum of them, as before, was a chain of
/// additions after the last one, and the 4-link cart's accelerations took
/// 94 ns instead of 86: docs/notes/speed-history.md "One body for the evaluation and
/// the solve").
pub fn accepted(out: &[TokenStream]) -> (TokenStream, TokenStream) {
    (quote! { let mut check = true; #(check &= f64::is_finite(#out);)* }, quote!(ok && check))
}

/// The body of `solve_mass(mass, forces)` for an `n × n` mass matrix whose
/// lower-triangle structural non-zeros are `pairs` (`(row, column)`, row ≥
/// column). `fallback` is the expression evaluated on failure (it sees
/// `mass` and `forces`). The body reads `mass` and `forces` by index only
/// (nalgebra's column-major storage: `(r, c)` at `c n + r`).
pub fn solve_body(n: usize, pairs: &[(usize, usize)], fallback: TokenStream) -> TokenStream {
    let Steps { factor, solve, out } = steps(
        n,
        pairs,
        &|a, b| {
            let at = b * n + a;
            quote!(m[#at])
        },
        &|i| quote!(f[#i]),
    );
    let (check, cond) = accepted(&out);
    quote! {
        let m = mass.as_slice();
        let f = forces.as_slice();
        #factor
        #solve
        #check
        if #cond {
            ::core::result::Result::Ok([#(#out),*].into())
        } else {
            #fallback
        }
    }
}
