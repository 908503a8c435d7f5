//! The invariants of ARCHITECTURE.md that a machine can check, from the
//! workspace's dependency graph (`cargo tree`, run-time edges only: no
//! build scripts, no procedural macros, no dev-dependencies).

use std::process::Command;

/// The packages `package` links at run time (names only), with `cargo
/// tree`'s further options `extra`.
fn run_time_dependencies_with(package: &str, extra: &[&str]) -> Vec<String> {
    let out = Command::new(env!("CARGO"))
        .args(["tree", "-p", package, "-e", "normal,no-proc-macro", "--prefix", "none", "--offline"])
        .args(extra)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap_or_else(|e| panic!("cargo tree: {e}"));
    assert!(out.status.success(), "cargo tree -p {package}: {}", String::from_utf8_lossy(&out.stderr));
    let mut names: Vec<String> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .filter(|n| *n != package)
        .map(str::to_string)
        .collect();
    names.sort();
    names.dedup();
    names
}

/// The packages `package` links at run time with its default features.
fn run_time_dependencies(package: &str) -> Vec<String> {
    run_time_dependencies_with(package, &[])
}

fn workspace_crates(deps: &[String]) -> Vec<&str> {
    deps.iter().map(String::as_str).filter(|n| n.starts_with("eom")).collect()
}

/// Nothing that runs at run time depends on the symbolic engine or on the
/// macro machinery: the FMU binary links the tape, the JIT and the runtime
/// only.
#[test]
fn the_fmu_binary_links_the_tape_and_the_runtime_only() {
    let deps = run_time_dependencies("eom-fmu");
    assert_eq!(workspace_crates(&deps), ["eom-jit", "eom-runtime", "eom-sparse", "eom-tape"], "{deps:?}");
    for banned in ["eom-symbolic", "proc-macro2", "quote", "syn"] {
        assert!(!deps.iter().any(|d| d == banned), "eom-fmu links {banned}: {deps:?}");
    }
}

/// The flight knows nothing of its studies or the command; the launcher
/// models it flies are compiled once, below it (`eom-launcher`,
/// `eom-launcher-layouts`), or
/// derived from a model file at run time through the interpreter.
#[test]
fn the_flight_depends_on_no_study() {
    let deps = run_time_dependencies("eom-flight");
    assert_eq!(
        workspace_crates(&deps),
        [
            "eom-interpreter",
            "eom-jit",
            "eom-launcher",
            "eom-launcher-layouts",
            "eom-models",
            "eom-runtime",
            "eom-sparse",
            "eom-symbolic",
            "eom-tape"
        ],
        "{deps:?}"
    );
}

/// The interpreter is the engine, the runtime's tape evaluator and the
/// JIT, nothing of the flight.
#[test]
fn the_interpreter_is_the_engine_and_the_runtime() {
    let deps = run_time_dependencies("eom-interpreter");
    assert_eq!(
        workspace_crates(&deps),
        ["eom-jit", "eom-runtime", "eom-sparse", "eom-symbolic", "eom-tape"],
        "{deps:?}"
    );
}

/// The JIT stands on the tape alone (the runtime takes it as an
/// `eom_tape::Evaluate`, so compiled models link no Cranelift).
#[test]
fn the_jit_stands_on_the_tape() {
    assert_eq!(workspace_crates(&run_time_dependencies("eom-jit")), ["eom-tape"]);
}

/// The lower floors have no workspace dependencies; the runtime stands on
/// them alone, and the engine never reaches the runtime.
#[test]
fn the_floors_stand_on_what_is_below_them() {
    assert_eq!(workspace_crates(&run_time_dependencies("eom-tape")), Vec::<&str>::new());
    assert_eq!(workspace_crates(&run_time_dependencies("eom-sparse")), Vec::<&str>::new());
    assert_eq!(workspace_crates(&run_time_dependencies("eom-runtime")), ["eom-sparse", "eom-tape"]);
    assert_eq!(workspace_crates(&run_time_dependencies("eom-symbolic")), ["eom-sparse", "eom-tape"]);
}

/// The facade without features is the macro and the runtime: a crate that
/// compiles models links no engine, flight or FMU code.
#[test]
fn the_facade_without_features_is_the_macro_and_the_runtime() {
    let deps = run_time_dependencies_with("eom", &["--no-default-features"]);
    assert_eq!(workspace_crates(&deps), ["eom-runtime", "eom-sparse", "eom-tape"], "{deps:?}");
}
