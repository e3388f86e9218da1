//! Shortest paths over the passable graph, for moving agents: A* from area to area with the
//! straight-line distance as its estimate, never walking through a road with debris left (it
//! may be the destination: a police force walks up to the debris it clears).

use super::city::{distance, City};
use crate::map::AreaIdx;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// The areas after `from` up to `to`, shortest first; `None` when `to` cannot be reached.
/// `blocked` flags the areas that cannot be walked through.
pub fn path(city: &City, blocked: &[bool], from: AreaIdx, to: AreaIdx) -> Option<Vec<AreaIdx>> {
    if from == to {
        return Some(Vec::new());
    }
    let n = city.map.areas().len();
    let goal = city.position(to);
    let estimate = |a: AreaIdx| distance(city.position(a), goal) as u64;
    let mut best = vec![u64::MAX; n];
    let mut came_from = vec![u32::MAX; n];
    let mut open = BinaryHeap::new();
    best[from.index()] = 0;
    open.push(Reverse((estimate(from), 0u64, from.0)));
    while let Some(Reverse((_, cost, a))) = open.pop() {
        let a = AreaIdx(a);
        if a == to {
            let mut out = Vec::new();
            let mut at = to;
            while at != from {
                out.push(at);
                at = AreaIdx(came_from[at.index()]);
            }
            out.reverse();
            return Some(out);
        }
        if cost > best[a.index()] || (a != from && blocked[a.index()]) {
            continue;
        }
        for (b, length) in city.links(a) {
            let c = cost + u64::from(length.max(1));
            if c < best[b.index()] {
                best[b.index()] = c;
                came_from[b.index()] = a.0;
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
