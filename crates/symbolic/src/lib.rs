//! The symbolic engine of eom.
//!
//! From a model file (energies, dissipation, generalized forces) to the
//! equations of motion `M(q,t) der(w) = f(q,w,t,p,u)` and `der(q) = B w`,
//! and from those to Rust code. Everything the `eom::model!` macro and the
//! `eom` command do happens here, so it can be unit-tested:
//!
//! * [`num`]: exact rational constants;
//! * [`expr`]: the hash-consed expression DAG and its canonical constructors;
//! * [`simplify`]: expansion and size measurements;
//! * [`diff`]: partial and total time derivatives;
//! * [`tape`]: common-subexpression elimination and numeric evaluation;
//! * [`print`]: text and LaTeX printing.

pub mod ast;
pub mod codegen;
pub mod diff;
pub mod equations;
pub mod error;
pub mod expr;
pub mod factor;
pub mod hamel;
pub mod lagrange;
pub mod lanes;
pub mod lex;
pub mod linearize;
pub mod model;
pub use eom_tape::num;
pub mod parse;
pub mod print;
pub mod series;
pub mod simplify;
pub mod subst;
pub mod subsum;
pub mod tape;
