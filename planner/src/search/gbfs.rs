//! Lazy greedy best-first search, as Fast Downward's `lazy_greedy` with preferred operators:
//! a successor goes into the open lists with its parent's heuristic value and is evaluated
//! only when taken out, which saves evaluating the many successors never taken. There are two
//! open lists, one of all successors and one of those reached by preferred operators; they take
//! turns, and each time the best heuristic value so far improves the preferred list is given
//! 1000 more turns.
//!
//! With a lookahead (Vidal's YAHSP), each evaluated state's relaxed plan is tried at once: its
//! operators are applied in order for as long as one applies, and the state reached is the next
//! to evaluate. A road graph's relaxed plan is its route, so a route costs one evaluation
//! instead of one per road. The states passed through are met but not expanded: one reached
//! again from the open lists is expanded then, so no state is lost to the search.

use super::clock::out_of_time;
use super::open_list::OpenList;
use super::outcome::{Outcome, Searched, Stats};
use super::setup::Setup;
use super::space::{SearchSpace, StateId};
use crate::task::{OpId, Task};

/// How many more turns the preferred list gets on progress.
const BOOST: i64 = 1000;

/// A successor waiting to be generated: the parent and the operator to apply in it.
type Pending = (StateId, OpId);

/// The two open lists and whose turn it is: the list taken from least often comes next (the
/// list of all successors on a tie), and a boost counts as turns the preferred list owes.
struct Alternation {
    lists: [OpenList<u64, Pending>; 2],
    taken: [i64; 2],
}

const ALL: usize = 0;
const PREFERRED: usize = 1;

impl Alternation {
    fn new() -> Alternation {
        Alternation { lists: [OpenList::new(), OpenList::new()], taken: [0, 0] }
    }

    fn pop(&mut self) -> Option<Pending> {
        let next = (0..2).filter(|&i| !self.lists[i].is_empty()).min_by_key(|&i| self.taken[i])?;
        self.taken[next] += 1;
        self.lists[next].pop()
    }

    fn boost_preferred(&mut self) {
        self.taken[PREFERRED] -= BOOST;
    }
}

pub(super) fn search(setup: Setup, lookahead: bool) -> Searched {
    let mut stats = Stats::default();
    let outcome = run(setup, lookahead, &mut stats);
    Searched { outcome, stats }
}

fn run(setup: Setup, lookahead: bool, stats: &mut Stats) -> Outcome {
    let Setup { task, start, successors, heuristic, deadline } = setup;
    // A state is in the space once taken from the open lists: the space is the closed set.
    let mut space = SearchSpace::new();
    let mut open = Alternation::new();
    let mut best_h = u64::MAX;
    let mut applicable = Vec::new();
    let mut is_preferred = vec![false; task.operators.len()];
    let mut next = Some(space.insert(start, None).0);
    let mut step = 0u64;
    loop {
        if out_of_time(step, deadline) {
            return Outcome::OutOfTime;
        }
        step += 1;
        let id = match next.take() {
            Some(id) => id,
            None => {
                let Some((parent, op)) = open.pop() else { return Outcome::Unsolvable };
                let state = task.apply(space.state(parent), op);
                match space.insert(state, Some((parent, op))) {
                    (id, true) => id,
                    // Passed through by a lookahead, never expanded.
                    (id, false) if !space.is_expanded(id) => id,
                    (_, false) => continue,
                }
            }
        };
        let state = space.state(id);
        if task.is_goal(state) {
            return Outcome::Plan(space.plan_to(id));
        }
        stats.evaluated += 1;
        let Some(h) = heuristic.value(state) else { continue };
        if h < best_h {
            best_h = h;
            open.boost_preferred();
        }
        stats.expanded += 1;
        space.set_expanded(id);
        let state = space.state(id);
        successors.applicable(task, state, &mut applicable);
        for &op in heuristic.preferred() {
            is_preferred[op.index()] = true;
        }
        for &op in &applicable {
            stats.generated += 1;
            open.lists[ALL].push(h, (id, op));
            if is_preferred[op.index()] {
                open.lists[PREFERRED].push(h, (id, op));
            }
        }
        for &op in heuristic.preferred() {
            is_preferred[op.index()] = false;
        }
        if lookahead {
            match look_ahead(task, &mut space, id, heuristic.relaxed_plan()) {
                Ahead::Goal(at) => return Outcome::Plan(space.plan_to(at)),
                Ahead::New(at) => next = Some(at),
                Ahead::Nowhere => {}
            }
        }
    }
}

/// Where a lookahead got to.
enum Ahead {
    /// A goal state, on the way or at the end.
    Goal(StateId),
    /// A state not met before, to evaluate next.
    New(StateId),
    /// Nowhere new.
    Nowhere,
}

/// Applies the relaxed plan's operators from state `from`, each time the first that applies,
/// each once, recording the states passed through.
fn look_ahead(task: &Task, space: &mut SearchSpace, from: StateId, relaxed_plan: &[OpId]) -> Ahead {
    let mut left: Vec<OpId> = relaxed_plan.to_vec();
    let mut at = from;
    let mut new = false;
    while let Some(k) = left.iter().position(|&op| task.applicable(space.state(at), op)) {
        let op = left.remove(k);
        let state = task.apply(space.state(at), op);
        let (id, is_new) = space.insert(state, Some((at, op)));
        at = id;
        new = is_new;
        if task.is_goal(space.state(at)) {
            return Ahead::Goal(at);
        }
    }
    if at != from && new {
        Ahead::New(at)
    } else {
        Ahead::Nowhere
    }
}
