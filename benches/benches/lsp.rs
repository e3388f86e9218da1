//! The language server as an editor meets it: the time from a `didChange` (an edit inside one
//! rule) to the `publishDiagnostics` it brings, on a 1,000-rule knowledge base and on the
//! 100,000-rule chain; and the server's memory with 50 files of 1,000 rules open. The server
//! runs in this process on its own thread, over in-memory pipes, as `fsc lsp` runs over stdio.
//!
//! `LSP_BENCH_EDITS` (default 21) sets the edits per file.

use framescript_lsp::Server;
use framescript_testkit::{generated_rule_base, long_chain};
use serde_json::{json, Value};
use std::io::{BufRead, BufReader, Read, Write};
use std::sync::mpsc::{channel, Receiver, Sender};
use std::time::{Duration, Instant};

/// One end of an in-memory pipe: what is written to the [`PipeWriter`] is read here.
struct PipeReader {
    from: Receiver<Vec<u8>>,
    chunk: Vec<u8>,
    at: usize,
}

impl Read for PipeReader {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        if self.at == self.chunk.len() {
            match self.from.recv() {
                Ok(chunk) => (self.chunk, self.at) = (chunk, 0),
                Err(_) => return Ok(0),
            }
        }
        let n = buf.len().min(self.chunk.len() - self.at);
        buf[..n].copy_from_slice(&self.chunk[self.at..self.at + n]);
        self.at += n;
        Ok(n)
    }
}

struct PipeWriter {
    to: Sender<Vec<u8>>,
    pending: Vec<u8>,
}

impl Write for PipeWriter {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.pending.extend_from_slice(buf);
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        if !self.pending.is_empty() {
            self.to.send(std::mem::take(&mut self.pending)).map_err(std::io::Error::other)?;
        }
        Ok(())
    }
}

fn pipe() -> (PipeWriter, PipeReader) {
    let (to, from) = channel();
    (PipeWriter { to, pending: Vec::new() }, PipeReader { from, chunk: Vec::new(), at: 0 })
}

/// A client talking to a server on its own thread.
struct Client {
    to_server: PipeWriter,
    from_server: BufReader<PipeReader>,
    next_id: i64,
}

impl Client {
    fn start() -> Client {
        let (to_server, server_input) = pipe();
        let (server_output, from_server) = pipe();
        std::thread::spawn(move || {
            let (mut input, mut output) = (BufReader::new(server_input), server_output);
            Server::new().serve(&mut input, &mut output).expect("the server runs");
        });
        let mut client = Client { to_server, from_server: BufReader::new(from_server), next_id: 1 };
        client.request("initialize", json!({ "capabilities": {} }));
        client.notify("initialized", json!({}));
        client
    }

    fn send(&mut self, message: Value) {
        let body = message.to_string();
        write!(self.to_server, "Content-Length: {}\r\n\r\n{body}", body.len()).unwrap();
        self.to_server.flush().unwrap();
    }

    fn receive(&mut self) -> Value {
        let mut length = 0;
        loop {
            let mut line = String::new();
            self.from_server.read_line(&mut line).unwrap();
            let line = line.trim_end();
            if line.is_empty() {
                break;
            }
            if let Some(n) = line.strip_prefix("Content-Length: ") {
                length = n.parse().unwrap();
            }
        }
        let mut body = vec![0; length];
        self.from_server.read_exact(&mut body).unwrap();
        serde_json::from_slice(&body).unwrap()
    }

    fn request(&mut self, method: &str, params: Value) -> Value {
        let id = self.next_id;
        self.next_id += 1;
        self.send(json!({ "jsonrpc": "2.0", "id": id, "method": method, "params": params }));
        loop {
            let message = self.receive();
            if message["id"] == id {
                return message;
            }
        }
    }

    fn notify(&mut self, method: &str, params: Value) {
        self.send(json!({ "jsonrpc": "2.0", "method": method, "params": params }));
    }

