//! Models the macro did not compile: a model file derived at run time
//! ([`interp::Interpreter`], through the same derivation as the macro) and
//! evaluated from its tape by the runtime's tape evaluator (the JIT by
//! default, or the interpreter: [`engine`]), its Jacobians
//! ([`interp::Linearizer`]), its trajectory from a state ([`simulate`]),
//! and the state files that give a model's
//! symbols their values ([`state`]). The `eom` facade re-exports both
//! modules (feature `interpreter`); the launcher's flight uses them for a
//! launcher model file read at run time.

pub mod engine;
pub mod interp;
pub mod simulate;
pub mod state;
