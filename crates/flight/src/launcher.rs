//! The compiled launcher models of the `eom-launcher` crate
//! (`models/launcher/`), re-exported here: `Launcher`, the built-in
//! `models/launcher.eom` (2 tanks × 3 slosh modes × 2 bending modes a
//! plane), and its compiled layouts (`layouts`), each compiled once.
//! The flight drives them through [`crate::model`].

pub use eom_launcher::*;
