//! The algebra of expressions: a hash-consed DAG of symbols, numbers,
//! sums, products, powers and functions, in canonical form.
//!
//! * [`expr`]: the pool and its canonical constructors;
//! * [`simplify`]: expansion and size measurements;
//! * [`diff`]: partial and total time derivatives;
//! * [`subst`]: substitution of symbols;
//! * [`series`]: truncation to an order in small symbols;
//! * [`print`](mod@print): text and LaTeX printing.

pub mod diff;
pub mod expr;
pub mod print;
pub mod series;
pub mod simplify;
pub mod subst;
