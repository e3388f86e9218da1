//! What a search gives back: how it ended, and what it counted.

use super::options::HeuristicKind;
use crate::task::{FactId, OpId};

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
