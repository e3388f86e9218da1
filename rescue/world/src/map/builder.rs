//! Builds a [`Map`] piece by piece and checks it: unique ids, edges between known nodes, faces
//! made of known edges that close, neighbours that exist. The GML reader feeds it and adds file
//! positions to its errors; the city generator can feed it directly and get the same checks.
//! `build` then derives what the simulator needs (mm coordinates, centroids, areas, the
//! passable graph), in time linear in the size of the map.

use super::geometry;
use super::id_index::IdIndex;
use super::model::{
    AreaEdge, AreaIdx, AreaKind, Bounds, Building, Edge, EdgeIdx, GmlId, Map, Node, NodeIdx, Point, Road,
};

/// One side of a face as written: a GML edge walked forward (`+`) or backward (`-`), with the
/// id of the area on its other side if it is passable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FaceEdge {
    pub edge: GmlId,
    pub forward: bool,
    pub neighbour: Option<GmlId>,
}

/// Why a piece does not fit. `position` counts a face's sides from 0.
#[derive(Debug, Clone, PartialEq)]
pub enum BuildError {
    NonFiniteNode { id: GmlId },
    DuplicateNode { id: GmlId, first: NodeIdx },
    DuplicateEdge { id: GmlId, first: EdgeIdx },
    UnknownNode { edge: GmlId, node: GmlId, is_end: bool },
    DuplicateArea { id: GmlId, first: AreaIdx },
    TooFewSides { area: GmlId, count: usize },
    UnknownEdge { area: GmlId, position: usize, edge: GmlId },
    OpenFace { area: GmlId, position: usize, edge: GmlId, end: GmlId, next_edge: GmlId, next_start: GmlId },
    UnknownNeighbour { area: AreaIdx, id: GmlId, position: usize, neighbour: GmlId },
    SelfNeighbour { area: AreaIdx, id: GmlId, position: usize },
    TooLarge { span_m: f64 },
}

impl BuildError {
    /// What went wrong, without saying which element (the caller names it).
    pub fn detail(&self) -> String {
        match *self {
            BuildError::NonFiniteNode { .. } => "coordinates must be finite numbers".into(),
            BuildError::DuplicateNode { .. } | BuildError::DuplicateEdge { .. } | BuildError::DuplicateArea { .. } => {
                "duplicate id".into()
            }
            BuildError::UnknownNode { node, is_end, .. } => {
                format!("{} node {node} does not exist", if is_end { "end" } else { "start" })
            }
            BuildError::TooFewSides { count, .. } => {
                format!("the face has {count} directed edge(s); a polygon needs at least 3")
            }
            BuildError::UnknownEdge { position, edge, .. } => {
                format!("directed edge {} refers to unknown edge {edge}", position + 1)
            }
            BuildError::OpenFace { position, edge, end, next_edge, next_start, .. } => format!(
                "the face does not close: directed edge {} (edge {edge}) ends at node {end} but the next one \
                 (edge {next_edge}) starts at node {next_start}",
                position + 1
            ),
            BuildError::UnknownNeighbour { position, neighbour, .. } => {
                format!("directed edge {} names neighbour {neighbour}, which is not a building or road", position + 1)
            }
            BuildError::SelfNeighbour { position, .. } => {
                format!("directed edge {} names the area itself as its neighbour", position + 1)
            }
            BuildError::TooLarge { span_m } => {
                format!("the map spans {span_m} m, more than integer millimetres can hold (2147483 m)")
            }
        }
    }

    /// The element at fault, e.g. `edge 103`.
    pub fn subject(&self) -> String {
        match *self {
            BuildError::NonFiniteNode { id } | BuildError::DuplicateNode { id, .. } => format!("node {id}"),
            BuildError::DuplicateEdge { id, .. } | BuildError::UnknownNode { edge: id, .. } => format!("edge {id}"),
            BuildError::DuplicateArea { id, .. }
            | BuildError::TooFewSides { area: id, .. }
            | BuildError::UnknownEdge { area: id, .. }
            | BuildError::OpenFace { area: id, .. }
            | BuildError::UnknownNeighbour { id, .. }
            | BuildError::SelfNeighbour { id, .. } => format!("area {id}"),
            BuildError::TooLarge { .. } => "map".into(),
        }
    }
}

impl std::fmt::Display for BuildError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.subject(), self.detail())
    }
}