    /// Waits for the diagnostics of `uri`; gives how many there were.
    fn diagnostics(&mut self, uri: &str) -> usize {
        loop {
            let message = self.receive();
            if message["method"] == "textDocument/publishDiagnostics" && message["params"]["uri"] == uri {
                return message["params"]["diagnostics"].as_array().map_or(0, Vec::len);
            }
        }
    }

    fn open(&mut self, uri: &str, text: &str) -> usize {
        let doc = json!({ "uri": uri, "languageId": "framescript", "version": 1, "text": text });
        self.notify("textDocument/didOpen", json!({ "textDocument": doc }));
        self.diagnostics(uri)
    }
}

/// The line and column of the conclusion of the rule in the middle of the text: the edit
/// goes there, so that it is inside one rule.
fn middle_conclusion(text: &str) -> (usize, usize) {
    let lines: Vec<&str> = text.lines().collect();
    let candidates: Vec<usize> = (0..lines.len()).filter(|&i| lines[i].contains(" then ")).collect();
    let line = candidates[candidates.len() / 2];
    let column = lines[line].find(" then ").unwrap() + " then ".len();
    (line, column)
}

fn median(v: &mut [Duration]) -> Duration {
    v.sort();
    v[v.len() / 2]
}

fn edits(name: &str, text: &str, count: usize) {
    let mut client = Client::start();
    let uri = format!("file:///{name}.fs");
    let start = Instant::now();
    let found = client.open(&uri, text);
    let opened = start.elapsed();
    let (line, column) = middle_conclusion(text);
    let rest = &text.lines().nth(line).unwrap()[column..];
    let original = &rest[..rest.find(' ').unwrap_or(rest.len())];
    // Each edit swaps the conclusion between a value outside the range (a diagnostic) and the
    // one written (none), so that every edit changes what is published.
    let mut current = original;
    let mut times = Vec::new();
    for version in 2..2 + count as i64 {
        let next = if current == original { "zz" } else { original };
        let change = json!({
            "range": {
                "start": { "line": line, "character": column },
                "end": { "line": line, "character": column + current.len() },
            },
            "text": next,
        });
        let params = json!({ "textDocument": { "uri": uri, "version": version }, "contentChanges": [change] });
        let t = Instant::now();
        client.notify("textDocument/didChange", params);
        let published = client.diagnostics(&uri);
        times.push(t.elapsed());
        assert_eq!(published > found, next == "zz", "the edit is checked");
        current = next;
    }
    let lines = text.lines().count();
    let p50 = median(&mut times);
    let max = *times.last().unwrap();
    println!(
        "{name:<14} {lines:>7} lines  open {:>9.2} ms ({found} diagnostics)  didChange → publishDiagnostics p50 {:>9.2} ms  max {:>9.2} ms  ({count} edits)",
        opened.as_secs_f64() * 1e3,
        p50.as_secs_f64() * 1e3,
        max.as_secs_f64() * 1e3,
    );
}

/// This process's resident memory, kB (Linux).
fn resident_kb() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

fn main() {
    let count: usize = std::env::var("LSP_BENCH_EDITS").ok().and_then(|v| v.parse().ok()).unwrap_or(21);
    edits("rules-1000", &generated_rule_base(1_000, true, 1), count);
    edits("chain-100000", &long_chain(100_000), count.min(7));

    let before = resident_kb();
    let mut client = Client::start();
    let texts: Vec<String> = (0..50).map(|seed| generated_rule_base(1_000, true, seed)).collect();
    let bytes: usize = texts.iter().map(String::len).sum();
    for (i, text) in texts.iter().enumerate() {
        client.open(&format!("file:///kb{i}.fs"), text);
    }
    let after = resident_kb();
    match (before, after) {
        (Some(b), Some(a)) => println!(
            "50 files of 1,000 rules open ({:.1} MB of text): the server holds {:.1} MB more resident memory",
            bytes as f64 / 1e6,
            a.saturating_sub(b) as f64 / 1e3
        ),
        _ => println!("resident memory is not readable here (/proc/self/status)"),
    }
}
