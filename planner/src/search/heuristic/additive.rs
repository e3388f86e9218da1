//! h_add: the sum of the goal facts' relaxed costs, each fact's cost the cheapest way to reach
//! it with an operator costing its own cost plus the sum of its preconditions'. Informative but
//! not admissible, as it counts operators shared by several facts more than once.

use std::borrow::Cow;

use super::exploration::{Combine, Lent, Spare, INFINITE};
use super::interface::Heuristic;
use super::relaxed::RelaxedTask;
use crate::task::{State, Task};

/// The additive heuristic for one task.
#[derive(Debug, Clone)]
pub struct Additive<'a> {
    relaxed: Cow<'a, RelaxedTask>,
    exploration: Lent<'a>,
}

impl<'a> Additive<'a> {
    pub fn new(task: &Task) -> Additive<'a> {
        Self::over(Cow::Owned(RelaxedTask::new(task)), None)
    }

    /// Over a relaxation built already, of the task to evaluate.
    pub fn over(relaxed: Cow<'a, RelaxedTask>, spare: Option<&'a Spare>) -> Additive<'a> {
        let exploration = Lent::new(&relaxed, spare);
        Additive { relaxed, exploration }
    }
}

impl Heuristic for Additive<'_> {
    fn value(&mut self, state: &State) -> Option<u64> {
        self.exploration.run(&self.relaxed, state, &self.relaxed.costs, Combine::Sum, true);
        Some(self.exploration.fact_cost[self.relaxed.goal as usize]).filter(|&h| h != INFINITE)
    }
}
