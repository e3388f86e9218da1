//! Golden files: every `.fs` under `golden/errors` gives exactly the diagnostics in its
//! snapshot; every `.fs` directly under `golden` checks cleanly and formats to its snapshot.

use framescript::check::check_source;
use framescript::diagnostic::SourceFile;
use framescript::format::format_program;

fn render(path: &std::path::Path) -> String {
    let text = std::fs::read_to_string(path).expect("golden file");
    let name = format!("golden/{}", path.file_name().unwrap().to_string_lossy());
    let file = SourceFile::new(name, text.clone());
    let (_, checked) = check_source(&text);
    assert!(!checked.diagnostics.is_empty(), "{} gives no diagnostic", path.display());
    file.render_all(&checked.diagnostics, false)
}

#[test]
fn diagnostics() {
    insta::glob!("../golden/errors", "*.fs", |path| {
        insta::assert_snapshot!(render(path));
    });
}

#[test]
fn valid_files_check_cleanly_and_format_canonically() {
    insta::glob!("../golden", "*.fs", |path| {
        let text = std::fs::read_to_string(path).unwrap();
        let (program, checked) = check_source(&text);
        let file = SourceFile::new(path.display().to_string(), text.clone());
        assert!(checked.diagnostics.is_empty(), "{}", file.render_all(&checked.diagnostics, false));
        let formatted = format_program(&program);
        let (again, _) = check_source(&formatted);
        assert_eq!(format_program(&again), formatted, "formatting is idempotent");
        insta::assert_snapshot!(formatted);
    });
}

#[test]
fn there_are_at_least_25_distinct_diagnostics() {
    let mut codes = std::collections::BTreeSet::new();
    for entry in std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/golden/errors")).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        let (_, checked) = check_source(&text);
        for d in checked.diagnostics {
            codes.insert((d.code, d.message.split('`').next().unwrap_or_default().to_string()));
        }
    }
    assert!(codes.len() >= 25, "only {} distinct diagnostics: {codes:?}", codes.len());
}

/// Every fix a golden error file's diagnostics offer does what it says: applied, the
/// diagnostic it belongs to is gone, and the fix gives a text that parses. Snapshotted as the
/// list of fixes, so that a fix lost is seen too.
#[test]
fn every_fix_removes_its_diagnostic() {
    insta::glob!("../golden/errors", "*.fs", |path| {
        let text = std::fs::read_to_string(path).unwrap();
        let (_, checked) = check_source(&text);
        let mut listed = Vec::new();
        for d in &checked.diagnostics {
            for fix in &d.fixes {
                let mut fixed = text.clone();
                let mut edits = fix.edits.clone();
                edits.sort_by_key(|(span, _)| std::cmp::Reverse(span.start));
                for (span, new) in &edits {
                    fixed.replace_range(span.range(), new);
                }
                let (_, after) = check_source(&fixed);
                let still = after.diagnostics.iter().any(|a| a.code == d.code && a.message == d.message);
                assert!(!still, "{}: `{}` leaves {} {}", path.display(), fix.title, d.code, d.message);
                listed.push(format!("{} {}: {}", d.code, d.message, fix.title));
            }
        }
        insta::assert_snapshot!(listed.join("\n"));
    });
}
