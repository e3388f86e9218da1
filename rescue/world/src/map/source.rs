//! Where an XML file's bytes come from: the file itself, streamed, or bytes already in memory.
//! Readers keep byte offsets; the line and column of one are found only when an error is
//! reported, by reading the bytes up to it again, so that a valid file pays nothing for them.

use crate::error::{Error, Result};
use std::fs::File;
use std::io::Read;
use std::path::Path;

/// A file to read, or its bytes; `path` names it in errors either way.
#[derive(Clone, Copy)]
pub(crate) struct Source<'a> {
    pub path: &'a Path,
    bytes: Option<&'a [u8]>,
}

/// How much of a file is read at a time.
const CHUNK: usize = 1 << 16;

impl<'a> Source<'a> {
    /// The file at `path`, read when opened.
    pub fn file(path: &'a Path) -> Source<'a> {
        Source { path, bytes: None }
    }

    /// Bytes in memory; `path` names them in errors.
    pub fn bytes(bytes: &'a [u8], path: &'a Path) -> Source<'a> {
        Source { path, bytes: Some(bytes) }
    }

    /// The bytes from the start.
    pub fn open(&self) -> Result<Box<dyn Read + Send + 'a>> {
        match self.bytes {
            Some(bytes) => Ok(Box::new(bytes)),
            None => {
                let file =
                    File::open(self.path).map_err(|source| Error::Io { path: self.path.to_path_buf(), source })?;
                Ok(Box::new(file))
            }
        }
    }

    /// The line and column (from 1; the column counts characters) of the byte at `offset`, in
    /// text already checked to be UTF-8 up to there. (0, 0) if the file can no longer be read.
    pub fn position(&self, offset: u64) -> (u32, u32) {
        let Ok(stream) = self.open() else {
            return (0, 0);
        };
        let mut stream = stream.take(offset);
        let (mut line, mut column) = (1u64, 1u64);
        let mut chunk = vec![0; CHUNK];
        let mut first = true;
        loop {
            match stream.read(&mut chunk) {
                Ok(0) => break,
                Ok(n) => {
                    // A byte order mark is no character of the first line, as editors show it.
                    if std::mem::take(&mut first) && chunk[..n].starts_with(b"\xef\xbb\xbf") {
                        column = 0;
                    }
                    for &b in &chunk[..n] {
                        if b == b'\n' {
                            line += 1;
                            column = 1;
                        } else if b & 0xc0 != 0x80 {
                            // Not a UTF-8 continuation byte: a character starts here.
                            column += 1;
                        }
                    }
                }
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(_) => return (0, 0),
            }
        }
        (u32::try_from(line).unwrap_or(u32::MAX), u32::try_from(column).unwrap_or(u32::MAX))
    }

    /// Whether `byte` occurs at `offset` or after it (false if the file can no longer be read).
    pub fn any_after(&self, offset: u64, byte: u8) -> bool {
        let Ok(mut stream) = self.open() else {
            return false;
        };
        if std::io::copy(&mut (&mut stream).take(offset), &mut std::io::sink()).is_err() {
            return false;
        }
        let mut chunk = vec![0; CHUNK];
        loop {
            match stream.read(&mut chunk) {
                Ok(0) | Err(_) => return false,
                Ok(n) if chunk[..n].contains(&byte) => return true,
                Ok(_) => {}
            }
        }
    }

    /// An error about the element at `offset`; `element` names it with its id, e.g. `gml:Edge 103`.
    pub fn invalid(&self, offset: u64, element: impl std::fmt::Display, message: impl Into<String>) -> Error {
        let (line, column) = self.position(offset);
        Error::Invalid {
            path: self.path.to_path_buf(),
            line,
            column,
            element: element.to_string(),
            message: message.into(),
        }
    }

    /// A problem of the whole file.
    pub fn file_error(&self, message: impl Into<String>) -> Error {
        Error::File { path: self.path.to_path_buf(), message: message.into() }
    }
}
