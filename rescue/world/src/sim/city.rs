//! What does not change while the simulation runs, computed once from the map: the buildings
//! in dense order with their fuel and heat capacity, which buildings radiate onto which, the
//! lengths of the passable links, the refuges and hydrants, and a grid to find areas near a
//! point. The changing state is [`World`](super::World); keeping the two apart makes a copy of
//! the world (for history) cost only what changes.

use super::params::Params;
use crate::map::{AreaIdx, BuildingKind, Map, Point};
use crate::settings::Settings;
use crate::Scenario;

/// A building's place in [`City::buildings`] and in the world's building states.
pub type BuildingSlot = u32;

/// The unchanging part of a simulation.
#[derive(Debug, Clone)]
pub struct City {
    pub map: Map,
    pub scenario: Scenario,
    pub settings: Settings,
    pub params: Params,
    /// Buildings in map order.
    pub buildings: Vec<CityBuilding>,
    /// The slot of each area's building, `None` for roads.
    slot_of: Vec<Option<BuildingSlot>>,
    /// For each building, the buildings its fire radiates onto, with the share of its
    /// radiation each receives.
    pub radiates_to: Vec<Vec<(BuildingSlot, f64)>>,
    /// Every area's neighbours with the length (mm) of the link to each, in the order of
    /// [`Map::neighbours`] and laid out as the map's adjacency is: a search reads one run of
    /// memory per area.
    links: Vec<(AreaIdx, u32)>,
    pub refuges: Vec<AreaIdx>,
    pub hydrants: Vec<AreaIdx>,
    pub grid: Grid,
    /// For each area, the distance from its centroid to its farthest corner, mm.
    extents: Vec<f64>,
    /// The largest of [`City::extent`].
    pub widest: f64,
}

/// A building's unchanging values.
#[derive(Debug, Clone)]
pub struct CityBuilding {
    pub area: AreaIdx,
    /// 0 wood, 1 steel, 2 concrete (unknown codes count as concrete).
    pub material: usize,
    pub floors: u32,
    /// Floor area, m² (ground area × floors).
    pub total_area: f64,
    /// Energy of its contents when nothing has burnt.
    pub fuel: f64,
    /// Heat capacity: energy per °C.
    pub capacity: f64,
    /// Refuges and centres do not burn (`resq-fire.<kind>_inflammable: false`).
    pub flammable: bool,
    /// The radius of a circle of its ground area, mm.
    pub radius: f64,
}

impl City {
    pub fn new(map: Map, scenario: Scenario, settings: Settings, params: Params) -> City {
        let mut buildings = Vec::new();
        let mut slot_of = vec![None; map.areas().len()];
        for (idx, area, b) in map.buildings() {
            slot_of[idx.index()] = Some(buildings.len() as BuildingSlot);
            let material = (b.code as usize).min(2);
            let total_area = f64::from(area.ground_area.max(1)) * f64::from(b.floors.max(1));
            let flammable = !matches!(
                b.kind,
                BuildingKind::Refuge { .. }
                    | BuildingKind::FireStation
                    | BuildingKind::PoliceOffice
                    | BuildingKind::AmbulanceCentre
            );
            buildings.push(CityBuilding {
                area: idx,
                material,
                floors: b.floors.max(1),
                total_area,
                fuel: total_area * params.energy[material],
                capacity: total_area * params.capacity[material],
                flammable,
                radius: (f64::from(area.ground_area.max(1)) / std::f64::consts::PI).sqrt() * 1000.0,
            });
        }
        let grid = Grid::new(&map, params.radiation_far.max(30_000.0) as i64);
        let radiates_to = radiation(&map, &buildings, &slot_of, &grid, &params);
        let mut links = Vec::new();
        for a in map.area_indices() {
            let here = map.area(a).centroid;
            links.extend(map.neighbours(a).iter().map(|&b| (b, distance(here, map.area(b).centroid).round() as u32)));
        }
        let refuges = map
            .buildings()
            .filter(|(_, _, b)| matches!(b.kind, BuildingKind::Refuge { .. }))
            .map(|(i, _, _)| i)
            .collect();
        let hydrants = map.roads().filter(|(_, _, r)| r.hydrant).map(|(i, _, _)| i).collect();
        let extents: Vec<f64> =
            map.areas().iter().map(|a| a.polygon().map(|p| distance(p, a.centroid)).fold(0.0, f64::max)).collect();
        let widest = extents.iter().copied().fold(0.0, f64::max);
        City {
            map,
            scenario,
            settings,
            params,
            buildings,
            slot_of,
            radiates_to,
            links,
            refuges,
            hydrants,
            grid,
            extents,
            widest,
        }
    }

    /// The city of a loaded map directory, with the config's random floors and building codes
    /// placed (seeded by its `random.seed`, 0 without one), as the RCRS kernel does at start.
    pub fn from_loaded(loaded: crate::LoadedMap, params: Params) -> City {
        let crate::LoadedMap { mut map, scenario, settings, .. } = loaded;
        map.apply_placement(&settings.gis, settings.random_seed.unwrap_or(0));
        City::new(map, scenario, settings, params)
    }

