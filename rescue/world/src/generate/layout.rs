//! The street plan of a generated city, before any building stands, and the choice of plan for
//! the requested counts.
//!
//! A plan is a grid of `nx × ny` blocks: vertical and horizontal road lines (3–8 m wide, one in
//! four an arterial of 6.5–8 m) at jittered spacing around a block size; an intersection
//! square where two lines cross and a road segment between neighbouring intersections. A few
//! segments outside a random spanning tree of the intersections are left out, which gives
//! T-junctions, dead ends and merged blocks while keeping every intersection connected.
//! Buildings will stand along *frontages*: one strip on each side of every segment, inside the
//! block (whose corners belong to the horizontal strips) or, on the edge of the map, outside it.
//! For very few roads the plan is a single straight street instead.
//!
//! The counts decide the plan. A plan offers a fixed number of roads (`base`: intersections
//! and segments), room for at most `capacity` buildings, and two ways to add roads one at a
//! time: an entrance piece in front of a building (at most one per building) and cutting a
//! segment into more pieces (none shorter than 4 m). So `base ≤ R ≤ base + B + split_capacity`
//! and `B ≤ capacity` make a plan feasible. Among several block sizes and grid sizes, the one
//! chosen is feasible and closest to a city that looks right: road pieces about 12 m long,
//! blocks about three-quarters built up, blocks about 80 m across. All lengths are integer
//! centimetres, so shared coordinates are exactly equal.

pub(crate) use super::planar::Cm;
use super::planar::{Rect, Side};
use splitmix::SplitMix64;

/// One metre.
pub(crate) const M: Cm = 100;

/// A building's side along the road, and its depth, at least (the size of a small house).
pub(crate) const MIN_FRONTAGE: Cm = 8 * M;
pub(crate) const MAX_FRONTAGE: Cm = 40 * M;
pub(crate) const MIN_DEPTH: Cm = 8 * M;
/// The deepest entrance piece: a building with an entrance stands this far back at most.
pub(crate) const MAX_SETBACK: Cm = 3 * M;
/// Free space at each end of a frontage, so that buildings keep off the crossing roads.
pub(crate) const END_MARGIN: Cm = M;
/// The shortest road piece a segment is cut into.
pub(crate) const MIN_PIECE: Cm = 4 * M;
/// The longest piece of the single-street plan.
const STREET_MAX_PIECE: Cm = 150 * M;
/// Depth of the frontages outside the grid, and the deepest strip inside a block.
const OUTER_DEPTH: Cm = 30 * M;
const MAX_STRIP_DEPTH: Cm = 40 * M;
/// Mean block sizes tried, small to large.
const BLOCK_SIZES: [Cm; 7] = [40 * M, 55 * M, 70 * M, 85 * M, 100 * M, 130 * M, 170 * M];
/// Percentage of the segments outside the spanning tree that are left out.
const DROP_PERCENT: u64 = 7;
/// The largest grid side tried (about 25 million blocks: beyond any supported count).
const MAX_GRID: u32 = 5000;

/// A road segment: a rectangle between two intersections, or the whole single street.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Segment {
    pub rect: Rect,
    pub horizontal: bool,
}

impl Segment {
    /// The extent along the road.
    pub fn span(&self) -> (Cm, Cm) {
        if self.horizontal {
            (self.rect.x0, self.rect.x1)
        } else {
            (self.rect.y0, self.rect.y1)
        }
    }

    pub fn length(&self) -> Cm {
        let (a, b) = self.span();
        b - a
    }

    /// The most pieces it may be cut into.
    pub fn max_pieces(&self) -> u64 {
        (self.length() / MIN_PIECE).max(1) as u64
    }
}

/// A strip beside one side of a segment where buildings stand with their `front` side on the
/// road side `line`, between `lo` and `hi` along the road, at most `depth` deep.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Frontage {
    pub segment: u32,
    pub front: Side,
    pub line: Cm,
    pub lo: Cm,
    pub hi: Cm,
    pub depth: Cm,
    /// The block (or outside strip) it belongs to: buildings are dealt out unit by unit.
    pub unit: u32,
}

