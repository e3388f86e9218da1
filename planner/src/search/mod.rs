//! Search for a plan in a grounded [`Task`]: greedy best-first search guided by a heuristic
//! (satisficing, fast) or A* with an admissible one (optimal). Both share the successor
//! generator, the search space that interns states and remembers how each was reached, and the
//! heuristics of [`heuristic`], which all work on the delete relaxation of the task.

mod astar;
mod gbfs;
pub mod heuristic;
mod open_list;
mod space;
pub mod successors;

use std::time::Instant;

use crate::task::{FactId, OpId, Task};

/// Which search to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Algorithm {
    /// Lazy greedy best-first search with preferred operators: fast, plans not optimal.
    Gbfs,
    /// A*: optimal plans, given an admissible heuristic.
    Astar,
}

/// Which heuristic guides the search.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HeuristicKind {
    /// The cost of a relaxed plan; gives preferred operators. Not admissible.
    Ff,
    /// The sum of the facts' relaxed costs. Not admissible.
    Add,
    /// The most costly goal fact in the relaxation. Admissible.
    Max,
    /// The landmark-cut heuristic. Admissible, and at least `Max`.
    LmCut,
    /// 0 at goal states, else the cheapest operator's cost. Admissible, and no guidance.
    Blind,
}

impl HeuristicKind {
    /// Whether it never overestimates the cost to the goal, which A* needs for optimal plans.
    pub fn is_admissible(self) -> bool {
        matches!(self, HeuristicKind::Max | HeuristicKind::LmCut | HeuristicKind::Blind)
    }
}

/// How to search.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Options {
    pub algorithm: Algorithm,
    pub heuristic: HeuristicKind,
    /// When to give up with [`Outcome::OutOfTime`]; `None` searches until done.
    pub deadline: Option<Instant>,
}

/// What a search did, counted as Fast Downward counts it.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// States whose successors were generated.
    pub expanded: u64,
    /// Heuristic evaluations.
    pub evaluated: u64,
    /// Successors generated, duplicates included.
    pub generated: u64,
}

/// How a search ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Outcome {
    /// The operators to apply, in order, from the initial state to a goal state.
    Plan(Vec<OpId>),
    /// No reachable state is a goal state.
    Unsolvable,
    /// The deadline passed first.
    OutOfTime,
}

/// A search's outcome and what it took.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Searched {
    pub outcome: Outcome,
    pub stats: Stats,
}

/// Why a search could not start.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SearchError {
    /// A* would give plans that need not be optimal.
    #[error("A* needs an admissible heuristic (max, lmcut or blind), not {0:?}")]
    InadmissibleHeuristic(HeuristicKind),
    /// The task names a fact it does not have.
    #[error("the task has {facts} facts but refers to fact {}", fact.0)]
    FactOutOfRange { fact: FactId, facts: usize },
}

/// Searches `task` for a plan as `options` ask.
pub fn search(task: &Task, options: &Options) -> Result<Searched, SearchError> {
    if options.algorithm == Algorithm::Astar && !options.heuristic.is_admissible() {
        return Err(SearchError::InadmissibleHeuristic(options.heuristic));
    }
    check_fact_ids(task)?;
    let mut heuristic = heuristic::create(task, options.heuristic);
    Ok(match options.algorithm {
        Algorithm::Gbfs => gbfs::search(task, heuristic.as_mut(), options.deadline),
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

/// How often, in states taken from the open list, a search looks at the clock: rarely enough
/// to cost nothing, often enough to stop soon after the deadline.
const CLOCK_INTERVAL: u64 = 256;

/// Whether the deadline has passed, looked up every [`CLOCK_INTERVAL`] steps (step 0 included,
/// so a deadline already past stops a search before it starts).
fn out_of_time(step: u64, deadline: Option<Instant>) -> bool {
    step % CLOCK_INTERVAL == 0 && deadline.is_some_and(|d| Instant::now() >= d)
}
