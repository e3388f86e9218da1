//! Shortest paths over the passable graph, for moving agents, never walking through a road
//! that debris blocks (it may be the destination: a police force walks up to the debris it
//! clears). Searches keep their state in hash maps, so their cost follows the part of the city
//! they explore, not its size: a city of 100,000 buildings costs a short trip no more than a
//! small one.

use super::city::{distance, City};
use crate::map::AreaIdx;
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};

/// The areas after `from` up to `to`, shortest first (A* with the straight-line distance as
/// its estimate); `None` when `to` cannot be reached. `blocked` flags the areas that cannot be
/// walked through.
pub fn path(city: &City, blocked: &[bool], from: AreaIdx, to: AreaIdx) -> Option<Vec<AreaIdx>> {
    let goal = city.position(to);
    search(city, blocked, from, |a| a == to, |a| distance(city.position(a), goal) as u64).map(|(_, p)| p)
}

/// The target nearest to `from` along passable paths (Dijkstra until the first target), and
/// the path to it.
pub fn nearest(
    city: &City,
    blocked: &[bool],
    from: AreaIdx,
    is_target: impl Fn(AreaIdx) -> bool,
) -> Option<(AreaIdx, Vec<AreaIdx>)> {
    search(city, blocked, from, is_target, |_| 0)
}

fn search(
    city: &City,
    blocked: &[bool],
    from: AreaIdx,
    is_target: impl Fn(AreaIdx) -> bool,
    estimate: impl Fn(AreaIdx) -> u64,
) -> Option<(AreaIdx, Vec<AreaIdx>)> {
    // Best cost found so far and the area it came from.
    let mut best: HashMap<u32, (u64, u32)> = HashMap::new();
    let mut open = BinaryHeap::new();
    best.insert(from.0, (0, u32::MAX));
    open.push(Reverse((estimate(from), 0u64, from.0)));
    while let Some(Reverse((_, cost, a))) = open.pop() {
        let at = AreaIdx(a);
        if best.get(&a).is_some_and(|&(c, _)| cost > c) {
            continue;
        }
        if is_target(at) {
            let mut path = Vec::new();
            let mut step = a;
            while step != from.0 {
                path.push(AreaIdx(step));
                step = best[&step].1;
            }
            path.reverse();
            return Some((at, path));
        }
        if at != from && blocked[at.index()] {
            continue;
        }
        for (b, length) in city.links(at) {
            let c = cost + u64::from(length.max(1));
            if best.get(&b.0).is_none_or(|&(old, _)| c < old) {
                best.insert(b.0, (c, a));
                open.push(Reverse((c + estimate(b), c, b.0)));
            }
        }
    }
    None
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
