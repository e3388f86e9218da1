//! The FrameScript compiler: parsing, checking, formatting and the reference interpreter.

pub mod batch;
pub mod check;
pub use diagnostics::diagnostic;
pub mod format;
pub mod interp;
pub mod ir;
pub mod jit;
pub mod kb;
pub mod object;
pub mod rust;
pub use diagnostics::span;
pub mod syntax;
