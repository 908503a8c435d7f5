//! Compile-fail tests: each mistake in a model gives one compile error at the
//! offending token (inline) or naming file:line:column (model files).
//! Regenerate the expected output with `TRYBUILD=overwrite cargo test --test ui`.

#[test]
fn model_mistakes_are_compile_errors() {
    let t = trybuild::TestCases::new();
    t.compile_fail("tests/ui/*/*.rs");
}
