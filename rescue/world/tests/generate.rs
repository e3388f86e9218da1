//! The city generator end to end: a generated city written to a temporary folder and loaded
//! back has exactly the requested counts, the very same map, scenario and settings, and the
//! invariants of a real map (one component, an entrance to a road for every building,
//! symmetric neighbours across one shared edge, closed faces, positive areas, no overlaps);
//! the same seed gives the same bytes. Small random counts are covered by a property test;
//! 100,000 buildings by an ignored test that also prints timings (run it in release).

use proptest::prelude::*;
use rescue_world::generate::{GenError, GeneratedCity, Spec};
use rescue_world::map::{write_map_dir, Aftershock, BuildingKind, Map};
use rescue_world::{load, LoadedMap, MapInfo, Settings};
use std::path::{Path, PathBuf};
use std::time::Instant;

fn generate(spec: &Spec) -> GeneratedCity {
    GeneratedCity::generate(spec).unwrap_or_else(|e| panic!("{spec:?}: {e}"))
}

/// Writes the city with the spec's settings and loads it back: same settings, map and scenario.
fn round_trip(spec: &Spec) -> (GeneratedCity, LoadedMap) {
    let city = generate(spec);
    let dir = tempfile::tempdir().unwrap();
    let settings = spec.settings();
    city.write(dir.path(), &settings).unwrap();
    let loaded = load(dir.path()).unwrap();
    assert_eq!(loaded.paths.map_dir, dir.path().join("map"));
    assert_eq!(loaded.paths.config_dir, Some(dir.path().join("config")));
    assert_eq!(loaded.settings, settings);
    assert_eq!(loaded.settings.random_seed, Some(spec.seed));
    same_map(&city.map, &loaded.map);
    assert_eq!(city.scenario, loaded.scenario);
    (city, loaded)
}

fn same_map(a: &Map, b: &Map) {
    assert_eq!(a.nodes(), b.nodes());
    assert_eq!(a.edges(), b.edges());
    assert_eq!(a.areas(), b.areas());
    assert_eq!(a.bounds(), b.bounds());
    for i in a.area_indices() {
        assert_eq!(a.neighbours(i), b.neighbours(i));
    }
}

/// The counts a spec asks for, as `MapInfo` reports them.
fn assert_counts(info: &MapInfo, spec: &Spec) {
    let [fire, police, ambulance] = spec.agent_split();
    let centres = spec.fire_stations + spec.police_offices + spec.ambulance_centres;
    assert_eq!(
        (info.buildings, info.roads, info.civilians, info.fire_brigades, info.police_forces, info.ambulance_teams),
        (spec.buildings, spec.roads, spec.civilians, fire, police, ambulance)
    );
    assert_eq!(
        (info.refuges, info.centres, info.gas_stations, info.hydrants, info.fires, info.aftershocks),
        (spec.refuges, centres, spec.gas_stations, spec.hydrants, spec.fires, spec.aftershocks.len())
    );
    assert_eq!((info.components, info.asymmetric_links), (1, 0));
}

/// The polygon's bounding box in mm and whether the polygon fills it (is a rectangle).
fn bounding_box(area: &rescue_world::map::Area) -> ([i64; 4], bool) {
    let pts: Vec<(i64, i64)> = area.polygon().map(|p| (i64::from(p.x), i64::from(p.y))).collect();
    let (xs, ys): (Vec<i64>, Vec<i64>) = pts.iter().copied().unzip();
    let b =
        [*xs.iter().min().unwrap(), *ys.iter().min().unwrap(), *xs.iter().max().unwrap(), *ys.iter().max().unwrap()];
    let twice: i64 = (0..pts.len())
        .map(|i| {
            let (a, c) = (pts[i], pts[(i + 1) % pts.len()]);
            a.0 * c.1 - c.0 * a.1
        })
        .sum();
    (b, twice.abs() == 2 * (b[2] - b[0]) * (b[3] - b[1]))
}

