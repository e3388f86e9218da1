//! The map as the simulator sees it at time 0: nodes, edges and areas (buildings and roads) in
//! dense vectors indexed by small typed indices, with the GML ids kept for output and lookup.
//!
//! Geometry follows the RCRS kernel (`gis2.GMLWorldModelCreator`): coordinates are shifted so the
//! map's minimum x and y become 0, scaled from metres to millimetres and truncated to integers.
//! Each area keeps its polygon as directed edges (in file order, each ending where the next
//! starts), its centroid and its ground area. An edge with a neighbour is passable; the others
//! are walls. The passable neighbour graph is kept as adjacency lists over area indices.
//! A `Map` is built and checked by [`MapBuilder`](super::MapBuilder); fields are read-only
//! outside this crate except for the per-building attributes a scenario or config may change.

use super::id_index::IdIndex;

/// A GML id (`gml:id`). Nodes, edges and areas are separate id spaces; area ids are entity ids.
pub type GmlId = u32;

macro_rules! index_type {
    ($(#[$doc:meta])* $name:ident) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
        #[serde(transparent)]
        pub struct $name(pub u32);

        impl $name {
            /// The position in the map's vector.
            pub fn index(self) -> usize {
                self.0 as usize
            }
        }
    };
}

index_type!(
    /// A node's position in [`Map::nodes`].
    NodeIdx
);
index_type!(
    /// An edge's position in [`Map::edges`].
    EdgeIdx
);
index_type!(
    /// An area's position in [`Map::areas`] and in the neighbour graph.
    AreaIdx
);

/// A point in integer millimetres, origin at the map's minimum corner (RCRS runtime units).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Point {
    pub x: i32,
    pub y: i32,
}

/// A GML node.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    pub id: GmlId,
    /// As written in the file (metres in every known map).
    pub x_m: f64,
    pub y_m: f64,
    /// Shifted and scaled like the kernel does.
    pub pos: Point,
}

/// A GML edge: a straight segment from `start` to `end`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Edge {
    pub id: GmlId,
    pub start: NodeIdx,
    pub end: NodeIdx,
}

/// One side of an area's polygon, walked in the polygon's order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AreaEdge {
    pub start: Point,
    pub end: Point,
    /// The GML edge, and whether it is walked start→end (`+`) or end→start (`-`).
    pub edge: EdgeIdx,
    pub forward: bool,
    /// The area across this side: `Some` means passable (an entrance for a building), `None` a wall.
    pub neighbour: Option<AreaIdx>,
}

/// A building or a road.
#[derive(Debug, Clone, PartialEq)]
pub struct Area {
    pub id: GmlId,
    pub kind: AreaKind,
    /// The polygon, closed: each side ends where the next starts, the last where the first starts.
    pub edges: Vec<AreaEdge>,
    /// The polygon's centroid, truncated to mm (the entity's `x`, `y`).
    pub centroid: Point,
    /// The polygon's area in m², truncated (`buildingareaground` for buildings; roads get it too).
    pub ground_area: u32,
}

/// Whether an area is a building or a road, with what only that kind has.
#[derive(Debug, Clone, PartialEq)]
pub enum AreaKind {
    Building(Building),
    Road(Road),
}

/// A building's attributes. The file's values after loading; the config's random placement
/// (see [`Map::apply_placement`]) and the scenario may change them.
#[derive(Debug, Clone, PartialEq)]
pub struct Building {
    /// `rcr:floors`, default 1.
    pub floors: u32,
    /// `rcr:buildingcode`, default 0: 0 wood, 1 steel, 2 concrete.
    pub code: u32,
    /// `rcr:importance`, default 1 (gas stations get 5).
    pub importance: u32,
    /// `rcr:capacity`, default 0.
    pub capacity: u32,
    /// What the scenario made of it.
    pub kind: BuildingKind,
}

impl Default for Building {
    fn default() -> Building {
        Building { floors: 1, code: 0, importance: 1, capacity: 0, kind: BuildingKind::Plain }
    }
}

impl Building {
    /// The material of a known building code.
    pub fn material(&self) -> Option<Material> {
        Material::from_code(self.code)
    }
}

/// Building materials (`StandardEntityConstants.BuildingCode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Material {
    Wood,
    Steel,
    Concrete,
}

impl Material {
    /// 0 wood, 1 steel, 2 concrete.
    pub fn from_code(code: u32) -> Option<Material> {
        match code {
            0 => Some(Material::Wood),
            1 => Some(Material::Steel),
            2 => Some(Material::Concrete),
            _ => None,
        }
    }
}

