//! Perception: on the test city an observer sees its own area and its neighbours, nothing
//! beyond the view distance, exactly what a brute-force sight-line check over every wall of
//! the map says; on a small built map, a wall hides what lies behind it and civilians inside a
//! building are seen only through its door; others' hp and damage are rounded as RCRS rounds
//! them, one's own are exact; buried civilians are heard through walls.

use rescue_world::map::{AreaIdx, Building, FaceEdge, MapBuilder, Point};
use rescue_world::sim::perception::{perceive, round_to, seen_temperature, Observation, Sight};
use rescue_world::sim::{City, HumanKind, Params, Simulation, World};
use rescue_world::{Scenario, Settings};

fn test_city() -> City {
    let loaded =
        rescue_world::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/maps/test")).expect("the test map");
    City::from_loaded(loaded, Params::default())
}

fn seen_areas(obs: &Observation) -> Vec<AreaIdx> {
    let mut v: Vec<AreaIdx> = obs.buildings.iter().map(|b| b.area).chain(obs.roads.iter().map(|r| r.area)).collect();
    v.sort();
    v
}

fn distance(a: Point, b: Point) -> f64 {
    (f64::from(a.x) - f64::from(b.x)).hypot(f64::from(a.y) - f64::from(b.y))
}

/// Whether segments p–q and a–b share a point, in floating point (the reference check).
fn meet(p: Point, q: Point, a: Point, b: Point) -> bool {
    let o = |a: Point, b: Point, c: Point| {
        let v = (f64::from(b.x) - f64::from(a.x)) * (f64::from(c.y) - f64::from(a.y))
            - (f64::from(b.y) - f64::from(a.y)) * (f64::from(c.x) - f64::from(a.x));
        v.signum() as i32 * i32::from(v != 0.0)
    };
    let on = |a: Point, b: Point, c: Point| {
        a.x.min(b.x) <= c.x && c.x <= a.x.max(b.x) && a.y.min(b.y) <= c.y && c.y <= a.y.max(b.y)
    };
    let (d1, d2, d3, d4) = (o(a, b, p), o(a, b, q), o(p, q, a), o(p, q, b));
    (d1 * d2 < 0 && d3 * d4 < 0)
        || (d1 == 0 && on(a, b, p))
        || (d2 == 0 && on(a, b, q))
        || (d3 == 0 && on(p, q, a))
        || (d4 == 0 && on(p, q, b))
}

/// The rule, checked against every wall of the map: area `target` is seen from `home`.
fn reference_sees(city: &City, home: AreaIdx, target: AreaIdx) -> bool {
    let map = &city.map;
    if target == home || map.neighbours(home).contains(&target) {
        return true;
    }
    let (p, q) = (city.position(home), city.position(target));
    if distance(p, q) > f64::from(city.settings.perception.max_distance) {
        return false;
    }
    map.area_indices()
        .filter(|&b| b != home && b != target && map.area(b).is_building())
        .all(|b| map.area(b).edges.iter().filter(|e| e.neighbour.is_none()).all(|e| !meet(p, q, e.start, e.end)))
}

#[test]
fn what_the_test_city_shows_matches_a_brute_force_check() {
    let city = test_city();
    let sim = Simulation::new(city, 4);
    let (city, world) = (sim.city(), sim.world());
    let sight = Sight::new(city);
    let scene = sight.scene(city, world);
    let mut seen_total = 0;
    for home in city.map.area_indices() {
        let obs = scene.area(home);
        let expected: Vec<AreaIdx> = city.map.area_indices().filter(|&t| reference_sees(city, home, t)).collect();
        assert_eq!(seen_areas(&obs), expected, "from area {}", home.0);
        seen_total += expected.len();
    }
    let n = city.map.areas().len();
    // The rule is not trivial on this map: more than the neighbours, less than everything.
    let neighbours: usize = city.map.area_indices().map(|a| city.map.neighbours(a).len() + 1).sum();
    assert!(seen_total > neighbours && seen_total < n * n / 2, "{seen_total} of {}", n * n);
}

