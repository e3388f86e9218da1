//! The counts `rescue map-info` prints: a quick check that a map directory loaded as expected,
//! in a form that is both readable (`name: value` lines) and scriptable (JSON, same names).

use super::model::{Bounds, BuildingKind, Map};
use super::scenario::Scenario;
use serde::Serialize;

/// What a map directory holds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapInfo {
    /// All buildings, refuges and centres included.
    pub buildings: usize,
    pub roads: usize,
    pub nodes: usize,
    pub edges: usize,
    pub civilians: usize,
    pub fire_brigades: usize,
    pub police_forces: usize,
    pub ambulance_teams: usize,
    pub refuges: usize,
    /// Fire stations, police offices and ambulance centres.
    pub centres: usize,
    pub hydrants: usize,
    pub gas_stations: usize,
    pub fires: usize,
    pub aftershocks: usize,
    /// Connected components of the passable graph (1 when everything is reachable).
    pub components: usize,
    /// Passable links without a link back.
    pub asymmetric_links: usize,
    /// Sum of building ground areas, m².
    pub building_area_m2: u64,
    /// Extent in the file's units (metres).
    pub bounds_m: Bounds,
}

impl MapInfo {
    pub fn new(map: &Map, scenario: &Scenario) -> MapInfo {
        let count = |pred: fn(BuildingKind) -> bool| map.buildings().filter(|(_, _, b)| pred(b.kind)).count();
        MapInfo {
            buildings: map.building_count(),
            roads: map.road_count(),
            nodes: map.nodes().len(),
            edges: map.edges().len(),
            civilians: scenario.civilians.len(),
            fire_brigades: scenario.fire_brigades.len(),
            police_forces: scenario.police_forces.len(),
            ambulance_teams: scenario.ambulance_teams.len(),
            refuges: count(|k| matches!(k, BuildingKind::Refuge { .. })),
            centres: count(BuildingKind::is_centre),
            hydrants: map.roads().filter(|(_, _, r)| r.hydrant).count(),
            gas_stations: count(|k| k == BuildingKind::GasStation),
            fires: scenario.fires.len(),
            aftershocks: scenario.aftershocks.len(),
            components: map.components().0,
            asymmetric_links: map.asymmetric_links().len(),
            building_area_m2: map.buildings().map(|(_, a, _)| u64::from(a.ground_area)).sum(),
            bounds_m: map.bounds(),
        }
    }

    /// One `name: value` line each, the counts first.
    pub fn to_text(&self) -> String {
        let b = &self.bounds_m;
        let counts = [
            ("buildings", self.buildings),
            ("roads", self.roads),
            ("nodes", self.nodes),
            ("edges", self.edges),
            ("civilians", self.civilians),
            ("fire_brigades", self.fire_brigades),
            ("police_forces", self.police_forces),
            ("ambulance_teams", self.ambulance_teams),
            ("refuges", self.refuges),
            ("centres", self.centres),
            ("hydrants", self.hydrants),
            ("gas_stations", self.gas_stations),
            ("fires", self.fires),
            ("aftershocks", self.aftershocks),
            ("components", self.components),
            ("asymmetric_links", self.asymmetric_links),
        ];
        let mut text = String::new();
        for (name, value) in counts {
            text.push_str(&format!("{name}: {value}\n"));
        }
        text.push_str(&format!("building_area_m2: {}\n", self.building_area_m2));
        text.push_str(&format!("bounds_m: {} {} {} {}\n", b.min_x, b.min_y, b.max_x, b.max_y));
        text
    }
}