/// The entity type a building becomes (RCRS subclasses of `Building`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BuildingKind {
    Plain,
    /// Heals civilians in its beds and refills fire brigades' tanks.
    Refuge {
        bed_capacity: u32,
        refill_capacity: u32,
    },
    FireStation,
    PoliceOffice,
    AmbulanceCentre,
    /// May explode when it burns.
    GasStation,
}

impl BuildingKind {
    /// Fire station, police office or ambulance centre (the agents' headquarters).
    pub fn is_centre(self) -> bool {
        matches!(self, BuildingKind::FireStation | BuildingKind::PoliceOffice | BuildingKind::AmbulanceCentre)
    }
}

/// A road's attributes.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Road {
    /// Fire brigades refill their tanks here.
    pub hydrant: bool,
}

impl Area {
    /// The building's attributes, if it is one.
    pub fn building(&self) -> Option<&Building> {
        match &self.kind {
            AreaKind::Building(b) => Some(b),
            AreaKind::Road(_) => None,
        }
    }

    /// The building's attributes, mutable.
    pub fn building_mut(&mut self) -> Option<&mut Building> {
        match &mut self.kind {
            AreaKind::Building(b) => Some(b),
            AreaKind::Road(_) => None,
        }
    }

    /// The road's attributes, if it is one.
    pub fn road(&self) -> Option<&Road> {
        match &self.kind {
            AreaKind::Road(r) => Some(r),
            AreaKind::Building(_) => None,
        }
    }

    pub fn is_building(&self) -> bool {
        matches!(self.kind, AreaKind::Building(_))
    }

    pub fn is_road(&self) -> bool {
        matches!(self.kind, AreaKind::Road(_))
    }

    /// The polygon's vertices in order (each side's start).
    pub fn polygon(&self) -> impl Iterator<Item = Point> + '_ {
        self.edges.iter().map(|e| e.start)
    }

    /// `buildingareatotal`: ground area × floors (0 for roads).
    pub fn total_area(&self) -> u64 {
        self.building().map_or(0, |b| u64::from(self.ground_area) * u64::from(b.floors))
    }
}

/// The map's extent in the file's units (metres).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Bounds {
    pub min_x: f64,
    pub min_y: f64,
    pub max_x: f64,
    pub max_y: f64,
}

/// A loaded, consistent map.
#[derive(Debug, Clone)]
pub struct Map {
    pub(crate) nodes: Vec<Node>,
    pub(crate) edges: Vec<Edge>,
    pub(crate) areas: Vec<Area>,
    pub(crate) bounds: Bounds,
    pub(crate) node_ids: IdIndex<NodeIdx>,
    pub(crate) edge_ids: IdIndex<EdgeIdx>,
    pub(crate) area_ids: IdIndex<AreaIdx>,
    /// Passable graph in compressed form: the neighbours of area `i` are
    /// `adjacency[offsets[i]..offsets[i + 1]]`, deduplicated, in the order of the area's sides.
    pub(crate) offsets: Vec<u32>,
    pub(crate) adjacency: Vec<AreaIdx>,
    pub(crate) building_count: usize,
}

impl Map {
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    pub fn edges(&self) -> &[Edge] {
        &self.edges
    }

    /// Buildings and roads in the order added: for a GML file, its buildings then its roads.
    pub fn areas(&self) -> &[Area] {
        &self.areas
    }

    /// Panics if `idx` does not come from this map.
    pub fn node(&self, idx: NodeIdx) -> &Node {
        &self.nodes[idx.index()]
    }

    /// Panics if `idx` does not come from this map.
    pub fn edge(&self, idx: EdgeIdx) -> &Edge {
        &self.edges[idx.index()]
    }

    /// Panics if `idx` does not come from this map.
    pub fn area(&self, idx: AreaIdx) -> &Area {
        &self.areas[idx.index()]
    }

    /// The building attributes of area `idx`, for the scenario and the config to change.
    /// Panics if `idx` does not come from this map.
    pub fn building_mut(&mut self, idx: AreaIdx) -> Option<&mut Building> {
        self.areas[idx.index()].building_mut()
    }

    /// Sets an area's centroid and ground area: a map rebuilt from a kernel's entities takes
    /// the kernel's (`X`, `Y`, `BUILDING_AREA_GROUND`), computed from the file's coordinates
    /// rather than from the whole millimetres sent.
    pub fn set_measures(&mut self, idx: AreaIdx, centroid: Point, ground_area: Option<u32>) {
        if let Some(a) = self.areas.get_mut(idx.index()) {
            a.centroid = centroid;
            a.ground_area = ground_area.unwrap_or(a.ground_area);
        }
    }

