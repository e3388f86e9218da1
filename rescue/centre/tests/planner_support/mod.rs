//! What the planner tests share: the cities, a centre that knows the whole truth, situations
//! arranged by hand, and where pyperplan is.
#![allow(dead_code)]

use rescue_centre::goal::Goal;
use rescue_centre::plan::{self, Execution, PlanStep};
use rescue_centre::CentreWorld;
use rescue_world::map::AreaIdx;
use rescue_world::sim::perception::{Observation, OwnState, SeenBlockade, SeenBuilding, SeenHuman, SeenRoad};
use rescue_world::sim::{City, Human, HumanKind, Params, Simulation, World};

pub fn test_city() -> City {
    let loaded =
        rescue_world::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/maps/test")).expect("the test map");
    City::from_loaded(loaded, Params::default())
}

/// The kobe preset, generated in memory as `rescue sim --preset kobe` has it.
pub fn kobe_city() -> City {
    let spec = rescue_world::generate::Spec::preset("kobe").unwrap();
    let city = rescue_world::generate::GeneratedCity::generate(&spec).unwrap();
    City::new(city.map, city.scenario, spec.settings(), Params::default())
}

/// A centre that knows the world exactly as it is: every building, road and human, and every
/// agent's own state.
pub fn omniscient(city: &City, world: &World) -> CentreWorld {
    let mut obs = Observation::empty(world.time, AreaIdx(0));
    for (c, b) in city.buildings.iter().zip(&world.buildings) {
        obs.buildings.push(SeenBuilding {
            area: c.area,
            fieryness: b.fieryness,
            temperature: b.temperature.round() as u32,
            brokenness: b.brokenness,
        });
    }
    for (road, _, _) in city.map.roads() {
        let blockades = world.blockades[world.blockades_on(road)]
            .iter()
            .filter(|b| b.repair_cost > 0)
            .map(|b| SeenBlockade { id: b.id, repair_cost: b.repair_cost, x: b.position.x, y: b.position.y })
            .collect();
        obs.roads.push(SeenRoad { area: road, blockades });
    }
    obs.roads.sort_by_key(|r| r.area);
    let id = |i: Option<u32>| i.map(|i| world.humans[i as usize].id);
    for h in &world.humans {
        obs.humans.push(SeenHuman {
            id: h.id,
            kind: h.kind,
            area: h.area,
            carried_by: id(h.carried_by),
            hp: h.hp,
            damage: h.damage,
            buriedness: h.buriedness,
        });
    }
    let mut centre = CentreWorld::new(city);
    centre.merge(u32::MAX, &obs);
    for h in world.humans.iter().filter(|h| h.kind.is_agent()) {
        let own = OwnState {
            id: h.id,
            kind: h.kind,
            area: h.area,
            hp: h.hp,
            damage: h.damage,
            buriedness: h.buriedness,
            stamina: h.stamina,
            water: h.water,
            carrying: id(h.carrying),
        };
        centre.merge(h.id, &Observation { own: Some(own), ..Observation::empty(world.time, h.area) });
    }
    centre
}

/// The simulation of `city` after the earthquake (seed 1), past the kernel's first steps in
/// which commands are ignored.
pub fn started(city: City) -> Simulation {
    let mut sim = Simulation::new(city, 1);
    while sim.world().time < sim.city().settings.kernel.ignore_until {
        sim.step(&[]);
    }
    sim
}

/// Executes a plan and checks that it achieved the goal with no command refused.
pub fn execute_ok(sim: &mut Simulation, agent: u32, goal: &Goal, plan: &[PlanStep], what: &str) -> Execution {
    let ex = plan::execute(sim, agent, goal, plan, 400).unwrap_or_else(|e| panic!("{what}: {e}"));
    assert!(ex.refusals.is_empty(), "{what}: refused {:?}", ex.refusals);
    assert!(ex.achieved, "{what}: not achieved: {ex:?}\nplan: {}", show(plan));
    assert_eq!(ex.done, plan.len(), "{what}: {ex:?}");
    ex
}

pub fn show(plan: &[PlanStep]) -> String {
    plan.iter().map(|s| s.to_string()).collect::<Vec<_>>().join("\n")
}

#[path = "../../../../planner/tests/support/pyperplan.rs"]
mod pyperplan_location;
#[allow(unused_imports)] // not every test that shares this support plans with pyperplan
pub use pyperplan_location::pyperplan;

pub fn area(city: &City, id: u32) -> AreaIdx {
    city.map.area_by_id(id).unwrap_or_else(|| panic!("no area {id}"))
}

