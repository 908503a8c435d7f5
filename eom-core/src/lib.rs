//! The macro and the runtime under one name. Code the macro generates names
//! the runtime through `::eom::__private`; a crate that compiles models
//! depends on this one as `eom` (`eom = { package = "eom-core", ... }`),
//! or on the `eom` package, which re-exports it with the flight, the FMUs
//! and the interpreter. `eom-flight` and the `eom` package keep `eom` as
//! their own name (`extern crate self as eom`) and re-export
//! [`__private`] from here, so the paths are defined once.
//!
//! ```ignore
//! eom::model!(file = "models/examples/cart_pole.eom");
//! use eom::Model;
//! ```

pub use eom_macros::model;
pub use eom_runtime as runtime;
pub use eom_runtime::{Compiled, Energy, Method, Model, Options, SimError, System, integrate};

/// Paths that generated code uses; not part of the public API.
#[doc(hidden)]
pub mod __private {
    pub use eom_runtime::{
        Cholesky, Dynamics, Elimination, Energy, EvalError, JacobianTerms, Model, accelerations_planned,
        kinematic_check, solve_planned,
    };
    pub use eom_tape::lanes::{Lanes, sin_cos_lanes};
    pub use eom_tape::trig::{cos, sin, sin_cos, sin_cos_array};
    pub use eom_tape::{Program, Tape};
    pub use nalgebra;
    pub use serde;
}
