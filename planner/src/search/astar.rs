//! A*: states taken cheapest f = g + h first, ties to the lower h (the nearer the goal) and then
//! to the earlier; with an admissible heuristic the first goal taken is reached optimally. A
//! state reached again more cheaply is reopened, since the heuristics need not be consistent.

use super::clock::out_of_time;
use super::open_list::OpenList;
use super::outcome::{Outcome, Searched, Stats};
use super::setup::Setup;
use super::space::{SearchSpace, StateId};

/// A state's h when it is a dead end.
const DEAD_END: u64 = u64::MAX;

pub(super) fn search(setup: Setup) -> Searched {
    let mut stats = Stats::default();
    let outcome = run(setup, &mut stats);
    Searched { outcome, stats }
}

fn run(setup: Setup, stats: &mut Stats) -> Outcome {
    let Setup { task, start, successors, heuristic, deadline } = setup;
    let mut space = SearchSpace::new();
    // By state id: the cheapest g found so far, and h.
    let mut g = Vec::new();
    let mut h = Vec::new();
    // Entries carry the g they were pushed with; one with a g above the state's is stale.
    let mut open: OpenList<(u64, u64), (StateId, u64)> = OpenList::new();
    let mut applicable = Vec::new();

    let (init, _) = space.insert(start, None);
    stats.evaluated += 1;
    let Some(h_init) = heuristic.value(space.state(init)) else { return Outcome::Unsolvable };
    g.push(0);
    h.push(h_init);
    open.push((h_init, h_init), (init, 0));

    let mut step = 0u64;
    loop {
        if out_of_time(step, deadline) {
            return Outcome::OutOfTime;
        }
        step += 1;
        let Some((id, g_id)) = open.pop() else { return Outcome::Unsolvable };
        if g_id > g[id.index()] {
            continue;
        }
        if task.is_goal(space.state(id)) {
            return Outcome::Plan(space.plan_to(id));
        }
        stats.expanded += 1;
        successors.applicable(task, space.state(id), &mut applicable);
        for &op in &applicable {
            stats.generated += 1;
            let next = task.apply(space.state(id), op);
            let g_next = g_id.saturating_add(task.operator(op).cost);
            let (next_id, new) = space.insert(next, Some((id, op)));
            let h_next = if new {
                stats.evaluated += 1;
                let h_next = heuristic.value(space.state(next_id)).unwrap_or(DEAD_END);
                g.push(g_next);
                h.push(h_next);
                h_next
            } else if g_next < g[next_id.index()] && h[next_id.index()] != DEAD_END {
                g[next_id.index()] = g_next;
                space.set_parent(next_id, id, op);
                h[next_id.index()]
            } else {
                continue;
            };
            if h_next != DEAD_END {
                open.push((g_next.saturating_add(h_next), h_next), (next_id, g_next));
            }
        }
    }
}
