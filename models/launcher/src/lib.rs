//! The launcher model of `models/launcher.eom` (2 tanks × 3 slosh modes × 2
//! planes, 2 bending modes per plane), compiled by the macro with its
//! Jacobians (`linearize`, for the frozen-time stability analysis; above
//! `eom_symbolic::emit::jacobians::TAPE_OPS` operations, as the launcher's are,
//! they are carried as a tape and evaluated, not compiled).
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

/// The compiled layouts besides the built-in size: the same model file with
/// its index ranges resized (tanks `j`, slosh modes per tank `k`, bending
/// modes per plane `i`). A scenario of one of these sizes flies compiled;
/// any other size flies through `--model FILE.eom`. Each adds its own
/// compilation of the model to the build of this crate.
pub mod layouts {
    /// One tank, one slosh mode, one bending mode: the smallest launcher,
    /// for speed.
    pub mod t1_k1_b1 {
        eom_macros::model!(file = "../launcher.eom", linearize, sizes(j = 1, k = 1, i = 1));
    }
    /// Three tanks of two slosh modes each, one bending mode a plane.
    pub mod t3_k2_b1 {
        eom_macros::model!(file = "../launcher.eom", linearize, sizes(j = 3, k = 2, i = 1));
    }
}

/// Calls `$f!(TYPE, ARGS...)` for every compiled launcher model: the
/// built-in one first, then each of [`layouts`] (the one list of them).
#[macro_export]
macro_rules! for_each_layout {
    ($f:ident ! ($($arg:tt)*)) => {
        $f!($crate::Launcher, "built-in", $($arg)*);
        $f!($crate::layouts::t1_k1_b1::Launcher, "compiled", $($arg)*);
        $f!($crate::layouts::t3_k2_b1::Launcher, "compiled", $($arg)*);
    };
}

/// The text of `models/launcher.eom`, the model compiled here (for the
/// interpreter: `eom state` names its state files' keys after it).
pub const MODEL_TEXT: &str = include_str!("../../launcher.eom");
