//! The `eom` command's integration tests, one test binary: each file of
//! `tests/` is a module here (run one with `cargo test -p eom-cli --test
//! commands cli::`); they run the built `eom` as a user runs it.

mod cli;
mod disperse_command;
mod fly_command;
mod fmu_command;
mod model_option;
mod stability_command;

/// Common helpers.
mod common {
    /// A path inside the repository, from its root.
    pub fn model_path(rel: &str) -> String {
        format!("{}/../../{}", env!("CARGO_MANIFEST_DIR"), rel)
    }
}
