//! Fast Downward (as `up-fast-downward` ships it) and unified-planning's plan validator, for
//! the tests that compare with them: `$FAST_DOWNWARD` (its `fast-downward.py`) and
//! `$PLANNERS_PYTHON` (a Python with `unified-planning`), else the virtual environment
//! `.ci/run` makes. `None` (after a note) when they are not there; under CI (`CI` set) their
//! absence fails the test.

use std::path::{Path, PathBuf};

pub struct Tools {
    pub python: PathBuf,
    pub fast_downward: PathBuf,
}

pub fn tools() -> Option<Tools> {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    let root = manifest.ancestors().find(|p| p.join("Cargo.lock").is_file()).unwrap_or(manifest);
    let venv = root.join("target/planners-venv");
    let python = std::env::var_os("PLANNERS_PYTHON").map(PathBuf::from).unwrap_or_else(|| venv.join("bin/python"));
    // The package lies under the environment's own Python version: lib/python3.X/site-packages.
    let installed = || {
        let lib = std::fs::read_dir(venv.join("lib")).ok()?;
        lib.flatten()
            .map(|e| e.path().join("site-packages/up_fast_downward/downward/fast-downward.py"))
            .find(|p| p.is_file())
    };
    let fast_downward = std::env::var_os("FAST_DOWNWARD").map(PathBuf::from).or_else(installed).unwrap_or_default();
    if python.is_file() && fast_downward.is_file() {
        return Some(Tools { python, fast_downward });
    }
    let message = format!(
        "Fast Downward or unified-planning is not there ({}, {}; set FAST_DOWNWARD and PLANNERS_PYTHON, or \
         run: python3 -m venv target/planners-venv && target/planners-venv/bin/pip install \
         up-fast-downward==1.0.0 unified-planning==1.3.0)",
        fast_downward.display(),
        python.display()
    );
    if std::env::var_os("CI").is_some() {
        panic!("{message}; .ci/run installs them");
    }
    eprintln!("note: skipped: {message}");
    None
}
