//! What one search runs over, as [`super::Prepared`] hands it to GBFS or A*.

use super::heuristic::Heuristic;
use super::successors::SuccessorGenerator;
use crate::task::{State, Task};
use std::time::Instant;

/// The task, the state the search starts from, the successor generator and heuristic made for
/// the task, and when the search must stop.
pub(super) struct Setup<'a> {
    pub task: &'a Task,
    pub start: State,
    pub successors: &'a SuccessorGenerator,
    pub heuristic: &'a mut dyn Heuristic,
    pub deadline: Option<Instant>,
}
