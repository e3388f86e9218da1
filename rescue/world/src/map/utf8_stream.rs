//! A byte stream that passes bytes on only once they are known to be UTF-8, and notes the first
//! character XML forbids (control characters other than tab and line ends, U+FFFE, U+FFFF).
//! The XML parser reads through it, so a file is checked in the same single pass that parses
//! it, with the offset of the first fault kept for the error.

use std::io::{self, BufRead, Read};

/// How much is read at a time.
const CHUNK: usize = 1 << 16;

/// Checks what it reads from `R`; see the module documentation.
pub(crate) struct Utf8Stream<R> {
    inner: R,
    buf: Box<[u8]>,
    /// The next byte to hand out.
    start: usize,
    /// The end of the checked bytes; `checked..end` is a character not yet complete.
    checked: usize,
    end: usize,
    /// The stream offset of `buf[0]`.
    base: u64,
    /// The offset of the first byte that is not UTF-8, once found.
    invalid_at: Option<u64>,
    /// The first character XML forbids, with its offset.
    forbidden: Option<(u64, char)>,
    /// The stream starts with a byte order mark.
    bom: bool,
}

/// The error this stream gives the parser at a byte that is not UTF-8.
#[derive(Debug)]
pub(crate) struct NotUtf8;

impl std::fmt::Display for NotUtf8 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("the file is not valid UTF-8")
    }
}

impl std::error::Error for NotUtf8 {}

impl<R: Read> Utf8Stream<R> {
    pub fn new(inner: R) -> Utf8Stream<R> {
        Utf8Stream {
            inner,
            buf: vec![0; CHUNK].into_boxed_slice(),
            start: 0,
            checked: 0,
            end: 0,
            base: 0,
            invalid_at: None,
            forbidden: None,
            bom: false,
        }
    }

    /// The offset of the first byte that is not UTF-8, if one was read.
    pub fn invalid_at(&self) -> Option<u64> {
        self.invalid_at
    }

    /// The first character XML forbids among the bytes checked so far, with its offset.
    pub fn forbidden(&self) -> Option<(u64, char)> {
        self.forbidden
    }

    /// The length of the byte order mark the stream starts with, which the parser skips without
    /// counting it in its offsets.
    pub fn bom_len(&self) -> u64 {
        if self.bom {
            3
        } else {
            0
        }
    }

    /// Reads and checks the rest of the stream without handing it out, so that a fault found
    /// later than a parse error is still known.
    pub fn drain(&mut self) {
        while self.invalid_at.is_none() {
            self.start = self.checked;
            match self.refill() {
                Ok(0) | Err(_) => break,
                Ok(_) => {}
            }
        }
    }

    /// Reads more: keeps an incomplete character, reads after it, and checks what is complete.
    /// Returns how many checked bytes there are to hand out (0 at the end).
    fn refill(&mut self) -> io::Result<usize> {
        let tail = self.end - self.checked;
        self.buf.copy_within(self.checked..self.end, 0);
        self.base += self.checked as u64;
        (self.start, self.checked, self.end) = (0, 0, tail);
        loop {
            let n = match self.inner.read(&mut self.buf[self.end..]) {
                Ok(n) => n,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(e),
            };
            if n == 0 {
                if self.end > 0 {
                    // The file ends inside a character.
                    return Err(self.not_utf8(0));
                }
                return Ok(0);
            }
            self.end += n;
            match std::str::from_utf8(&self.buf[..self.end]) {
                Ok(_) => self.checked = self.end,
                Err(e) if e.error_len().is_some() => return Err(self.not_utf8(e.valid_up_to())),
                // The last character is cut by the end of what was read: read on unless nothing is complete.
                Err(e) => self.checked = e.valid_up_to(),
            }
            if self.checked > 0 {
                break;
            }
        }
        if self.base == 0 && self.buf[..self.checked].starts_with(b"\xef\xbb\xbf") {
            self.bom = true;
        }
        if self.forbidden.is_none() {
            self.forbidden = forbidden(&self.buf[..self.checked]).map(|(at, c)| (self.base + at as u64, c));
        }
        Ok(self.checked)
    }

