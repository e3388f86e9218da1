//! Why the team stopped.

use std::net::SocketAddr;

/// Why the team stopped.
#[derive(Debug, thiserror::Error)]
pub enum TeamError {
    #[error("no kernel at {addr} within {seconds} s: {error}")]
    NoKernel { addr: SocketAddr, seconds: f64, error: String },
    #[error("the kernel gave the team no entity")]
    NoEntities,
    #[error("{0}")]
    Kernel(String),
    #[error("the initial world: {0}")]
    Rebuild(rescue_rcrs::rebuild::RebuildError),
    #[error("the rules do not fit the map: {0}")]
    Rules(String),
    #[error("the centre's step failed: {0}")]
    Centre(String),
    #[error("{0}")]
    Io(String),
}
