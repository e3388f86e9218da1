//! Turns axis-aligned rectangles that touch but never overlap into the pieces of an RCRS map:
//! shared nodes, shared edges, and each rectangle's polygon with the neighbour across each
//! side.
//!
//! RCRS maps (and the loader's neighbour graph) need a side shared by two faces to be one GML
//! edge that both faces reference, so a rectangle's side is cut wherever another rectangle's
//! corner lies on it (a building's corner on a road's side, a road piece's end on an
//! intersection's side). Every side lies on a line (a horizontal one at its y, a vertical one
//! at its x); on each line the corners of all sides there cut it into elementary intervals,
//! each of which becomes one edge, shared by the face above (or right) and the face below (or
//! left) that cover it. Sorting the sides by line makes this O(n log n) for n rectangles, with
//! no search for who touches whom. Polygons run counter-clockwise from the bottom-left corner.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// Lengths in centimetres.
pub(crate) type Cm = i64;

/// An axis-aligned rectangle in centimetres, `x0 < x1` and `y0 < y1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Rect {
    pub x0: Cm,
    pub y0: Cm,
    pub x1: Cm,
    pub y1: Cm,
}

impl Rect {
    /// Whether the interiors meet (touching along a side or at a corner does not count).
    #[cfg(test)]
    pub fn overlaps(&self, other: &Rect) -> bool {
        self.x0 < other.x1 && other.x0 < self.x1 && self.y0 < other.y1 && other.y0 < self.y1
    }
}

/// A side of a rectangle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Side {
    Bottom = 0,
    Right = 1,
    Top = 2,
    Left = 3,
}

/// A rectangle to turn into an area. A building's sides are walls except its `front`, which is
/// passable where it touches a road (its entrance); sides between roads are passable.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Face {
    pub rect: Rect,
    pub road: bool,
    pub front: Option<Side>,
}

/// The result: nodes as (x, y), edges as (start node, end node) from the lower coordinate to
/// the higher, and polygons as (edge, walked forward, neighbour face), face `f` being
/// `sides[offsets[f]..offsets[f + 1]]`.
#[derive(Debug, Default)]
pub(crate) struct Planar {
    pub nodes: Vec<(Cm, Cm)>,
    pub edges: Vec<(u32, u32)>,
    pub offsets: Vec<u32>,
    pub sides: Vec<(u32, bool, Option<u32>)>,
}

impl Planar {
    pub fn polygon(&self, face: usize) -> &[(u32, bool, Option<u32>)] {
        &self.sides[self.offsets[face] as usize..self.offsets[face + 1] as usize]
    }
}

/// A fast, deterministic hasher for packed coordinates (the SplitMix64 finaliser).
#[derive(Default)]
struct PointHasher(u64);

impl Hasher for PointHasher {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 << 8) ^ u64::from(b) ^ (self.0 >> 56);
        }
    }

    fn write_u64(&mut self, n: u64) {
        self.0 ^= n;
    }

    fn finish(&self) -> u64 {
        splitmix::mix(self.0.wrapping_add(splitmix::GOLDEN_GAMMA))
    }
}

/// One side of a face on its line. `high` means the face lies above (or right of) the line.
#[derive(Clone, Copy)]
struct SideOnLine {
    vertical: bool,
    coord: Cm,
    high: bool,
    lo: Cm,
    hi: Cm,
    face: u32,
}

const NONE: u32 = u32::MAX;

/// Whether the side between `f` (its side `f_side`) and `g` (its side `g_side`) is passable.
fn passable(f: &Face, f_side: Side, g: &Face, g_side: Side) -> bool {
    match (f.road, g.road) {
        (true, true) => true,
        (false, true) => f.front == Some(f_side),
        (true, false) => g.front == Some(g_side),
        (false, false) => false,
    }
}

/// Cuts the faces' sides into shared edges. Faces must not overlap.
pub(crate) fn planarize(faces: &[Face]) -> Planar {
    let entries = sorted_sides(faces);
    let mut cutter = Cutter::new(faces);
    let mut start = 0;
    while start < entries.len() {
        let (vertical, coord) = (entries[start].vertical, entries[start].coord);
        let mut end = start;
        while end < entries.len() && entries[end].vertical == vertical && entries[end].coord == coord {
            end += 1;
        }
        cutter.line(&entries[start..end]);
        start = end;
    }
    cutter.finish()
}