impl std::error::Error for BuildError {}

struct PendingArea {
    id: GmlId,
    kind: AreaKind,
    sides: Vec<(EdgeIdx, bool, Option<GmlId>)>,
}

/// Collects nodes, then edges, then areas, checking each as it comes.
#[derive(Default)]
pub struct MapBuilder {
    nodes: Vec<Node>,
    node_ids: IdIndex<NodeIdx>,
    edges: Vec<Edge>,
    edge_ids: IdIndex<EdgeIdx>,
    areas: Vec<PendingArea>,
    area_ids: IdIndex<AreaIdx>,
    building_count: usize,
    /// Nodes come in the kernel's millimetres, already shifted (a map rebuilt from what a
    /// kernel sent), rather than in the file's units.
    kernel_units: bool,
}

/// The next index of a vector, as a u32 (maps beyond 4 billion elements cannot be indexed).
fn next_index(len: usize) -> u32 {
    u32::try_from(len).unwrap_or(u32::MAX)
}

impl MapBuilder {
    pub fn new() -> MapBuilder {
        MapBuilder::default()
    }

    /// A builder whose nodes are given in the kernel's integer millimetres (see
    /// [`MapBuilder::add_node_mm`]): they keep their positions exactly.
    pub fn in_kernel_units() -> MapBuilder {
        MapBuilder { kernel_units: true, ..MapBuilder::default() }
    }

    /// Adds a node at a point in the kernel's millimetres; for a builder made by
    /// [`MapBuilder::in_kernel_units`].
    pub fn add_node_mm(&mut self, id: GmlId, at: Point) -> Result<NodeIdx, BuildError> {
        self.add_node(id, f64::from(at.x) / 1000.0, f64::from(at.y) / 1000.0)
    }

    /// Adds a node at (`x_m`, `y_m`) in the file's units.
    pub fn add_node(&mut self, id: GmlId, x_m: f64, y_m: f64) -> Result<NodeIdx, BuildError> {
        if !x_m.is_finite() || !y_m.is_finite() {
            return Err(BuildError::NonFiniteNode { id });
        }
        let idx = NodeIdx(next_index(self.nodes.len()));
        self.node_ids.insert_new(id, idx).map_err(|first| BuildError::DuplicateNode { id, first })?;
        self.nodes.push(Node { id, x_m, y_m, pos: Point::default() });
        Ok(idx)
    }

    /// Adds an edge between two nodes already added.
    pub fn add_edge(&mut self, id: GmlId, start: GmlId, end: GmlId) -> Result<EdgeIdx, BuildError> {
        if let Some(first) = self.edge_ids.get(id) {
            return Err(BuildError::DuplicateEdge { id, first });
        }
        let node = |node: GmlId, is_end: bool| {
            self.node_ids.get(node).ok_or(BuildError::UnknownNode { edge: id, node, is_end })
        };
        let (start, end) = (node(start, false)?, node(end, true)?);
        let idx = EdgeIdx(next_index(self.edges.len()));
        // Not there: checked above.
        let _ = self.edge_ids.insert_new(id, idx);
        self.edges.push(Edge { id, start, end });
        Ok(idx)
    }

    /// Adds a building whose polygon is `face`.
    pub fn add_building(&mut self, id: GmlId, face: &[FaceEdge], building: Building) -> Result<AreaIdx, BuildError> {
        self.add_area(id, face, AreaKind::Building(building))
    }

    /// Adds a road whose polygon is `face`.
    pub fn add_road(&mut self, id: GmlId, face: &[FaceEdge]) -> Result<AreaIdx, BuildError> {
        self.add_area(id, face, AreaKind::Road(Road::default()))
    }

