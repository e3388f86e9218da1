//! The RCRS test map (`shared/maps/test`, read in place): the counts of the paper's Table 1, the
//! geometry invariants a simulator relies on, the 2017 scenario and the config, and a digest of
//! everything the loader gives, so that any change in what it reads shows.

use rescue_world::map::{AreaIdx, BuildingKind, Material};
use rescue_world::{load, load_with, LoadOptions, LoadedMap, MapInfo};
use std::collections::VecDeque;
use std::path::PathBuf;

fn test_dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/maps/test"))
}

fn counts(loaded: &LoadedMap) -> [usize; 10] {
    let i = MapInfo::new(&loaded.map, &loaded.scenario);
    [
        i.buildings,
        i.roads,
        i.nodes,
        i.edges,
        i.civilians,
        i.fire_brigades,
        i.police_forces,
        i.ambulance_teams,
        i.refuges,
        i.centres,
    ]
}

const TABLE_1: [usize; 10] = [37, 58, 315, 413, 5, 1, 1, 1, 2, 0];

/// A CRC-32 of everything loaded: nodes, edges, areas, bounds, neighbours and the scenario.
fn digest(loaded: &LoadedMap) -> u32 {
    let map = &loaded.map;
    let mut hasher = crc32fast::Hasher::new();
    for part in [
        format!("{:?}", map.nodes()),
        format!("{:?}", map.edges()),
        format!("{:?}", map.areas()),
        format!("{:?}", map.bounds()),
        format!("{:?}", map.area_indices().map(|a| map.neighbours(a)).collect::<Vec<_>>()),
        format!("{:?}", loaded.scenario),
    ] {
        hasher.update(part.as_bytes());
    }
    hasher.finalize()
}

#[test]
fn everything_loaded_is_as_before() {
    // What the loader before the streaming one gave (both were run on these files and agreed):
    // a change here is a change in what is read.
    assert_eq!(digest(&load(test_dir()).unwrap()), 2240678857);
    let options = LoadOptions { scenario: Some("scenario-2017.xml".into()), ..LoadOptions::default() };
    assert_eq!(digest(&load_with(test_dir(), &options).unwrap()), 1830471114);
}

#[test]
fn counts_from_the_parent_folder() {
    let loaded = load(test_dir()).unwrap();
    assert_eq!(counts(&loaded), TABLE_1);
    assert_eq!(loaded.paths.map_dir, test_dir().join("map"));
    assert_eq!(loaded.paths.config_dir, Some(test_dir().join("config")));
    assert_eq!(loaded.paths.scenario_file, Some(test_dir().join("map/scenario.xml")));
}

#[test]
fn counts_from_the_map_folder() {
    let loaded = load(test_dir().join("map")).unwrap();
    assert_eq!(counts(&loaded), TABLE_1);
    // The config is found beside the map folder, as RCRS lays maps out.
    assert_eq!(loaded.settings.random_seed, Some(1023));
}

#[test]
fn faces_close_and_areas_are_plausible() {
    let map = load(test_dir()).unwrap().map;
    let b = map.bounds();
    assert_eq!((b.min_x, b.min_y, b.max_x, b.max_y), (-30.0, -20.0, 135.0, 121.0));
    let (width, height) = (((b.max_x - b.min_x) * 1000.0) as i32, ((b.max_y - b.min_y) * 1000.0) as i32);
    let mut total = 0u64;
    for area in map.areas() {
        assert!(area.edges.len() >= 3, "area {}", area.id);
        for (i, side) in area.edges.iter().enumerate() {
            let next = &area.edges[(i + 1) % area.edges.len()];
            assert_eq!(side.end, next.start, "area {} side {i}", area.id);
        }
        let (xs, ys): (Vec<i32>, Vec<i32>) = area.polygon().map(|p| (p.x, p.y)).unzip();
        let inside = |v: i32, s: &[i32]| *s.iter().min().unwrap() <= v && v <= *s.iter().max().unwrap();
        assert!(inside(area.centroid.x, &xs) && inside(area.centroid.y, &ys), "centroid of {}", area.id);
        assert!(area.polygon().all(|p| (0..=width).contains(&p.x) && (0..=height).contains(&p.y)));
        assert!(area.ground_area > 0, "area {} has no surface", area.id);
        total += u64::from(area.ground_area);
    }
    // Areas tile part of the bounding box without overlapping it.
    let bbox = 165 * 141;
    assert!(total <= bbox && total > bbox / 4, "total {total} of {bbox} m²");
    let buildings: u64 = map.buildings().map(|(_, a, _)| u64::from(a.ground_area)).sum();
    assert_eq!(buildings, 5548);
    // Mm positions are the kernel's: shifted to the minimum corner and scaled.
    let n0 = map.node(map.node_by_id(0).unwrap());
    assert_eq!((n0.x_m, n0.y_m), (83.16, 43.16));
    assert_eq!((n0.pos.x, n0.pos.y), (113160, 63160));
}