impl Frontage {
    /// How many buildings fit: the minimum frontage each, margins at both ends, and room for
    /// the minimum depth behind the deepest entrance.
    pub fn capacity(&self) -> u64 {
        if self.depth < MIN_DEPTH + MAX_SETBACK {
            return 0;
        }
        ((self.hi - self.lo - 2 * END_MARGIN).max(0) / MIN_FRONTAGE) as u64
    }
}

/// What kind of plan, for the summary.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Shape {
    Grid { nx: u32, ny: u32, block: Cm },
    Street { length: Cm },
}

/// A street plan.
#[derive(Debug, Clone)]
pub(crate) struct Plan {
    pub shape: Shape,
    pub intersections: Vec<Rect>,
    pub segments: Vec<Segment>,
    pub frontages: Vec<Frontage>,
    pub units: u32,
    /// Cuts the plan needs in any case (the single street's pieces are at most 150 m).
    pub min_splits: u64,
    /// The built-up extent, for "downtown" (taller buildings near the middle).
    pub extent: Rect,
}

/// The numbers that decide whether a plan fits the counts.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Totals {
    pub base: u64,
    pub split_capacity: u64,
    pub capacity: u64,
    pub length: Cm,
    pub segments: u64,
    pub min_splits: u64,
}

/// How the roads beyond the base are made: `entrances` pieces and `splits` cuts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Allocation {
    pub entrances: u64,
    pub splits: u64,
}

impl Totals {
    /// The entrances and cuts that give exactly `roads` roads with `buildings` buildings, if
    /// the plan allows: entrances first (as in RCRS maps, where most buildings have one), then
    /// cuts.
    pub fn allocate(&self, buildings: u64, roads: u64) -> Option<Allocation> {
        if buildings > self.capacity || roads < self.base {
            return None;
        }
        let extra = roads - self.base;
        let splits = self.min_splits.max(extra.saturating_sub(buildings));
        if splits > extra || splits > self.split_capacity {
            return None;
        }
        Some(Allocation { entrances: extra - splits, splits })
    }

    /// The mean road piece (m) and the built-up share of the plan for the counts.
    fn look(&self, buildings: u64, roads: u64) -> Option<(f64, f64)> {
        let a = self.allocate(buildings, roads)?;
        let piece = self.length as f64 / (self.segments + a.splits) as f64 / M as f64;
        let fill = if buildings == 0 { 0.0 } else { buildings as f64 / self.capacity as f64 };
        Some((piece, fill))
    }

    /// How far from a good-looking city the plan would be (lower is better): road pieces far
    /// from 12 m, blocks far from three-quarters built up, blocks far from 80 m.
    fn score(&self, buildings: u64, roads: u64, block: Cm) -> Option<f64> {
        let (piece, fill) = self.look(buildings, roads)?;
        let ratio = |x: f64, y: f64| if x > y { x / y } else { y / x };
        let mut score = ratio(piece.max(0.01), TARGET_PIECE_M);
        if buildings > 0 {
            // Capped: a handful of buildings in a city of many roads is sparse whatever the grid.
            score += 1.5 * ratio(fill, TARGET_FILL).min(3.0);
        }
        Some(score + 0.5 * ratio(block as f64 / M as f64, 80.0))
    }

    /// Whether a larger grid can only look worse: its pieces are already long enough and its
    /// blocks already sparse enough, and a larger grid lengthens the one and thins the other.
    fn settled(&self, buildings: u64, roads: u64) -> bool {
        self.look(buildings, roads).is_some_and(|(piece, fill)| piece >= TARGET_PIECE_M && fill <= TARGET_FILL)
    }
}

/// The mean road piece and built-up share that look like a city.
const TARGET_PIECE_M: f64 = 12.0;
const TARGET_FILL: f64 = 0.75;