#[test]
fn an_agent_sees_its_area_its_neighbours_and_nothing_beyond_range() {
    let sim = Simulation::new(test_city(), 4);
    let (city, world) = (sim.city(), sim.world());
    for (i, h) in world.humans.iter().enumerate().filter(|(_, h)| h.kind.is_agent()) {
        let obs = perceive(city, world, i);
        assert_eq!(obs.time, world.time);
        assert_eq!(obs.from, h.area);
        let own = obs.own.expect("an agent's own state");
        assert_eq!((own.id, own.kind, own.area, own.hp, own.damage), (h.id, h.kind, h.area, h.hp, h.damage));
        assert_eq!((own.buriedness, own.stamina, own.water), (h.buriedness, h.stamina, h.water));
        let seen = seen_areas(&obs);
        assert!(seen.contains(&h.area));
        for n in city.map.neighbours(h.area) {
            assert!(seen.contains(n), "agent {} misses neighbour {}", h.id, n.0);
        }
        let here = city.position(h.area);
        let max = f64::from(city.settings.perception.max_distance);
        for &a in &seen {
            let close = a == h.area || city.map.neighbours(h.area).contains(&a);
            assert!(close || distance(here, city.position(a)) <= max, "area {} is beyond 30 m", a.0);
        }
        assert!(seen.len() > 1 + city.map.neighbours(h.area).len(), "agent {} sees only its room", h.id);
        assert!(obs.humans.iter().all(|s| s.id != h.id), "one does not see oneself as another");
        // The content is the world's.
        for b in &obs.buildings {
            let truth = world.building(city.slot(b.area).unwrap());
            assert_eq!((b.fieryness, b.brokenness), (truth.fieryness, truth.brokenness));
            assert_eq!(b.temperature, seen_temperature(truth.temperature));
        }
        for r in &obs.roads {
            let truth: Vec<(u32, u32)> = world
                .blockades
                .iter()
                .filter(|b| b.road == r.area && b.repair_cost > 0)
                .map(|b| (b.id, b.repair_cost))
                .collect();
            assert_eq!(r.blockades.iter().map(|b| (b.id, b.repair_cost)).collect::<Vec<_>>(), truth);
        }
        assert_eq!(obs, perceive(city, world, i), "perception is a function of the world");
    }
}

#[test]
fn others_hp_and_damage_are_rounded_ones_own_are_exact() {
    let sim = Simulation::new(test_city(), 4);
    let city = sim.city();
    let mut world = sim.world().clone();
    let agent = world.humans.iter().position(|h| h.kind.is_agent()).unwrap();
    let other = world.humans.iter().position(|h| h.kind == HumanKind::Civilian).unwrap();
    let here = world.humans[agent].area;
    for (i, (hp, damage)) in [(agent, (9_499, 26)), (other, (9_500, 24))] {
        let h = &mut world.humans[i];
        (h.area, h.hp, h.damage, h.buriedness) = (here, hp, damage, 3);
    }
    let obs = perceive(city, &world, agent);
    let own = obs.own.unwrap();
    assert_eq!((own.hp, own.damage), (9_499, 26));
    let seen = obs.humans.iter().find(|s| s.id == world.humans[other].id).expect("a human in one's own area");
    assert_eq!((seen.hp, seen.damage, seen.buriedness, seen.area), (10_000, 0, 3, here));
    let p = &city.settings.perception;
    assert_eq!((p.hp_precision, p.damage_precision), (1000, 50));
    for s in &obs.humans {
        let truth = world.humans.iter().find(|h| h.id == s.id).unwrap();
        assert_eq!((s.hp, s.damage), (round_to(truth.hp, 1000), round_to(truth.damage, 50)));
    }
}

/// A small map with exact geometry (metres; the builder moves the origin to the minimum corner):
///
/// ```text
///   T3 (-8..-4, 14..18)     D (2..8, 10..14), door onto R1
///   R2 (-10..0, 0..10) | R1 (0..10, 0..10) (observer)   W (12..14, -10..20) a wall   T (16..20, 3..7)
///                                                        R3 (16..26, -5..-1), a road behind W
///   F (40..44, 3..7), beyond the view distance
/// ```
struct Synthetic {
    city: City,
    world: World,
    r1: AreaIdx,
    r2: AreaIdx,
    r3: AreaIdx,
    d: AreaIdx,
    t: AreaIdx,
    t3: AreaIdx,
    w: Option<AreaIdx>,
    f: AreaIdx,
}

