//! The FrameScript compiler: parsing, checking, formatting and the reference interpreter.

pub mod diagnostic;
pub mod format;
pub mod kb;
pub mod check;
pub mod interp;
pub mod span;
pub mod syntax;
