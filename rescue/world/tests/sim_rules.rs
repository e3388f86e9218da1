//! The simulator's rules one by one, on a street built for the purpose: a row of buildings
//! along a road split into one piece per building, so that distances are exact.

use rescue_world::map::{AreaIdx, Building, BuildingKind, FaceEdge, Map, MapBuilder};
use rescue_world::sim::world::{fieryness, Blockade, HumanKind};
use rescue_world::sim::{Action, City, Command, Params, Refusal, Simulation};
use rescue_world::{Scenario, Settings};
use std::collections::HashMap;

/// `n` buildings `w` × `d` m with `gap` m between them, north of a 6 m road; building i has
/// area id 100 + i and road piece i id 200 + i. Refuges at the given building numbers.
fn street(n: u32, w: f64, d: f64, gap: f64, refuges: &[u32]) -> Map {
    let mut b = MapBuilder::new();
    let mut nodes: HashMap<(i64, i64), u32> = HashMap::new();
    let mut edges: HashMap<(u32, u32), u32> = HashMap::new();
    let mut node = |b: &mut MapBuilder, x: f64, y: f64| {
        let key = ((x * 1000.0) as i64, (y * 1000.0) as i64);
        let next = nodes.len() as u32;
        *nodes.entry(key).or_insert_with(|| {
            b.add_node(next, x, y).unwrap();
            next
        })
    };
    // A face from its corners, sharing edges (either way round) with faces added before.
    let mut face = |b: &mut MapBuilder, corners: &[(f64, f64)], neighbours: &[Option<u32>]| -> Vec<FaceEdge> {
        let ids: Vec<u32> = corners.iter().map(|&(x, y)| node(b, x, y)).collect();
        (0..ids.len())
            .map(|k| {
                let (s, e) = (ids[k], ids[(k + 1) % ids.len()]);
                let (edge, forward) = match (edges.get(&(s, e)), edges.get(&(e, s))) {
                    (Some(&id), _) => (id, true),
                    (_, Some(&id)) => (id, false),
                    _ => {
                        let id = edges.len() as u32;
                        b.add_edge(id, s, e).unwrap();
                        edges.insert((s, e), id);
                        (id, true)
                    }
                };
                FaceEdge { edge, forward, neighbour: neighbours[k] }
            })
            .collect()
    };
    let pitch = w + gap;
    for i in 0..n {
        let x0 = f64::from(i) * pitch;
        let sides = face(&mut b, &[(x0, 0.0), (x0 + w, 0.0), (x0 + w, d), (x0, d)], &[Some(200 + i), None, None, None]);
        let kind = if refuges.contains(&i) {
            BuildingKind::Refuge { bed_capacity: 5, refill_capacity: 1000 }
        } else {
            BuildingKind::Plain
        };
        b.add_building(100 + i, &sides, Building { kind, ..Building::default() }).unwrap();
    }
    for i in 0..n {
        let (x0, x1) = (f64::from(i) * pitch, f64::from(i + 1) * pitch);
        let east = (i + 1 < n).then_some(200 + i + 1);
        let west = (i > 0).then_some(200 + i - 1);
        let corners = [(x0, -6.0), (x1, -6.0), (x1, 0.0), (x0 + w, 0.0), (x0, 0.0)];
        let sides = face(&mut b, &corners, &[None, east, None, Some(100 + i), west]);
        b.add_road(200 + i, &sides).unwrap();
    }
    b.build().unwrap()
}

/// Settings with no earthquake damage and commands counted from the first step.
fn calm() -> Settings {
    let mut s = Settings::default();
    for p in &mut s.collapse.degree_probability {
        *p = [1.0, 0.0, 0.0, 0.0, 0.0];
    }
    s.kernel.ignore_until = 0;
    s
}

fn area(map: &Map, id: u32) -> AreaIdx {
    map.area_by_id(id).unwrap()
}

fn sim(map: Map, scenario: Scenario) -> Simulation {
    Simulation::new(City::new(map, scenario, calm(), Params::default()), 1)
}

