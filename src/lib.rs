//! eom: equations of motion from energies, derived at compile time.
//!
//! A model file (`*.eom`) gives a mechanical system's kinetic energy,
//! potential energy, Rayleigh dissipation function and generalized forces;
//! [`model!`] derives Lagrange's (or Boltzmann–Hamel's) equations
//! symbolically at compile time and emits Rust code for
//! `M(q,t) der(w) = f` and `der(q) = B w`, with nalgebra static matrices.
//! The [`runtime`] integrates them.
//!
//! This is the one crate to depend on. Without features it is the macro
//! and the runtime; the rest is behind cargo features:
//!
//! | feature | what it adds |
//! |---|---|
//! | `interpreter` | [`interp`]: a model file derived at run time and evaluated from its tape; [`simulate`]: its trajectory; [`state`]: state files; [`symbolic`]: the engine |
//! | `flight` | [`flight`]: the launcher's 6-DoF flight; [`studies`]: the `fly` report, stability, dispersion campaigns; [`models`]: tank and vehicle parameters |
//! | `fmu` | [`fmu`]: a model file exported as an FMU (implies `interpreter`) |
//!
//! ```ignore
//! eom::model!(file = "models/examples/cart_pole.eom");
//! use eom::Model;
//! let (m, f, qd) = CartPole::dynamics(t, &q, &w, &params, &rates, &inputs);
//! ```

pub use eom_macros::model;
pub use eom_runtime as runtime;
pub use eom_runtime::{Compiled, Energy, Method, Model, Options, SimError, System, integrate};

/// Paths that generated code uses; not part of the public API.
#[doc(hidden)]
pub use eom_runtime::__private;

#[cfg(feature = "interpreter")]
pub use eom_interpreter::{engine, interp, simulate, state};
#[cfg(feature = "interpreter")]
pub use eom_symbolic as symbolic;

#[cfg(feature = "fmu")]
pub mod fmu;

#[cfg(feature = "flight")]
pub use eom_flight as flight;
#[cfg(feature = "flight")]
pub use eom_models as models;
#[cfg(feature = "flight")]
pub use eom_studies as studies;
