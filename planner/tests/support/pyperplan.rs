//! Where pyperplan is, for the tests that compare with it: `$PYPERPLAN`, else the virtual
//! environment `.ci/run` makes. `None` (after a note) when it is not there; under CI (`CI`
//! set) its absence fails the test. Shared with the rescue centre's tests.

use std::path::PathBuf;

pub fn pyperplan() -> Option<PathBuf> {
    // The workspace's root, whichever crate's tests include this.
    let manifest = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let root = manifest.ancestors().find(|p| p.join("Cargo.lock").is_file()).unwrap_or(manifest);
    let path = std::env::var_os("PYPERPLAN")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target/pyperplan-venv/bin/pyperplan"));
    if path.is_file() {
        return Some(path);
    }
    let message = format!(
        "pyperplan is not at {} (set PYPERPLAN, or run: python3 -m venv target/pyperplan-venv && \
         target/pyperplan-venv/bin/pip install pyperplan==2.1)",
        path.display()
    );
    if std::env::var_os("CI").is_some() {
        panic!("{message}; .ci/run installs it");
    }
    eprintln!("note: skipped: {message}");
    None
}