#[test]
fn fire_spreads_to_a_close_neighbour_and_not_across_a_wide_gap() {
    for (gap, spreads) in [(2.0, true), (25.0, false)] {
        let map = street(2, 12.0, 12.0, gap, &[]);
        let fires = vec![area(&map, 100)];
        let mut s = sim(map, Scenario { fires, ..Scenario::default() });
        let mut neighbour_burnt = false;
        for _ in 0..40 {
            s.step(&[]);
            neighbour_burnt |= fieryness::on_fire(s.world().buildings[1].fieryness);
        }
        assert_eq!(neighbour_burnt, spreads, "gap {gap} m");
        assert_eq!(s.world().buildings[0].fieryness, fieryness::BURNT_OUT, "unattended, it burns out");
    }
}

#[test]
fn a_fire_goes_through_the_stages_of_fieryness() {
    let map = street(1, 10.0, 10.0, 0.0, &[]);
    let fires = vec![area(&map, 100)];
    let mut s = sim(map, Scenario { fires, ..Scenario::default() });
    let mut seen = Vec::new();
    for _ in 0..40 {
        s.step(&[]);
        let f = s.world().buildings[0].fieryness;
        if seen.last() != Some(&f) {
            seen.push(f);
        }
    }
    assert_eq!(seen, [fieryness::HEATING, fieryness::BURNING, fieryness::INFERNO, fieryness::BURNT_OUT]);
}

#[test]
fn water_puts_out_a_fresh_fire_and_empties_the_tank() {
    let map = street(2, 10.0, 10.0, 30.0, &[]);
    let (house, road) = (area(&map, 100), area(&map, 200));
    let scenario = Scenario { fires: vec![house], fire_brigades: vec![road], ..Scenario::default() };
    let mut s = sim(map, scenario);
    let brigade = s.world().humans[0].id;
    let pour = Command { agent: brigade, action: Action::Extinguish { building: house, water: 3000 } };
    for _ in 0..3 {
        assert!(s.step(std::slice::from_ref(&pour)).is_empty());
    }
    let b = &s.world().buildings[0];
    assert!(!b.burning, "three tanks' worth of minutes put out a 100 m² fire: {b:?}");
    assert_eq!(b.fieryness, fieryness::MINOR_DAMAGE);
    assert_eq!(s.world().humans[0].water, 15000 - 3 * 3000);
}

#[test]
fn a_hose_reaches_50_m_and_no_further() {
    let map = street(3, 10.0, 10.0, 20.0, &[]);
    let scenario =
        Scenario { fires: vec![area(&map, 102)], fire_brigades: vec![area(&map, 200)], ..Scenario::default() };
    let far = area(&map, 102);
    let mut s = sim(map, scenario);
    let brigade = s.world().humans[0].id;
    let refusals = s.step(&[Command { agent: brigade, action: Action::Extinguish { building: far, water: 3000 } }]);
    assert_eq!(refusals.len(), 1);
    assert_eq!(refusals[0].reason.to_string(), "the building is 51 m away, beyond the 50 m a hose reaches");
}

#[test]
fn police_clear_debris_at_their_rate_and_the_road_opens() {
    let map = street(3, 10.0, 10.0, 2.0, &[]);
    let middle = area(&map, 201);
    let scenario = Scenario { police_forces: vec![area(&map, 200)], ..Scenario::default() };
    let s = sim(map, scenario);
    // 60 m² of debris on the middle piece of road (72 m²): it cannot be walked through.
    let mut world = s.world().clone();
    world.blockades.push(Blockade { id: 999, road: middle, repair_cost: 60, position: s.city().position(middle) });
    let mut s2 = s.with_world(world);
    let police = s2.world().humans[0].id;
    let clear = Command { agent: police, action: Action::Clear { road: middle } };
    assert!(s2.world().blocked_areas(s2.city())[middle.index()]);
    s2.step(std::slice::from_ref(&clear));
    assert_eq!(s2.world().debris(middle), 45);
    s2.step(std::slice::from_ref(&clear));
    assert_eq!(s2.world().debris(middle), 30);
    assert!(!s2.world().blocked_areas(s2.city())[middle.index()], "30 of 72 m² leave a lane");
    for _ in 0..2 {
        s2.step(std::slice::from_ref(&clear));
    }
    assert_eq!(s2.world().debris(middle), 0);
    let refusals = s2.step(std::slice::from_ref(&clear));
    assert_eq!(refusals[0].reason.to_string(), "no debris within reach on that road");
}

