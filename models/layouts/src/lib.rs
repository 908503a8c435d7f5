//! The compiled layouts of `models/launcher.eom` besides its built-in size
//! (`eom-launcher`): the same model file with its index ranges resized
//! (tanks `j`, slosh modes per tank `k`, bending modes per plane `i`). A
//! scenario of one of these sizes flies compiled; any other size flies
//! through `--model FILE.eom`.
//!
//! A crate apart from the built-in model's so that an edit of the model
//! file compiles the two side by side (each is as long to compile as the
//! built-in model): the edit → rebuild time is the longer of the two, not
//! their sum. Each layout adds its own compilation of the model.
#![allow(missing_docs)]

// The generated code names the runtime `::eom::__private` (as in
// eom-launcher).
extern crate eom_runtime as eom;

/// One tank, one slosh mode, one bending mode: the smallest launcher, for
/// speed.
pub mod t1_k1_b1 {
    eom_macros::model!(file = "../launcher.eom", linearize, sizes(j = 1, k = 1, i = 1));
}

/// Three tanks of two slosh modes each, one bending mode a plane.
pub mod t3_k2_b1 {
    eom_macros::model!(file = "../launcher.eom", linearize, sizes(j = 3, k = 2, i = 1));
}

/// Calls `$f!(TYPE, ARGS...)` for every layout of this crate (the one list
/// of them; the flight registers the built-in model before them).
#[macro_export]
macro_rules! for_each_layout {
    ($f:ident ! ($($arg:tt)*)) => {
        $f!($crate::t1_k1_b1::Launcher, "compiled", $($arg)*);
        $f!($crate::t3_k2_b1::Launcher, "compiled", $($arg)*);
    };
}
