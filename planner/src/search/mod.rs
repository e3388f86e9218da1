//! Search for a plan in a grounded [`Task`]: greedy best-first search guided by a heuristic
//! (satisficing, fast) or A* with an admissible one (optimal). Both share the successor
//! generator, the search space that interns states and remembers how each was reached, and the
//! heuristics of [`heuristic`], which all work on the delete relaxation of the task. What a
//! search builds from the operators before it starts is [`Prepared`], kept for tasks that
//! share their operators.

mod astar;
mod clock;
mod gbfs;
pub mod heuristic;
mod open_list;
pub mod options;
pub mod outcome;
mod prepared;
mod setup;
mod space;
pub mod successors;

pub use options::{Algorithm, HeuristicKind, Options};
pub use outcome::{Outcome, SearchError, Searched, Stats};
pub use prepared::Prepared;

use crate::task::Task;

/// Searches `task` for a plan as `options` ask.
pub fn search(task: &Task, options: &Options) -> Result<Searched, SearchError> {
    Prepared::new(task)?.search(task, options)
}

/// `plan` without its loops: wherever it passes through a state again, the steps between are
/// cut, so a lookahead's detour that comes back costs nothing. The plan must apply from the
/// initial state; what is left applies too and ends where it ended.
pub fn without_loops(task: &Task, plan: &[crate::task::OpId]) -> Vec<crate::task::OpId> {
    let mut states = Vec::with_capacity(plan.len() + 1);
    states.push(task.initial_state());
    for &op in plan {
        let next = task.apply(states.last().expect("the initial state is there"), op);
        states.push(next);
    }
    let last: rustc_hash::FxHashMap<&crate::task::State, usize> =
        states.iter().enumerate().map(|(i, s)| (s, i)).collect();
    let mut kept = Vec::with_capacity(plan.len());
    let mut i = 0;
    while i < plan.len() {
        // Jump to the last time the plan is in this state, then take the step from there.
        let j = last[&states[i]];
        if j >= plan.len() {
            break;
        }
        kept.push(plan[j]);
        i = j + 1;
    }
    kept
}
