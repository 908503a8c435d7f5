//! The launcher model of `models/launcher.eom` (2 tanks × 3 slosh modes × 2
//! planes, 2 bending modes per plane), compiled by the macro with its
//! Jacobians (`linearize`, for the frozen-time stability analysis; above
//! `eom_symbolic::emit::jacobians::TAPE_OPS` operations, as the launcher's are,
//! they are carried as a tape and evaluated, not compiled).
//!
//! Its compiled layouts of other sizes are the `eom-launcher-layouts`
//! crate's (`models/layouts/`), compiled beside this one.
//!
//! A crate of its own so that the generated functions compile once: the
//! flight (`eom-flight`, which re-exports this crate as its `launcher`
//! module), its unit tests, the FMUs and the command all link this
//! compilation instead of expanding the model again (docs/notes/speed-history.md "Test
//! suite"). Editing `models/launcher.eom` recompiles this crate and, through
//! it, what uses the model.
#![allow(missing_docs)]

// The generated code names the runtime as `::eom::__private`, the path the
// `eom` facade re-exports; this crate lies below the facade, so the
// runtime itself takes that name here (an `extern crate` alias enters the
// extern prelude, where `::eom` resolves).
extern crate eom_runtime as eom;

eom_macros::model!(file = "../launcher.eom", linearize);

/// The text of `models/launcher.eom`, the model compiled here (for the
/// interpreter: `eom state` names its state files' keys after it).
pub const MODEL_TEXT: &str = include_str!("../../launcher.eom");
