//! `rescue train` as the tests run it: the binary started on loopback and its address and token
//! read from what it prints, and HTTP/1.1 requests over fresh connections, every wait within
//! a deadline.

// Each test file uses part of this.
#![allow(dead_code)]

use framescript_testkit::crash::Watched;
use std::io::{Read, Write};
use std::net::TcpStream;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

pub const TEST_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/maps/test");

/// How long the server may take to start or to answer.
pub const ANSWER: Duration = Duration::from_secs(60);

/// A request's answer: its status line and its body as JSON (`Null` when it is not JSON).
pub type Answer = (String, serde_json::Value);

/// Sends `request` over a fresh connection to `address`.
pub fn open(address: &str, request: &str) -> std::io::Result<TcpStream> {
    let mut stream = TcpStream::connect(address)?;
    stream.set_read_timeout(Some(ANSWER))?;
    stream.write_all(request.as_bytes())?;
    Ok(stream)
}

/// What `stream` answers, up to `until` (or its end).
pub fn read(stream: &mut TcpStream, until: &str) -> std::io::Result<String> {
    let mut got = Vec::new();
    let mut buf = [0u8; 4096];
    loop {
        let n = stream.read(&mut buf)?;
        if n == 0 {
            break;
        }
        got.extend_from_slice(&buf[..n]);
        if !until.is_empty() && String::from_utf8_lossy(&got).contains(until) {
            break;
        }
    }
    Ok(String::from_utf8_lossy(&got).into_owned())
}

/// One request over a fresh connection; the answer's text up to `until` (or its end).
pub fn http(address: &str, request: &str, until: &str) -> String {
    open(address, request).and_then(|mut s| read(&mut s, until)).unwrap_or_else(|e| panic!("{address}: {e}"))
}

/// An answer's status line and JSON body.
pub fn parse(answer: &str) -> Answer {
    let (head, json) = answer.split_once("\r\n\r\n").unwrap_or((answer, ""));
    (head.lines().next().unwrap_or("").to_string(), serde_json::from_str(json).unwrap_or(serde_json::Value::Null))
}

/// `rescue train` on the test map keeping its rules in a file, killed when dropped, with its
/// address and token from the address it prints.
pub struct Trainer {
    pub process: Watched,
    pub address: String,
    pub token: String,
}

impl Trainer {
    pub fn serve(kb: &Path) -> Trainer {
        Trainer::serve_telling(kb, Stdio::inherit())
    }

    /// The same, with its standard error sent to `stderr`.
    pub fn serve_telling(kb: &Path, stderr: Stdio) -> Trainer {
        let mut process = Trainer::start(kb, stderr);
        let line = process.line(ANSWER, "the address it serves on").unwrap_or_default();
        Trainer::at(process, &line)
    }

    /// Starts the server without waiting for it: the address comes with [`Trainer::at`].
    pub fn start(kb: &Path, stderr: Stdio) -> Watched {
        Watched::spawn(
            Command::new(env!("CARGO_BIN_EXE_rescue"))
                .args(["train", TEST_DIR, "--port", "0", "--kb"])
                .arg(kb)
                .stderr(stderr),
            "rescue train",
        )
    }

    /// The server started, from the line it printed.
    pub fn at(mut process: Watched, line: &str) -> Trainer {
        let url = line.trim().strip_prefix("serving the trainer's interface on http://");
        let Some((address, token)) = url.and_then(|u| u.split_once("/?token=")) else {
            process.kill();
            panic!("rescue train did not say where it serves: {line:?}");
        };
        Trainer { process, address: address.to_string(), token: token.to_string() }
    }

    /// The headers of a request from a script: this server's host, its token.
    pub fn headers(&self) -> String {
        format!("Host: {}\r\nAuthorization: Bearer {}\r\n", self.address, self.token)
    }

    /// A JSON request (a `GET` without a body), sent and not yet answered.
    pub fn send(&self, method: &str, path: &str, body: Option<&serde_json::Value>) -> std::io::Result<TcpStream> {
        let body = body.map(|b| b.to_string()).unwrap_or_default();
        let request = format!(
            "{method} {path} HTTP/1.1\r\n{}Connection: close\r\nContent-Type: application/json\r\nContent-Length: {}\r\n\r\n{body}",
            self.headers(),
            body.len()
        );
        open(&self.address, &request)
    }

    pub fn get(&self, path: &str) -> String {
        http(&self.address, &format!("GET {path} HTTP/1.1\r\n{}Connection: close\r\n\r\n", self.headers()), "")
    }

    /// A JSON request; the answer's status line and body.
    pub fn post(&self, path: &str, body: &serde_json::Value) -> Answer {
        let answer = self.send("POST", path, Some(body)).and_then(|mut s| read(&mut s, ""));
        parse(&answer.unwrap_or_else(|e| panic!("POST {path}: {e}")))
    }
}
