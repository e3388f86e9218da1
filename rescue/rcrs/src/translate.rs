//! The world of this project in RCRS terms: areas, humans and blockades as entities with RCRS
//! property URNs in RCRS units (millimetres, m², litres, °C, HP out of 10,000), and agents'
//! commands as the simulator's actions.
//!
//! Entity ids are the world's own: an area's GML id, a human's and a blockade's entity id.
//! Where the world has no finer state than RCRS's properties ask for, the entity says what the
//! world knows:
//! - humans stand at their area's centroid (`X`, `Y`), face east (`DIRECTION` 0) and have an
//!   empty `POSITION_HISTORY`;
//! - a blockade's outline (`APEXES`) is a square centred where it lies, of the area its repair
//!   cost gives (m²), since the world keeps no outline;
//! - `BUILDING_ATTRIBUTES` is 0, and `IGNITION` is never sent (perception does not report it).

use crate::entity::{ChangeSet, Edge, Entity, EntityId, Property, Value};
use crate::message::Act;
use crate::urn::{EntityUrn, PropertyUrn as P};
use rescue_world::map::{AreaIdx, AreaKind, BuildingKind, Point};
use rescue_world::sim::perception::{Observation, SeenBlockade};
use rescue_world::sim::world::{Blockade, Human, HumanKind};
use rescue_world::sim::{Action, City, World};

/// The entity type of an area.
pub fn area_urn(city: &City, area: AreaIdx) -> EntityUrn {
    match &city.map.area(area).kind {
        AreaKind::Road(r) if r.hydrant => EntityUrn::HYDRANT,
        AreaKind::Road(_) => EntityUrn::ROAD,
        AreaKind::Building(b) => match b.kind {
            BuildingKind::Plain => EntityUrn::BUILDING,
            BuildingKind::Refuge { .. } => EntityUrn::REFUGE,
            BuildingKind::FireStation => EntityUrn::FIRE_STATION,
            BuildingKind::PoliceOffice => EntityUrn::POLICE_OFFICE,
            BuildingKind::AmbulanceCentre => EntityUrn::AMBULANCE_CENTRE,
            BuildingKind::GasStation => EntityUrn::GAS_STATION,
        },
    }
}

/// The entity type of a human.
pub fn human_urn(kind: HumanKind) -> EntityUrn {
    match kind {
        HumanKind::Civilian => EntityUrn::CIVILIAN,
        HumanKind::FireBrigade => EntityUrn::FIRE_BRIGADE,
        HumanKind::PoliceForce => EntityUrn::POLICE_FORCE,
        HumanKind::AmbulanceTeam => EntityUrn::AMBULANCE_TEAM,
    }
}

/// The kind of human an entity type is, if it is one.
pub fn human_kind(urn: EntityUrn) -> Option<HumanKind> {
    Some(match urn {
        EntityUrn::CIVILIAN => HumanKind::Civilian,
        EntityUrn::FIRE_BRIGADE => HumanKind::FireBrigade,
        EntityUrn::POLICE_FORCE => HumanKind::PoliceForce,
        EntityUrn::AMBULANCE_TEAM => HumanKind::AmbulanceTeam,
        _ => return None,
    })
}

fn id(value: u32) -> EntityId {
    // Entity ids of RCRS maps and of this world are below 2³¹.
    value as EntityId
}

fn int(value: impl TryInto<i32>) -> Value {
    Value::Int(value.try_into().unwrap_or(i32::MAX))
}

/// An area with what does not change: its outline, neighbours and building attributes. Its
/// blockades and a building's fire are left out, as RCRS hides them from an agent's initial
/// world. (Left out rather than sent undefined: the reference client cannot read an undefined
/// blockade list.)
pub fn area(city: &City, area: AreaIdx) -> Entity {
    let a = city.map.area(area);
    let mut properties = vec![
        Property::new(P::X, int(a.centroid.x)),
        Property::new(P::Y, int(a.centroid.y)),
        Property::new(P::EDGES, Value::Edges(edges(city, area))),
        Property::new(P::APEXES, Value::IntList(a.polygon().flat_map(|p| [p.x, p.y]).collect())),
    ];
    if let AreaKind::Building(b) = &a.kind {
        properties.extend([
            Property::new(P::FLOORS, int(b.floors)),
            Property::new(P::BUILDING_ATTRIBUTES, Value::Int(0)),
            Property::new(P::BUILDING_CODE, int(b.code)),
            Property::new(P::BUILDING_AREA_GROUND, int(a.ground_area)),
            Property::new(P::BUILDING_AREA_TOTAL, int(a.total_area())),
            Property::new(P::IMPORTANCE, int(b.importance)),
        ]);
        if let BuildingKind::Refuge { bed_capacity, refill_capacity } = b.kind {
            properties.extend([
                Property::new(P::CAPACITY, int(b.capacity)),
                Property::new(P::BEDCAPACITY, int(bed_capacity)),
                Property::new(P::REFILLCAPACITY, int(refill_capacity)),
            ]);
        }
    }
    Entity { urn: area_urn(city, area), id: id(a.id), properties }
}