    fn not_utf8(&mut self, at: usize) -> io::Error {
        self.invalid_at = Some(self.base + at as u64);
        io::Error::new(io::ErrorKind::InvalidData, NotUtf8)
    }
}

/// The first character XML forbids in UTF-8 text, with its byte position.
fn forbidden(text: &[u8]) -> Option<(usize, char)> {
    // One branch-free pass first: almost every file has none, and 0xEF (which starts U+FFFE and
    // U+FFFF) is rare outside East Asian text.
    let suspect = text.iter().fold(0u8, |acc, &b| {
        let control = u8::from(b < 0x20) & u8::from(b != b'\t') & u8::from(b != b'\n') & u8::from(b != b'\r');
        acc | control | u8::from(b == 0xef)
    }) != 0;
    if !suspect {
        return None;
    }
    text.iter().enumerate().find_map(|(i, &b)| match b {
        b'\t' | b'\n' | b'\r' => None,
        0..0x20 => Some((i, char::from(b))),
        0xef if text.get(i + 1) == Some(&0xbf) && matches!(text.get(i + 2), Some(0xbe | 0xbf)) => {
            Some((i, if text[i + 2] == 0xbe { '\u{fffe}' } else { '\u{ffff}' }))
        }
        _ => None,
    })
}

impl<R: Read> Read for Utf8Stream<R> {
    fn read(&mut self, out: &mut [u8]) -> io::Result<usize> {
        let available = self.fill_buf()?;
        let n = available.len().min(out.len());
        out[..n].copy_from_slice(&available[..n]);
        self.consume(n);
        Ok(n)
    }
}

impl<R: Read> BufRead for Utf8Stream<R> {
    fn fill_buf(&mut self) -> io::Result<&[u8]> {
        if self.invalid_at.is_some() {
            return Err(io::Error::new(io::ErrorKind::InvalidData, NotUtf8));
        }
        if self.start == self.checked {
            self.refill()?;
        }
        Ok(&self.buf[self.start..self.checked])
    }

    fn consume(&mut self, n: usize) {
        self.start = (self.start + n).min(self.checked);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reads everything through a stream whose inner reader gives `step` bytes at a time.
    fn read_all(bytes: &[u8], step: usize) -> (Vec<u8>, Option<u64>, Option<(u64, char)>) {
        struct Trickle<'a>(&'a [u8], usize);
        impl Read for Trickle<'_> {
            fn read(&mut self, out: &mut [u8]) -> io::Result<usize> {
                let n = self.0.len().min(self.1).min(out.len());
                out[..n].copy_from_slice(&self.0[..n]);
                self.0 = &self.0[n..];
                Ok(n)
            }
        }
        let mut stream = Utf8Stream::new(Trickle(bytes, step));
        let mut out = Vec::new();
        let _ = stream.read_to_end(&mut out);
        stream.drain();
        (out, stream.invalid_at(), stream.forbidden())
    }

    #[test]
    fn characters_cut_between_reads_are_joined() {
        let text = "größe ≥ 3 🚒\n".repeat(50);
        for step in [1, 2, 3, 7, CHUNK] {
            assert_eq!(read_all(text.as_bytes(), step), (text.clone().into_bytes(), None, None));
        }
    }

    #[test]
    fn faults_are_found_where_they_are() {
        let mut bytes = b"<a>\xc3\xa9</a>".to_vec();
        assert_eq!(read_all(&bytes, 1).1, None);
        bytes[4] = b'x';
        assert_eq!(read_all(&bytes, 1).1, Some(3));
        assert_eq!(read_all(b"<a>\xc3", 5).1, Some(3));
        assert_eq!(read_all(b"<a>\x01</a>\x02", 2).2, Some((3, '\u{1}')));
        assert_eq!(read_all("<a>\u{ffff}</a>".as_bytes(), 100).2, Some((3, '\u{ffff}')));
        // A fault after the first one read is still found by draining.
        assert_eq!(
            read_all(&[b'a'; CHUNK * 2 + 1].iter().copied().chain([0xff]).collect::<Vec<_>>(), CHUNK).1,
            Some(2 * CHUNK as u64 + 1)
        );
    }
}
