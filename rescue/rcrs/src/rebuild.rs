//! The other way: the map an agent rebuilds from its initial world (`KA_CONNECT_OK`'s
//! entities), and the settings of its config. Nodes and edges get ids of their own (the
//! protocol carries only the sides' end points); areas keep theirs, with their outlines,
//! neighbours and building attributes, so the map is the kernel's map. (A road's ground area,
//! which RCRS does not send, is computed from the millimetres and may differ by 1 m².)

use crate::entity::{ChangeSet, Entity, EntityId, Value};
use crate::message::{Act, AgentCommand};
use crate::translate::human_kind;
use crate::urn::{EntityUrn, PropertyUrn as P};
use rescue_world::map::{AreaIdx, Building, BuildingKind, FaceEdge, GmlId, Map, MapBuilder, Point};
use rescue_world::sim::perception::{HelpCall, Observation, OwnState, SeenBlockade, SeenBuilding, SeenHuman, SeenRoad};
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
    #[error("KA_SENSE of agent {0} does not hold the agent itself with its POSITION")]
    NoSelf(EntityId),
    #[error("entity {entity}'s POSITION {position} is no area or human of this map")]
    NoPosition { entity: EntityId, position: i32 },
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

/// What an agent's `KA_SENSE` says it perceives, as the world's [`Observation`]: the inverse of
/// [`translate::perceived`](crate::translate::perceived), with the help calls among what it
/// heard (a civilian's `AK_SAY` "Help").
pub fn observation_of(
    map: &Map,
    time: u32,
    me: EntityId,
    updates: &ChangeSet,
    hearing: &[AgentCommand],
) -> Result<Observation, RebuildError> {
    let area_of = |id: i32| u32::try_from(id).ok().and_then(|g| map.area_by_id(g));
    let uint = |e: &Entity, urn: P| e.int(urn).and_then(|v| u32::try_from(v).ok()).unwrap_or(0);
    let own_entity = updates.changes.iter().find(|e| e.id == me);
    let own_entity = own_entity.filter(|e| e.int(P::POSITION).is_some()).ok_or(RebuildError::NoSelf(me))?;
    let own_position = own_entity.int(P::POSITION).unwrap_or_default();
    let from = area_of(own_position).ok_or(RebuildError::NoPosition { entity: me, position: own_position })?;
    let carried =
        |by: EntityId| updates.changes.iter().find(|e| e.id != by && e.int(P::POSITION) == Some(by)).map(|e| e.id);
    let own = human_kind(own_entity.urn).map(|kind| OwnState {
        id: me as u32,
        kind,
        area: from,
        hp: uint(own_entity, P::HP),
        damage: uint(own_entity, P::DAMAGE),
        buriedness: uint(own_entity, P::BURIEDNESS),
        stamina: uint(own_entity, P::STAMINA),
        water: uint(own_entity, P::WATER_QUANTITY),
        carrying: carried(me).map(|c| c as u32),
    });
    let mut obs = Observation::empty(time, from);
    obs.own = own;
    // Where each human in the change set is, by its POSITION: an area, or a carrier.
    let area_of_human = |e: &Entity| -> Result<(AreaIdx, Option<u32>), RebuildError> {
        let position = e.int(P::POSITION).unwrap_or_default();
        if let Some(a) = area_of(position) {
            return Ok((a, None));
        }
        let carrier = updates.changes.iter().find(|c| c.id == position && human_kind(c.urn).is_some());
        let at = carrier.and_then(|c| c.int(P::POSITION)).and_then(area_of);
        match at {
            Some(a) => Ok((a, Some(position as u32))),
            None => Err(RebuildError::NoPosition { entity: e.id, position }),
        }
    };
    for e in &updates.changes {
        let Some(area) = area_of(e.id).filter(|_| e.urn != EntityUrn::BLOCKADE && human_kind(e.urn).is_none()) else {
            if let Some(kind) = human_kind(e.urn).filter(|_| e.id != me) {
                let (area, carried_by) = area_of_human(e)?;
                obs.humans.push(SeenHuman {
                    id: e.id as u32,
                    kind,
                    area,
                    carried_by,
                    hp: uint(e, P::HP),
                    damage: uint(e, P::DAMAGE),
                    buriedness: uint(e, P::BURIEDNESS),
                });
            }
            continue;
        };
        if let Some(fieryness) = e.int(P::FIERYNESS) {
            obs.buildings.push(SeenBuilding {
                area,
                fieryness: u8::try_from(fieryness).unwrap_or(0),
                temperature: uint(e, P::TEMPERATURE),
                brokenness: u8::try_from(uint(e, P::BROKENNESS)).unwrap_or(0),
            });
        }
        if let Some(ids) = e.ints(P::BLOCKADES) {
            let blockades = ids
                .iter()
                .filter_map(|id| updates.changes.iter().find(|b| b.id == *id && b.urn == EntityUrn::BLOCKADE))
                .map(|b| SeenBlockade {
                    id: b.id as u32,
                    repair_cost: uint(b, P::REPAIR_COST),
                    x: b.int(P::X).unwrap_or_default(),
                    y: b.int(P::Y).unwrap_or_default(),
                })
                .collect();
            obs.roads.push(SeenRoad { area, blockades });
        }
    }
    for h in hearing {
        if matches!(&h.act, Act::Say { message } if message == b"Help") {
            obs.calls.push(HelpCall { civilian: h.agent as u32 });
        }
    }
    obs.buildings.sort_by_key(|b| b.area);
    obs.roads.sort_by_key(|r| r.area);
    obs.humans.sort_by_key(|h| h.id);
    obs.calls.sort_by_key(|c| c.civilian);
    obs.calls.dedup();
    Ok(obs)
}