/// The sides of an area's outline, with the GML id of the area across each passable one.
fn edges(city: &City, area: AreaIdx) -> Vec<Edge> {
    city.map
        .area(area)
        .edges
        .iter()
        .map(|e| Edge {
            start_x: e.start.x,
            start_y: e.start.y,
            end_x: e.end.x,
            end_y: e.end.y,
            neighbour: e.neighbour.map_or(0, |n| id(city.map.area(n).id)),
        })
        .collect()
}

/// The entity id of where a human is: the ambulance carrying it, or its area.
fn position(city: &City, world: &World, h: &Human) -> EntityId {
    match h.carried_by {
        Some(ambulance) => id(world.humans[ambulance as usize].id),
        None => id(city.map.area(h.area).id),
    }
}

/// A human as the kernel knows it, every property defined.
pub fn human(city: &City, world: &World, index: usize) -> Entity {
    let h = &world.humans[index];
    let at = city.map.area(h.area).centroid;
    let mut properties = vec![
        Property::new(P::X, int(at.x)),
        Property::new(P::Y, int(at.y)),
        Property::new(P::POSITION, Value::Int(position(city, world, h))),
        Property::new(P::POSITION_HISTORY, Value::IntList(Vec::new())),
        Property::new(P::DIRECTION, Value::Int(0)),
        Property::new(P::STAMINA, int(h.stamina)),
        Property::new(P::HP, int(h.hp)),
        Property::new(P::DAMAGE, int(h.damage)),
        Property::new(P::BURIEDNESS, int(h.buriedness)),
        Property::new(P::TRAVEL_DISTANCE, int(h.travel)),
    ];
    if h.kind == HumanKind::FireBrigade {
        properties.push(Property::new(P::WATER_QUANTITY, int(h.water)));
    }
    Entity { urn: human_urn(h.kind), id: id(h.id), properties }
}

/// Another agent in an initial world: where it is, nothing more.
pub fn human_position(city: &City, world: &World, index: usize) -> Entity {
    let h = &world.humans[index];
    Entity {
        urn: human_urn(h.kind),
        id: id(h.id),
        properties: vec![Property::new(P::POSITION, Value::Int(position(city, world, h)))],
    }
}

/// The initial world of the agent controlling `entity`: every road and building with what
/// does not change, every other platoon agent's position, and the agent's own entity whole.
/// Civilians and blockades are left to perception.
pub fn initial_world(city: &City, world: &World, entity: EntityId) -> Vec<Entity> {
    let mut out: Vec<Entity> = city.map.area_indices().map(|a| area(city, a)).collect();
    for (i, h) in world.humans.iter().enumerate() {
        if id(h.id) == entity {
            out.push(human(city, world, i));
        } else if h.kind.is_agent() {
            out.push(human_position(city, world, i));
        }
    }
    out
}

/// A blockade as it is seen.
pub fn blockade(city: &City, b: &Blockade) -> Entity {
    seen_blockade(
        id(city.map.area(b.road).id),
        &SeenBlockade { id: b.id, repair_cost: b.repair_cost, x: b.position.x, y: b.position.y },
    )
}

fn seen_blockade(road: EntityId, b: &SeenBlockade) -> Entity {
    let half = ((f64::from(b.repair_cost)).sqrt() * 500.0).round() as i32;
    let apexes = vec![b.x - half, b.y - half, b.x + half, b.y - half, b.x + half, b.y + half, b.x - half, b.y + half];
    Entity {
        urn: EntityUrn::BLOCKADE,
        id: id(b.id),
        properties: vec![
            Property::new(P::X, Value::Int(b.x)),
            Property::new(P::Y, Value::Int(b.y)),
            Property::new(P::POSITION, Value::Int(road)),
            Property::new(P::REPAIR_COST, int(b.repair_cost)),
            Property::new(P::APEXES, Value::IntList(apexes)),
        ],
    }
}