/// Everything a generated city must satisfy beyond its counts.
fn check_city(map: &Map, max_floor: u32) {
    assert_eq!(map.components().0, 1, "one connected component");
    assert!(map.asymmetric_links().is_empty());
    // Shared geometry is shared: no two nodes at one place, no two edges between one pair.
    let mut places: Vec<(u64, u64)> = map.nodes().iter().map(|n| (n.x_m.to_bits(), n.y_m.to_bits())).collect();
    places.sort_unstable();
    places.dedup();
    assert_eq!(places.len(), map.nodes().len(), "duplicate node positions");
    let mut pairs: Vec<(u32, u32)> =
        map.edges().iter().map(|e| (e.start.0.min(e.end.0), e.start.0.max(e.end.0))).collect();
    pairs.sort_unstable();
    pairs.dedup();
    assert_eq!(pairs.len(), map.edges().len(), "duplicate edges");
    let mut uses = vec![0u8; map.edges().len()];
    let mut boxes = Vec::with_capacity(map.areas().len());
    for a in map.area_indices() {
        let area = map.area(a);
        assert!(area.edges.len() >= 4, "area {}", area.id);
        for (i, side) in area.edges.iter().enumerate() {
            let next = &area.edges[(i + 1) % area.edges.len()];
            assert_eq!(side.end, next.start, "area {} side {i} does not close", area.id);
            uses[side.edge.index()] += 1;
            if let Some(n) = side.neighbour {
                let back = map.area(n).edges.iter().any(|s| s.edge == side.edge && s.neighbour == Some(a));
                assert!(back, "{} -> {} is not one shared edge both ways", area.id, map.area(n).id);
            }
        }
        assert!(area.ground_area > 0, "area {} has no surface", area.id);
        let (b, rectangle) = bounding_box(area);
        assert!(rectangle, "area {} is not a rectangle", area.id);
        if let Some(building) = area.building() {
            // Entrances lead to roads only; every building has one.
            let ns = map.neighbours(a);
            assert!(!ns.is_empty() && ns.iter().all(|&n| map.area(n).is_road()), "building {}", area.id);
            let (w, h) = (b[2] - b[0], b[3] - b[1]);
            assert!((7_990..=40_010).contains(&w.min(h)) && w.max(h) <= 40_010, "building {} is {w}x{h} mm", area.id);
            assert!((1..=max_floor).contains(&building.floors) && building.code <= 2);
        }
        boxes.push((b, a));
    }
    assert!(uses.iter().all(|&u| u == 1 || u == 2), "an edge is used by no face or by more than two");
    // No two areas overlap: they are rectangles, so their boxes are exact. A sweep along x.
    boxes.sort_unstable_by_key(|(b, _)| b[0]);
    for (i, (a, ia)) in boxes.iter().enumerate() {
        for (b, ib) in &boxes[i + 1..] {
            if b[0] >= a[2] {
                break;
            }
            assert!(b[1] >= a[3] || a[1] >= b[3], "areas {} and {} overlap", map.area(*ia).id, map.area(*ib).id);
        }
    }
}

#[test]
fn small_cities_round_trip() {
    for (b, r, c, a) in [(10, 25, 4, 3), (37, 58, 5, 3), (0, 1, 0, 0), (1, 1, 1, 1), (25, 4, 3, 2), (3, 200, 2, 9)] {
        let spec = Spec::new(b, r, c, a, 7);
        let (city, loaded) = round_trip(&spec);
        assert_counts(&MapInfo::new(&loaded.map, &loaded.scenario), &spec);
        check_city(&loaded.map, spec.max_floor);
        assert_eq!(city.layout.intersections + city.layout.pieces + city.layout.entrances, r);
    }
    // Aftershocks are kept as the reader keeps them: by time, the last of a time winning.
    let shock = |time, intensity| Aftershock { time, intensity };
    let spec =
        Spec { aftershocks: vec![shock(10, 0.5), shock(3, 0.25), shock(10, 0.75)], ..Spec::new(20, 40, 0, 0, 1) };
    let (city, _) = round_trip(&spec);
    assert_eq!(city.scenario.aftershocks, [shock(3, 0.25), shock(10, 0.75)]);
}

#[test]
fn presets_round_trip() {
    for name in ["kobe", "montreal"] {
        let spec = Spec::preset(name).unwrap();
        let (city, loaded) = round_trip(&spec);
        let info = MapInfo::new(&loaded.map, &loaded.scenario);
        assert_counts(&info, &spec);
        check_city(&loaded.map, spec.max_floor);
        // A city, not a strip: several blocks each way, and most buildings behind an entrance piece.
        assert!(city.layout.blocks.0 >= 5 && city.layout.blocks.1 >= 5, "{name}: {:?}", city.layout);
        assert!(info.nodes > 3 * info.buildings);
        // Refuges got beds by size; gas stations their importance.
        for (_, _, b) in loaded.map.buildings() {
            match b.kind {
                BuildingKind::Refuge { bed_capacity, refill_capacity } => {
                    assert!((10..=500).contains(&bed_capacity) && refill_capacity == 1000)
                }
                BuildingKind::GasStation => assert_eq!(b.importance, 5),
                _ => {}
            }
        }
        // Fires burn plain buildings; agents stand on roads, in their own service's centre, or
        // inside plain buildings (about `AGENTS_INSIDE` percent of them).
        let map = &loaded.map;
        let kind = |i: rescue_world::map::AreaIdx| map.area(i).building().map(|b| b.kind);
        assert!(loaded.scenario.fires.iter().all(|&f| kind(f) == Some(BuildingKind::Plain)));
        let mut agents_inside = 0;
        for (agents, centre) in [
            (&loaded.scenario.fire_brigades, BuildingKind::FireStation),
            (&loaded.scenario.police_forces, BuildingKind::PoliceOffice),
            (&loaded.scenario.ambulance_teams, BuildingKind::AmbulanceCentre),
        ] {
            let plain = [Some(BuildingKind::Plain), Some(BuildingKind::GasStation)];
            assert!(agents
                .iter()
                .all(|&at| map.area(at).is_road() || kind(at) == Some(centre) || plain.contains(&kind(at))));
            agents_inside += agents.iter().filter(|&&at| plain.contains(&kind(at))).count();
        }
        let share = agents_inside * 100 / spec.agents;
        assert!((5..=30).contains(&share), "{name}: {agents_inside} of {} agents inside buildings", spec.agents);
        let inside = loaded.scenario.civilians.iter().filter(|&&at| map.area(at).is_building()).count();
        assert!(inside * 100 >= spec.civilians * 80, "{name}: {inside} of {} civilians inside", spec.civilians);
    }
}