    fn add_area(&mut self, id: GmlId, face: &[FaceEdge], kind: AreaKind) -> Result<AreaIdx, BuildError> {
        if let Some(first) = self.area_ids.get(id) {
            return Err(BuildError::DuplicateArea { id, first });
        }
        let mut sides = Vec::with_capacity(face.len());
        for (position, side) in face.iter().enumerate() {
            let Some(edge) = self.edge_ids.get(side.edge) else {
                return Err(BuildError::UnknownEdge { area: id, position, edge: side.edge });
            };
            sides.push((edge, side.forward, side.neighbour));
        }
        if sides.len() < 3 {
            return Err(BuildError::TooFewSides { area: id, count: sides.len() });
        }
        for (position, &(edge, forward, _)) in sides.iter().enumerate() {
            let (next, next_forward, _) = sides[(position + 1) % sides.len()];
            let end = self.walk(edge, forward).1;
            let next_start = self.walk(next, next_forward).0;
            let same_place = {
                let (a, b) = (&self.nodes[end.index()], &self.nodes[next_start.index()]);
                a.x_m == b.x_m && a.y_m == b.y_m
            };
            if end != next_start && !same_place {
                return Err(BuildError::OpenFace {
                    area: id,
                    position,
                    edge: self.edges[edge.index()].id,
                    end: self.nodes[end.index()].id,
                    next_edge: self.edges[next.index()].id,
                    next_start: self.nodes[next_start.index()].id,
                });
            }
        }
        let idx = AreaIdx(next_index(self.areas.len()));
        if matches!(kind, AreaKind::Building(_)) {
            self.building_count += 1;
        }
        // Not there: checked above.
        let _ = self.area_ids.insert_new(id, idx);
        self.areas.push(PendingArea { id, kind, sides });
        Ok(idx)
    }

    /// The (start, end) nodes of an edge walked in the given direction.
    fn walk(&self, edge: EdgeIdx, forward: bool) -> (NodeIdx, NodeIdx) {
        let e = &self.edges[edge.index()];
        if forward {
            (e.start, e.end)
        } else {
            (e.end, e.start)
        }
    }

