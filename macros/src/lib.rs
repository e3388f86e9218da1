//! The `frames!` procedural macro. Not written yet: it will check FrameScript written inside
//! Rust source at compile time and turn it into Rust types and decision functions.