impl Plan {
    pub fn totals(&self) -> Totals {
        Totals {
            base: (self.intersections.len() + self.segments.len()) as u64,
            split_capacity: self.segments.iter().map(|s| s.max_pieces() - 1).sum(),
            capacity: self.frontages.iter().map(Frontage::capacity).sum(),
            length: self.segments.iter().map(Segment::length).sum(),
            segments: self.segments.len() as u64,
            min_splits: self.min_splits,
        }
    }
}

/// A generator for one purpose, fixed by the seed and the purpose's numbers, so that a plan
/// is the same however many others were tried before it.
pub(crate) fn stream(seed: u64, purpose: &[u64]) -> SplitMix64 {
    let mut rng = SplitMix64::new(seed);
    for &p in purpose {
        let mixed = rng.next_u64() ^ p.wrapping_mul(splitmix::GOLDEN_GAMMA);
        rng = SplitMix64::new(mixed);
    }
    rng
}

/// A uniform integer in `lo..=hi` (`lo` when `hi < lo`).
pub(crate) fn between(rng: &mut SplitMix64, lo: i64, hi: i64) -> i64 {
    if hi <= lo {
        return lo;
    }
    lo + rng.below((hi - lo) as u64 + 1) as i64
}

/// Road lines along one axis: line `i` covers `lo[i]..hi[i]`, block `i` lies between `hi[i]`
/// and `lo[i + 1]`.
struct Axis {
    lo: Vec<Cm>,
    hi: Vec<Cm>,
}

impl Axis {
    fn new(rng: &mut SplitMix64, blocks: u32, block: Cm) -> Axis {
        let mut pos = OUTER_DEPTH + 10 * M;
        let (mut lo, mut hi) = (Vec::new(), Vec::new());
        for i in 0..=blocks {
            let width = if rng.below(4) == 0 { between(rng, 650, 800) } else { between(rng, 300, 600) };
            lo.push(pos);
            pos += width;
            hi.push(pos);
            if i < blocks {
                pos += block * between(rng, 70, 130) / 100;
            }
        }
        Axis { lo, hi }
    }

    /// Depth of the strips along the two sides of block `i` that cross this axis: less than
    /// half the block, so strips facing each other never meet.
    fn strip_depth(&self, i: usize) -> Cm {
        ((self.lo[i + 1] - self.hi[i]) / 2 - M / 2).min(MAX_STRIP_DEPTH)
    }

    /// Depth of the horizontal strips of block row `i`, which own the block's corners: about a
    /// third of the block, so that the vertical sides keep room for buildings of their own.
    fn corner_depth(&self, i: usize) -> Cm {
        let height = self.lo[i + 1] - self.hi[i];
        (height * 32 / 100).max(MIN_DEPTH + MAX_SETBACK).min(self.strip_depth(i))
    }
}

/// Union-find over intersections, for the spanning tree.
fn root(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let up = parent[parent[x as usize] as usize];
        parent[x as usize] = up;
        x = up;
    }
    x
}

/// A street segment of the grid: horizontal `(i, j)` joins intersections `(i, j)` and
/// `(i + 1, j)`; vertical `(i, j)` joins `(i, j)` and `(i, j + 1)`.
#[derive(Clone, Copy)]
struct GridSegment {
    horizontal: bool,
    i: usize,
    j: usize,
}

/// The grid plan of `nx × ny` blocks of about `block`.
pub(crate) fn grid(seed: u64, block: Cm, nx: u32, ny: u32) -> Plan {
    let mut rng = stream(seed, &[1, block as u64, u64::from(nx), u64::from(ny)]);
    let xs = Axis::new(&mut rng, nx, block);
    let ys = Axis::new(&mut rng, ny, block);
    let (nx, ny) = (nx as usize, ny as usize);
    let candidates = grid_segments(nx, ny);
    let keep = streets_kept(&mut rng, &candidates, nx, ny);
    let (cx, cy) = (nx + 1, ny + 1);
    let mut intersections = Vec::with_capacity(cx * cy);
    for j in 0..cy {
        for i in 0..cx {
            intersections.push(Rect { x0: xs.lo[i], y0: ys.lo[j], x1: xs.hi[i], y1: ys.hi[j] });
        }
    }
    let mut fronts = Fronts { list: Vec::new(), outer: (nx * ny) as u32, segment: 0 };
    let mut segments = Vec::new();
    for (k, &c) in candidates.iter().enumerate() {
        if keep[k] {
            let segment = segments.len() as u32;
            segments.push(fronts.segment(segment, c, &xs, &ys, nx, ny));
        }
    }
    let extent = Rect { x0: xs.lo[0], y0: ys.lo[0], x1: xs.hi[nx], y1: ys.hi[ny] };
    Plan {
        shape: Shape::Grid { nx: nx as u32, ny: ny as u32, block },
        intersections,
        segments,
        frontages: fronts.list,
        units: fronts.outer,
        min_splits: 0,
        extent,
    }
}

