//! One proxy per connected agent: a thread that reads the connection's frames, decodes them
//! and hands them to the kernel over a channel, and the connection's writing half. A frame
//! that does not decode is reported and skipped (the framing is intact); a connection that
//! closes, stalls inside a frame or sends a frame over the size limit is reported gone.

use rescue_rcrs::{read_frame, write_frame, FrameError, Message};
use std::io;
use std::net::{SocketAddr, TcpStream};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Sender;
use std::sync::Arc;
use std::time::Duration;

/// What a proxy tells the kernel.
#[derive(Debug)]
pub enum Event {
    Connected {
        connection: u64,
        peer: SocketAddr,
        writer: Writer,
    },
    Received {
        connection: u64,
        message: Message,
    },
    /// A frame that is no message of the protocol; the connection goes on.
    Garbage {
        connection: u64,
        why: String,
    },
    /// The connection is over.
    Gone {
        connection: u64,
        why: String,
    },
}

/// The writing half of a connection.
#[derive(Debug)]
pub struct Writer {
    stream: TcpStream,
}

impl Writer {
    pub fn send(&mut self, message: &Message) -> io::Result<()> {
        write_frame(&mut self.stream, &message.encode())
    }

    pub fn close(&self) {
        let _ = self.stream.shutdown(std::net::Shutdown::Both);
    }
}

/// How long a read waits before it looks whether the kernel has stopped: also the longest a
/// peer may stall inside a frame.
pub const READ_TIMEOUT: Duration = Duration::from_secs(2);

/// How long a write may block on a peer that does not read.
pub const WRITE_TIMEOUT: Duration = Duration::from_secs(10);

/// Starts the proxy of a new connection: announces it, then reads until it is gone or the
/// kernel stops.
pub fn start(
    stream: TcpStream,
    connection: u64,
    frame_limit: usize,
    events: Sender<Event>,
    stopped: Arc<AtomicBool>,
) -> io::Result<()> {
    let peer = stream.peer_addr()?;
    stream.set_nodelay(true)?;
    stream.set_read_timeout(Some(READ_TIMEOUT))?;
    stream.set_write_timeout(Some(WRITE_TIMEOUT))?;
    let writer = Writer { stream: stream.try_clone()? };
    if events.send(Event::Connected { connection, peer, writer }).is_err() {
        return Ok(());
    }
    std::thread::Builder::new().name(format!("rcrs-proxy-{connection}")).spawn(move || {
        let mut stream = stream;
        loop {
            let event = match read_frame(&mut stream, frame_limit) {
                Ok(bytes) => match Message::decode(&bytes) {
                    Ok(message) => Event::Received { connection, message },
                    Err(e) => Event::Garbage { connection, why: e.to_string() },
                },
                Err(FrameError::Timeout) if !stopped.load(Ordering::Relaxed) => continue,
                Err(FrameError::Timeout) => return,
                Err(e) => Event::Gone { connection, why: e.to_string() },
            };
            let gone = matches!(event, Event::Gone { .. });
            if events.send(event).is_err() || gone {
                return;
            }
        }
    })?;
    Ok(())
}
