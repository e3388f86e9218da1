//! Puts the buildings and the road pieces on a street plan: exactly the requested number of
//! each, as rectangles ready for [`planarize`](super::planar::planarize).
//!
//! Buildings are dealt out block by block in random order, each block built up to a random
//! density (55–100% of what fits) until all are placed; blocks left over stay empty (parks,
//! yards). Along a frontage the buildings get random widths (8–40 m), depths (8 m to the strip's
//! depth) and gaps, some gaps zero (row houses sharing a wall). A building either stands on
//! the road, its front side being its entrance, or 1–3 m back behind an entrance piece: a small
//! road (2–4 m wide) from the road to its front, as RCRS maps connect most buildings.
//! Segments are then cut into pieces of random length, at least 4 m, the cuts snapped onto
//! nearby building corners so that no sliver edges appear. Floors and materials follow the
//! footprint and the distance to the middle of the city ("downtown" is taller).

use super::layout::{
    between, stream, Allocation, Cm, Frontage, Plan, END_MARGIN, M, MAX_FRONTAGE, MAX_SETBACK, MIN_DEPTH, MIN_FRONTAGE,
    MIN_PIECE,
};
use super::planar::{Rect, Side};
use splitmix::SplitMix64;

/// What a road rectangle is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum RoadKind {
    Intersection,
    /// A piece of a segment.
    Piece,
    /// The small road in front of one building.
    Entrance,
}

#[derive(Debug, Clone, Copy)]
pub(crate) struct Lot {
    pub rect: Rect,
    pub front: Side,
    pub floors: u32,
    pub code: u32,
}

/// Every rectangle of the city.
#[derive(Debug, Default)]
pub(crate) struct Placed {
    pub buildings: Vec<Lot>,
    pub roads: Vec<(Rect, RoadKind)>,
}

/// Places exactly `buildings` buildings and the roads of `allocation` on `plan`, whose
/// capacity and split capacity the allocation must respect (see `Totals::allocate`).
pub(crate) fn place(plan: &Plan, seed: u64, buildings: u64, allocation: Allocation, max_floor: u32) -> Placed {
    let mut rng = stream(seed, &[3]);
    let counts = deal(plan, &mut rng, buildings);

    let mut placed = Placed::default();
    placed.buildings.reserve(buildings as usize);
    placed
        .roads
        .reserve(plan.intersections.len() + plan.segments.len() + (allocation.entrances + allocation.splits) as usize);
    placed.roads.extend(plan.intersections.iter().map(|&r| (r, RoadKind::Intersection)));
    // Where buildings and entrances touch each segment, for snapping the cuts.
    let mut contacts: Vec<Vec<Cm>> = vec![Vec::new(); plan.segments.len()];
    let mut entrances = Vec::with_capacity(allocation.entrances as usize);
    let (mut to_place, mut with_entrance) = (buildings, allocation.entrances);
    let e = plan.extent;
    let centre = ((e.x0 + e.x1) / 2, (e.y0 + e.y1) / 2);
    let radius = ((e.x1 - e.x0).max(e.y1 - e.y0) / 2).max(1);
    for (f, &count) in plan.frontages.iter().zip(&counts) {
        for (a, b) in spread(f, &mut rng, count) {
            // Selection sampling: exactly `allocation.entrances` of the buildings get one.
            let entrance = rng.below(to_place) < with_entrance;
            to_place -= 1;
            let depth = (MIN_DEPTH).max((f.depth - MAX_SETBACK) * between(&mut rng, 50, 100) / 100);
            let setback = if entrance {
                with_entrance -= 1;
                let setback = between(&mut rng, M, MAX_SETBACK);
                let width = between(&mut rng, 2 * M, (4 * M).min(b - a - 2 * M));
                let at = between(&mut rng, a + M, b - M - width);
                entrances.push(local(f, at, at + width, 0, setback));
                contacts[f.segment as usize].extend([at, at + width]);
                setback
            } else {
                contacts[f.segment as usize].extend([a, b]);
                0
            };
            let rect = local(f, a, b, setback, setback + depth);
            let (x, y) = ((rect.x0 + rect.x1) / 2, (rect.y0 + rect.y1) / 2);
            let far = ((x - centre.0).abs().max((y - centre.1).abs()) * 100 / radius).min(100);
            let floors = floors(&mut rng, max_floor, 100 - far, (b - a) * depth);
            let code = material(&mut rng, floors);
            placed.buildings.push(Lot { rect, front: f.front, floors, code });
        }
    }
    debug_assert_eq!((to_place, with_entrance), (0, 0));

    let splits = split_counts(plan, &mut rng, allocation.splits);
    for ((segment, cuts), near) in plan.segments.iter().zip(splits).zip(&mut contacts) {
        near.sort_unstable();
        let (lo, hi) = segment.span();
        let mut from = lo;
        for to in cut(&mut rng, lo, hi, cuts + 1, near) {
            let rect = if segment.horizontal {
                Rect { x0: from, x1: to, ..segment.rect }
            } else {
                Rect { y0: from, y1: to, ..segment.rect }
            };
            placed.roads.push((rect, RoadKind::Piece));
            from = to;
        }
    }
    placed.roads.extend(entrances.into_iter().map(|r| (r, RoadKind::Entrance)));
    placed
}

