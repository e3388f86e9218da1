//! `fsc lsp` end to end: pytest-lsp, a real LSP client, drives the server through an editor's
//! sequence on the golden files (`tests/lsp/test_fsc_lsp.py`); and malformed messages written
//! by hand get their JSON-RPC errors while the server goes on.

use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

const FSC: &str = env!("CARGO_BIN_EXE_fsc");

/// The Python of the virtual environment `.ci/run` makes for pytest-lsp (`$LSP_PYTHON`
/// overrides it). `None` (after a note) when it is not there; under CI its absence fails.
fn python() -> Option<PathBuf> {
    let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."));
    let path =
        std::env::var_os("LSP_PYTHON").map(PathBuf::from).unwrap_or_else(|| root.join("target/lsp-venv/bin/python"));
    if path.is_file() {
        return Some(path);
    }
    let message = format!(
        "pytest-lsp's Python is not at {} (set LSP_PYTHON, or run: python3 -m venv target/lsp-venv && \
         target/lsp-venv/bin/pip install pytest-lsp==1.0.1)",
        path.display()
    );
    if std::env::var_os("CI").is_some() {
        panic!("{message}; .ci/run installs it");
    }
    eprintln!("note: skipped: {message}");
    None
}

#[test]
fn pytest_lsp_drives_the_server_through_an_editors_session() {
    let Some(python) = python() else { return };
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = Command::new(python)
        .args(["-m", "pytest", "-q", "-p", "no:cacheprovider"])
        .arg(here.join("tests/lsp"))
        .env("FSC", FSC)
        .env("GOLDEN", here.join("../tests/golden"))
        .output()
        .expect("pytest runs");
    let report = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "{report}");
    assert!(report.contains("2 passed"), "{report}");
}

fn frame(body: &str) -> Vec<u8> {
    format!("Content-Length: {}\r\n\r\n{body}", body.len()).into_bytes()
}

/// The bodies of the messages the server wrote.
fn bodies(out: &[u8]) -> Vec<serde_json::Value> {
    let mut reader = BufReader::new(out);
    let mut found = Vec::new();
    loop {
        let mut header = String::new();
        if reader.read_line(&mut header).unwrap() == 0 {
            return found;
        }
        let length: usize = header.trim().trim_start_matches("Content-Length:").trim().parse().unwrap();
        let mut blank = String::new();
        reader.read_line(&mut blank).unwrap();
        let mut body = vec![0; length];
        reader.read_exact(&mut body).unwrap();
        found.push(serde_json::from_slice(&body).unwrap());
    }
}

#[test]
fn malformed_messages_get_json_rpc_errors_and_the_server_goes_on() {
    let mut server = Command::new(FSC).arg("lsp").stdin(Stdio::piped()).stdout(Stdio::piped()).spawn().unwrap();
    let mut input = server.stdin.take().unwrap();
    let init = r#"{"jsonrpc":"2.0","id":1,"method":"initialize","params":{"capabilities":{}}}"#;
    let open = r#"{"jsonrpc":"2.0","method":"textDocument/didOpen","params":{"textDocument":{"uri":"file:///a.fs","languageId":"framescript","version":1,"text":"x ako object with\n    s:\n        range [a, b]\n        if_needed\n            if this s == then a\n"}}}"#;
    for part in [
        frame(init),
        frame("{this is not json"),
        frame(r#"{"jsonrpc":"2.0","id":2,"method":"textDocument/hover","params":{"nonsense":true}}"#),
        frame(r#"{"jsonrpc":"2.0","id":3,"method":"no/such/method"}"#),
        frame(open),
        frame(r#"{"jsonrpc":"2.0","id":4,"method":"shutdown"}"#),
        frame(r#"{"jsonrpc":"2.0","method":"exit"}"#),
    ] {
        input.write_all(&part).unwrap();
    }
    drop(input);
    let mut out = Vec::new();
    server.stdout.take().unwrap().read_to_end(&mut out).unwrap();
    assert!(server.wait().unwrap().success(), "exit after shutdown is a clean end");
    let messages = bodies(&out);
    let error = |i: usize| messages[i]["error"]["code"].as_i64();
    assert_eq!(messages[0]["id"], 1);
    assert!(messages[0]["result"]["capabilities"]["hoverProvider"].as_bool().unwrap());
    assert_eq!((messages[1]["id"].clone(), error(1)), (serde_json::Value::Null, Some(-32700)));
    assert_eq!((messages[2]["id"].clone(), error(2)), (serde_json::json!(2), Some(-32602)));
    assert_eq!((messages[3]["id"].clone(), error(3)), (serde_json::json!(3), Some(-32601)));
    // The half-typed rule is a diagnostic, not a crash.
    assert_eq!(messages[4]["method"], "textDocument/publishDiagnostics");
    assert!(!messages[4]["params"]["diagnostics"].as_array().unwrap().is_empty());
    assert_eq!(
        (messages[5]["id"].clone(), messages[5]["result"].clone()),
        (serde_json::json!(4), serde_json::Value::Null)
    );
}
