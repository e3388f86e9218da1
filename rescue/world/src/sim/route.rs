//! Shortest paths over the passable graph, for moving agents, never walking through a road
//! that debris blocks (it may be the destination: a police force walks up to the debris it
//! clears). Searches reuse their state from one search to the next (stamped, not cleared), so
//! their cost follows the part of the city they explore, not its size: in a city of 100,000
//! buildings a short trip costs no more than in a small one.

use super::city::{distance, City};
use crate::map::AreaIdx;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// The areas after `from` up to `to`, shortest first (A* with the straight-line distance as
/// its estimate); `None` when `to` cannot be reached. `blocked` flags the areas that cannot be
/// walked through.
pub fn path(city: &City, blocked: &[bool], from: AreaIdx, to: AreaIdx) -> Option<Vec<AreaIdx>> {
    path_within(city, blocked, from, to, usize::MAX)
}

/// [`path`], giving up (`None`) after looking at `budget` areas: for choosers that try several
/// destinations and would rather skip one far out of reach than search the whole city for it.
pub fn path_within(city: &City, blocked: &[bool], from: AreaIdx, to: AreaIdx, budget: usize) -> Option<Vec<AreaIdx>> {
    let goal = city.position(to);
    search(city, blocked, from, |a| a == to, |a| distance(city.position(a), goal) as u64, budget).map(|(_, p)| p)
}

/// The target nearest to `from` along passable paths (Dijkstra until the first target), and
/// the path to it.
pub fn nearest(
    city: &City,
    blocked: &[bool],
    from: AreaIdx,
    is_target: impl Fn(AreaIdx) -> bool,
) -> Option<(AreaIdx, Vec<AreaIdx>)> {
    search(city, blocked, from, is_target, |_| 0, usize::MAX)
}

/// The `k` targets nearest to `from` along passable paths, nearest first, with their path
/// lengths (mm): one Dijkstra that stops at the k-th target, for choosers that weigh a few
/// candidates. Targets behind blocked areas are reached but not passed, as in [`nearest`].
pub fn nearest_k(
    city: &City,
    blocked: &[bool],
    from: AreaIdx,
    k: usize,
    is_target: impl Fn(AreaIdx) -> bool,
) -> Vec<(AreaIdx, u64)> {
    let mut found = Vec::new();
    if k > 0 {
        explore(
            city,
            blocked,
            from,
            |_| 0,
            usize::MAX,
            |at, cost, _| {
                if is_target(at) {
                    found.push((at, cost));
                }
                (found.len() >= k).then_some(())
            },
        );
    }
    found
}

fn search(
    city: &City,
    blocked: &[bool],
    from: AreaIdx,
    is_target: impl Fn(AreaIdx) -> bool,
    estimate: impl Fn(AreaIdx) -> u64,
    budget: usize,
) -> Option<(AreaIdx, Vec<AreaIdx>)> {
    explore(city, blocked, from, estimate, budget, |at, _, s| {
        if !is_target(at) {
            return None;
        }
        let mut path = Vec::new();
        let mut step = at.0;
        while step != from.0 {
            path.push(AreaIdx(step));
            step = s.get(step as usize).map_or(from.0, |(_, came)| came);
        }
        path.reverse();
        Some((at, path))
    })
}

/// A* from `from` (Dijkstra with a zero estimate), calling `settle` on every area in the
/// order of its path length until it gives an answer, or `budget` areas were settled, or
/// everything reachable was.
fn explore<R>(
    city: &City,
    blocked: &[bool],
    from: AreaIdx,
    estimate: impl Fn(AreaIdx) -> u64,
    mut budget: usize,
    mut settle: impl FnMut(AreaIdx, u64, &Scratch) -> Option<R>,
) -> Option<R> {
    SCRATCH.with(|scratch| {
        let mut s = scratch.borrow_mut();
        let s = s.start(city.map.areas().len());
        let mut open = BinaryHeap::new();
        s.set(from.index(), 0, u32::MAX);
        open.push(Reverse((estimate(from), 0u64, from.0)));
        while let Some(Reverse((_, cost, a))) = open.pop() {
            let at = AreaIdx(a);
            if s.get(at.index()).is_some_and(|(c, _)| cost > c) {
                continue;
            }
            budget = budget.checked_sub(1)?;
            if let Some(answer) = settle(at, cost, s) {
                return Some(answer);
            }
            if at != from && blocked[at.index()] {
                continue;
            }
            for (b, length) in city.links(at) {
                let c = cost + u64::from(length.max(1));
                if s.get(b.index()).is_none_or(|(old, _)| c < old) {
                    s.set(b.index(), c, a);
                    open.push(Reverse((c + estimate(b), c, b.0)));
                }
            }
        }
        None
    })
}

thread_local! {
    /// Reused between searches, so a short search costs what it explores, not the city's size.
    static SCRATCH: std::cell::RefCell<Scratch> = Default::default();
}

/// Costs and predecessors by area, valid where their stamp is the current search's.
#[derive(Default)]
struct Scratch {
    best: Vec<(u64, u32)>,
    stamp: Vec<u32>,
    search: u32,
}

impl Scratch {
    fn start(&mut self, areas: usize) -> &mut Scratch {
        if self.stamp.len() < areas {
            self.stamp.resize(areas, 0);
            self.best.resize(areas, (0, 0));
        }
        self.search = self.search.wrapping_add(1);
        if self.search == 0 {
            // After 2³² searches every stamp might look current: start the stamps again.
            self.stamp.iter_mut().for_each(|s| *s = 0);
            self.search = 1;
        }
        self
    }