/// The rectangle `u0..u1` along the frontage and `v0..v1` away from its road.
fn local(f: &Frontage, u0: Cm, u1: Cm, v0: Cm, v1: Cm) -> Rect {
    match f.front {
        Side::Bottom => Rect { x0: u0, x1: u1, y0: f.line + v0, y1: f.line + v1 },
        Side::Top => Rect { x0: u0, x1: u1, y0: f.line - v1, y1: f.line - v0 },
        Side::Left => Rect { x0: f.line + v0, x1: f.line + v1, y0: u0, y1: u1 },
        Side::Right => Rect { x0: f.line - v1, x1: f.line - v0, y0: u0, y1: u1 },
    }
}

/// How many buildings each frontage gets.
fn deal(plan: &Plan, rng: &mut SplitMix64, buildings: u64) -> Vec<u64> {
    // The frontages of each unit, as a compressed list.
    let units = plan.units as usize;
    let mut offsets = vec![0usize; units + 1];
    for f in &plan.frontages {
        offsets[f.unit as usize + 1] += 1;
    }
    for u in 0..units {
        offsets[u + 1] += offsets[u];
    }
    let mut fill = offsets.clone();
    let mut members = vec![0u32; plan.frontages.len()];
    for (i, f) in plan.frontages.iter().enumerate() {
        members[fill[f.unit as usize]] = i as u32;
        fill[f.unit as usize] += 1;
    }
    let mut order: Vec<u32> = (0..units as u32).collect();
    for k in (1..order.len()).rev() {
        order.swap(k, rng.below(k as u64 + 1) as usize);
    }

    let mut counts = vec![0u64; plan.frontages.len()];
    let mut left = buildings;
    // First each unit to its own density, then, if buildings remain, everything to the full.
    for pass in 0..2 {
        for &u in &order {
            let density = between(rng, 55, 100) as u64;
            for &f in &members[offsets[u as usize]..offsets[u as usize + 1]] {
                let capacity = plan.frontages[f as usize].capacity();
                let want = if pass == 0 { (capacity * density + 50) / 100 } else { capacity };
                let add = want.saturating_sub(counts[f as usize]).min(left);
                counts[f as usize] += add;
                left -= add;
            }
        }
    }
    debug_assert_eq!(left, 0, "more buildings than the plan holds");
    counts
}

/// The `count` buildings of a frontage as intervals `(a, b)` along the road, in order.
fn spread(f: &Frontage, rng: &mut SplitMix64, count: u64) -> Vec<(Cm, Cm)> {
    if count == 0 {
        return Vec::new();
    }
    let n = count as Cm;
    let room = f.hi - f.lo - 2 * END_MARGIN;
    // At least the minimum frontage each, since `count` is within the capacity.
    let mean = (room / n).min(MAX_FRONTAGE);
    let widths: Vec<Cm> = (0..n).map(|_| MIN_FRONTAGE.max(mean * between(rng, 55, 100) / 100)).collect();
    let spare = room - widths.iter().sum::<Cm>();
    // Gap weights: the two ends and, between buildings, either nothing (a shared wall) or some.
    let weights: Vec<Cm> =
        (0..=n).map(|i| if i > 0 && i < n && rng.below(100) < 35 { 0 } else { between(rng, 20, 100) }).collect();
    let total: Cm = weights.iter().sum();
    let mut intervals = Vec::with_capacity(count as usize);
    let (mut at, mut weight_so_far, mut gap_so_far) = (f.lo + END_MARGIN, 0, 0);
    for (i, &w) in widths.iter().enumerate() {
        weight_so_far += weights[i];
        let gap = spare * weight_so_far / total;
        at += gap - gap_so_far;
        gap_so_far = gap;
        intervals.push((at, at + w));
        at += w;
    }
    intervals
}

