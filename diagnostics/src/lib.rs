//! Byte spans into a source text ([`span`]) and the diagnostics that point into them
//! ([`diagnostic`]), shared by the FrameScript compiler and the PDDL planner so that both
//! report problems alike.

pub mod diagnostic;
pub mod span;

pub use diagnostic::{Diagnostic, Label, Severity, SourceFile};
pub use span::{LineIndex, Span};