fn files(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    for sub in ["map", "config"] {
        let mut names: Vec<PathBuf> = std::fs::read_dir(dir.join(sub)).unwrap().map(|e| e.unwrap().path()).collect();
        names.sort();
        for p in names {
            out.push((p.strip_prefix(dir).unwrap().to_path_buf(), std::fs::read(&p).unwrap()));
        }
    }
    out
}

#[test]
fn same_seed_same_bytes_other_seed_other_city() {
    let spec = Spec::preset("kobe").unwrap();
    let written = |spec: &Spec| {
        let dir = tempfile::tempdir().unwrap();
        generate(spec).write(dir.path(), &spec.settings()).unwrap();
        files(dir.path())
    };
    let (a, b) = (written(&spec), written(&spec));
    assert_eq!(a.len(), 13, "{:?}", a.iter().map(|f| &f.0).collect::<Vec<_>>());
    assert!(a == b, "same seed, different files");
    let other = written(&Spec { seed: 2, ..spec.clone() });
    let gml = |files: &[(PathBuf, Vec<u8>)]| files.iter().find(|f| f.0.ends_with("map.gml")).unwrap().1.clone();
    assert_ne!(gml(&a), gml(&other));
    // The file is compact (one element of a list per line, no indentation) and has the
    // structure of RCRS maps.
    let text = String::from_utf8(gml(&a)).unwrap();
    assert!(text.lines().all(|l| !l.starts_with(' ')));
    assert!(text.starts_with(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<rcr:map xmlns:rcr=\"urn:roborescue:map:gml\" \
         xmlns:xlink=\"http://www.w3.org/1999/xlink\" xmlns:gml=\"http://www.opengis.net/gml\">\n<rcr:nodelist>\n\
         <gml:Node gml:id=\""
    ));
    let node = text.lines().nth(3).unwrap();
    assert!(node.contains("\"><gml:pointProperty><gml:Point><gml:coordinates>"), "{node}");
    let coordinates = node.split("<gml:coordinates>").nth(1).unwrap().split('<').next().unwrap();
    assert!(coordinates.split(',').all(|c| c.split('.').nth(1).is_some_and(|d| d.len() == 3)), "{coordinates}");
    let building = text.lines().find(|l| l.starts_with("<rcr:building ")).unwrap();
    assert!(building.contains("><gml:Face rcr:floors=\"") && building.contains(" rcr:neighbour=\""), "{building}");
    let scenario = &a.iter().find(|f| f.0.ends_with("scenario.xml")).unwrap().1;
    let scenario = String::from_utf8(scenario.clone()).unwrap();
    assert!(scenario.contains("<scenario:scenario xmlns:scenario=\"urn:roborescue:map:scenario\">"));
    assert!(scenario.contains("<scenario:refuge scenario:location=\"") && scenario.contains("scenario:bedCapacity="));
}

#[test]
fn settings_round_trip_through_the_config() {
    // The RCRS test config (read in place) has random placement and four comms channels.
    let test = load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/maps/test")).unwrap();
    let city = generate(&Spec::new(12, 20, 2, 2, 3));
    let dir = tempfile::tempdir().unwrap();
    write_map_dir(dir.path(), &city.map, &city.scenario, &test.settings).unwrap();
    let loaded = load(dir.path()).unwrap();
    assert_eq!(loaded.settings, test.settings);
    assert_eq!(loaded.settings.comms.channels.len(), 4);
    // Settings no config can hold are refused, not silently changed.
    let mut odd = Settings::default();
    odd.gis.floor_rates = Some(vec![1, 2]);
    let err = write_map_dir(dir.path(), &city.map, &city.scenario, &odd).unwrap_err().to_string();
    assert!(err.contains("cannot be written as a config"), "{err}");
    let settings = Settings::default();
    write_map_dir(dir.path(), &city.map, &city.scenario, &settings).unwrap();
    assert_eq!(load(dir.path()).unwrap().settings, settings);
}