#[test]
fn neighbours_are_symmetric_and_share_their_edge() {
    let map = load(test_dir()).unwrap().map;
    assert!(map.asymmetric_links().is_empty());
    for a in map.area_indices() {
        for side in map.area(a).edges.iter().filter(|s| s.neighbour.is_some()) {
            let b = side.neighbour.unwrap();
            let back = map.area(b).edges.iter().find(|s| s.neighbour == Some(a) && s.edge == side.edge);
            let back =
                back.unwrap_or_else(|| panic!("{} -> {} has no shared side back", map.area(a).id, map.area(b).id));
            // The same segment; faces are not all wound the same way, so its direction may agree.
            let same =
                (back.start, back.end) == (side.end, side.start) || (back.start, back.end) == (side.start, side.end);
            assert!(same, "{} -> {}", map.area(a).id, map.area(b).id);
        }
    }
}

#[test]
fn every_building_is_reachable_from_the_roads() {
    let map = load(test_dir()).unwrap().map;
    assert_eq!(map.components().0, 1);
    for (idx, area, _) in map.buildings() {
        let entrance = map.neighbours(idx).iter().any(|&n| map.area(n).is_road());
        assert!(entrance || !map.neighbours(idx).is_empty(), "building {} is closed", area.id);
    }
    let mut seen = vec![false; map.areas().len()];
    let mut queue: VecDeque<AreaIdx> = map.roads().map(|(i, _, _)| i).collect();
    for &r in &queue {
        seen[r.index()] = true;
    }
    while let Some(a) = queue.pop_front() {
        for &n in map.neighbours(a) {
            if !seen[n.index()] {
                seen[n.index()] = true;
                queue.push_back(n);
            }
        }
    }
    assert!(seen.iter().all(|&s| s));
}

#[test]
fn scenario_kinds_and_humans() {
    let loaded = load(test_dir()).unwrap();
    let (map, scenario) = (&loaded.map, &loaded.scenario);
    let refuge = map.area(map.area_by_id(298).unwrap()).building().unwrap();
    assert_eq!(refuge.kind, BuildingKind::Refuge { bed_capacity: 2, refill_capacity: 1000 });
    let civilians_at = map.area_by_id(254).unwrap();
    assert_eq!(scenario.civilians, vec![civilians_at; 5]);
    assert_eq!(scenario.ambulance_teams, vec![map.area_by_id(976).unwrap()]);
    assert!(scenario.fires.is_empty() && scenario.aftershocks.is_empty());
    // The file's attributes: one floor of wood everywhere.
    assert!(map
        .buildings()
        .all(|(_, _, b)| b.floors == 1 && b.material() == Some(Material::Wood) && b.importance == 1));
}

#[test]
fn the_2017_scenario() {
    let options = LoadOptions { scenario: Some("scenario-2017.xml".into()), ..LoadOptions::default() };
    let loaded = load_with(test_dir(), &options).unwrap();
    let info = MapInfo::new(&loaded.map, &loaded.scenario);
    assert_eq!((info.refuges, info.fires, info.aftershocks), (1, 1, 1));
    assert_eq!(loaded.scenario.fires, vec![loaded.map.area_by_id(248).unwrap()]);
    let shock = loaded.scenario.aftershocks[0];
    assert_eq!((shock.time, shock.intensity), (10, 0.5));
    // No bedCapacity in this file: the config's default (1000) applies.
    let refuge = loaded.map.area(loaded.map.area_by_id(255).unwrap()).building().unwrap();
    assert_eq!(refuge.kind, BuildingKind::Refuge { bed_capacity: 1000, refill_capacity: 1000 });
}

