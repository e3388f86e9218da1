//! Heuristics: estimates of the cost from a state to the goal, all computed on the delete
//! relaxation of the task (negative preconditions and delete effects ignored), which keeps
//! h_max and LM-cut admissible. Each is a struct built once per task that reuses its buffers
//! across states.

mod additive;
mod blind;
mod exploration;
mod ff;
mod hmax;
mod lmcut;
mod relaxed;

pub use additive::Additive;
pub use blind::Blind;
pub use ff::Ff;
pub use hmax::Max;
pub use lmcut::LmCut;

use super::HeuristicKind;
use crate::task::{OpId, State, Task};

/// A heuristic bound to one task.
pub trait Heuristic {
    /// The estimate for `state`, a state of the task, or `None` when the goal cannot be reached
    /// from it even in the relaxation: a dead end.
    fn value(&mut self, state: &State) -> Option<u64>;

    /// The operators the last [`Heuristic::value`] call found worth trying first, by
    /// increasing id, all applicable in that state. Only h_FF finds any.
    fn preferred(&self) -> &[OpId] {
        &[]
    }
}

/// The heuristic of that kind for `task`.
pub fn create(task: &Task, kind: HeuristicKind) -> Box<dyn Heuristic + '_> {
    match kind {
        HeuristicKind::Ff => Box::new(Ff::new(task)),
        HeuristicKind::Add => Box::new(Additive::new(task)),
        HeuristicKind::Max => Box::new(Max::new(task)),
        HeuristicKind::LmCut => Box::new(LmCut::new(task)),
        HeuristicKind::Blind => Box::new(Blind::new(task)),
    }
}

/// One evaluation, building the heuristic for it: for tests and one-off uses; a search keeps
/// the heuristic from [`create`] instead.
pub fn evaluate(task: &Task, kind: HeuristicKind, state: &State) -> Option<u64> {
    create(task, kind).value(state)
}
