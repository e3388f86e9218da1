//! The other way: the map an agent rebuilds from its initial world (`KA_CONNECT_OK`'s
//! entities), and the settings of its config. Nodes and edges get ids of their own (the
//! protocol carries only the sides' end points); areas keep theirs, with their outlines,
//! neighbours and building attributes, so the map is the kernel's map. (A road's ground area,
//! which RCRS does not send, is computed from the millimetres and may differ by 1 m².)

use crate::entity::{Entity, Value};
use crate::urn::{EntityUrn, PropertyUrn as P};
use rescue_world::map::{Building, BuildingKind, FaceEdge, GmlId, Map, MapBuilder, Point};
use rescue_world::{Config, Settings};
use std::collections::{BTreeMap, HashMap};

/// Why an initial world gives no map.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RebuildError {
    #[error("area {0} has no EDGES")]
    NoEdges(i32),
    #[error("area {area}: {why}")]
    Area { area: i32, why: String },
    #[error("the areas do not make a map: {0}")]
    Map(String),
    #[error("the config: {0}")]
    Config(String),
}

fn area_kind(urn: EntityUrn) -> Option<Option<BuildingKind>> {
    Some(match urn {
        EntityUrn::ROAD | EntityUrn::HYDRANT => None,
        EntityUrn::BUILDING => Some(BuildingKind::Plain),
        EntityUrn::REFUGE => Some(BuildingKind::Refuge { bed_capacity: 0, refill_capacity: 0 }),
        EntityUrn::FIRE_STATION => Some(BuildingKind::FireStation),
        EntityUrn::POLICE_OFFICE => Some(BuildingKind::PoliceOffice),
        EntityUrn::AMBULANCE_CENTRE => Some(BuildingKind::AmbulanceCentre),
        EntityUrn::GAS_STATION => Some(BuildingKind::GasStation),
        _ => return None,
    })
}

fn uint(e: &Entity, urn: P, default: u32) -> u32 {
    e.int(urn).and_then(|v| u32::try_from(v).ok()).unwrap_or(default)
}

/// The map of the roads and buildings among `entities`, in their order.
pub fn map_of(entities: &[Entity]) -> Result<Map, RebuildError> {
    let areas: Vec<(&Entity, Option<BuildingKind>)> =
        entities.iter().filter_map(|e| area_kind(e.urn).map(|kind| (e, kind))).collect();
    let mut b = MapBuilder::in_kernel_units();
    let mut nodes: HashMap<Point, GmlId> = HashMap::new();
    let mut edges: HashMap<(Point, Point), GmlId> = HashMap::new();
    let mut faces = Vec::with_capacity(areas.len());
    for (e, _) in &areas {
        let Some(Value::Edges(sides)) = e.get(P::EDGES) else { return Err(RebuildError::NoEdges(e.id)) };
        let mut face = Vec::with_capacity(sides.len());
        for side in sides {
            let (start, end) = (Point { x: side.start_x, y: side.start_y }, Point { x: side.end_x, y: side.end_y });
            for p in [start, end] {
                if !nodes.contains_key(&p) {
                    let id = nodes.len() as GmlId + 1;
                    b.add_node_mm(id, p).map_err(|err| RebuildError::Map(err.to_string()))?;
                    nodes.insert(p, id);
                }
            }
            // One GML edge for both directions of a segment.
            let (key, forward) =
                if (start.x, start.y) <= (end.x, end.y) { ((start, end), true) } else { ((end, start), false) };
            let edge = match edges.get(&key) {
                Some(&id) => id,
                None => {
                    let id = edges.len() as GmlId + 1;
                    b.add_edge(id, nodes[&key.0], nodes[&key.1]).map_err(|err| RebuildError::Map(err.to_string()))?;
                    edges.insert(key, id);
                    id
                }
            };
            let neighbour = u32::try_from(side.neighbour).ok().filter(|&n| n != 0);
            face.push(FaceEdge { edge, forward, neighbour });
        }
        faces.push(face);
    }
    for ((e, kind), face) in areas.iter().zip(&faces) {
        let id = u32::try_from(e.id).map_err(|_| RebuildError::Area { area: e.id, why: "a negative id".into() })?;
        let added = match kind {
            None => b.add_road(id, face),
            Some(kind) => {
                let kind = match kind {
                    BuildingKind::Refuge { .. } => BuildingKind::Refuge {
                        bed_capacity: uint(e, P::BEDCAPACITY, 0),
                        refill_capacity: uint(e, P::REFILLCAPACITY, 0),
                    },
                    other => *other,
                };
                let building = Building {
                    floors: uint(e, P::FLOORS, 1),
                    code: uint(e, P::BUILDING_CODE, 0),
                    importance: uint(e, P::IMPORTANCE, 1),
                    capacity: uint(e, P::CAPACITY, 0),
                    kind,
                };
                b.add_building(id, face, building)
            }
        };
        added.map_err(|err| RebuildError::Area { area: e.id, why: err.detail() })?;
    }
    let mut map = b.build().map_err(|err| RebuildError::Map(err.to_string()))?;
    for (e, _) in &areas {
        let Some(a) = map.area_by_id(e.id as u32) else { continue };
        if let (Some(x), Some(y)) = (e.int(P::X), e.int(P::Y)) {
            let ground = e.int(P::BUILDING_AREA_GROUND).and_then(|g| u32::try_from(g).ok());
            map.set_measures(a, Point { x, y }, ground);
        }
        if e.urn == EntityUrn::HYDRANT {
            map.set_hydrant(a, true);
        }
    }
    Ok(map)
}

/// The typed settings of a config as a kernel sends it.
pub fn settings_of(config: &BTreeMap<String, String>) -> Result<Settings, RebuildError> {
    let mut c = Config::new();
    for (k, v) in config {
        c.set(k, v);
    }
    Settings::from_config(&c).map_err(|e| RebuildError::Config(e.to_string()))
}