#[test]
fn config_values() {
    let loaded = load(test_dir()).unwrap();
    let (c, s) = (&loaded.config, &loaded.settings);
    assert_eq!(s.random_seed, Some(1023));
    assert_eq!((s.kernel.timesteps, s.kernel.think_time_ms, s.kernel.ignore_until), (300, 1000, 3));
    assert_eq!(c.get("kernel.host"), Some("localhost"));
    assert_eq!(c.get("kernel.startup.connect-time"), Some("300000"));
    let filters = c.get("kernel.commandfilters").unwrap();
    assert_eq!(filters.split(' ').count(), 5);
    assert!(s.human_random_id);
    assert_eq!((s.gis.map_file.as_str(), s.gis.scenario_file.as_str()), ("map.gml", "scenario.xml"));
    assert_eq!((s.gis.max_floor, s.gis.max_building_code), (3, 2));
    assert_eq!(s.gis.floor_rates, Some(vec![2, 1, 1]));
    assert_eq!(s.gis.code_rates, Some(vec![75, 20, 5]));
    assert_eq!((s.fire.tank_maximum, s.fire.refill_rate, s.fire.refill_hydrant_rate), (15000, 1500, 400));
    assert_eq!((s.fire.extinguish_max_distance, s.fire.extinguish_max_sum), (50000, 3000));
    assert_eq!((s.perception.max_distance, s.perception.ray_count, s.perception.damage_precision), (30000, 72, 50));
    assert_eq!((s.clear.repair_rate, s.clear.repair_distance, s.clear.repair_rad), (15, 10000, 2000));
    assert_eq!(s.misc.buriedness[2], [0, 35, 60, 80]);
    assert_eq!(s.misc.collapse.damage, [2.0, 10.0, 10000.0]);
    assert_eq!(s.misc.collapse.multiplier, [0.2; 3]);
    assert_eq!(s.misc.collapse.probability[1][2], [0.1, 0.03, 0.005]);
    assert_eq!(s.misc.bury.damage, [3.0, 15.0, 100.0]);
    assert_eq!(s.misc.fire.multiplier, [1.0, 1.0, 0.2]);
    assert_eq!(s.collapse.degree_probability[2], [0.1, 0.1, 0.2, 0.25, 0.35]);
    assert_eq!(s.collapse.degree_damage[3], (100.0, 5.0));
    assert_eq!(s.ignition.gas_station_explosion_range, 50000);
    assert_eq!(s.ignition.random_lambda, 0.000001);
    assert_eq!(s.civilian.conscious_threshold, 2500);
    // comms.cfg includes comms-05-medium.cfg: one voice channel and three radio channels.
    assert_eq!(s.comms.channels.len(), 4);
    assert_eq!((s.comms.max_platoon, s.comms.max_centre), (1, 2));
    assert_eq!(s.comms.channels[0].input_dropout, Some(0.1));
    assert_eq!(s.comms.channels[2].output_dropout, Some(0.05));
    assert_eq!(c.location("random.seed").map(|(p, l)| (p.ends_with("config/common.cfg"), l)), Some((true, 4)));
}

#[test]
fn placement_is_explicit_and_deterministic() {
    let loaded = load(test_dir()).unwrap();
    let gis = &loaded.settings.gis;
    let seed = loaded.settings.random_seed.unwrap();
    let mut a = loaded.map.clone();
    a.apply_placement(gis, seed);
    let mut b = loaded.map.clone();
    b.apply_placement(gis, seed);
    let floors = |m: &rescue_world::Map| m.buildings().map(|(_, _, b)| (b.floors, b.code)).collect::<Vec<_>>();
    assert_eq!(floors(&a), floors(&b));
    assert!(a.buildings().all(|(_, _, b)| (1..=3).contains(&b.floors) && b.code <= 2));
    assert!(a.buildings().any(|(_, _, b)| b.floors > 1), "37 draws at 2:1:1 all gave one floor");
    let ground: u64 = a.buildings().map(|(_, area, _)| u64::from(area.ground_area)).sum();
    let total: u64 = a.areas().iter().map(|area| area.total_area()).sum();
    assert!(total > ground);
    let mut c = loaded.map.clone();
    c.apply_placement(gis, seed + 1);
    assert_ne!(floors(&a), floors(&c));
    // The loaded map itself keeps the file's values.
    assert!(loaded.map.buildings().all(|(_, _, b)| b.floors == 1 && b.code == 0));
}
