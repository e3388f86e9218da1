//! The city generator behind `rescue gen-map`: a deterministic RCRS city with exactly the
//! requested numbers of buildings, roads, civilians and agents, as an in-memory [`Map`] and
//! [`Scenario`] (so the simulator can run on it without files) and, through
//! [`write_map_dir`](crate::map::write_map_dir), as a map directory RCRS reads.
//!
//! The city is a grid-ish street plan (`layout`): jittered blocks of 40–170 m between roads
//! 3–8 m wide, split into intersection squares and segment pieces as RCRS maps are, a few
//! segments left out for T-junctions and dead ends. Buildings (`place`) are rectangles of
//! 8–40 m along the roads, each reaching a road through one shared edge, its entrance: either
//! directly or through a small entrance piece, which is itself a road. Exact counts come from
//! the plan's choice (bigger blocks for fewer roads per building, smaller ones or parks for more)
//! and two fine adjustments: entrance pieces (at most one per building) and cutting segments into
//! more pieces. `planar` turns the rectangles into shared nodes and edges, and the map is built
//! through [`MapBuilder`], so it gets the loader's checks. Then `people` adds the scenario.
//!
//! Any number of roads from 1 up works, provided there are enough for the buildings: with very
//! few roads the city is one long street (pieces of at most 150 m, buildings on both sides), so
//! `roads ≥ buildings / 30 + 1` always works and far fewer give [`GenError::TooFewRoads`], which
//! names a road count that works. More roads than buildings need is never a problem: the grid
//! grows and blocks stay empty (parks). Everything random comes from [`SplitMix64`](splitmix::SplitMix64) streams of the
//! seed, so a seed always gives the same city (and byte-identical files).
//!
//! Sizes: time is O(n log n) in the number of areas (sorting the sides by line) and memory
//! O(n); in a release build 100,000 buildings and 210,000 roads take about a second to generate
//! and half a second to write (483 MB of GML).

mod layout;
mod people;
mod place;
mod planar;

use crate::map::{Aftershock, BuildError, Building, FaceEdge, Map, MapBuilder, Scenario};
use crate::settings::Settings;
use layout::{Shape, M};
use place::RoadKind;
use planar::Face;
use std::path::Path;

/// The largest counts accepted (memory, not the method, is the limit).
pub const MAX_BUILDINGS: usize = 1_000_000;
pub const MAX_ROADS: usize = 4_000_000;
pub const MAX_HUMANS: usize = 10_000_000;

/// Agent shares of fire brigades, police forces and ambulance teams, in percent (about the
/// proportions of RCRS competition scenarios).
pub const AGENT_SHARES: [u32; 3] = [40, 30, 30];

/// The chance, in percent, that a generated agent starts inside a plain building or gas
/// station by default.
pub const AGENTS_INSIDE: u32 = 15;

/// The presets' names.
pub const PRESETS: [&str; 2] = ["kobe", "montreal"];

/// What to generate. Buildings include the refuges, centres and gas stations.
#[derive(Debug, Clone, PartialEq)]
pub struct Spec {
    pub buildings: usize,
    pub roads: usize,
    pub civilians: usize,
    /// Split into fire brigades, police forces and ambulance teams by [`AGENT_SHARES`].
    pub agents: usize,
    /// The chance, in percent, that an agent starts inside a plain building or gas station.
    pub agents_inside: u32,
    pub seed: u64,
    pub refuges: usize,
    pub fire_stations: usize,
    pub police_offices: usize,
    pub ambulance_centres: usize,
    pub gas_stations: usize,
    pub hydrants: usize,
    /// Buildings burning at time 0.
    pub fires: usize,
    pub aftershocks: Vec<Aftershock>,
    /// Floors go from 1 to this (taller near the middle of the city).
    pub max_floor: u32,
    /// Refuges' `refillCapacity` (their beds follow their size).
    pub refill_capacity: u32,
}

impl Spec {
    /// The counts, with the special buildings scaled to them: one refuge per 120 buildings (at
    /// least one from 10 buildings), one centre of each service from 40 buildings, one gas
    /// station per 150 buildings, one hydrant per 40 roads, no fires, floors up to 3 (5 from
    /// 10,000 buildings), [`AGENTS_INSIDE`] percent of agents inside buildings.
    pub fn new(buildings: usize, roads: usize, civilians: usize, agents: usize, seed: u64) -> Spec {
        let centres = usize::from(buildings >= 40);
        Spec {
            buildings,
            roads,
            civilians,
            agents,
            agents_inside: AGENTS_INSIDE,
            seed,
            refuges: if buildings >= 10 { (buildings / 120).max(1) } else { 0 },
            fire_stations: centres,
            police_offices: centres,
            ambulance_centres: centres,
            gas_stations: buildings / 150,
            hydrants: roads / 40,
            fires: 0,
            aftershocks: Vec::new(),
            max_floor: if buildings >= 10_000 { 5 } else { 3 },
            refill_capacity: 1000,
        }
    }

