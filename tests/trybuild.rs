//! Compile-fail tests: a bad model file is one compile error naming file, line and column.

#[test]
fn ui() {
    // trybuild builds the cases in a crate of its own under target/; the macro resolves
    // model paths against this override instead (see robot-macros).
    // SAFETY: set before any other thread of this test binary reads the environment.
    unsafe { std::env::set_var("CARGO_MANIFEST_DIR_OVERRIDE", env!("CARGO_MANIFEST_DIR")) };
    let t = trybuild::TestCases::new();
    t.compile_fail("tests/ui/*.rs");
}