#[test]
fn an_ambulance_digs_out_loads_carries_and_unloads_into_a_refuge() {
    let map = street(3, 10.0, 10.0, 2.0, &[2]);
    let (house, refuge) = (area(&map, 100), area(&map, 102));
    let scenario = Scenario { civilians: vec![house], ambulance_teams: vec![area(&map, 200)], ..Scenario::default() };
    let s = sim(map, scenario);
    let mut world = s.world().clone();
    world.humans[0].buriedness = 2;
    world.humans[0].injuries = [30.0, 0.0, 0.0];
    let mut s = s.with_world(world);
    let (civilian, ambulance) = (s.world().humans[0].id, s.world().humans[1].id);
    let order = |action| Command { agent: ambulance, action };
    let r = s.step(&[order(Action::Rescue { human: civilian })]);
    assert_eq!(r[0].reason.to_string(), format!("{civilian} is not here"));
    assert!(s.step(&[order(Action::Move { to: house })]).is_empty());
    assert_eq!(s.world().humans[1].area, house);
    let r = s.step(&[order(Action::Load { human: civilian })]);
    assert_eq!(r[0].reason.to_string(), format!("{civilian} is still buried"));
    for _ in 0..2 {
        assert!(s.step(&[order(Action::Rescue { human: civilian })]).is_empty());
    }
    assert_eq!(s.world().humans[0].buriedness, 0);
    assert!(s.step(&[order(Action::Load { human: civilian })]).is_empty());
    assert!(s.step(&[order(Action::Move { to: refuge })]).is_empty());
    assert_eq!(s.world().humans[0].area, refuge, "the civilian travels aboard");
    assert!(s.step(&[order(Action::Unload)]).is_empty());
    let (hp, injury) = (s.world().humans[0].hp, s.world().humans[0].injuries[0]);
    s.step(&[]);
    let h = &s.world().humans[0];
    assert!(h.in_bed && h.carried_by.is_none());
    assert_eq!(h.hp, hp, "no HP is lost in a bed");
    // RCRS's progressInRefuge: d − k·d² − l − 2·(noise mean), with collapse k 0.00025, l 0.01.
    let healed = injury - 0.00025 * injury * injury - 0.01 - 0.2;
    assert!((h.injuries[0] - healed).abs() < 1e-9, "a bed heals: {injury} then {}", h.injuries[0]);
}

#[test]
fn injuries_grow_until_a_refuge_bed_even_after_digging_out_and_a_healed_civilian_frees_the_bed() {
    let map = street(2, 10.0, 10.0, 2.0, &[1]);
    let (house, refuge) = (area(&map, 100), area(&map, 101));
    // One civilian dug out in a house; five in the refuge's five beds and one waiting.
    let scenario =
        Scenario { civilians: vec![house, refuge, refuge, refuge, refuge, refuge, refuge], ..Scenario::default() };
    let s = sim(map, scenario);
    let mut world = s.world().clone();
    world.humans[0].injuries = [0.0, 15.0, 0.0];
    for h in &mut world.humans[1..6] {
        h.injuries = [0.8, 0.0, 0.0];
    }
    world.humans[6].injuries = [20.0, 0.0, 0.0];
    let mut s = s.with_world(world);
    s.step(&[]);
    let w = s.world();
    // RCRS's misc simulator grows every damage above 0 each step by k·d² + l + the noise's
    // mean (bury k 0.000035, l 0.01, mean 0.1), whatever became of its cause.
    let grown = 15.0 + 0.000035 * 15.0 * 15.0 + 0.01 + 0.1;
    assert!((w.humans[0].injuries[1] - grown).abs() < 1e-9, "{}", w.humans[0].injuries[1]);
    assert_eq!(w.humans[0].hp, 10_000 - 15);
    assert!(w.humans[1..6].iter().all(|h| h.in_bed && h.hp == 10_000), "no HP is lost in a bed");
    assert!(!w.humans[6].in_bed);
    assert_eq!(w.humans[6].hp, 10_000 - 20, "one waiting for a bed keeps losing HP");
    s.step(&[]);
    let w = s.world();
    assert!(w.humans[1..6].iter().all(|h| h.damage == 0 && !h.in_bed), "healed, they free their beds");
    assert!(w.humans[6].in_bed, "the one waiting takes a bed freed");
}