    /// A published scenario size with special buildings chosen here (the RCRS files' own
    /// choices are not reproduced): `kobe` 757 buildings, 1602 roads, 200 civilians, 90 agents,
    /// 7 refuges, one centre of each service, 5 gas stations, 40 hydrants, 5 fires; `montreal`
    /// 927 buildings, 3059 roads, 100 civilians, 36 agents, 6 refuges, one centre of each,
    /// 6 gas stations, 60 hydrants, 4 fires. Seed 1.
    pub fn preset(name: &str) -> Option<Spec> {
        let (b, r, c, a, refuges, gas, hydrants, fires) = match name {
            "kobe" => (757, 1602, 200, 90, 7, 5, 40, 5),
            "montreal" => (927, 3059, 100, 36, 6, 6, 60, 4),
            _ => return None,
        };
        Some(Spec {
            refuges,
            fire_stations: 1,
            police_offices: 1,
            ambulance_centres: 1,
            gas_stations: gas,
            hydrants,
            fires,
            ..Spec::new(b, r, c, a, 1)
        })
    }

    /// Fire brigades, police forces and ambulance teams: [`AGENT_SHARES`] of the agents,
    /// rounded by largest remainder (ties to the earlier service), so they add up.
    pub fn agent_split(&self) -> [usize; 3] {
        let total: u64 = AGENT_SHARES.iter().map(|&s| u64::from(s)).sum();
        let a = self.agents as u64;
        let mut split = AGENT_SHARES.map(|s| (a * u64::from(s) / total) as usize);
        let mut left = self.agents - split.iter().sum::<usize>();
        let mut order = [0, 1, 2];
        order.sort_by_key(|&i| std::cmp::Reverse(a * u64::from(AGENT_SHARES[i]) % total));
        for i in order {
            if left > 0 {
                split[i] += 1;
                left -= 1;
            }
        }
        split
    }

    /// Refuges, centres and gas stations together.
    pub fn special_buildings(&self) -> usize {
        self.refuges + self.fire_stations + self.police_offices + self.ambulance_centres + self.gas_stations
    }

    /// The settings to write with the city: the defaults, with `random.seed` the city's seed and
    /// the floor cap the city's.
    pub fn settings(&self) -> Settings {
        let defaults = Settings::default();
        let gis = crate::settings::Gis { max_floor: self.max_floor, ..defaults.gis.clone() };
        Settings { random_seed: Some(self.seed), gis, ..defaults }
    }
}

/// Why a city cannot be generated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GenError {
    #[error("a city needs at least one road")]
    NoRoads,
    #[error("{what} {value} is more than the generator takes ({max})")]
    TooLarge { what: &'static str, value: usize, max: usize },
    #[error("{roads} road(s) cannot serve {buildings} buildings: {}", match needed {
        Some(n) => format!("this city needs at least {n} roads (or fewer buildings)"),
        None => "try more roads or fewer buildings".to_string(),
    })]
    TooFewRoads { buildings: usize, roads: usize, needed: Option<usize> },
    #[error("{special} refuges, centres and gas stations do not fit in {buildings} buildings")]
    TooManySpecial { special: usize, buildings: usize },
    #[error("{fires} fires need as many plain buildings, but only {plain} buildings are plain")]
    TooManyFires { fires: usize, plain: usize },
    #[error("{hydrants} hydrants need as many roads, but there are only {roads}")]
    TooManyHydrants { hydrants: usize, roads: usize },
    #[error("the floor cap must be at least 1")]
    NoFloors,
    #[error("unknown preset {0:?} (known: kobe, montreal)")]
    UnknownPreset(String),
    /// A bug: the generated pieces do not make a consistent map.
    #[error("internal error: the generated map is inconsistent: {0}")]
    Internal(String),
}

/// How the city was laid out, for the summary line.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// Blocks across and up; (0, 0) for a single street.
    pub blocks: (u32, u32),
    /// Mean block size, m (the street's length for a single street).
    pub block_m: f64,
    pub intersections: usize,
    /// Pieces the segments were cut into.
    pub pieces: usize,
    /// Buildings with an entrance piece.
    pub entrances: usize,
    /// Width and height of the map, m.
    pub size_m: (f64, f64),
}

