//! The entities agents may control: every platoon agent of the world and every centre
//! building, in the world's order, each free or taken by one connection.

use rescue_rcrs::translate::{area_urn, human_urn};
use rescue_rcrs::{EntityId, EntityUrn};
use rescue_world::map::{AreaIdx, BuildingKind};
use rescue_world::sim::{City, World};

/// Where a controllable entity lives in the world.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Body {
    /// A platoon agent: its index in `World::humans`.
    Human(usize),
    /// A centre: its building.
    Centre(AreaIdx),
}

/// One controllable entity.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Controllable {
    pub id: EntityId,
    pub urn: EntityUrn,
    pub body: Body,
    /// The connection that controls it.
    pub by: Option<u64>,
}

/// The world's controllable entities.
#[derive(Debug, Clone, Default)]
pub struct Controlled {
    pub entities: Vec<Controllable>,
}

impl Controlled {
    pub fn new(city: &City, world: &World) -> Controlled {
        let mut entities = Vec::new();
        for (i, h) in world.humans.iter().enumerate() {
            if h.kind.is_agent() {
                entities.push(Controllable {
                    id: h.id as EntityId,
                    urn: human_urn(h.kind),
                    body: Body::Human(i),
                    by: None,
                });
            }
        }
        for (area, a, b) in city.map.buildings() {
            if matches!(b.kind, BuildingKind::FireStation | BuildingKind::PoliceOffice | BuildingKind::AmbulanceCentre)
            {
                entities.push(Controllable {
                    id: a.id as EntityId,
                    urn: area_urn(city, area),
                    body: Body::Centre(area),
                    by: None,
                });
            }
        }
        Controlled { entities }
    }

    /// Takes the first free entity of a requested type, in the order of the request's types.
    pub fn take(&mut self, requested: &[EntityUrn], connection: u64) -> Option<&Controllable> {
        let i = requested.iter().find_map(|urn| self.entities.iter().position(|e| e.by.is_none() && e.urn == *urn))?;
        self.entities[i].by = Some(connection);
        Some(&self.entities[i])
    }

    /// Frees what `connection` controlled.
    pub fn free(&mut self, connection: u64) -> Option<EntityId> {
        let e = self.entities.iter_mut().find(|e| e.by == Some(connection))?;
        e.by = None;
        Some(e.id)
    }

    pub fn get(&self, id: EntityId) -> Option<&Controllable> {
        self.entities.iter().find(|e| e.id == id)
    }

    pub fn taken(&self) -> usize {
        self.entities.iter().filter(|e| e.by.is_some()).count()
    }
}
