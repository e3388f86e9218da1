//! What every heuristic offers a search.

use crate::task::{OpId, State};

/// A heuristic bound to one task.
pub trait Heuristic {
    /// The estimate for `state`, a state of the task, or `None` when the goal cannot be reached
    /// from it even in the relaxation: a dead end.
    fn value(&mut self, state: &State) -> Option<u64>;

    /// The operators the last [`Heuristic::value`] call found worth trying first, by
    /// increasing id, all applicable in that state. Only h_FF finds any.
    fn preferred(&self) -> &[OpId] {
        &[]
    }

    /// The relaxed plan the last [`Heuristic::value`] call read, in an order its operators
    /// may apply: by the relaxed cost at which each became applicable. Only h_FF reads one.
    fn relaxed_plan(&self) -> &[OpId] {
        &[]
    }
}
