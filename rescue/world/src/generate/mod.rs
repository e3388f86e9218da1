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
//! O(n); `README.md` gives the times measured.

mod layout;
mod people;
mod place;
mod planar;
mod spec;

use crate::map::{BuildError, Building, FaceEdge, Map, MapBuilder, Scenario};
use crate::settings::Settings;
use layout::{Shape, M};
use place::RoadKind;
use planar::Face;
use std::path::Path;

pub use spec::{Spec, AGENTS_INSIDE, AGENT_SHARES, MAX_BUILDINGS, MAX_HUMANS, MAX_ROADS, PRESETS};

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
pub struct GeneratedCity {
    pub map: Map,
    pub scenario: Scenario,
    pub layout: Layout,
}

impl GeneratedCity {
    /// Generates the city of `spec`, or says why the counts are impossible.
    pub fn generate(spec: &Spec) -> Result<GeneratedCity, GenError> {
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
        Ok(GeneratedCity { map, scenario, layout })
    }

    /// Writes the city as a map directory (`dir/map/`, `dir/config/`) with `settings`.
    pub fn write(&self, dir: &Path, settings: &Settings) -> crate::Result<()> {
        crate::map::write_map_dir(dir, &self.map, &self.scenario, settings)
    }
}

/// The map and scenario of `spec` (see [`GeneratedCity::generate`]).
pub fn generate(spec: &Spec) -> Result<(Map, Scenario), GenError> {
    GeneratedCity::generate(spec).map(|c| (c.map, c.scenario))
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
            let city = GeneratedCity::generate(&spec).unwrap_or_else(|e| panic!("{b}/{r}: {e}"));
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
        let e = |spec: Spec| GeneratedCity::generate(&spec).unwrap_err();
        assert_eq!(e(Spec::new(10, 0, 0, 0, 1)), GenError::NoRoads);
        let GenError::TooFewRoads { needed: Some(n), .. } = e(Spec::new(3000, 2, 0, 0, 1)) else { panic!() };
        assert!(n > 2 && GeneratedCity::generate(&Spec { refuges: 0, ..Spec::new(3000, n, 0, 0, 1) }).is_ok());
        assert_eq!(
            e(Spec { refuges: 4, ..Spec::new(3, 10, 0, 0, 1) }),
            GenError::TooManySpecial { special: 4, buildings: 3 }
        );
        assert_eq!(e(Spec { fires: 4, ..Spec::new(3, 10, 0, 0, 1) }), GenError::TooManyFires { fires: 4, plain: 3 });
        assert!(matches!(e(Spec { hydrants: 11, ..Spec::new(3, 10, 0, 0, 1) }), GenError::TooManyHydrants { .. }));
        assert!(matches!(e(Spec::new(MAX_BUILDINGS + 1, 10, 0, 0, 1)), GenError::TooLarge { .. }));
    }
}