/// Every street segment a grid of `nx × ny` blocks could have: the horizontal ones row by
/// row, then the vertical ones column by column.
fn grid_segments(nx: usize, ny: usize) -> Vec<GridSegment> {
    let (cx, cy) = (nx + 1, ny + 1);
    let mut candidates = Vec::with_capacity(nx * cy + cx * ny);
    for j in 0..cy {
        for i in 0..nx {
            candidates.push(GridSegment { horizontal: true, i, j });
        }
    }
    for i in 0..cx {
        for j in 0..ny {
            candidates.push(GridSegment { horizontal: false, i, j });
        }
    }
    candidates
}

/// Which segments stay streets: in a random order, every segment that joins two parts of the
/// network (a spanning tree, so the city is connected), and of the others all but
/// [`DROP_PERCENT`] percent.
fn streets_kept(rng: &mut SplitMix64, candidates: &[GridSegment], nx: usize, ny: usize) -> Vec<bool> {
    let (cx, cy) = (nx + 1, ny + 1);
    let vertex = |i: usize, j: usize| (j * cx + i) as u32;
    let mut order: Vec<u32> = (0..candidates.len() as u32).collect();
    for k in (1..order.len()).rev() {
        order.swap(k, rng.below(k as u64 + 1) as usize);
    }
    let mut parent: Vec<u32> = (0..(cx * cy) as u32).collect();
    let mut keep = vec![true; candidates.len()];
    for &k in &order {
        let GridSegment { horizontal, i, j } = candidates[k as usize];
        let (a, b) = if horizontal { (vertex(i, j), vertex(i + 1, j)) } else { (vertex(i, j), vertex(i, j + 1)) };
        let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
        if ra != rb {
            parent[ra as usize] = rb;
        } else if rng.below(100) < DROP_PERCENT {
            keep[k as usize] = false;
        }
    }
    keep
}

/// The frontages of the grid's streets so far, and the next unit number for a stretch of the
/// outside (blocks are units `0..nx * ny`).
struct Fronts {
    list: Vec<Frontage>,
    outer: u32,
    /// The segment whose frontages are being added.
    segment: u32,
}

impl Fronts {
    /// A frontage on `front` of the current segment, facing block `block` (`None`: the
    /// outside).
    fn add(&mut self, front: Side, line: Cm, lo: Cm, hi: Cm, depth: Cm, block: Option<usize>) {
        let unit = block.map_or_else(
            || {
                self.outer += 1;
                self.outer - 1
            },
            |b| b as u32,
        );
        self.list.push(Frontage { segment: self.segment, front, line, lo, hi, depth, unit });
    }