/// A generated city.
#[derive(Debug, Clone)]
pub struct City {
    pub map: Map,
    pub scenario: Scenario,
    pub layout: Layout,
}

impl City {
    /// Generates the city of `spec`, or says why the counts are impossible.
    pub fn generate(spec: &Spec) -> Result<City, GenError> {
        check(spec)?;
        let (b, r) = (spec.buildings as u64, spec.roads as u64);
        let Some(plan) = layout::choose(spec.seed, b, r) else {
            let needed = layout::fewest_roads(spec.seed, b, MAX_ROADS as u64).map(|n| n as usize);
            return Err(GenError::TooFewRoads { buildings: spec.buildings, roads: spec.roads, needed });
        };
        let allocation = plan
            .totals()
            .allocate(b, r)
            .ok_or_else(|| GenError::Internal("the chosen plan does not fit the counts".into()))?;
        let placed = place::place(&plan, spec.seed, b, allocation, spec.max_floor);
        if placed.buildings.len() != spec.buildings || placed.roads.len() != spec.roads {
            return Err(GenError::Internal(format!(
                "placed {} buildings and {} roads",
                placed.buildings.len(),
                placed.roads.len()
            )));
        }
        let mut map = build(&placed).map_err(|e| GenError::Internal(e.to_string()))?;
        let kinds: Vec<RoadKind> = placed.roads.iter().map(|&(_, k)| k).collect();
        let scenario = people::populate(spec, &mut map, &kinds);
        let count = |kind| kinds.iter().filter(|&&k| k == kind).count();
        let bounds = map.bounds();
        let (blocks, block_m) = match plan.shape {
            Shape::Grid { nx, ny, block } => ((nx, ny), (block / M) as f64),
            Shape::Street { length } => ((0, 0), length as f64 / M as f64),
        };
        let layout = Layout {
            blocks,
            block_m,
            intersections: count(RoadKind::Intersection),
            pieces: count(RoadKind::Piece),
            entrances: count(RoadKind::Entrance),
            size_m: (bounds.max_x - bounds.min_x, bounds.max_y - bounds.min_y),
        };
        Ok(City { map, scenario, layout })
    }

    /// Writes the city as a map directory (`dir/map/`, `dir/config/`) with `settings`.
    pub fn write(&self, dir: &Path, settings: &Settings) -> crate::Result<()> {
        crate::map::write_map_dir(dir, &self.map, &self.scenario, settings)
    }
}

/// The map and scenario of `spec` (see [`City::generate`]).
pub fn generate(spec: &Spec) -> Result<(Map, Scenario), GenError> {
    City::generate(spec).map(|c| (c.map, c.scenario))
}

/// Rejects counts no city can have, before any work.
fn check(spec: &Spec) -> Result<(), GenError> {
    let limits = [
        ("buildings", spec.buildings, MAX_BUILDINGS),
        ("roads", spec.roads, MAX_ROADS),
        ("civilians", spec.civilians, MAX_HUMANS),
        ("agents", spec.agents, MAX_HUMANS),
    ];
    for (what, value, max) in limits {
        if value > max {
            return Err(GenError::TooLarge { what, value, max });
        }
    }
    if spec.roads == 0 {
        return Err(GenError::NoRoads);
    }
    if spec.max_floor == 0 {
        return Err(GenError::NoFloors);
    }
    let special = spec.special_buildings();
    if special > spec.buildings {
        return Err(GenError::TooManySpecial { special, buildings: spec.buildings });
    }
    if spec.fires > spec.buildings - special {
        return Err(GenError::TooManyFires { fires: spec.fires, plain: spec.buildings - special });
    }
    if spec.hydrants > spec.roads {
        return Err(GenError::TooManyHydrants { hydrants: spec.hydrants, roads: spec.roads });
    }
    Ok(())
}

