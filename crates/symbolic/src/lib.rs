//! The symbolic engine of eom.
//!
//! From a model file (energies, dissipation, generalized forces) to the
//! equations of motion `M(q,t) der(w) = f(q,w,t,p,u)` and `der(q) = B w`,
//! and from those to Rust code or a tape. Everything the `eom::model!`
//! macro and the `eom` command derive happens here, so it can be
//! unit-tested. By layer, in the order a model flows through them:
//!
//! * [`syntax`]: lexing and parsing into a syntax tree;
//! * [`elaborate`]: names resolved, families expanded, `let`s and `sum`s
//!   unrolled, into a model of scalar symbols and expressions;
//! * [`algebra`]: the expression DAG, expansion, derivatives, series;
//! * [`mechanics`]: Lagrange and Boltzmann–Hamel equations, Jacobians,
//!   truncation in small quantities;
//! * [`lower`]: tapes, split sums, lanes, paired sines and cosines;
//! * [`emit`]: the generated Rust (structs, `Model` impl, the
//!   pattern-following LDLᵀ, the Jacobians);
//! * [`expand`]: the macro's whole path from input to tokens;
//! * [`error`]: errors with their place; [`num`]: exact rational numbers.

pub mod algebra;
pub mod elaborate;
pub mod emit;
pub mod error;
pub mod expand;
pub mod lower;
pub mod mechanics;
pub use eom_tape::num;
pub mod syntax;
