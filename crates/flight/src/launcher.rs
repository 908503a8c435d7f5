//! The compiled launcher models, re-exported here: `Launcher`, the
//! built-in `models/launcher.eom` (2 tanks × 3 slosh modes × 2 bending
//! modes a plane) of the `eom-launcher` crate (`models/launcher/`), and its
//! compiled layouts of other sizes (`layouts`, the `eom-launcher-layouts`
//! crate, `models/layouts/`), each compiled once. The flight drives them
//! through [`crate::model`].

pub use eom_launcher::*;
pub use eom_launcher_layouts as layouts;