    /// Marks road `idx` as a hydrant or not; false if it is not a road.
    pub fn set_hydrant(&mut self, idx: AreaIdx, hydrant: bool) -> bool {
        match &mut self.areas[idx.index()].kind {
            AreaKind::Road(r) => {
                r.hydrant = hydrant;
                true
            }
            AreaKind::Building(_) => false,
        }
    }

    pub fn node_by_id(&self, id: GmlId) -> Option<NodeIdx> {
        self.node_ids.get(id)
    }

    pub fn edge_by_id(&self, id: GmlId) -> Option<EdgeIdx> {
        self.edge_ids.get(id)
    }

    pub fn area_by_id(&self, id: GmlId) -> Option<AreaIdx> {
        self.area_ids.get(id)
    }

    /// All area indices.
    pub fn area_indices(&self) -> impl Iterator<Item = AreaIdx> {
        (0..self.areas.len() as u32).map(AreaIdx)
    }

    /// Buildings with their index and attributes.
    pub fn buildings(&self) -> impl Iterator<Item = (AreaIdx, &Area, &Building)> {
        self.areas.iter().enumerate().filter_map(|(i, a)| a.building().map(|b| (AreaIdx(i as u32), a, b)))
    }

    /// Roads with their index and attributes.
    pub fn roads(&self) -> impl Iterator<Item = (AreaIdx, &Area, &Road)> {
        self.areas.iter().enumerate().filter_map(|(i, a)| a.road().map(|r| (AreaIdx(i as u32), a, r)))
    }

    pub fn building_count(&self) -> usize {
        self.building_count
    }

    pub fn road_count(&self) -> usize {
        self.areas.len() - self.building_count
    }

    /// The extent of the nodes in the file's units; the mm origin is (`min_x`, `min_y`).
    pub fn bounds(&self) -> Bounds {
        self.bounds
    }

    /// A point in the file's units converted like the kernel converts nodes (may saturate).
    pub fn to_mm(&self, x_m: f64, y_m: f64) -> Point {
        Point { x: ((x_m - self.bounds.min_x) * 1000.0) as i32, y: ((y_m - self.bounds.min_y) * 1000.0) as i32 }
    }

    /// The areas reachable in one step from `area` (across its passable sides).
    pub fn neighbours(&self, area: AreaIdx) -> &[AreaIdx] {
        &self.adjacency[self.neighbour_range(area)]
    }

    /// Where `area`'s neighbours are in the adjacency, for arrays laid out as it is.
    pub(crate) fn neighbour_range(&self, area: AreaIdx) -> std::ops::Range<usize> {
        let i = area.index();
        self.offsets[i] as usize..self.offsets[i + 1] as usize
    }

    /// Passable links `a → b` whose reverse `b → a` is missing. Empty in every known map; the
    /// graph is directed as written, so a non-empty result means one-way passages.
    pub fn asymmetric_links(&self) -> Vec<(AreaIdx, AreaIdx)> {
        let mut result = Vec::new();
        for a in self.area_indices() {
            for &b in self.neighbours(a) {
                if !self.neighbours(b).contains(&a) {
                    result.push((a, b));
                }
            }
        }
        result
    }

    /// The connected component of every area, links taken both ways; components are numbered
    /// from 0 in order of their first area.
    pub fn components(&self) -> (usize, Vec<u32>) {
        let n = self.areas.len();
        let mut parent: Vec<u32> = (0..n as u32).collect();
        fn root(parent: &mut [u32], mut x: u32) -> u32 {
            while parent[x as usize] != x {
                let up = parent[parent[x as usize] as usize];
                parent[x as usize] = up;
                x = up;
            }
            x
        }
        for a in self.area_indices() {
            for &b in self.neighbours(a) {
                let (ra, rb) = (root(&mut parent, a.0), root(&mut parent, b.0));
                if ra != rb {
                    parent[ra.max(rb) as usize] = ra.min(rb);
                }
            }
        }
        let mut number = vec![u32::MAX; n];
        let mut count = 0u32;
        let mut component = Vec::with_capacity(n);
        for i in 0..n as u32 {
            let r = root(&mut parent, i) as usize;
            if number[r] == u32::MAX {
                number[r] = count;
                count += 1;
            }
            component.push(number[r]);
        }
        (count as usize, component)
    }

    /// The largest GML area id (entity id); fresh entity ids for humans start above it.
    pub fn max_area_id(&self) -> Option<GmlId> {
        self.areas.iter().map(|a| a.id).max()
    }
}