    /// Resolves neighbours and derives the runtime geometry.
    pub fn build(mut self) -> Result<Map, BuildError> {
        let mut bounds = Bounds::default();
        if let Some(first) = self.nodes.first() {
            bounds = Bounds { min_x: first.x_m, min_y: first.y_m, max_x: first.x_m, max_y: first.y_m };
        }
        for n in &self.nodes {
            bounds.min_x = bounds.min_x.min(n.x_m);
            bounds.min_y = bounds.min_y.min(n.y_m);
            bounds.max_x = bounds.max_x.max(n.x_m);
            bounds.max_y = bounds.max_y.max(n.y_m);
        }
        let span_m = (bounds.max_x - bounds.min_x).max(bounds.max_y - bounds.min_y);
        if span_m * 1000.0 > f64::from(i32::MAX) {
            return Err(BuildError::TooLarge { span_m });
        }
        // The kernel's ScaleConversion: (v - min) * 1000, truncated toward zero; nodes given in
        // millimetres are whole numbers of them, rounded back from metres.
        let mm = |x_m: f64, y_m: f64| ((x_m - bounds.min_x) * 1000.0, (y_m - bounds.min_y) * 1000.0);
        for n in &mut self.nodes {
            n.pos = if self.kernel_units {
                Point { x: (n.x_m * 1000.0).round() as i32, y: (n.y_m * 1000.0).round() as i32 }
            } else {
                let (x, y) = mm(n.x_m, n.y_m);
                Point { x: x as i32, y: y as i32 }
            };
        }

        let mut areas = Vec::with_capacity(self.areas.len());
        let mut offsets = Vec::with_capacity(self.areas.len() + 1);
        let mut adjacency = Vec::new();
        let mut vertices = Vec::new();
        offsets.push(0u32);
        for (i, pending) in std::mem::take(&mut self.areas).into_iter().enumerate() {
            let here = AreaIdx(next_index(i));
            let first_neighbour = adjacency.len();
            let mut edges = Vec::with_capacity(pending.sides.len());
            vertices.clear();
            for (position, &(edge, forward, neighbour)) in pending.sides.iter().enumerate() {
                let (start, end) = self.walk(edge, forward);
                let neighbour = match neighbour {
                    None => None,
                    Some(nid) => {
                        let Some(n) = self.area_ids.get(nid) else {
                            return Err(BuildError::UnknownNeighbour {
                                area: here,
                                id: pending.id,
                                position,
                                neighbour: nid,
                            });
                        };
                        if n == here {
                            return Err(BuildError::SelfNeighbour { area: here, id: pending.id, position });
                        }
                        if !adjacency[first_neighbour..].contains(&n) {
                            adjacency.push(n);
                        }
                        Some(n)
                    }
                };
                let (s, e) = (&self.nodes[start.index()], &self.nodes[end.index()]);
                vertices.push(mm(s.x_m, s.y_m));
                edges.push(AreaEdge { start: s.pos, end: e.pos, edge, forward, neighbour });
            }
            offsets.push(next_index(adjacency.len()));
            let (cx, cy) = geometry::centroid(&vertices);
            let ground_area = (geometry::area(&vertices) * 1e-6) as u32;
            areas.push(super::model::Area {
                id: pending.id,
                kind: pending.kind,
                edges,
                centroid: Point { x: cx as i32, y: cy as i32 },
                ground_area,
            });
        }
        Ok(Map {
            nodes: self.nodes,
            edges: self.edges,
            areas,
            bounds,
            node_ids: self.node_ids,
            edge_ids: self.edge_ids,
            area_ids: self.area_ids,
            offsets,
            adjacency,
            building_count: self.building_count,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn side(edge: GmlId, forward: bool, neighbour: Option<GmlId>) -> FaceEdge {
        FaceEdge { edge, forward, neighbour }
    }

    /// Two unit squares side by side (0..1 and 1..2), a building and a road sharing edge 12.
    fn two_squares() -> MapBuilder {
        let mut b = MapBuilder::new();
        for (id, x, y) in [(1, 0.0, 0.0), (2, 1.0, 0.0), (3, 1.0, 1.0), (4, 0.0, 1.0), (5, 2.0, 0.0), (6, 2.0, 1.0)] {
            b.add_node(id, x, y).unwrap();
        }
        for (id, s, e) in [(10, 1, 2), (11, 4, 1), (12, 2, 3), (13, 3, 4), (14, 2, 5), (15, 5, 6), (16, 6, 3)] {
            b.add_edge(id, s, e).unwrap();
        }
        let faces = [side(10, true, None), side(12, true, Some(101)), side(13, true, None), side(11, true, None)];
        b.add_building(100, &faces, Building::default()).unwrap();
        let faces = [side(14, true, None), side(15, true, None), side(16, true, None), side(12, false, Some(100))];
        b.add_road(101, &faces).unwrap();
        b
    }

    #[test]
    fn derived_geometry() {
        let map = two_squares().build().unwrap();
        assert_eq!((map.building_count(), map.road_count()), (1, 1));
        let building = map.area(AreaIdx(0));
        assert_eq!(building.centroid, Point { x: 500, y: 500 });
        assert_eq!(building.ground_area, 1);
        assert_eq!(map.area(AreaIdx(1)).centroid, Point { x: 1500, y: 500 });
        assert_eq!(map.neighbours(AreaIdx(0)), &[AreaIdx(1)]);
        assert_eq!(map.neighbours(AreaIdx(1)), &[AreaIdx(0)]);
        assert!(map.asymmetric_links().is_empty());
        assert_eq!(map.components().0, 1);
        assert_eq!(map.node(NodeIdx(5)).pos, Point { x: 2000, y: 1000 });
    }

    #[test]
    fn bad_pieces() {
        let mut b = two_squares();
        assert_eq!(b.add_node(1, 0.0, 0.0).unwrap_err().to_string(), "node 1: duplicate id");
        assert_eq!(b.add_node(9, f64::NAN, 0.0).unwrap_err().to_string(), "node 9: coordinates must be finite numbers");
        assert_eq!(b.add_edge(20, 1, 99).unwrap_err().to_string(), "edge 20: end node 99 does not exist");
        assert_eq!(
            b.add_road(102, &[side(10, true, None), side(99, true, None)]).unwrap_err().to_string(),
            "area 102: directed edge 2 refers to unknown edge 99"
        );
        assert_eq!(
            b.add_road(102, &[side(10, true, None), side(10, false, None)]).unwrap_err().to_string(),
            "area 102: the face has 2 directed edge(s); a polygon needs at least 3"
        );
        assert_eq!(
            b.add_road(102, &[side(10, true, None), side(13, true, None), side(11, true, None)])
                .unwrap_err()
                .to_string(),
            "area 102: the face does not close: directed edge 1 (edge 10) ends at node 2 but the next one \
             (edge 13) starts at node 3"
        );
        let mut b = two_squares();
        let faces = [side(10, false, None), side(11, false, Some(7)), side(13, false, None), side(12, false, None)];
        b.add_road(102, &faces).unwrap();
        assert_eq!(
            b.build().unwrap_err().to_string(),
            "area 102: directed edge 2 names neighbour 7, which is not a building or road"
        );
    }
}
