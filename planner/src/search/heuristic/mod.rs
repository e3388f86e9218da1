//! Heuristics: estimates of the cost from a state to the goal, all computed on the delete
//! relaxation of the task (negative preconditions and delete effects ignored), which keeps
//! h_max and LM-cut admissible. Each is a struct built once per task that reuses its buffers
//! across states; the relaxation itself ([`RelaxedTask`]) may be built once for tasks that
//! share their operators, and lent.

mod additive;
mod blind;
mod exploration;
mod ff;
mod hmax;
mod interface;
mod lmcut;
mod relaxed;

pub use additive::Additive;
pub use blind::Blind;
pub use exploration::Spare;
pub use ff::Ff;
pub use hmax::Max;
pub use interface::Heuristic;
pub use lmcut::LmCut;
pub use relaxed::{Change, Held, RelaxedTask};

use super::options::HeuristicKind;
use crate::task::{State, Task};
use std::borrow::Cow;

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

/// The heuristic of that kind for `task`, over `relaxed`, the relaxation of `task` (with its
/// goal), with its buffers lent by `spare` if it has some that fit.
pub fn create_over<'a>(
    task: &'a Task,
    kind: HeuristicKind,
    relaxed: &'a RelaxedTask,
    spare: Option<&'a Spare>,
) -> Box<dyn Heuristic + 'a> {
    let relaxed = Cow::Borrowed(relaxed);
    match kind {
        HeuristicKind::Ff => Box::new(Ff::over(task, relaxed, spare)),
        HeuristicKind::Add => Box::new(Additive::over(relaxed, spare)),
        HeuristicKind::Max => Box::new(Max::over(relaxed, spare)),
        HeuristicKind::LmCut => Box::new(LmCut::over(relaxed, spare)),
        HeuristicKind::Blind => Box::new(Blind::new(task)),
    }
}

/// One evaluation, building the heuristic for it: for tests and one-off uses; a search keeps
/// the heuristic from [`create`] instead.
pub fn evaluate(task: &Task, kind: HeuristicKind, state: &State) -> Option<u64> {
    create(task, kind).value(state)
}
