//! Nothing but tests: `tests/ui.rs` compiles each case of `tests/ui/` with
//! trybuild against `eom-core` (as `eom`) and compares the compiler's
//! errors with the `.stderr` next to it.