    fn get(&self, i: usize) -> Option<(u64, u32)> {
        (self.stamp[i] == self.search).then(|| self.best[i])
    }

    fn set(&mut self, i: usize, cost: u64, came_from: u32) {
        self.stamp[i] = self.search;
        self.best[i] = (cost, came_from);
    }
}

/// For every area, the nearest of a set of targets along passable paths, found at once for
/// all areas (Dijkstra from the targets outwards): what a policy that sends many agents to
/// the nearest job needs, for the cost of one search.
#[derive(Debug, Clone)]
pub struct Field {
    distance: Vec<u64>,
    target: Vec<u32>,
}

impl Field {
    pub fn new(city: &City, blocked: &[bool], targets: &[AreaIdx]) -> Field {
        let n = city.map.areas().len();
        let mut distance = vec![u64::MAX; n];
        let mut target = vec![u32::MAX; n];
        let mut open = BinaryHeap::new();
        for &t in targets {
            if distance[t.index()] != 0 {
                distance[t.index()] = 0;
                target[t.index()] = t.0;
                open.push(Reverse((0u64, t.0)));
            }
        }
        while let Some(Reverse((cost, a))) = open.pop() {
            let at = AreaIdx(a);
            if cost > distance[at.index()] {
                continue;
            }
            // An agent walks through every area of its path but the target and its own: a
            // blocked area is reached (an agent there can still leave) but not crossed.
            if cost > 0 && blocked[at.index()] {
                continue;
            }
            for (b, length) in city.links(at) {
                let c = cost + u64::from(length.max(1));
                if c < distance[b.index()] {
                    distance[b.index()] = c;
                    target[b.index()] = target[at.index()];
                    open.push(Reverse((c, b.0)));
                }
            }
        }
        Field { distance, target }
    }

    /// The target nearest to `from` and the path length to it, mm.
    pub fn nearest(&self, from: AreaIdx) -> Option<(AreaIdx, u64)> {
        let t = *self.target.get(from.index())?;
        (t != u32::MAX).then(|| (AreaIdx(t), self.distance[from.index()]))
    }
}

/// The path's length, mm, starting at `from`.
pub fn length(city: &City, from: AreaIdx, path: &[AreaIdx]) -> u64 {
    let mut at = from;
    let mut total = 0;
    for &next in path {
        total += city.links(at).find(|&(b, _)| b == next).map_or(0, |(_, l)| u64::from(l));
        at = next;
    }
    total
}

/// The roads as the command centre knows them, kept between searches: the areas known blocked
/// (`CentreWorld::blocked_roads` as flags) and who reaches what along the rest.
#[derive(Debug, Clone, Copy)]
pub struct KnownRoads<'a> {
    pub blocked: &'a [bool],
    pub reach: &'a Reach,
}

/// Which areas can reach which along passable paths, for the cost of one pass over the city:
/// the components of the graph of areas not blocked. A blocked area is entered, never
/// crossed, so it is reached from every component beside it, and an agent standing on one
/// can leave it into any of them. Exactly the reach of the searches above.
#[derive(Debug, Clone)]
pub struct Reach {
    /// Per area, the range of `components` touching it.
    spans: Vec<(u32, u32)>,
    components: Vec<u32>,
    count: u32,
}

const NONE: u32 = u32::MAX;

impl Reach {
    pub fn new(city: &City, blocked: &[bool]) -> Reach {
        let n = city.map.areas().len();
        let mut component = vec![NONE; n];
        let mut next = 0;
        let mut stack = Vec::new();
        for start in 0..n {
            if blocked[start] || component[start] != NONE {
                continue;
            }
            component[start] = next;
            stack.push(AreaIdx(start as u32));
            while let Some(at) = stack.pop() {
                for (b, _) in city.links(at) {
                    if !blocked[b.index()] && component[b.index()] == NONE {
                        component[b.index()] = next;
                        stack.push(b);
                    }
                }
            }
            next += 1;
        }
        let mut spans = Vec::with_capacity(n);
        let mut components = Vec::with_capacity(n);
        for (a, &c) in component.iter().enumerate() {
            let start = components.len();
            if c != NONE {
                components.push(c);
            } else {
                for b in city.map.neighbours(AreaIdx(a as u32)) {
                    let c = component[b.index()];
                    if c != NONE && !components[start..].contains(&c) {
                        components.push(c);
                    }
                }
            }
            spans.push((start as u32, components.len() as u32));
        }
        Reach { spans, components, count: next }
    }

    /// The components touching an area: its own, or for a blocked area those of its neighbours.
    /// An agent there walks into them, and an agent in them reaches it.
    pub fn components(&self, area: AreaIdx) -> &[u32] {
        let (a, b) = self.spans[area.index()];
        &self.components[a as usize..b as usize]
    }

    /// How many components there are (they are numbered from 0).
    pub fn count(&self) -> usize {
        self.count as usize
    }

    /// Whether an agent at `from` reaches `to`.
    pub fn reaches(&self, from: AreaIdx, to: AreaIdx) -> bool {
        let b = self.components(to);
        from == to || self.components(from).iter().any(|c| b.contains(c))
    }
}
