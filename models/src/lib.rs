//! Model files of eom, bundled so that tools and tests can reach them by
//! name, and (from step 3 on) the physical data behind them.
//!
//! * `examples/`: the example models of the model-language specification,
//!   byte-identical copies;
//! * `chain/`: planar n-link chains, the derivation benchmark, and the
//!   n-link pendulum on a cart (`cartN`), the evaluation benchmark compared
//!   with PyDy and CasADi;
//! * `states/`: state files for `eom eval` / `eom simulate`;
//! * [`outflow`]: a tank's outflow against time and the mass it drained;
//! * [`tank`]: the equivalent pendulum model of a cylindrical tank (Eq. 1).
//! * [`vehicle`]: mass properties of a launcher of cylinders with draining
//!   tanks, and their time derivatives, for the launcher model.

pub mod outflow;
pub mod tank;
pub mod vehicle;

/// A bundled model file: its name and text.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ModelFile {
    /// Path below `models/`, without `.eom`.
    pub name: &'static str,
    /// The model-language text.
    pub source: &'static str,
}

/// Every bundled model file.
pub const MODELS: &[ModelFile] = &[
    ModelFile { name: "examples/cart_pole", source: include_str!("../examples/cart_pole.eom") },
    ModelFile { name: "examples/double_pendulum", source: include_str!("../examples/double_pendulum.eom") },
    ModelFile { name: "examples/reel_pendulum", source: include_str!("../examples/reel_pendulum.eom") },
    ModelFile { name: "examples/rigid_body", source: include_str!("../examples/rigid_body.eom") },
    ModelFile { name: "examples/rigid_body_quat", source: include_str!("../examples/rigid_body_quat.eom") },
    ModelFile { name: "examples/slosh_cart", source: include_str!("../examples/slosh_cart.eom") },
    ModelFile { name: "chain/chain2", source: include_str!("../chain/chain2.eom") },
    ModelFile { name: "chain/chain4", source: include_str!("../chain/chain4.eom") },
    ModelFile { name: "chain/chain8", source: include_str!("../chain/chain8.eom") },
    ModelFile { name: "chain/chain16", source: include_str!("../chain/chain16.eom") },
    ModelFile { name: "chain/cart4", source: include_str!("../chain/cart4.eom") },
    ModelFile { name: "chain/cart8", source: include_str!("../chain/cart8.eom") },
    ModelFile { name: "chain/cart16", source: include_str!("../chain/cart16.eom") },
];

/// The bundled model of this name (`examples/cart_pole`), if any.
pub fn find(name: &str) -> Option<&'static ModelFile> {
    MODELS.iter().find(|m| m.name == name)
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_bundled_file_is_listed_and_found() {
        for dir in ["examples", "chain"] {
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(dir);
            for entry in std::fs::read_dir(&path).into_iter().flatten().flatten() {
                let name = entry.file_name().to_string_lossy().to_string();
                if let Some(stem) = name.strip_suffix(".eom") {
                    let key = format!("{dir}/{stem}");
                    let m = super::find(&key).unwrap_or_else(|| panic!("{key} is not listed in MODELS"));
                    assert_eq!(m.source, std::fs::read_to_string(entry.path()).unwrap_or_default());
                }
            }
        }
    }
}
