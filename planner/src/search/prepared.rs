//! What a search builds from a task's operators before it starts (the successor generator and
//! the delete relaxation), kept for the next search of a task with the same operators. The
//! variants of a shared grounding ([`crate::ground::Shared`]) differ only in their initial
//! states and goals, and a planner searching for each in turn builds these once; when the
//! grounding is extended, they take in only the facts and operators it gained.

use super::heuristic::{self, RelaxedTask, Spare};
use super::options::{Algorithm, Options};
use super::outcome::{SearchError, Searched};
use super::setup::Setup;
use super::successors::SuccessorGenerator;
use super::{astar, gbfs};
use crate::task::{FactId, Task};

/// The successor generator and delete relaxation of a task's operators.
#[derive(Debug, Clone)]
pub struct Prepared {
    facts: usize,
    operators: usize,
    successors: SuccessorGenerator,
    /// Built when a heuristic first needs it.
    relaxed: Option<RelaxedTask>,
    /// The heuristics' explorations between searches: as large as the task, they would take
    /// longer to fill than a short search takes.
    spare: Spare,
}

impl Prepared {
    /// Prepares the search of `task`, or says why its operators cannot be searched.
    pub fn new(task: &Task) -> Result<Prepared, SearchError> {
        Prepared::building(task, false)
    }

    /// As [`Prepared::new`], with the delete relaxation the heuristics of h_FF's family need
    /// built at once, beside the successor generator: on two cores a large task's are built
    /// in the time of one.
    pub fn with_relaxation(task: &Task) -> Result<Prepared, SearchError> {
        Prepared::building(task, true)
    }

    fn building(task: &Task, relaxed: bool) -> Result<Prepared, SearchError> {
        let lists = task.operators.iter().flat_map(|o| [&o.pre, &o.pre_false, &o.add, &o.del]);
        check_fact_ids(task.facts.len(), lists.flatten().copied())?;
        let (successors, relaxed) = if relaxed {
            let (s, r) = rayon::join(|| SuccessorGenerator::new(task), || RelaxedTask::new(task));
            (s, Some(r))
        } else {
            (SuccessorGenerator::new(task), None)
        };
        Ok(Prepared {
            facts: task.facts.len(),
            operators: task.operators.len(),
            successors,
            relaxed,
            spare: Spare::default(),
        })
    }

    /// Prepares the search of `task`, which has the facts and operators of the task this was
    /// prepared for first, unchanged, and maybe more: as a shared grounding's task is when it
    /// is extended. Only what was added is read; the searches are those of a search prepared
    /// afresh.
    pub fn extend(&mut self, task: &Task) -> Result<(), SearchError> {
        if (task.facts.len(), task.operators.len()) == (self.facts, self.operators) {
            return Ok(());
        }
        if task.facts.len() < self.facts || task.operators.len() < self.operators {
            *self = Prepared::building(task, self.relaxed.is_some())?;
            return Ok(());
        }
        let added = task.operators[self.operators..].iter().flat_map(|o| [&o.pre, &o.pre_false, &o.add, &o.del]);
        check_fact_ids(task.facts.len(), added.flatten().copied())?;
        match &mut self.relaxed {
            Some(r) => rayon::join(|| self.successors.grow(task), || r.extend(task)),
            None => (self.successors.grow(task), ()),
        };
        self.facts = task.facts.len();
        self.operators = task.operators.len();
        Ok(())
    }

    /// Searches `task` for a plan as `options` ask. `task` must have the operators of the task
    /// this was prepared for (its initial state and goal may differ); one with other numbers
    /// of facts or operators is prepared afresh.
    pub fn search(&mut self, task: &Task, options: &Options) -> Result<Searched, SearchError> {
        if options.algorithm == Algorithm::Astar && !options.heuristic.is_admissible() {
            return Err(SearchError::InadmissibleHeuristic(options.heuristic));
        }
        if task.facts.len() != self.facts || task.operators.len() != self.operators {
            *self = Prepared::building(task, options.heuristic.is_relaxed())?;
        }
        check_fact_ids(task.facts.len(), task.init.iter().chain(&task.goal).chain(&task.goal_false).copied())?;
        let start = task.initial_state();
        let mut h = if options.heuristic.is_relaxed() {
            let relaxed = match &mut self.relaxed {
                Some(r) => {
                    r.set_goal(&task.goal);
                    r
                }
                None => self.relaxed.insert(RelaxedTask::new(task)),
            };
            relaxed.hold(&start);
            heuristic::create_over(task, options.heuristic, relaxed, Some(&self.spare))
        } else {
            heuristic::create(task, options.heuristic)
        };
        let setup =
            Setup { task, start, successors: &self.successors, heuristic: h.as_mut(), deadline: options.deadline };
        Ok(match options.algorithm {
            Algorithm::Gbfs => gbfs::search(setup, options.lookahead),
            Algorithm::Astar => astar::search(setup),
        })
    }
}

/// Rejects facts beyond the task's `facts`, on which states would be indexed out of bounds.
fn check_fact_ids(facts: usize, mut ids: impl Iterator<Item = FactId>) -> Result<(), SearchError> {
    match ids.find(|f| f.index() >= facts) {
        Some(fact) => Err(SearchError::FactOutOfRange { fact, facts }),
        None => Ok(()),
    }
}
