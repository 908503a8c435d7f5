//! The temporaries of a generated function: a `let` each while a function
//! is small, slots of a scratch array past `MAX_LETS`, and long sums
//! split (`LONG_SUM`) so that rustc's expression trees stay shallow.

use proc_macro2::{Ident, TokenStream};
use quote::{format_ident, quote};

/// Sums with more terms than this are emitted as a block of `+=` statements
/// (here and in [`crate::emit::solve`]).
pub(crate) const LONG_SUM: usize = 16;

/// Temporaries of one generated function: `let` bindings up to
/// `MAX_LETS` of them, slots of one scratch array beyond.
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