    /// The building slot of an area, if it is a building.
    pub fn slot(&self, area: AreaIdx) -> Option<BuildingSlot> {
        self.slot_of.get(area.index()).copied().flatten()
    }

    /// The distance from an area's centroid to its farthest corner, mm: no point of the area
    /// is farther.
    pub fn extent(&self, area: AreaIdx) -> f64 {
        self.extents[area.index()]
    }

    /// Whether this much debris (m²) makes an area impassable: it covers
    /// `Params::impassable_share` of it or more. The one rule of the simulator, the centre's
    /// knowledge and the planner.
    pub fn impassable(&self, area: AreaIdx, debris: u64) -> bool {
        debris > 0 && debris as f64 >= self.params.impassable_share * f64::from(self.map.area(area).ground_area.max(1))
    }

    /// An area's centroid, mm.
    pub fn position(&self, area: AreaIdx) -> Point {
        self.map.area(area).centroid
    }

    /// The neighbours of an area with the lengths of the links to them, mm.
    pub fn links(&self, area: AreaIdx) -> impl Iterator<Item = (AreaIdx, u32)> + '_ {
        self.links[self.map.neighbour_range(area)].iter().copied()
    }

    pub fn is_refuge(&self, area: AreaIdx) -> bool {
        matches!(self.map.area(area).building().map(|b| b.kind), Some(BuildingKind::Refuge { .. }))
    }

    pub fn is_hydrant(&self, area: AreaIdx) -> bool {
        self.map.area(area).road().is_some_and(|r| r.hydrant)
    }

    /// Beds of a refuge (0 for other areas).
    pub fn beds(&self, area: AreaIdx) -> u32 {
        match self.map.area(area).building().map(|b| b.kind) {
            Some(BuildingKind::Refuge { bed_capacity, .. }) => bed_capacity,
            _ => 0,
        }
    }
}

/// Straight-line distance, mm.
pub fn distance(a: Point, b: Point) -> f64 {
    let (dx, dy) = (f64::from(a.x) - f64::from(b.x), f64::from(a.y) - f64::from(b.y));
    (dx * dx + dy * dy).sqrt()
}

/// For each building, the buildings within the radiation's reach and their shares.
fn radiation(
    map: &Map,
    buildings: &[CityBuilding],
    slot_of: &[Option<BuildingSlot>],
    grid: &Grid,
    params: &Params,
) -> Vec<Vec<(BuildingSlot, f64)>> {
    let widest = buildings.iter().map(|b| b.radius).fold(0.0, f64::max);
    buildings
        .iter()
        .map(|from| {
            let here = map.area(from.area).centroid;
            let mut out = Vec::new();
            let reach = params.radiation_far + from.radius + widest;
            grid.near(here, reach as i64, |other| {
                let Some(slot) = slot_of[other.index()] else { return };
                if other == from.area {
                    return;
                }
                let to = &buildings[slot as usize];
                let gap = (distance(here, map.area(other).centroid) - from.radius - to.radius).max(0.0);
                if gap > params.radiation_far {
                    return;
                }
                let share = if gap <= params.radiation_near { 1.0 } else { (params.radiation_near / gap).powi(2) };
                out.push((slot, share));
            });
            out.sort_by_key(|&(slot, _)| slot);
            out
        })
        .collect()
}

/// Areas bucketed by the cell of their centroid, to find those near a point without looking
/// at every area.
#[derive(Debug, Clone)]
pub struct Grid {
    cell: i64,
    columns: i64,
    rows: i64,
    cells: Vec<Vec<AreaIdx>>,
}

impl Grid {
    pub fn new(map: &Map, cell: i64) -> Grid {
        let cell = cell.max(1);
        let (mut max_x, mut max_y) = (0i64, 0i64);
        for a in map.areas() {
            max_x = max_x.max(i64::from(a.centroid.x));
            max_y = max_y.max(i64::from(a.centroid.y));
        }
        let (columns, rows) = (max_x / cell + 1, max_y / cell + 1);
        let mut cells = vec![Vec::new(); (columns * rows) as usize];
        for idx in map.area_indices() {
            let p = map.area(idx).centroid;
            let (c, r) = (i64::from(p.x.max(0)) / cell, i64::from(p.y.max(0)) / cell);
            cells[(r.min(rows - 1) * columns + c.min(columns - 1)) as usize].push(idx);
        }
        Grid { cell, columns, rows, cells }
    }

    /// Calls `f` for every area whose centroid may lie within `reach` mm of `p` (a superset:
    /// the areas of the cells the square around `p` touches), in a fixed order.
    pub fn near(&self, p: Point, reach: i64, mut f: impl FnMut(AreaIdx)) {
        let cell = |v: i64, n: i64| (v.max(0) / self.cell).min(n - 1);
        let (x, y) = (i64::from(p.x), i64::from(p.y));
        for r in cell(y - reach, self.rows)..=cell(y + reach, self.rows) {
            for c in cell(x - reach, self.columns)..=cell(x + reach, self.columns) {
                for &a in &self.cells[(r * self.columns + c) as usize] {
                    f(a);
                }
            }
        }
    }
}
