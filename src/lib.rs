//! eom: equations of motion from energies, derived at compile time.
//!
//! A model file (`*.eom`) gives a mechanical system's kinetic energy,
//! potential energy, Rayleigh dissipation function and generalized forces;
//! [`model!`] derives Lagrange's equations symbolically at compile time and
//! emits Rust code for `M(q,t) der(w) = f` and `der(q) = B w`, with nalgebra
//! static matrices. The [`runtime`] integrates them; [`interp`] evaluates the
//! same derivation without compiling (the `eom` command).
//!
//! ```ignore
//! eom::model!(file = "models/cart_pole.eom");
//! use eom::Model;
//! let (m, f, qd) = CartPole::dynamics(t, &q, &w, &params, &rates, &inputs);
//! ```

extern crate self as eom;

pub mod fmu;
pub mod interp;
pub mod state;

pub use eom_flight as flight;
pub use eom_macros::model;
pub use eom_runtime as runtime;
pub use eom_runtime::{Compiled, Energy, Method, Model, Options, SimError, System, integrate};
pub use eom_symbolic as symbolic;

/// Paths that generated code uses ([`eom_core::__private`]); not part of
/// the public API.
#[doc(hidden)]
pub use eom_core::__private;