/// Floors: each further floor with a chance that grows towards the middle (`central` 0..=100)
/// and with the footprint (cm²).
fn floors(rng: &mut SplitMix64, max_floor: u32, central: Cm, footprint: Cm) -> u32 {
    let big = if footprint > 400 * M * M { 10 } else { 0 };
    let chance = (25 + central * 35 / 100 + big) as u64;
    let mut floors = 1;
    while floors < max_floor && rng.below(100) < chance {
        floors += 1;
    }
    floors
}

/// Building code (0 wood, 1 steel, 2 concrete): taller buildings are rarely wooden.
fn material(rng: &mut SplitMix64, floors: u32) -> u32 {
    let weights: [u32; 3] = match floors {
        1 => [80, 15, 5],
        2 => [55, 30, 15],
        _ => [10, 35, 55],
    };
    rng.weighted(&weights).unwrap_or(0) as u32
}

/// The cuts of each segment: proportional to its length, within its own limit.
fn split_counts(plan: &Plan, rng: &mut SplitMix64, splits: u64) -> Vec<u64> {
    let caps: Vec<u64> = plan.segments.iter().map(|s| s.max_pieces() - 1).collect();
    let total: u128 = plan.segments.iter().map(|s| s.length() as u128).sum();
    let mut counts: Vec<u64> = plan
        .segments
        .iter()
        .zip(&caps)
        .map(|(s, &cap)| ((u128::from(splits) * s.length() as u128 / total.max(1)) as u64).min(cap))
        .collect();
    let mut left = splits - counts.iter().sum::<u64>();
    // The rounding remainder, one each round the segments from a random start.
    let n = counts.len();
    let mut i = rng.below(n as u64) as usize;
    let mut idle = 0;
    while left > 0 && idle < n {
        if counts[i] < caps[i] {
            counts[i] += 1;
            left -= 1;
            idle = 0;
        } else {
            idle += 1;
        }
        i = (i + 1) % n;
    }
    debug_assert_eq!(left, 0, "more cuts than the segments allow");
    counts
}

/// The ends of `pieces` pieces from `lo` to `hi`, each at least `MIN_PIECE` before snapping;
/// a cut within 1 m of a contact point (sorted) moves onto it.
fn cut(rng: &mut SplitMix64, lo: Cm, hi: Cm, pieces: u64, near: &[Cm]) -> Vec<Cm> {
    let n = pieces as Cm;
    let spare = hi - lo - n * MIN_PIECE;
    let weights: Vec<Cm> = (0..n).map(|_| between(rng, 60, 140)).collect();
    let total: Cm = weights.iter().sum();
    let mut ends = Vec::with_capacity(pieces as usize);
    let mut so_far = 0;
    for (i, &w) in weights.iter().enumerate() {
        so_far += w;
        let mut at = lo + (i as Cm + 1) * MIN_PIECE + spare * so_far / total;
        if i + 1 < n as usize {
            let k = near.partition_point(|&c| c < at);
            let closest = [k.checked_sub(1), Some(k)]
                .into_iter()
                .flatten()
                .filter_map(|k| near.get(k))
                .min_by_key(|&&c| (c - at).abs());
            if let Some(&c) = closest {
                if (c - at).abs() < M {
                    at = c;
                }
            }
        } else {
            at = hi;
        }
        ends.push(at);
    }
    ends
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pieces_are_long_enough_and_snap() {
        let mut rng = SplitMix64::new(5);
        for pieces in 1..20 {
            let ends = cut(&mut rng, 1000, 1000 + 8000, pieces, &[1450, 5020]);
            assert_eq!(ends.len() as u64, pieces);
            assert_eq!(*ends.last().unwrap(), 9000);
            let mut from = 1000;
            for &to in &ends {
                assert!(to - from >= MIN_PIECE - 2 * M, "{ends:?}");
                from = to;
            }
        }
        let ends = cut(&mut SplitMix64::new(1), 0, 1000, 2, &[470]);
        assert_eq!(ends, vec![470, 1000]);
    }

    #[test]
    fn buildings_spread_within_the_frontage() {
        let f = Frontage { segment: 0, front: Side::Bottom, line: 0, lo: 0, hi: 10_000, depth: 2000, unit: 0 };
        let mut rng = SplitMix64::new(9);
        for count in 0..=f.capacity() {
            let spots = spread(&f, &mut rng, count);
            assert_eq!(spots.len() as u64, count);
            let mut at = END_MARGIN;
            for &(a, b) in &spots {
                assert!(a >= at && b - a >= MIN_FRONTAGE && b - a <= MAX_FRONTAGE, "{spots:?}");
                at = b;
            }
            assert!(at <= 10_000 - END_MARGIN);
        }
    }
}
