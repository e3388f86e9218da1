//! An RCRS kernel around this project's simulator. Agents connect over TCP with the
//! competition's protocol (`rescue-rcrs`), each through its own [`proxy`] thread; the kernel
//! gives each an entity ([`controlled`]), starts when every entity has an acknowledged agent
//! or the start-up time is over, and then, each step ([`kernel`]), senses every agent, collects
//! its commands until the think time or until all have acted, applies them to the simulator
//! and scores. A bad peer is logged and ignored; the run goes on.

pub mod controlled;
pub mod kernel;
pub mod proxy;

pub use kernel::{Kernel, KernelError, KernelOptions, RunSummary, StepLine};
