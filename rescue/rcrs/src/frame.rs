//! The framing of RCRS connections: each message is a 4-byte big-endian length, then that many
//! bytes of one protobuf `MessageProto`. Reading checks the length against a limit before it
//! allocates, so a peer cannot make the reader hold more than the limit.

use std::io::{self, Read, Write};

/// The largest frame read by default: 64 MiB, far above the initial world of a 100,000-building
/// city (about 40 MB).
pub const DEFAULT_LIMIT: usize = 64 << 20;

/// Why no frame was read.
#[derive(Debug, thiserror::Error)]
pub enum FrameError {
    /// The peer closed the connection between frames.
    #[error("the connection is closed")]
    Closed,
    /// The peer closed the connection inside a frame.
    #[error("the connection closed inside a frame: {got} of {expected} bytes came")]
    Truncated { expected: usize, got: usize },
    #[error("a frame of {size} bytes is over the limit of {limit}")]
    TooLarge { size: usize, limit: usize },
    /// The socket's read timeout passed before a frame began; nothing was lost, and the
    /// caller may read again.
    #[error("no frame within the read timeout")]
    Timeout,
    /// The read timeout passed inside a frame: the stream cannot be followed any further.
    #[error("the peer stalled inside a frame: {got} of {expected} bytes came within the read timeout")]
    Stalled { expected: usize, got: usize },
    #[error("{0}")]
    Io(#[from] io::Error),
}

/// Reads one frame's bytes.
pub fn read_frame(r: &mut impl Read, limit: usize) -> Result<Vec<u8>, FrameError> {
    let mut head = [0u8; 4];
    match read_full(r, &mut head)? {
        Filled::All => {}
        Filled::Ended(0) => return Err(FrameError::Closed),
        Filled::TimedOut(0) => return Err(FrameError::Timeout),
        Filled::Ended(got) => return Err(FrameError::Truncated { expected: 4, got }),
        Filled::TimedOut(got) => return Err(FrameError::Stalled { expected: 4, got }),
    }
    let size = u32::from_be_bytes(head) as usize;
    if size > limit {
        return Err(FrameError::TooLarge { size, limit });
    }
    let mut body = vec![0u8; size];
    match read_full(r, &mut body)? {
        Filled::All => Ok(body),
        Filled::Ended(got) => Err(FrameError::Truncated { expected: size, got }),
        Filled::TimedOut(got) => Err(FrameError::Stalled { expected: size, got }),
    }
}

/// How far a buffer was filled.
enum Filled {
    All,
    /// The stream ended after this many bytes.
    Ended(usize),
    /// The read timeout passed after this many bytes.
    TimedOut(usize),
}

/// Writes one frame.
pub fn write_frame(w: &mut impl Write, bytes: &[u8]) -> io::Result<()> {
    let size =
        u32::try_from(bytes.len()).map_err(|_| io::Error::new(io::ErrorKind::InvalidInput, "frame over 4 GiB"))?;
    let mut out = Vec::with_capacity(4 + bytes.len());
    out.extend_from_slice(&size.to_be_bytes());
    out.extend_from_slice(bytes);
    w.write_all(&out)?;
    w.flush()
}

/// Whether an I/O error means the peer has closed the connection: a reset, or a write after
/// it closed.
pub fn closed_by_peer(e: &io::Error) -> bool {
    matches!(e.kind(), io::ErrorKind::ConnectionReset | io::ErrorKind::ConnectionAborted | io::ErrorKind::BrokenPipe)
}

/// A failed write's error as a read would name it, so that a peer that closed is told as
/// [`FrameError::Closed`] whichever way round it was found.
pub fn write_error(e: io::Error) -> FrameError {
    if closed_by_peer(&e) {
        FrameError::Closed
    } else {
        FrameError::Io(e)
    }
}

/// Fills `buf` as far as the stream goes.
fn read_full(r: &mut impl Read, buf: &mut [u8]) -> Result<Filled, FrameError> {
    let mut got = 0;
    while got < buf.len() {
        match r.read(&mut buf[got..]) {
            Ok(0) => return Ok(Filled::Ended(got)),
            Ok(n) => got += n,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            // A peer that closed with data unread resets the connection: closed all the same.
            Err(e) if closed_by_peer(&e) => return Ok(Filled::Ended(got)),
            Err(e) if matches!(e.kind(), io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut) => {
                return Ok(Filled::TimedOut(got))
            }
            Err(e) => return Err(FrameError::Io(e)),
        }
    }
    Ok(Filled::All)
}
