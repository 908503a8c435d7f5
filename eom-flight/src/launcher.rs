//! The launcher model of `models/launcher.eom` (2 tanks × 3 slosh modes × 2
//! planes, 2 bending modes per plane), compiled by the macro.
#![allow(missing_docs)]

eom_macros::model!(file = "../models/launcher.eom", linearize);

/// The text of `models/launcher.eom`, the model compiled here (for the
/// interpreter: `eom state` names its state files' keys after it).
pub const MODEL_TEXT: &str = include_str!("../../models/launcher.eom");
