//! Search for a plan in a grounded [`Task`]: greedy best-first search guided by a heuristic
//! (satisficing, fast) or A* with an admissible one (optimal). Both share the successor
//! generator, the search space that interns states and remembers how each was reached, and the
//! heuristics of [`heuristic`], which all work on the delete relaxation of the task.

mod astar;
mod clock;
mod gbfs;
pub mod heuristic;
mod open_list;
pub mod options;
pub mod outcome;
mod space;
pub mod successors;

pub use options::{Algorithm, HeuristicKind, Options};
pub use outcome::{Outcome, SearchError, Searched, Stats};

use crate::task::Task;

/// Searches `task` for a plan as `options` ask.
pub fn search(task: &Task, options: &Options) -> Result<Searched, SearchError> {
    if options.algorithm == Algorithm::Astar && !options.heuristic.is_admissible() {
        return Err(SearchError::InadmissibleHeuristic(options.heuristic));
    }
    check_fact_ids(task)?;
    let mut heuristic = heuristic::create(task, options.heuristic);
    Ok(match options.algorithm {
        Algorithm::Gbfs => gbfs::search(task, heuristic.as_mut(), options.deadline, options.lookahead),
        Algorithm::Astar => astar::search(task, heuristic.as_mut(), options.deadline),
    })
}

/// Rejects a task whose lists name facts beyond `facts`, on which states would be indexed out
/// of bounds.
fn check_fact_ids(task: &Task) -> Result<(), SearchError> {
    let facts = task.facts.len();
    let lists = task.operators.iter().flat_map(|o| [&o.pre, &o.pre_false, &o.add, &o.del]);
    let all = lists.chain([&task.init, &task.goal, &task.goal_false]).flatten();
    match all.copied().find(|f| f.index() >= facts) {
        Some(fact) => Err(SearchError::FactOutOfRange { fact, facts }),
        None => Ok(()),
    }
}