/// Nodes and edges with fresh ids.
struct Geo {
    b: MapBuilder,
    nodes: u32,
    edges: u32,
}

impl Geo {
    fn node(&mut self, x: f64, y: f64) -> u32 {
        self.nodes += 1;
        self.b.add_node(self.nodes, x, y).unwrap();
        self.nodes
    }

    fn edge(&mut self, s: u32, e: u32) -> u32 {
        self.edges += 1;
        self.b.add_edge(self.edges, s, e).unwrap();
        self.edges
    }

    /// A rectangle's four sides, all walls.
    fn rect(&mut self, x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<FaceEdge> {
        let c = [self.node(x0, y0), self.node(x1, y0), self.node(x1, y1), self.node(x0, y1)];
        (0..4).map(|i| side(self.edge(c[i], c[(i + 1) % 4]), None)).collect()
    }
}

fn side(edge: u32, neighbour: Option<u32>) -> FaceEdge {
    FaceEdge { edge, forward: true, neighbour }
}

fn back(edge: u32, neighbour: Option<u32>) -> FaceEdge {
    FaceEdge { edge, forward: false, neighbour }
}

fn synthetic(with_wall: bool) -> Synthetic {
    let mut g = Geo { b: MapBuilder::new(), nodes: 0, edges: 1000 };
    let (id_r1, id_r2, id_d) = (1, 2, 3);
    // R1, with its sides shared with R2 (x = 0) and D's door (y = 10, x 2..8).
    let n00 = g.node(0.0, 0.0);
    let n10 = g.node(10.0, 0.0);
    let n1010 = g.node(10.0, 10.0);
    let n810 = g.node(8.0, 10.0);
    let n210 = g.node(2.0, 10.0);
    let n010 = g.node(0.0, 10.0);
    let e_bottom = g.edge(n00, n10);
    let e_right = g.edge(n10, n1010);
    let e_top_r = g.edge(n1010, n810);
    let e_door = g.edge(n810, n210);
    let e_top_l = g.edge(n210, n010);
    let e_left = g.edge(n010, n00);
    // R2: (-10,0) (0,0) (0,10) (-10,10).
    let m0 = g.node(-10.0, 0.0);
    let m1 = g.node(-10.0, 10.0);
    let r2_bottom = g.edge(m0, n00);
    let r2_top = g.edge(n010, m1);
    let r2_left = g.edge(m1, m0);
    // D: (2,10) (8,10) (8,14) (2,14), its door the side it shares with R1.
    let d0 = g.node(8.0, 14.0);
    let d1 = g.node(2.0, 14.0);
    let d_right = g.edge(n810, d0);
    let d_top = g.edge(d0, d1);
    let d_left = g.edge(d1, n210);
    let t3 = g.rect(-8.0, 14.0, -4.0, 18.0);
    let t = g.rect(16.0, 3.0, 20.0, 7.0);
    let r3 = g.rect(16.0, -5.0, 26.0, -1.0);
    let f = g.rect(40.0, 3.0, 44.0, 7.0);
    let w = g.rect(12.0, -10.0, 14.0, 20.0);
    let b = &mut g.b;
    let a_d = b
        .add_building(
            id_d,
            &[back(e_door, Some(id_r1)), side(d_right, None), side(d_top, None), side(d_left, None)],
            Building::default(),
        )
        .unwrap();
    let a_t3 = b.add_building(10, &t3, Building::default()).unwrap();
    let a_t = b.add_building(11, &t, Building::default()).unwrap();
    let a_f = b.add_building(12, &f, Building::default()).unwrap();
    let a_w = with_wall.then(|| b.add_building(13, &w, Building::default()).unwrap());
    let r1_faces = [
        side(e_bottom, None),
        side(e_right, None),
        side(e_top_r, None),
        side(e_door, Some(id_d)),
        side(e_top_l, None),
        side(e_left, Some(id_r2)),
    ];
    let a_r1 = b.add_road(id_r1, &r1_faces).unwrap();
    let r2_faces = [side(r2_bottom, None), back(e_left, Some(id_r1)), side(r2_top, None), side(r2_left, None)];
    let a_r2 = b.add_road(id_r2, &r2_faces).unwrap();
    let a_r3 = b.add_road(20, &r3).unwrap();
    let map = g.b.build().unwrap();
    let scenario = Scenario { civilians: vec![a_t, a_t3, a_d, a_r3], fire_brigades: vec![a_r1], ..Scenario::default() };
    let city = City::new(map, scenario, Settings::default(), Params::default());
    let world = World::new(&city, 1);
    Synthetic { city, world, r1: a_r1, r2: a_r2, r3: a_r3, d: a_d, t: a_t, t3: a_t3, w: a_w, f: a_f }
}

#[test]
fn walls_hide_what_lies_behind_them() {
    let s = synthetic(true);
    assert_eq!(s.world.humans[4].kind, HumanKind::FireBrigade);
    let obs = perceive(&s.city, &s.world, 4);
    let seen = seen_areas(&obs);
    let w = s.w.unwrap();
    for a in [s.r1, s.r2, s.d, s.t3, w] {
        assert!(seen.contains(&a), "area {} should be in sight", a.0);
    }
    for a in [s.t, s.r3, s.f] {
        assert!(!seen.contains(&a), "area {} should be hidden", a.0);
    }
    // Civilians: the one in D is seen through its door; the one inside T3 is not (its walls),
    // nor those behind the wall.
    let ids: Vec<u32> = obs.humans.iter().map(|h| h.id).collect();
    let civilian_in = |a: AreaIdx| s.world.humans.iter().find(|h| h.area == a).unwrap().id;
    assert_eq!(ids, vec![civilian_in(s.d)]);

    // Without the wall, the building and the road behind it come into sight, and so does the
    // civilian standing on the road; F stays beyond the view distance.
    let s = synthetic(false);
    let obs = perceive(&s.city, &s.world, 4);
    let seen = seen_areas(&obs);
    assert!(seen.contains(&s.t) && seen.contains(&s.r3) && !seen.contains(&s.f));
    let ids: Vec<u32> = obs.humans.iter().map(|h| h.id).collect();
    let civilian_in = |a: AreaIdx| s.world.humans.iter().find(|h| h.area == a).unwrap().id;
    let mut expected = vec![civilian_in(s.d), civilian_in(s.r3)];
    expected.sort();
    assert_eq!(ids, expected);
}

#[test]
fn buried_civilians_are_heard_through_walls() {
    let mut s = synthetic(true);
    let behind = s.world.humans.iter().position(|h| h.area == s.t).unwrap();
    s.world.humans[behind].buriedness = 10;
    let sight = Sight::new(&s.city);
    let p = s.city.settings.civilian.help_probability;
    let steps = 4000;
    let mut heard = 0;
    for t in 0..steps {
        s.world.time = t;
        let obs = sight.scene(&s.city, &s.world).human(4);
        assert!(obs.humans.iter().all(|h| h.id != s.world.humans[behind].id), "heard, not seen");
        if obs.calls.iter().any(|c| c.civilian == s.world.humans[behind].id) {
            heard += 1;
        }
        assert!(obs.calls.len() <= 1, "only buried civilians call");
    }
    let (n, sd) = (f64::from(steps), (f64::from(steps) * p * (1.0 - p)).sqrt());
    assert!((f64::from(heard) - n * p).abs() < 5.0 * sd, "heard {heard} of {steps} at p = {p}");
    // Unconscious civilians are silent.
    s.world.humans[behind].hp = s.city.settings.civilian.conscious_threshold - 1;
    let silent = (0..500).all(|t| {
        s.world.time = t;
        sight.scene(&s.city, &s.world).human(4).calls.is_empty()
    });
    assert!(silent);
}

#[test]
fn the_observation_serializes() {
    let sim = Simulation::new(test_city(), 4);
    let i = sim.world().humans.iter().position(|h| h.kind.is_agent()).unwrap();
    let json = serde_json::to_string(&perceive(sim.city(), sim.world(), i)).unwrap();
    assert!(json.contains("\"own\":{") && json.contains("\"buildings\":["), "{json}");
}
