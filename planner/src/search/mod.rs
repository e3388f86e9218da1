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
///
/// A state along the plan is known by the facts in which it differs from the initial state:
/// a plan changes a few facts a step, and a grounded city's states are tens of kilobytes.
pub fn without_loops(task: &Task, plan: &[crate::task::OpId]) -> Vec<crate::task::OpId> {
    use crate::task::FactId;
    use std::collections::BTreeSet;
    let init: std::borrow::Cow<[FactId]> = if task.init.is_sorted() {
        std::borrow::Cow::Borrowed(&task.init)
    } else {
        let mut sorted = task.init.clone();
        sorted.sort_unstable();
        std::borrow::Cow::Owned(sorted)
    };
    let initially = |f: FactId| init.binary_search(&f).is_ok();
    // The facts whose values differ from the initial state's: holding now when they did not,
    // or not when they did.
    let mut differ: BTreeSet<FactId> = BTreeSet::new();
    let mut states: Vec<Vec<FactId>> = Vec::with_capacity(plan.len() + 1);
    states.push(Vec::new());
    for &op in plan {
        let o = task.operator(op);
        // Deletes first, then adds, as applying does: a fact both deleted and added holds.
        let now = |f: &FactId, differ: &BTreeSet<FactId>| initially(*f) != differ.contains(f);
        for (f, holds) in o.del.iter().map(|f| (f, false)).chain(o.add.iter().map(|f| (f, true))) {
            if now(f, &differ) != holds && !differ.remove(f) {
                differ.insert(*f);
            }
        }
        states.push(differ.iter().copied().collect());
    }
    let last: rustc_hash::FxHashMap<&[FactId], usize> =
        states.iter().enumerate().map(|(i, s)| (s.as_slice(), i)).collect();
    let mut kept = Vec::with_capacity(plan.len());
    let mut i = 0;
    while i < plan.len() {
        // Jump to the last time the plan is in this state, then take the step from there.
        let j = last[states[i].as_slice()];
        if j >= plan.len() {
            break;
        }
        kept.push(plan[j]);
        i = j + 1;
    }
    kept
}
