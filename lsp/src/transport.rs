//! The protocol's framing: `Content-Length` headers, then a JSON-RPC body. Reading is done
//! here rather than by `lsp_server`'s own stdio loop, which stops at the first malformed
//! message: a malformed message gets its JSON-RPC error and the server reads on.

use lsp_server::{Message, RequestId, Response};
use std::io::{self, BufRead, Write};

/// What one frame held.
#[derive(Debug)]
pub enum Incoming {
    Message(Message),
    /// Not a message: the JSON-RPC error to answer it with.
    Invalid(Response),
}

/// JSON-RPC's codes for input that is not a request.
const PARSE_ERROR: i32 = -32700;
const INVALID_REQUEST: i32 = -32600;

/// Reads the next frame; `None` at the end of the input.
pub fn read(input: &mut impl BufRead) -> io::Result<Option<Incoming>> {
    let mut length = None;
    let mut line = String::new();
    let mut bad_header = None;
    loop {
        line.clear();
        if input.read_line(&mut line)? == 0 {
            return Ok(None);
        }
        let header = line.trim_end_matches(['\r', '\n']);
        if header.is_empty() {
            if length.is_some() || bad_header.is_some() {
                break;
            }
            // Blank lines between frames are skipped.
            continue;
        }
        match header.split_once(':') {
            Some((name, value)) if name.trim().eq_ignore_ascii_case("content-length") => {
                match value.trim().parse::<usize>() {
                    Ok(n) => length = Some(n),
                    Err(_) => bad_header = Some(format!("bad Content-Length: {value:?}")),
                }
            }
            Some(_) => {}
            None => bad_header = Some(format!("malformed header line: {header:?}")),
        }
    }
    let Some(length) = length else {
        let why = bad_header.unwrap_or_else(|| "no Content-Length header".into());
        return Ok(Some(Incoming::Invalid(error(None, PARSE_ERROR, why))));
    };
    let mut body = vec![0; length];
    input.read_exact(&mut body)?;
    let value: serde_json::Value = match serde_json::from_slice(&body) {
        Ok(v) => v,
        Err(e) => return Ok(Some(Incoming::Invalid(error(None, PARSE_ERROR, format!("not JSON: {e}"))))),
    };
    let id = value.get("id").cloned();
    match serde_json::from_value::<Message>(value) {
        Ok(message) => Ok(Some(Incoming::Message(message))),
        Err(e) => Ok(Some(Incoming::Invalid(error(id, INVALID_REQUEST, format!("not a JSON-RPC message: {e}"))))),
    }
}

/// An error answer; without a usable id it goes out with `"id": null`, as JSON-RPC says.
fn error(id: Option<serde_json::Value>, code: i32, message: String) -> Response {
    let id = id.and_then(|v| serde_json::from_value::<RequestId>(v).ok()).unwrap_or_else(null_id);
    Response::new_err(id, code, message)
}

/// A marker id for answers to input that had none; [`write`] sends it as `null`.
fn null_id() -> RequestId {
    RequestId::from(NULL_ID.to_string())
}

const NULL_ID: &str = "\u{0}null";

pub fn write(output: &mut impl Write, message: &Message) -> io::Result<()> {
    let mut value = serde_json::to_value(message)?;
    if let Some(object) = value.as_object_mut() {
        object.insert("jsonrpc".into(), "2.0".into());
        if object.get("id").and_then(|v| v.as_str()) == Some(NULL_ID) {
            object.insert("id".into(), serde_json::Value::Null);
        }
    }
    let text = serde_json::to_string(&value)?;
    write!(output, "Content-Length: {}\r\n\r\n{text}", text.len())?;
    output.flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(body: &str) -> String {
        format!("Content-Length: {}\r\n\r\n{body}", body.len())
    }

    #[test]
    fn malformed_frames_get_errors_and_reading_goes_on() {
        let input = [
            frame("{not json"),
            frame(r#"{"jsonrpc":"2.0","id":7,"params":3}"#),
            "Content-Length: ten\r\n\r\n".to_string(),
            frame(r#"{"jsonrpc":"2.0","id":1,"method":"shutdown"}"#),
        ]
        .concat();
        let mut input = io::Cursor::new(input.into_bytes());
        let mut seen = Vec::new();
        while let Some(incoming) = read(&mut input).unwrap() {
            let mut out = Vec::new();
            match incoming {
                Incoming::Message(m) => write(&mut out, &m).unwrap(),
                Incoming::Invalid(r) => write(&mut out, &Message::Response(r)).unwrap(),
            }
            let text = String::from_utf8(out).unwrap();
            seen.push(text[text.find('{').unwrap()..].to_string());
        }
        assert_eq!(seen.len(), 4);
        assert!(seen[0].contains(r#""id":null"#) && seen[0].contains("-32700"), "{}", seen[0]);
        assert!(seen[1].contains(r#""id":7"#) && seen[1].contains("-32600"), "{}", seen[1]);
        assert!(seen[2].contains("-32700") && seen[2].contains("Content-Length"), "{}", seen[2]);
        assert!(seen[3].contains(r#""method":"shutdown""#), "{}", seen[3]);
    }
}
