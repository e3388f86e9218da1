//! What grounding gives besides the task: its counts, and why it could not be done.

/// Why a checked domain and problem could not be grounded.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum GroundError {
    #[error("`{0}` is not declared (check the domain and problem first)")]
    Undeclared(String),
    /// A variant's atom that was not among those grounded for: operators it enables may be
    /// missing.
    #[error("the atom {0} was not among the initial atoms grounded for")]
    NotGrounded(String),
    /// Additions that a grounding cannot be extended with (see [`super::Shared::extend_with`]).
    #[error("the grounding cannot be extended to this problem: {0}")]
    NotExtensible(String),
    /// An atom to leave out of a variant that is not a fact of the task: a static atom,
    /// grounded away.
    #[error("the atom {0} is static in this grounding and cannot be left out")]
    NotLeftOut(String),
}

/// The grounding's own counts, for statistics.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct GroundStats {
    /// Atoms reached in the relaxation, static ones included.
    pub reached: usize,
    /// Action instances whose positive preconditions were reached.
    pub instances: usize,
}
