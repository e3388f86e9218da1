//! The crates depend on each other one way, as `ARCHITECTURE.md` draws them, and heavy or
//! test-only dependencies stay where they belong. Read from the manifests, so that a new
//! dependency that breaks a layer fails here rather than in a reader's head.

use std::collections::BTreeSet;
use std::path::Path;

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

/// The normal dependencies of the crate in `folder` (not dev- or build-dependencies: a test
/// may use anything).
fn dependencies(folder: &str) -> BTreeSet<String> {
    let path = Path::new(ROOT).join(folder).join("Cargo.toml");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let manifest: toml::Table = text.parse().unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    match manifest.get("dependencies") {
        Some(toml::Value::Table(deps)) => deps.keys().cloned().collect(),
        _ => BTreeSet::new(),
    }
}

fn assert_none_of(folder: &str, forbidden: &[&str], why: &str) {
    let deps = dependencies(folder);
    let found: Vec<&&str> = forbidden.iter().filter(|d| deps.contains(**d)).collect();
    assert!(found.is_empty(), "{folder} depends on {found:?}: {why}");
}

#[test]
fn the_world_does_not_depend_on_framescript_or_the_centre() {
    assert_none_of(
        "rescue/world",
        &["framescript", "framescript-runtime", "framescript-stdlib", "rescue-centre", "rescue"],
        "the world is the simulator's and the map's, whoever reasons about it",
    );
}

#[test]
fn the_protocol_and_the_kernel_know_the_world_but_not_framescript_or_the_centre() {
    for folder in ["rescue/rcrs", "rescue/kernel"] {
        assert_none_of(
            folder,
            &["framescript", "framescript-runtime", "rescue-centre", "rescue"],
            "the kernel serves the world to any team, whoever reasons for it",
        );
    }
    assert_none_of(
        "rescue/world",
        &["rescue-rcrs", "rescue-kernel", "rescue-team"],
        "the world does not know the protocol",
    );
    assert_none_of("rescue/team", &["rescue-kernel", "rescue"], "the team plays on any kernel, with no way into it");
}

#[test]
fn the_expert_cannot_read_the_rules() {
    let deps = dependencies("rescue/expert");
    assert_eq!(deps, BTreeSet::from(["serde".to_string()]), "its policy judges what the centre knows, never the rules");
}

#[test]
fn the_language_server_serves_the_compiler_and_nothing_of_the_domain() {
    assert_none_of(
        "lsp",
        &["framescript-runtime", "rescue-world", "rescue-centre", "rescue", "tokio", "clap"],
        "the server serves the compiler's own analysis of any knowledge base, with no async runtime",
    );
    assert!(dependencies("lsp").contains("framescript"), "it reuses the compiler rather than parsing again");
    for folder in ["compiler", "runtime", "stdlib"] {
        assert_none_of(folder, &["framescript-lsp", "lsp-types", "lsp-server"], "the compiler knows no editor");
    }
}

#[test]
fn the_centre_does_not_depend_on_the_application() {
    assert_none_of("rescue/centre", &["rescue"], "the application drives the centre, not the other way");
}

#[test]
fn only_the_application_depends_on_the_command_line_and_the_server() {
    let heavy = ["clap", "indicatif", "plotters", "axum", "tokio", "tokio-stream"];
    for folder in [
        "rescue/world",
        "rescue/rcrs",
        "rescue/kernel",
        "rescue/centre",
        "compiler",
        "runtime",
        "stdlib",
        "splitmix",
        "lsp",
    ] {
        assert_none_of(folder, &heavy, "a library is used by more than one binary");
    }
}

#[test]
fn library_code_never_uses_test_fixtures() {
    for folder in [
        "compiler",
        "runtime",
        "stdlib",
        "macros",
        "rescue/world",
        "rescue/rcrs",
        "rescue/kernel",
        "rescue/centre",
        "rescue/app",
    ] {
        assert_none_of(folder, &["framescript-testkit"], "fixtures are for tests, benchmarks and `fsc bench`");
    }
}

#[test]
fn the_compiler_does_not_depend_on_the_runtime() {
    assert_none_of("compiler", &["framescript-runtime"], "the runtime is built on the compiler");
}

#[test]
fn the_planner_and_the_diagnostics_stand_on_their_own() {
    let project = [
        "framescript",
        "framescript-runtime",
        "framescript-stdlib",
        "rescue-world",
        "rescue-centre",
        "rescue-rcrs",
        "rescue-kernel",
        "rescue-team",
        "rescue",
    ];
    assert_none_of("planner", &project, "the planner is domain-independent and usable on its own");
    assert_none_of("diagnostics", &project, "the compiler and the planner both report through it");
    assert_none_of("diagnostics", &["pddl-planner"], "the planner is built on it");
    for folder in ["planner", "diagnostics"] {
        assert_none_of(folder, &["clap", "indicatif", "plotters", "axum", "tokio"], "a library of its own");
    }
}
