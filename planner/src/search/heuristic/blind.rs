//! The blind heuristic: 0 at goal states and the cheapest operator's cost elsewhere, since a
//! state that is not a goal needs at least one operator. Admissible, and next to no guidance:
//! A* with it is uniform-cost search.

use super::interface::Heuristic;
use crate::task::{State, Task};

/// The blind heuristic for one task.
#[derive(Debug, Clone)]
pub struct Blind<'a> {
    task: &'a Task,
    cheapest: u64,
}

impl<'a> Blind<'a> {
    pub fn new(task: &'a Task) -> Blind<'a> {
        let cheapest = task.operators.iter().map(|o| o.cost).min().unwrap_or(0);
        Blind { task, cheapest }
    }
}

impl Heuristic for Blind<'_> {
    fn value(&mut self, state: &State) -> Option<u64> {
        Some(if self.task.is_goal(state) { 0 } else { self.cheapest })
    }
}
