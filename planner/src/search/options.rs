//! What a search is asked for: the algorithm, the heuristic and the deadline.

use std::time::Instant;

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

    /// Whether it is computed on the delete relaxation (all but `Blind`).
    pub fn is_relaxed(self) -> bool {
        self != HeuristicKind::Blind
    }
}

/// How to search.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Options {
    pub algorithm: Algorithm,
    pub heuristic: HeuristicKind,
    /// When to give up with [`Outcome::OutOfTime`]; `None` searches until done.
    pub deadline: Option<Instant>,
    /// GBFS only: after each evaluation, apply as much of the relaxed plan as applies, in
    /// order, and go on from the state it reaches (a lookahead, as YAHSP does). With h_FF only.
    pub lookahead: bool,
}

impl Options {
    /// `algorithm` with `heuristic`, no deadline, no lookahead.
    pub fn new(algorithm: Algorithm, heuristic: HeuristicKind) -> Options {
        Options { algorithm, heuristic, deadline: None, lookahead: false }
    }
}