/// Every side of every face, by line, then side, then position.
fn sorted_sides(faces: &[Face]) -> Vec<SideOnLine> {
    let mut entries = Vec::with_capacity(faces.len() * 4);
    for (f, face) in faces.iter().enumerate() {
        let (r, face) = (face.rect, f as u32);
        debug_assert!(0 <= r.x0 && r.x0 < r.x1 && r.x1 <= Cm::from(u32::MAX), "bad rectangle {r:?}");
        debug_assert!(0 <= r.y0 && r.y0 < r.y1 && r.y1 <= Cm::from(u32::MAX), "bad rectangle {r:?}");
        entries.push(SideOnLine { vertical: false, coord: r.y0, high: true, lo: r.x0, hi: r.x1, face });
        entries.push(SideOnLine { vertical: false, coord: r.y1, high: false, lo: r.x0, hi: r.x1, face });
        entries.push(SideOnLine { vertical: true, coord: r.x0, high: true, lo: r.y0, hi: r.y1, face });
        entries.push(SideOnLine { vertical: true, coord: r.x1, high: false, lo: r.y0, hi: r.y1, face });
    }
    // One packed key compares faster than a tuple (coordinates are non-negative and below 2³²
    // cm).
    entries.sort_unstable_by_key(|e| {
        (u128::from(e.vertical) << 97)
            | (u128::from(e.coord as u32) << 65)
            | (u128::from(e.high) << 64)
            | (u128::from(e.lo as u32) << 32)
            | u128::from(e.face)
    });
    entries
}

/// The planar graph being built line by line, with the scratch buffers of one line.
struct Cutter<'f> {
    faces: &'f [Face],
    out: Planar,
    node_ids: HashMap<u64, u32, BuildHasherDefault<PointHasher>>,
    /// Per face and side, its range in `runs`; the runs are filled line by line.
    ranges: Vec<[(u32, u32); 4]>,
    /// Per piece of a side: its edge, and the face beyond it when the way through is open.
    runs: Vec<(u32, Option<u32>)>,
    cuts: Vec<Cm>,
    high_face: Vec<u32>,
    low_face: Vec<u32>,
    edge_of: Vec<u32>,
}

