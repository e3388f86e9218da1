//! Compile errors of `frames!`: each file under `ui/` must fail to build with exactly the
//! messages of its `.stderr` file (`TRYBUILD=overwrite` rewrites them).

#[test]
fn compile_errors() {
    trybuild::TestCases::new().compile_fail("tests/ui/*.rs");
}
