//! `fsc lsp`: the FrameScript language server. It serves the compiler's own parser, checker,
//! formatter and interpreter over the Language Server Protocol, one file a knowledge base, as
//! `fsc check` treats it (`docs/editors.md`).
//!
//! Built on `lsp-server`'s message types and `lsp-types`: a synchronous loop, as the compiler
//! is synchronous, with no async runtime; the framing is read here so that a malformed message
//! gets its JSON-RPC error and the server goes on.

mod actions;
mod completion;
mod diagnostics;
mod document;
mod folding;
mod formatting;
mod hover;
mod index;
mod inlay;
mod navigation;
mod position;
mod semantic;
mod server;
mod transport;

pub use server::{Ended, Server};

/// Serves a client over standard input and output until it exits.
pub fn run_stdio() -> std::io::Result<Ended> {
    let stdin = std::io::stdin();
    let stdout = std::io::stdout();
    Server::new().serve(&mut stdin.lock(), &mut stdout.lock())
}