/// The test city after the earthquake with its debris cleared but on road 975 (blocked: the
/// direct way from the ambulance on road 976 to building 254) and road 929 (a dead end),
/// civilian 977 buried 3 deep in building 254.
pub fn situation() -> Simulation {
    let sim = started(test_city());
    let city = sim.shared_city();
    let mut world = sim.world().clone();
    let keep = [area(&city, 975), area(&city, 929)];
    for b in world.blockades.iter_mut().filter(|b| !keep.contains(&b.road)) {
        b.repair_cost = 0;
    }
    let civilian = world.human_index(977).unwrap();
    world.humans[civilian].buriedness = 3;
    sim.with_world(world)
}

pub fn edit(sim: &Simulation, f: impl FnOnce(&City, &mut World)) -> Simulation {
    let mut world = sim.world().clone();
    f(sim.city(), &mut world);
    sim.clone().with_world(world)
}

pub fn human(world: &mut World, id: u32) -> &mut Human {
    let i = world.human_index(id).unwrap();
    &mut world.humans[i]
}

/// The Kobe preset after the earthquake, past the kernel's first steps, with three quarters of
/// its debris cleared: the earthquake blocks half its roads, which leaves most agents shut in;
/// the debris left still blocks a few hundred roads, for detours.
pub struct Kobe {
    pub sim: Simulation,
}

impl Kobe {
    pub fn new() -> Kobe {
        let sim = started(kobe_city());
        let mut world = sim.world().clone();
        for b in world.blockades.iter_mut().filter(|b| b.road.0 % 4 != 0) {
            b.repair_cost = 0;
        }
        let blocked = world.blocked_areas(sim.city()).iter().filter(|&&b| b).count();
        assert!(blocked > 100, "{blocked} blocked roads");
        Kobe { sim: sim.with_world(world) }
    }

    pub fn agents(&self, kind: HumanKind) -> Vec<u32> {
        self.sim.world().humans.iter().filter(|h| h.kind == kind && h.can_act()).map(|h| h.id).collect()
    }

    /// Of the agents of `kind`, the first with the shortest built-in plan for one of `goals`
    /// (tried in order, the first that any agent can plan for).
    pub fn pick(&self, kind: HumanKind, goals: impl IntoIterator<Item = Goal>) -> (u32, Goal) {
        let centre = omniscient(self.sim.city(), self.sim.world());
        for goal in goals {
            let best = self
                .agents(kind)
                .into_iter()
                .filter_map(|a| plan::plan(self.sim.city(), &centre, a, &goal).ok().map(|p| (p.len(), a)))
                .min();
            if let Some((_, agent)) = best {
                return (agent, goal);
            }
        }
        panic!("no {kind:?} can plan for any of the goals");
    }
}

/// Kobe goals for each kind, and the situation each is pursued in.
pub fn kobe_goals(k: &Kobe) -> Vec<(Simulation, u32, Goal, &'static str)> {
    let city = k.sim.shared_city();
    let world = k.sim.world();
    let mut out = Vec::new();
    // The buried civilian (by id) that the nearest ambulance reaches; it is kept from dying
    // while it is dug out, whatever the injury model does.
    let buried: Vec<u32> = world
        .humans
        .iter()
        .filter(|h| h.kind == HumanKind::Civilian && h.alive() && h.buriedness > 0)
        .map(|h| h.id)
        .collect();
    let (ambulance, goal) =
        k.pick(HumanKind::AmbulanceTeam, buried.iter().map(|&c| Goal::Rescue { human: c, deliver: true }));
    let Goal::Rescue { human: civilian, .. } = goal else { unreachable!() };
    let sim = edit(&k.sim, |_, w| {
        let h = human(w, civilian);
        (h.injuries, h.damage) = ([0.0; 3], 0);
    });
    out.push((sim, ambulance, goal, "kobe rescue"));
    // A blocked road that a police force reaches.
    let blocked = world.blocked_areas(&city);
    let roads = world.roads_with_debris().into_iter().filter(|r| blocked[r.index()]).map(|road| Goal::Clear { road });
    let (police, goal) = k.pick(HumanKind::PoliceForce, roads);
    out.push((k.sim.clone(), police, goal, "kobe clear"));
    // A fresh fire in a small house some 200 m from a brigade, with a full tank and an empty one.
    let brigade = k.agents(HumanKind::FireBrigade)[0];
    let at = city.position(world.humans[world.human_index(brigade).unwrap()].area);
    let house = city
        .buildings
        .iter()
        .filter(|b| b.flammable && b.total_area <= 150.0)
        .map(|b| b.area)
        .min_by_key(|&a| (rescue_world::sim::city::distance(at, city.position(a)) - 200_000.0).abs() as u64)
        .unwrap();
    let sim = edit(&k.sim, |c, w| rescue_world::sim::fire::ignite(c, w, c.slot(house).unwrap()));
    out.push((sim, brigade, Goal::Douse { building: house }, "kobe douse"));
    // With an empty tank, a fire beside a refuge (a fire burns out in about 20 steps; a tank
    // fills in 10), for the brigade nearest to the refuge.
    let refuge = city.refuges[0];
    let at = city.position(refuge);
    let house = city
        .buildings
        .iter()
        .filter(|b| b.flammable && b.area != refuge)
        .map(|b| b.area)
        .min_by_key(|&a| rescue_world::sim::city::distance(at, city.position(a)) as u64)
        .unwrap();
    let brigade = *k
        .agents(HumanKind::FireBrigade)
        .iter()
        .min_by_key(|&&b| {
            rescue_world::sim::city::distance(at, city.position(world.humans[world.human_index(b).unwrap()].area))
                as u64
        })
        .unwrap();
    let sim = edit(&k.sim, |c, w| {
        rescue_world::sim::fire::ignite(c, w, c.slot(house).unwrap());
        human(w, brigade).water = 0;
    });
    out.push((sim, brigade, Goal::Douse { building: house }, "kobe douse, empty tank"));
    // A building about 500 m from an ambulance.
    let scout = k.agents(HumanKind::AmbulanceTeam)[0];
    let at = city.position(world.humans[world.human_index(scout).unwrap()].area);
    let far = city
        .buildings
        .iter()
        .map(|b| b.area)
        .min_by_key(|&a| (rescue_world::sim::city::distance(at, city.position(a)) - 500_000.0).abs() as u64)
        .unwrap();
    out.push((k.sim.clone(), scout, Goal::Scout { area: far }, "kobe scout"));
    out
}

