//! The search space: every state met so far, numbered in the order met, and for each the step
//! (parent and operator) that reached it, from which a plan is read back.

use rustc_hash::FxHashMap;
use std::rc::Rc;

use crate::task::{OpId, State};

/// A state's number in a [`SearchSpace`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct StateId(pub u32);

impl StateId {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// The states met, each stored once (shared by the lookup table and the list). A state is a
/// bit per fact, so a grounded city's states are tens of kilobytes: they are hashed with Fx,
/// several times faster than the standard hasher over that many words.
#[derive(Debug, Default)]
pub struct SearchSpace {
    ids: FxHashMap<Rc<State>, StateId>,
    states: Vec<Rc<State>>,
    /// How each state was reached; `None` for the initial state.
    parents: Vec<Option<(StateId, OpId)>>,
    /// Whether each state's successors were generated: a state a lookahead passed through is
    /// met but not expanded.
    expanded: Vec<bool>,
}

impl SearchSpace {
    pub fn new() -> SearchSpace {
        SearchSpace::default()
    }

    /// The state's id, and whether it is new; a new state is recorded as reached by `parent`.
    pub fn insert(&mut self, state: State, parent: Option<(StateId, OpId)>) -> (StateId, bool) {
        if let Some(&id) = self.ids.get(&state) {
            return (id, false);
        }
        let id = StateId(u32::try_from(self.states.len()).expect("fewer than 2^32 states fit in memory"));
        let state = Rc::new(state);
        self.ids.insert(Rc::clone(&state), id);
        self.states.push(state);
        self.parents.push(parent);
        self.expanded.push(false);
        (id, true)
    }

    pub fn is_expanded(&self, id: StateId) -> bool {
        self.expanded[id.index()]
    }

    pub fn set_expanded(&mut self, id: StateId) {
        self.expanded[id.index()] = true;
    }

    pub fn state(&self, id: StateId) -> &State {
        &self.states[id.index()]
    }

    /// Records a cheaper way to reach `id`.
    pub fn set_parent(&mut self, id: StateId, parent: StateId, op: OpId) {
        self.parents[id.index()] = Some((parent, op));
    }

    /// The operators from the initial state to `id`, following parents back.
    pub fn plan_to(&self, id: StateId) -> Vec<OpId> {
        let mut plan = Vec::new();
        let mut at = id;
        while let Some((parent, op)) = self.parents[at.index()] {
            plan.push(op);
            at = parent;
        }
        plan.reverse();
        plan
    }
}