/// What an agent perceives, as the changes of a `KA_SENSE`: the buildings' fire and damage,
/// the roads' blockades (and the blockades themselves), the humans in sight as perception
/// rounds them, and the agent's own entity whole. `deletes` is left to the caller, who knows
/// which blockades the agent was told of.
pub fn perceived(city: &City, world: &World, agent: Option<usize>, seen: &Observation) -> ChangeSet {
    let mut changes = Vec::new();
    for b in &seen.buildings {
        changes.push(Entity {
            urn: area_urn(city, b.area),
            id: id(city.map.area(b.area).id),
            properties: vec![
                Property::new(P::FIERYNESS, Value::Int(i32::from(b.fieryness))),
                Property::new(P::TEMPERATURE, int(b.temperature)),
                Property::new(P::BROKENNESS, Value::Int(i32::from(b.brokenness))),
            ],
        });
    }
    for r in &seen.roads {
        let road = id(city.map.area(r.area).id);
        changes.push(Entity {
            urn: area_urn(city, r.area),
            id: road,
            properties: vec![Property::new(
                P::BLOCKADES,
                Value::IntList(r.blockades.iter().map(|b| id(b.id)).collect()),
            )],
        });
        changes.extend(r.blockades.iter().map(|b| seen_blockade(road, b)));
    }
    for h in &seen.humans {
        let at: Point = city.map.area(h.area).centroid;
        let position = match h.carried_by {
            Some(ambulance) => id(ambulance),
            None => id(city.map.area(h.area).id),
        };
        changes.push(Entity {
            urn: human_urn(h.kind),
            id: id(h.id),
            properties: vec![
                Property::new(P::X, int(at.x)),
                Property::new(P::Y, int(at.y)),
                Property::new(P::POSITION, Value::Int(position)),
                Property::new(P::HP, int(h.hp)),
                Property::new(P::DAMAGE, int(h.damage)),
                Property::new(P::BURIEDNESS, int(h.buriedness)),
            ],
        });
    }
    if let Some(i) = agent {
        changes.push(human(city, world, i));
    }
    ChangeSet { changes, deletes: Vec::new() }
}

/// Why a command has no action in the simulator.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum Untranslatable {
    #[error("{0} is no area of this map")]
    NoArea(EntityId),
    #[error("{0} is no blockade")]
    NoBlockade(EntityId),
    #[error("{0} is no human")]
    NoHuman(EntityId),
    #[error("the path is empty")]
    EmptyPath,
    #[error("{0} is no message for the simulator")]
    NotAnAction(&'static str),
}

/// The simulator's action for an agent's command. A move goes towards the last area of its
/// path by the simulator's own route, as far as one step walks; `AK_CLEAR_AREA` clears the
/// road the agent stands on; `AK_EXTINGUISH` pours what the agent asked for.
pub fn action(city: &City, world: &World, agent: usize, act: &Act) -> Result<Action, Untranslatable> {
    let area_of = |e: EntityId| -> Result<AreaIdx, Untranslatable> {
        u32::try_from(e).ok().and_then(|g| city.map.area_by_id(g)).ok_or(Untranslatable::NoArea(e))
    };
    let human_of = |e: EntityId| -> Result<u32, Untranslatable> {
        u32::try_from(e).ok().filter(|&h| world.human_index(h).is_some()).ok_or(Untranslatable::NoHuman(e))
    };
    Ok(match act {
        Act::Rest => Action::Rest,
        Act::Move { path, .. } => Action::Move { to: area_of(*path.last().ok_or(Untranslatable::EmptyPath)?)? },
        Act::Extinguish { target, water } => {
            Action::Extinguish { building: area_of(*target)?, water: u32::try_from(*water).unwrap_or(0) }
        }
        Act::Clear { target } => {
            let b = u32::try_from(*target).ok().and_then(|b| world.blockades.iter().find(|x| x.id == b));
            Action::Clear { road: b.ok_or(Untranslatable::NoBlockade(*target))?.road }
        }
        Act::ClearArea { .. } => Action::Clear { road: world.humans[agent].area },
        Act::Rescue { target } => Action::Rescue { human: human_of(*target)? },
        Act::Load { target } => Action::Load { human: human_of(*target)? },
        Act::Unload => Action::Unload,
        other => return Err(Untranslatable::NotAnAction(other.urn().name())),
    })
}
