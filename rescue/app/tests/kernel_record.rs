//! A kernel run's record that is not one, or is damaged, is refused with its file and line.

use rescue::record::{Record, RecordError};

fn read(text: &str) -> Result<Record, RecordError> {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.record");
    std::fs::write(&path, text).unwrap();
    Record::read(&path).map_err(|e| {
        assert!(e.to_string().starts_with(&path.display().to_string()), "{e}");
        e
    })
}

const HEADER: &str =
    r#"{"record":"rescue kernel record","version":1,"source":{"preset":{"name":"kobe"}},"seed":3,"start_digest":"00"}"#;

#[test]
fn a_record_reads_back() {
    let r = read(&format!("{HEADER}\n{}\n", r#"{"time":1,"commands":[{"agent":5,"action":"rest"}],"digest":"ab"}"#))
        .unwrap();
    assert_eq!(r.header.seed, 3);
    assert_eq!(r.steps.len(), 1);
    assert_eq!(r.steps[0].commands[0].agent, 5);
}

#[test]
fn bad_records_are_refused_with_their_line() {
    let e = read("").unwrap_err();
    assert!(matches!(e, RecordError::Bad { line: 1, .. }), "{e}");
    let e = read("{\"x\": 1}\n").unwrap_err();
    assert!(e.to_string().contains(":1: not a record of `rescue kernel --record`"), "{e}");
    let e = read(&format!(
        "{HEADER}\n{{\"time\":1,\"commands\":[{{\"agent\":5,\"action\":\"fly\"}}],\"digest\":\"ab\"}}\n"
    ))
    .unwrap_err();
    assert!(matches!(e, RecordError::Bad { line: 2, .. }), "{e}");
    let e = read(&format!("{HEADER}\n{}\n", r#"{"time":2,"commands":[],"digest":"ab"}"#)).unwrap_err();
    assert!(e.to_string().ends_with(":2: step 2 where step 1 was due"), "{e}");
}
