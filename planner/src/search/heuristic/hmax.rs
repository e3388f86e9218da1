//! h_max: the relaxed cost of the costliest goal fact, each fact's cost the cheapest way to
//! reach it with an operator costing its own cost plus its costliest precondition's.
//! Admissible, since any plan must reach every goal fact, and every fact through a chain of
//! operators at least that costly.

use std::borrow::Cow;

use super::exploration::{Combine, Lent, Spare, INFINITE};
use super::interface::Heuristic;
use super::relaxed::RelaxedTask;
use crate::task::{State, Task};

/// The max heuristic for one task.
#[derive(Debug, Clone)]
pub struct Max<'a> {
    relaxed: Cow<'a, RelaxedTask>,
    exploration: Lent<'a>,
}

impl<'a> Max<'a> {
    pub fn new(task: &Task) -> Max<'a> {
        Self::over(Cow::Owned(RelaxedTask::new(task)), None)
    }

    /// Over a relaxation built already, of the task to evaluate.
    pub fn over(relaxed: Cow<'a, RelaxedTask>, spare: Option<&'a Spare>) -> Max<'a> {
        let exploration = Lent::new(&relaxed, spare);
        Max { relaxed, exploration }
    }
}

impl Heuristic for Max<'_> {
    fn value(&mut self, state: &State) -> Option<u64> {
        self.exploration.run(&self.relaxed, state, &self.relaxed.costs, Combine::Max, true);
        Some(self.exploration.fact_cost[self.relaxed.goal as usize]).filter(|&h| h != INFINITE)
    }
}
