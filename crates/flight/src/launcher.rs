//! The launcher model of `models/launcher.eom` (2 tanks × 3 slosh modes × 2
//! planes, 2 bending modes per plane), compiled once in the `eom-launcher`
//! crate (`models/launcher/`) and re-exported here.

pub use eom_launcher::*;
