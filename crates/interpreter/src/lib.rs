//! Models the macro did not compile: a model file derived at run time
//! ([`interp::Interpreter`], through the same derivation as the macro) and
//! evaluated from its tape by the runtime's tape evaluator, its Jacobians
//! ([`interp::Linearizer`]), and the state files that give a model's
//! symbols their values ([`state`]). The `eom` facade re-exports both
//! modules (feature `interpreter`); the launcher's flight uses them for a
//! launcher model file read at run time.

pub mod interp;
pub mod state;