/// Test-city goals of every kind, each in its situation (see [`situation`]): a civilian dug
/// out and delivered around a blocked road, dug out only, a blocked road cleared, a house
/// doused with a full tank and another with an empty one, a far refuge scouted.
pub fn test_city_goals() -> Vec<(Simulation, u32, Goal, &'static str)> {
    let sim = situation();
    let city = sim.shared_city();
    let fire = |id: u32, brigade_at: u32, water: u32| {
        let house = area(&city, id);
        let s = edit(&sim, |c, w| {
            rescue_world::sim::fire::ignite(c, w, c.slot(house).unwrap());
            let b = human(w, 982);
            (b.area, b.water) = (area(c, brigade_at), water);
        });
        (s, Goal::Douse { building: house })
    };
    let (douse, douse_goal) = fire(944, 273, 15_000);
    let (empty, empty_goal) = fire(940, 256, 0);
    vec![
        (sim.clone(), 984, Goal::Rescue { human: 977, deliver: true }, "rescue and deliver"),
        (sim.clone(), 984, Goal::Rescue { human: 977, deliver: false }, "rescue"),
        (sim.clone(), 983, Goal::Clear { road: area(&city, 975) }, "clear"),
        (douse, 982, douse_goal, "douse"),
        (empty, 982, empty_goal, "douse, empty tank"),
        (sim.clone(), 983, Goal::Scout { area: area(&city, 298) }, "scout"),
    ]
}

/// Goals that hold already in [`situation`], with their agents: a road with no debris, a
/// building not on fire, a civilian not buried (not to be delivered).
pub fn already_holding(city: &City) -> Vec<(u32, Goal)> {
    vec![
        (983, Goal::Clear { road: area(city, 279) }),
        (982, Goal::Douse { building: area(city, 959) }),
        (984, Goal::Rescue { human: 978, deliver: false }),
    ]
}

/// The test city run with the built-in policy for `steps` steps while its agents report to the
/// centre over the config's radio: a centre that knows only what it was told.
pub fn reported(steps: u32) -> (Simulation, CentreWorld) {
    let mut sim = Simulation::new(test_city(), 1);
    let mut uplink = rescue_centre::Uplink::new(sim.city(), 1);
    let policy = rescue_world::sim::Policy;
    for _ in 0..steps {
        let commands = policy.commands(sim.city(), sim.world());
        sim.step(&commands);
        uplink.step(sim.city(), sim.world());
    }
    (sim, uplink.centre)
}

/// Every goal the centre's knowledge suggests, for every agent it has a report of: the buried
/// civilians it knows (delivered), the roads it knows with debris, the fires it knows, the
/// buildings it never saw (scouted).
pub fn known_goals(centre: &CentreWorld) -> Vec<(u32, Goal)> {
    let mut out = Vec::new();
    for (id, own) in centre.agents() {
        let goals: Vec<Goal> = match own.value.kind {
            HumanKind::AmbulanceTeam => {
                centre.buried().into_iter().map(|civilian| Goal::Rescue { human: civilian, deliver: true }).collect()
            }
            HumanKind::PoliceForce => centre.roads_with_debris().into_iter().map(|road| Goal::Clear { road }).collect(),
            HumanKind::FireBrigade => centre.fires().into_iter().map(|building| Goal::Douse { building }).collect(),
            HumanKind::Civilian => Vec::new(),
        };
        out.extend(goals.into_iter().map(|g| (id, g)));
        out.extend(centre.unknown_buildings().into_iter().map(|area| (id, Goal::Scout { area })));
    }
    out
}
