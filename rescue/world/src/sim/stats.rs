//! What a step did, in numbers.

use super::city::City;
use super::score;
use super::world::{fieryness, HumanKind, World};

/// The numbers of a world after a step.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Stats {
    pub time: u32,
    /// Buildings on fire (fieryness 1 to 3).
    pub fires: u32,
    /// Living humans still buried.
    pub buried: u32,
    /// Roads that cannot be walked through (see [`World::blocked_areas`]).
    pub blocked_roads: u32,
    /// Roads with any debris left.
    pub roads_with_debris: u32,
    pub civilians_alive: u32,
    /// Civilians alive in a refuge.
    pub civilians_in_refuges: u32,
    pub score: f64,
}

/// The numbers of a world.
pub fn stats(city: &City, world: &World) -> Stats {
    let alive_civilians = world.humans.iter().filter(|h| h.kind == HumanKind::Civilian && h.alive());
    Stats {
        time: world.time,
        fires: world.buildings.iter().filter(|b| fieryness::on_fire(b.fieryness)).count() as u32,
        buried: world.humans.iter().filter(|h| h.alive() && h.buriedness > 0).count() as u32,
        blocked_roads: world.blocked_areas(city).iter().filter(|&&b| b).count() as u32,
        roads_with_debris: world.roads_with_debris().len() as u32,
        civilians_alive: alive_civilians.clone().count() as u32,
        civilians_in_refuges: alive_civilians.filter(|h| h.carried_by.is_none() && city.is_refuge(h.area)).count()
            as u32,
        score: score::score(city, world).total,
    }
}