#[test]
fn a_buried_civilian_seriously_hurt_and_left_alone_dies_at_step_172() {
    // The figure docs/simulator.md gives: collapse serious 10, burial serious 15.
    let map = street(1, 10.0, 10.0, 0.0, &[]);
    let scenario = Scenario { civilians: vec![area(&map, 100)], ..Scenario::default() };
    let s = sim(map, scenario);
    let mut world = s.world().clone();
    world.humans[0].buriedness = 30;
    world.humans[0].injuries = [10.0, 15.0, 0.0];
    let mut s = s.with_world(world);
    let mut died = None;
    for t in 1..=300 {
        s.step(&[]);
        if died.is_none() && s.world().humans[0].hp == 0 {
            died = Some(t);
        }
    }
    assert_eq!(died, Some(172));
}

#[test]
fn commands_the_kernel_would_drop_change_nothing() {
    let map = street(2, 10.0, 10.0, 2.0, &[]);
    let road = area(&map, 200);
    let scenario =
        Scenario { civilians: vec![road], fire_brigades: vec![road], police_forces: vec![road], ..Scenario::default() };
    let s = sim(map, scenario);
    let mut world = s.world().clone();
    world.humans[2].buriedness = 5;
    let mut s = s.with_world(world);
    let ids: Vec<u32> = s.world().humans.iter().map(|h| h.id).collect();
    let before = s.world().clone();
    let refusals = s.step(&[
        Command { agent: ids[0], action: Action::Rest },
        Command { agent: ids[1], action: Action::Clear { road } },
        Command { agent: ids[1], action: Action::Rest },
        Command { agent: ids[2], action: Action::Rest },
        Command { agent: 12345, action: Action::Rest },
    ]);
    let reasons: Vec<String> = refusals.iter().map(|r| r.reason.to_string()).collect();
    assert_eq!(
        reasons,
        [
            format!("{} is a civilian", ids[0]),
            "one command per agent per step: the first counts".into(),
            "the agent is buried".into(),
            "no agent has id 12345".into(),
            "only a police force can do that, not a fire brigade".into(),
        ]
    );
    assert_eq!(refusals.iter().map(Refusal::agent_unable).collect::<Vec<_>>(), [false, false, true, false, false]);
    assert_eq!(s.world().humans[1].area, before.humans[1].area);
    assert_eq!(s.world().humans.iter().map(|h| h.kind).collect::<Vec<_>>()[1], HumanKind::FireBrigade);
}

#[test]
fn a_critical_injury_kills_and_the_dead_stay_dead() {
    let map = street(1, 10.0, 10.0, 0.0, &[]);
    let scenario = Scenario { civilians: vec![area(&map, 100)], ..Scenario::default() };
    let s = sim(map, scenario);
    let mut world = s.world().clone();
    world.humans[0].injuries = [10_000.0, 0.0, 0.0];
    let mut s = s.with_world(world);
    s.step(&[]);
    assert_eq!(s.world().humans[0].hp, 0);
    for _ in 0..5 {
        s.step(&[]);
        assert_eq!((s.world().humans[0].hp, s.world().humans[0].damage), (0, 0));
    }
}
