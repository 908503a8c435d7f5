//! The root package's integration tests, one test binary: each file of
//! `tests/` is a module here (run one with `cargo test --test integration
//! cli::`), so that the helpers of `common/`, the link and the generic code
//! they share are built once instead of once per file (docs/notes/speed-history.md "Test
//! suite"). The two files that expand large models are binaries of their
//! own (`compiled_vs_interpreted`, `launcher_compiled`), so that they
//! build in parallel with this one.

mod common;

mod architecture;
mod closed_forms;
mod docs;
mod examples;
mod hamel;
mod launcher;
mod linearize;
mod paper_equations;
mod physics;
mod rigid_body_motion;
mod stability_cart;
mod truncation;