    /// The street segment of `c`, with a frontage on each of its sides.
    fn segment(&mut self, segment: u32, c: GridSegment, xs: &Axis, ys: &Axis, nx: usize, ny: usize) -> Segment {
        let GridSegment { horizontal, i, j } = c;
        self.segment = segment;
        if horizontal {
            let rect = Rect { x0: xs.hi[i], y0: ys.lo[j], x1: xs.lo[i + 1], y1: ys.hi[j] };
            // Above: block (i, j) or the outside; below: block (i, j - 1) or the outside.
            let (depth, block) = if j < ny { (ys.corner_depth(j), Some(j * nx + i)) } else { (OUTER_DEPTH, None) };
            self.add(Side::Bottom, rect.y1, rect.x0, rect.x1, depth, block);
            let (depth, block) =
                if j > 0 { (ys.corner_depth(j - 1), Some((j - 1) * nx + i)) } else { (OUTER_DEPTH, None) };
            self.add(Side::Top, rect.y0, rect.x0, rect.x1, depth, block);
            Segment { rect, horizontal }
        } else {
            let rect = Rect { x0: xs.lo[i], y0: ys.hi[j], x1: xs.hi[i], y1: ys.lo[j + 1] };
            // Inside a block the corners belong to the horizontal strips.
            let corner = ys.corner_depth(j);
            if i < nx {
                let depth = xs.strip_depth(i);
                self.add(Side::Left, rect.x1, rect.y0 + corner, rect.y1 - corner, depth, Some(j * nx + i));
            } else {
                self.add(Side::Left, rect.x1, rect.y0, rect.y1, OUTER_DEPTH, None);
            }
            if i > 0 {
                let depth = xs.strip_depth(i - 1);
                self.add(Side::Right, rect.x0, rect.y0 + corner, rect.y1 - corner, depth, Some(j * nx + i - 1));
            } else {
                self.add(Side::Right, rect.x0, rect.y0, rect.y1, OUTER_DEPTH, None);
            }
            Segment { rect, horizontal }
        }
    }
}

/// The single-street plan: one straight road `length` long with a frontage on each side.
pub(crate) fn street(seed: u64, length: Cm) -> Plan {
    let mut rng = stream(seed, &[2, length as u64]);
    let width = between(&mut rng, 300, 800);
    let (x0, y0) = (OUTER_DEPTH + 10 * M, OUTER_DEPTH + 10 * M);
    let rect = Rect { x0, y0, x1: x0 + length, y1: y0 + width };
    let frontages = vec![
        Frontage {
            segment: 0,
            front: Side::Bottom,
            line: rect.y1,
            lo: rect.x0,
            hi: rect.x1,
            depth: OUTER_DEPTH,
            unit: 0,
        },
        Frontage { segment: 0, front: Side::Top, line: rect.y0, lo: rect.x0, hi: rect.x1, depth: OUTER_DEPTH, unit: 1 },
    ];
    Plan {
        shape: Shape::Street { length },
        intersections: Vec::new(),
        segments: vec![Segment { rect, horizontal: true }],
        frontages,
        units: 2,
        min_splits: (length as u64).div_ceil(STREET_MAX_PIECE as u64) - 1,
        extent: rect,
    }
}

/// The grid side lengths of step `t` (1, 2, 3, ...): 1×1, 2×1, 2×2, 3×2, 3×3, ...
fn dims(t: u32) -> (u32, u32) {
    (t / 2 + 1, t.div_ceil(2))
}

/// The single street for the counts: long enough for the buildings at about 80% of its
/// capacity and for pieces of about 6 m, if that many pieces are needed.
fn street_for(seed: u64, buildings: u64, roads: u64) -> Plan {
    let per_side = (buildings * 10).div_ceil(16) as Cm;
    let mut length = (per_side * MIN_FRONTAGE + 2 * END_MARGIN).max(20 * M);
    let pieces = roads.saturating_sub(buildings).max(1) as Cm;
    if pieces * MIN_PIECE > length {
        length = pieces * 6 * M;
    }
    street(seed, length)
}