#[test]
fn impossible_counts_say_what_would_work() {
    let err = GeneratedCity::generate(&Spec::new(3000, 5, 0, 0, 1)).unwrap_err();
    let GenError::TooFewRoads { needed: Some(needed), .. } = err.clone() else { panic!("{err:?}") };
    assert_eq!(
        err.to_string(),
        format!("5 road(s) cannot serve 3000 buildings: this city needs at least {needed} roads (or fewer buildings)")
    );
    assert!(needed <= 3000 / 30 + 1);
    let spec = Spec::new(3000, needed, 0, 0, 1);
    assert_eq!(generate(&spec).map.road_count(), needed);
    assert_eq!(GeneratedCity::generate(&Spec::new(0, 0, 0, 0, 1)).unwrap_err(), GenError::NoRoads);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 40, ..ProptestConfig::default() })]

    /// Any small counts: an exact, valid city, or (only with fewer than B/30 + 1 roads) a
    /// clear error naming a road count that works.
    #[test]
    fn random_counts(b in 0usize..=70, r in 1usize..=260, c in 0usize..=20, a in 0usize..=12, seed in any::<u64>()) {
        let spec = Spec::new(b, r, c, a, seed);
        match GeneratedCity::generate(&spec) {
            Ok(city) => {
                let dir = tempfile::tempdir().unwrap();
                city.write(dir.path(), &spec.settings()).unwrap();
                let loaded = load(dir.path()).unwrap();
                prop_assert_eq!(&loaded.settings, &spec.settings());
                assert_counts(&MapInfo::new(&loaded.map, &loaded.scenario), &spec);
                same_map(&city.map, &loaded.map);
                prop_assert_eq!(&city.scenario, &loaded.scenario);
                check_city(&loaded.map, spec.max_floor);
            }
            Err(GenError::TooFewRoads { needed, .. }) => {
                prop_assert!(30 * (r - 1) < b, "{} roads should serve {} buildings", r, b);
                prop_assert!(needed.is_some_and(|n| n > r));
            }
            Err(e) => prop_assert!(false, "{}", e),
        }
    }
}

/// `cargo test --release -p rescue --test generate -- --ignored --nocapture`
#[test]
#[ignore = "100,000 buildings: a few seconds in release, long in debug"]
fn a_hundred_thousand_buildings() {
    let spec = Spec::new(100_000, 210_000, 20_000, 1_000, 1);
    let start = Instant::now();
    let city = generate(&spec);
    let generated = start.elapsed();
    let dir = tempfile::tempdir().unwrap();
    city.write(dir.path(), &spec.settings()).unwrap();
    let written = start.elapsed() - generated;
    let size = std::fs::metadata(dir.path().join("map/map.gml")).unwrap().len();
    let start = Instant::now();
    let loaded = load(dir.path()).unwrap();
    let read = start.elapsed();
    println!(
        "100k buildings: generated in {generated:.2?}, written in {written:.2?} ({} MB), loaded in {read:.2?}; {:?}",
        size / 1_000_000,
        city.layout
    );
    assert_counts(&MapInfo::new(&loaded.map, &loaded.scenario), &spec);
    same_map(&city.map, &loaded.map);
}

/// As real scenarios place agents inside buildings, the presets' earthquakes bury agents of
/// every kind in some runs.
#[test]
fn presets_bury_agents_of_every_kind_in_some_runs() {
    use rescue_world::sim::{HumanKind, Params, Simulation};
    for name in rescue_world::generate::PRESETS {
        let spec = Spec::preset(name).unwrap();
        let generated = rescue_world::generate::GeneratedCity::generate(&spec).unwrap();
        let city = rescue_world::sim::City::new(generated.map, generated.scenario, spec.settings(), Params::default());
        let mut kinds = std::collections::BTreeSet::new();
        for seed in 1..=3 {
            let sim = Simulation::new(city.clone(), seed);
            kinds.extend(sim.world().humans.iter().filter(|h| h.kind.is_agent() && h.buriedness > 0).map(|h| h.kind));
        }
        let all = [HumanKind::FireBrigade, HumanKind::PoliceForce, HumanKind::AmbulanceTeam];
        assert!(all.iter().all(|k| kinds.contains(k)), "{name}, seeds 1 to 3: only {kinds:?} buried");
    }
}