/// Builds the map from the rectangles: area ids 1.. (buildings, then roads), then node ids,
/// then edge ids, all in one id space as in RCRS maps, where they never collide.
fn build(placed: &place::Placed) -> Result<Map, BuildError> {
    let mut faces = Vec::with_capacity(placed.buildings.len() + placed.roads.len());
    faces.extend(placed.buildings.iter().map(|l| Face { rect: l.rect, road: false, front: Some(l.front) }));
    faces.extend(placed.roads.iter().map(|&(rect, _)| Face { rect, road: true, front: None }));
    let planar = planar::planarize(&faces);
    let id = |n: usize| u32::try_from(n).unwrap_or(u32::MAX);
    let node_base = 1 + faces.len();
    let edge_base = node_base + planar.nodes.len();
    let mut builder = MapBuilder::new();
    for (i, &(x, y)) in planar.nodes.iter().enumerate() {
        builder.add_node(id(node_base + i), x as f64 / M as f64, y as f64 / M as f64)?;
    }
    for (i, &(a, b)) in planar.edges.iter().enumerate() {
        builder.add_edge(id(edge_base + i), id(node_base + a as usize), id(node_base + b as usize))?;
    }
    let mut sides = Vec::new();
    for (f, face) in faces.iter().enumerate() {
        sides.clear();
        sides.extend(planar.polygon(f).iter().map(|&(edge, forward, neighbour)| FaceEdge {
            edge: id(edge_base + edge as usize),
            forward,
            neighbour: neighbour.map(|n| id(1 + n as usize)),
        }));
        if face.road {
            builder.add_road(id(1 + f), &sides)?;
        } else {
            let lot = &placed.buildings[f];
            let building = Building { floors: lot.floors, code: lot.code, ..Building::default() };
            builder.add_building(id(1 + f), &sides, building)?;
        }
    }
    builder.build()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agent_split_adds_up() {
        let split = |a| Spec::new(0, 1, 0, a, 0).agent_split();
        assert_eq!(split(90), [36, 27, 27]);
        assert_eq!(split(36), [14, 11, 11]);
        assert_eq!(split(1), [1, 0, 0]);
        assert_eq!(split(2), [1, 1, 0]);
        assert_eq!(split(3), [1, 1, 1]);
        for a in 0..200 {
            assert_eq!(split(a).iter().sum::<usize>(), a);
        }
    }

    #[test]
    fn exact_counts_and_a_connected_city() {
        for (b, r) in [(0, 1), (0, 5), (1, 1), (3, 2), (10, 25), (37, 58), (60, 20), (5, 300)] {
            let spec = Spec::new(b, r, 7, 5, 11);
            let city = City::generate(&spec).unwrap_or_else(|e| panic!("{b}/{r}: {e}"));
            let map = &city.map;
            assert_eq!((map.building_count(), map.road_count()), (b, r), "{:?}", city.layout);
            assert_eq!(map.components().0, 1, "{b}/{r}");
            assert!(map.asymmetric_links().is_empty());
            for (i, _, _) in map.buildings() {
                assert!(map.neighbours(i).iter().any(|&n| map.area(n).is_road()), "{b}/{r}: building {i:?}");
            }
            assert_eq!(city.scenario.civilians.len(), 7);
            let s = &city.scenario;
            assert_eq!(s.fire_brigades.len() + s.police_forces.len() + s.ambulance_teams.len(), 5);
        }
    }

    #[test]
    fn rectangles_never_overlap() {
        for seed in 0..6 {
            let spec = Spec::new(150, 320, 0, 0, seed);
            let (b, r) = (spec.buildings as u64, spec.roads as u64);
            let plan = layout::choose(seed, b, r).unwrap();
            let placed = place::place(&plan, seed, b, plan.totals().allocate(b, r).unwrap(), 3);
            let rects: Vec<_> =
                placed.buildings.iter().map(|l| l.rect).chain(placed.roads.iter().map(|&(r, _)| r)).collect();
            for (i, a) in rects.iter().enumerate() {
                assert!(a.x0 < a.x1 && a.y0 < a.y1);
                for b in &rects[i + 1..] {
                    assert!(!a.overlaps(b), "seed {seed}: {a:?} {b:?}");
                }
            }
        }
    }

    #[test]
    fn impossible_counts_are_errors() {
        let e = |spec: Spec| City::generate(&spec).unwrap_err();
        assert_eq!(e(Spec::new(10, 0, 0, 0, 1)), GenError::NoRoads);
        let GenError::TooFewRoads { needed: Some(n), .. } = e(Spec::new(3000, 2, 0, 0, 1)) else { panic!() };
        assert!(n > 2 && City::generate(&Spec { refuges: 0, ..Spec::new(3000, n, 0, 0, 1) }).is_ok());
        assert_eq!(
            e(Spec { refuges: 4, ..Spec::new(3, 10, 0, 0, 1) }),
            GenError::TooManySpecial { special: 4, buildings: 3 }
        );
        assert_eq!(e(Spec { fires: 4, ..Spec::new(3, 10, 0, 0, 1) }), GenError::TooManyFires { fires: 4, plain: 3 });
        assert!(matches!(e(Spec { hydrants: 11, ..Spec::new(3, 10, 0, 0, 1) }), GenError::TooManyHydrants { .. }));
        assert!(matches!(e(Spec::new(MAX_BUILDINGS + 1, 10, 0, 0, 1)), GenError::TooLarge { .. }));
    }
}