/// The plan for `buildings` buildings and exactly `roads` roads, or `None` when the roads are
/// too few (the only way the counts can be impossible: more roads always fit a larger grid).
pub(crate) fn choose(seed: u64, buildings: u64, roads: u64) -> Option<Plan> {
    let mut best: Option<(f64, Plan)> = None;
    let mut consider = |plan: Plan, block: Cm, penalty: f64| {
        if let Some(score) = plan.totals().score(buildings, roads, block) {
            if best.as_ref().is_none_or(|(s, _)| score + penalty < *s) {
                best = Some((score + penalty, plan));
            }
        }
    };
    for block in BLOCK_SIZES {
        let plan_at = |t: u32| {
            let (nx, ny) = dims(t);
            grid(seed, block, nx, ny)
        };
        // The smallest grid with room for the buildings and enough ways to add roads,
        // assuming (nearly) monotone growth: gallop, then bisect.
        let big_enough = |t: &Totals| t.capacity >= buildings && t.base + t.split_capacity + buildings >= roads;
        let mut hi = 1;
        let mut plan = plan_at(hi);
        while !big_enough(&plan.totals()) {
            if plan.totals().base > roads || hi >= MAX_GRID {
                break;
            }
            hi = (hi * 2).min(MAX_GRID);
            plan = plan_at(hi);
        }
        let totals = plan.totals();
        if !big_enough(&totals) {
            continue;
        }
        let mut lo = hi / 2;
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            let candidate = plan_at(mid);
            if big_enough(&candidate.totals()) {
                hi = mid;
                plan = candidate;
            } else {
                lo = mid;
            }
        }
        // Then a few larger grids: fewer buildings per block, more roads of their own.
        let mut t = hi;
        for _ in 0..8 {
            let totals = plan.totals();
            consider(plan, block, 0.0);
            if totals.base > roads || totals.settled(buildings, roads) {
                break;
            }
            t = (t + 1).max(t * 5 / 4);
            if t > MAX_GRID {
                break;
            }
            plan = plan_at(t);
        }
    }
    // The single street looks less like a city; it is there for very few roads.
    consider(street_for(seed, buildings, roads), 80 * M, 3.0);
    best.map(|(_, plan)| plan)
}

/// The fewest roads the generator can give `buildings` buildings, found by search (`None`
/// beyond `limit`).
pub(crate) fn fewest_roads(seed: u64, buildings: u64, limit: u64) -> Option<u64> {
    let mut hi = 1;
    while choose(seed, buildings, hi).is_none() {
        if hi >= limit {
            return None;
        }
        hi = (hi * 2).min(limit);
    }
    let mut lo = hi / 2;
    while hi - lo > 1 {
        let mid = (lo + hi) / 2;
        if choose(seed, buildings, mid).is_some() {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grids_are_connected_and_frontages_fit_their_blocks() {
        for seed in 0..20 {
            let plan = grid(seed, 70 * M, 4, 3);
            let (cx, cy) = (5usize, 4usize);
            assert_eq!(plan.intersections.len(), cx * cy);
            // A spanning tree needs cx * cy - 1 segments; some of the rest may be dropped.
            assert!(plan.segments.len() >= cx * cy - 1 && plan.segments.len() <= 4 * 4 + 5 * 3);
            for f in &plan.frontages {
                assert!(f.hi > f.lo && f.depth >= MIN_DEPTH + MAX_SETBACK, "{f:?}");
            }
            assert!(plan.totals().capacity > 50);
        }
    }

    #[test]
    fn allocation_prefers_entrances_then_cuts() {
        let totals = Totals { base: 10, split_capacity: 20, capacity: 30, length: 0, segments: 5, min_splits: 0 };
        assert_eq!(totals.allocate(8, 15), Some(Allocation { entrances: 5, splits: 0 }));
        assert_eq!(totals.allocate(8, 30), Some(Allocation { entrances: 8, splits: 12 }));
        assert_eq!(totals.allocate(8, 39), None);
        assert_eq!(totals.allocate(8, 9), None);
        assert_eq!(totals.allocate(31, 20), None);
        let street = Totals { min_splits: 3, ..totals };
        assert_eq!(street.allocate(8, 12), None);
        assert_eq!(street.allocate(8, 13), Some(Allocation { entrances: 0, splits: 3 }));
    }

    #[test]
    fn few_roads_make_a_street() {
        let plan = choose(1, 12, 3).unwrap();
        assert!(matches!(plan.shape, Shape::Street { .. }));
        assert!(choose(1, 5000, 3).is_none());
        let fewest = fewest_roads(1, 5000, 1 << 20).unwrap();
        assert!(choose(1, 5000, fewest).is_some() && fewest > 3);
    }
}
