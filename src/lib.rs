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

/// The macro, the runtime and the paths generated code uses
/// (`__private`): eom-core's, re-exported as they are, so this package and
/// the small facade name the same items.
pub use eom_core::*;
pub use eom_flight as flight;
pub use eom_symbolic as symbolic;