impl<'f> Cutter<'f> {
    fn new(faces: &'f [Face]) -> Cutter<'f> {
        let mut node_ids: HashMap<u64, u32, BuildHasherDefault<PointHasher>> = HashMap::default();
        node_ids.reserve(faces.len() * 3);
        Cutter {
            faces,
            out: Planar::default(),
            node_ids,
            ranges: vec![[(0u32, 0u32); 4]; faces.len()],
            runs: Vec::with_capacity(faces.len() * 6),
            cuts: Vec::new(),
            high_face: Vec::new(),
            low_face: Vec::new(),
            edge_of: Vec::new(),
        }
    }

    /// The node at `(x, y)`, made the first time.
    fn node(&mut self, x: Cm, y: Cm) -> u32 {
        let key = ((x as u64) << 32) | (y as u64 & 0xFFFF_FFFF);
        let nodes = &mut self.out.nodes;
        *self.node_ids.entry(key).or_insert_with(|| {
            nodes.push((x, y));
            (nodes.len() - 1) as u32
        })
    }

    /// The sides on one line (`group`, all of one `vertical` and `coord`): cut where any of
    /// them starts or ends, an edge for every piece some face has, and each side's pieces
    /// with the face across.
    fn line(&mut self, group: &[SideOnLine]) {
        let (vertical, coord) = (group[0].vertical, group[0].coord);
        self.cuts.clear();
        self.cuts.extend(group.iter().flat_map(|e| [e.lo, e.hi]));
        self.cuts.sort_unstable();
        self.cuts.dedup();
        let intervals = self.cuts.len() - 1;
        let index = |cuts: &[Cm], v: Cm| cuts.partition_point(|&c| c < v);
        self.high_face.clear();
        self.high_face.resize(intervals, NONE);
        self.low_face.clear();
        self.low_face.resize(intervals, NONE);
        for e in group {
            let covered = if e.high { &mut self.high_face } else { &mut self.low_face };
            for slot in &mut covered[index(&self.cuts, e.lo)..index(&self.cuts, e.hi)] {
                debug_assert_eq!(*slot, NONE, "overlapping faces on a line");
                *slot = e.face;
            }
        }
        self.edge_of.clear();
        self.edge_of.resize(intervals, NONE);
        for k in 0..intervals {
            if self.high_face[k] != NONE || self.low_face[k] != NONE {
                let point = |v: Cm| if vertical { (coord, v) } else { (v, coord) };
                let (a, b) = (point(self.cuts[k]), point(self.cuts[k + 1]));
                let a = self.node(a.0, a.1);
                let b = self.node(b.0, b.1);
                self.edge_of[k] = self.out.edges.len() as u32;
                self.out.edges.push((a, b));
            }
        }
        for e in group {
            let (side, other_side) = match (vertical, e.high) {
                (false, true) => (Side::Bottom, Side::Top),
                (false, false) => (Side::Top, Side::Bottom),
                (true, true) => (Side::Left, Side::Right),
                (true, false) => (Side::Right, Side::Left),
            };
            let first = self.runs.len() as u32;
            for k in index(&self.cuts, e.lo)..index(&self.cuts, e.hi) {
                let other = if e.high { self.low_face[k] } else { self.high_face[k] };
                let faces = self.faces;
                let open = other != NONE && passable(&faces[e.face as usize], side, &faces[other as usize], other_side);
                self.runs.push((self.edge_of[k], open.then_some(other)));
            }
            self.ranges[e.face as usize][side as usize] = (first, self.runs.len() as u32);
        }
    }

    /// Each face's sides in order. Counter-clockwise: the bottom left to right and the right
    /// side upwards walk their edges forward; the top and the left side walk them backward,
    /// in reverse order.
    fn finish(self) -> Planar {
        let (mut out, runs) = (self.out, self.runs);
        out.offsets.reserve(self.faces.len() + 1);
        out.offsets.push(0);
        out.sides.reserve(runs.len());
        for r in &self.ranges {
            let run = |(a, b): (u32, u32)| &runs[a as usize..b as usize];
            out.sides.extend(run(r[Side::Bottom as usize]).iter().map(|&(e, n)| (e, true, n)));
            out.sides.extend(run(r[Side::Right as usize]).iter().map(|&(e, n)| (e, true, n)));
            out.sides.extend(run(r[Side::Top as usize]).iter().rev().map(|&(e, n)| (e, false, n)));
            out.sides.extend(run(r[Side::Left as usize]).iter().rev().map(|&(e, n)| (e, false, n)));
            out.offsets.push(out.sides.len() as u32);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(x0: Cm, y0: Cm, x1: Cm, y1: Cm) -> Rect {
        Rect { x0, y0, x1, y1 }
    }

    #[test]
    fn a_t_junction_shares_cut_edges() {
        // A long road, a building standing on it with its front down, and a shorter road
        // beside the building also on the long road.
        let faces = [
            Face { rect: rect(2, 1, 4, 3), road: false, front: Some(Side::Bottom) },
            Face { rect: rect(0, 0, 6, 1), road: true, front: None },
            Face { rect: rect(4, 1, 5, 2), road: true, front: None },
        ];
        let p = planarize(&faces);
        // The long road's top is cut at 2, 4 and 5.
        assert_eq!(p.polygon(1).len(), 3 + 4);
        let building = p.polygon(0);
        assert_eq!(building.len(), 5, "{building:?}");
        // Its bottom is the road's edge 2..4, with the road as neighbour; the right side is cut
        // at 2 by the small road's corner, and is a wall towards it.
        assert_eq!(building[0].2, Some(1));
        assert!(building[1..].iter().all(|s| s.2.is_none()));
        let shared = building[0].0;
        assert!(p.polygon(1).iter().any(|s| s.0 == shared && s.2 == Some(0)));
        // Roads meeting are passable both ways.
        assert!(p.polygon(2).iter().any(|s| s.2 == Some(1)));
        assert!(p.polygon(1).iter().any(|s| s.2 == Some(2)));
        // Every polygon closes.
        for f in 0..faces.len() {
            let poly = p.polygon(f);
            for (i, &(e, forward, _)) in poly.iter().enumerate() {
                let (next, next_forward, _) = poly[(i + 1) % poly.len()];
                let end = if forward { p.edges[e as usize].1 } else { p.edges[e as usize].0 };
                let next_start = if next_forward { p.edges[next as usize].0 } else { p.edges[next as usize].1 };
                assert_eq!(end, next_start, "face {f} side {i}");
            }
        }
        // 2 nodes per cut of the two horizontal lines plus the corners, no duplicates.
        let mut nodes = p.nodes.clone();
        nodes.sort_unstable();
        nodes.dedup();
        assert_eq!(nodes.len(), p.nodes.len());
    }
}
