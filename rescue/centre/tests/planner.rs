//! The built-in planner: for every goal kind, on the test city and on the Kobe preset, its plans
//! are plans of the emitted PDDL problems (checked symbolically) and, carried out in the
//! simulator, achieve their goals with no command refused; it answers well within a step; and
//! what it cannot plan, the validator rejects and the executor stops at, it says clearly.

mod planner_support;

use planner_support::*;
use rescue_centre::goal::Goal;
use rescue_centre::plan::pddl;
use rescue_centre::plan::{self, names, PlanError, PlanStep, Planner};
use rescue_world::map::AreaIdx;
use rescue_world::sim::{HumanKind, Simulation};
use std::time::{Duration, Instant};

/// Plans with the built-in planner from a centre that knows the truth, checks the plan against
/// the problem, executes it and checks the goal holds with nothing refused.
fn plan_and_achieve(mut sim: Simulation, agent: u32, goal: &Goal, what: &str) -> Vec<PlanStep> {
    let centre = omniscient(sim.city(), sim.world());
    let ex =
        plan::expand(sim.city(), &centre, agent, goal, &Planner::BuiltIn).unwrap_or_else(|e| panic!("{what}: {e}"));
    plan::validate(&pddl::domain(), &ex.problem, &ex.plan)
        .unwrap_or_else(|e| panic!("{what}: {e}\n{}", show(&ex.plan)));
    assert_eq!(plan::plan(sim.city(), &centre, agent, goal).unwrap(), ex.plan);
    execute_ok(&mut sim, agent, goal, &ex.plan, what);
    ex.plan
}

fn moves_through(plan: &[PlanStep], name: &str) -> bool {
    plan.iter().any(|s| s.name == "move" && s.args[1..].iter().any(|a| a == name))
}

#[test]
fn rescue_on_the_test_city() {
    let sim = situation();
    let plan = plan_and_achieve(sim.clone(), 984, &Goal::Rescue { human: 977, deliver: true }, "deliver");
    // Around the blocked road, not through it.
    assert!(!moves_through(&plan, "road975"), "{}", show(&plan));
    assert_eq!(
        plan.iter().filter(|s| s.name != "move").map(|s| s.name.as_str()).collect::<Vec<_>>(),
        ["rescue", "load", "unload"]
    );
    let plan = plan_and_achieve(sim.clone(), 984, &Goal::Rescue { human: 977, deliver: false }, "dig out");
    assert_eq!(plan.last().unwrap().name, "rescue");
    // Carrying another civilian, the ambulance first sets it down in the refuge beside it.
    let carrying = edit(&sim, |_, w| {
        let (a, c) = (w.human_index(984).unwrap(), w.human_index(978).unwrap());
        w.humans[a].carrying = Some(c as u32);
        w.humans[c].carried_by = Some(a as u32);
        w.humans[c].area = w.humans[a].area;
    });
    let plan = plan_and_achieve(carrying, 984, &Goal::Rescue { human: 977, deliver: true }, "carrying");
    assert_eq!(
        plan[..2].iter().map(|s| s.to_string()).collect::<Vec<_>>(),
        ["(move ambulance984 road976 building255)", "(unload ambulance984 civilian978 building255)"]
    );
    // Already aboard: straight to the refuge.
    let aboard = edit(&sim, |_, w| {
        let (a, c) = (w.human_index(984).unwrap(), w.human_index(977).unwrap());
        w.humans[c].buriedness = 0;
        w.humans[a].carrying = Some(c as u32);
        w.humans[c].carried_by = Some(a as u32);
        w.humans[c].area = w.humans[a].area;
    });
    let plan = plan_and_achieve(aboard, 984, &Goal::Rescue { human: 977, deliver: true }, "aboard");
    assert_eq!(show(&plan), "(move ambulance984 road976 building255)\n(unload ambulance984 civilian977 building255)");
}

/// A buried agent of any kind is dug out as a civilian is, and never loaded: the plan is a
/// plan of its problem, and carried out it leaves the agent unburied where it was.
#[test]
fn an_agent_of_any_kind_is_dug_out_and_left_to_act() {
    let sim = situation();
    let spot = sim.world().humans[sim.world().human_index(977).unwrap()].area;
    for agent in [983, 982, 981] {
        let kind = sim.world().humans[sim.world().human_index(agent).unwrap()].kind;
        let buried = edit(&sim, |_, w| {
            let h = human(w, agent);
            h.buriedness = 5;
            h.area = spot;
        });
        let goal = Goal::Rescue { human: agent, deliver: false };
        let plan = plan_and_achieve(buried.clone(), 984, &goal, kind.name());
        let name = names::human_name(kind, agent);
        assert_eq!(
            plan.last().unwrap().to_string(),
            format!("(rescue ambulance984 {name} building254)"),
            "{}",
            show(&plan)
        );
        assert!(plan.iter().all(|s| s.name != "load" && s.args[0] == "ambulance984"), "{}", show(&plan));
        let centre = omniscient(buried.city(), buried.world());
        let problem = pddl::problem(buried.city(), &centre, 984, &goal).unwrap();
        assert_eq!(problem.object_type(&name), Some(names::agent_type(kind)));
        assert!(problem.init.contains(&pddl::Atom::new("human-at", &[&name, "building254"])), "{problem}");
        assert!(
            !problem.init.iter().any(|a| a.predicate == "at" && a.args[0] == name),
            "only its agent moves: {problem}"
        );
    }
}

#[test]
fn clear_douse_and_scout_on_the_test_city() {
    let sim = situation();
    let city = sim.shared_city();
    // The police force stands on a blocked road (it may leave it) and clears road 975.
    let plan = plan_and_achieve(sim.clone(), 983, &Goal::Clear { road: area(&city, 975) }, "clear");
    assert_eq!(plan.last().unwrap().name, "clear");
    // A fire in a small house across the city from the brigade, with a full tank; another,
    // with an empty one (a fire burns out in about 20 steps: refilling takes 10).
    let ignite = |id| {
        let fire = area(&city, id);
        (fire, edit(&sim, |c, w| rescue_world::sim::fire::ignite(c, w, c.slot(fire).unwrap())))
    };
    let (fire, burning) = ignite(944);
    let away = edit(&burning, |c, w| human(w, 982).area = area(c, 273));
    let plan = plan_and_achieve(away, 982, &Goal::Douse { building: fire }, "douse");
    assert_eq!(plan.last().unwrap().name, "extinguish");
    assert!(plan.iter().filter(|s| s.name == "move").count() >= 2, "{}", show(&plan));
    let (fire, burning) = ignite(940);
    let empty = edit(&burning, |_, w| human(w, 982).water = 0);
    let plan = plan_and_achieve(empty, 982, &Goal::Douse { building: fire }, "douse, empty tank");
    assert!(plan.iter().any(|s| s.name == "refill"), "{}", show(&plan));
    // Any agent scouts: the police force goes to see refuge 298 at the far corner.
    let plan = plan_and_achieve(sim.clone(), 983, &Goal::Scout { area: area(&city, 298) }, "scout");
    assert_eq!(plan.last().unwrap().name, "look");
    let plan = plan_and_achieve(sim, 984, &Goal::Scout { area: area(&city, 976) }, "scout where it stands");
    assert_eq!(show(&plan), "(look ambulance984 road976 road976)");
}

#[test]
fn goals_that_already_hold_have_empty_plans() {
    let sim = situation();
    let city = sim.shared_city();
    let centre = omniscient(&city, sim.world());
    for (agent, goal) in already_holding(&city) {
        let ex = plan::expand(&city, &centre, agent, &goal, &Planner::BuiltIn).unwrap();
        assert_eq!(ex.plan, [], "{goal:?}");
        // The problem names its target all the same, and its goal holds at the start.
        plan::validate(&pddl::domain(), &ex.problem, &[]).unwrap_or_else(|e| panic!("{goal:?}: {e}"));
    }
}

#[test]
fn every_goal_kind_on_kobe() {
    let k = Kobe::new();
    for (sim, agent, goal, what) in kobe_goals(&k) {
        let plan = plan_and_achieve(sim, agent, &goal, what);
        eprintln!("{what}: {} steps", plan.len());
    }
}

/// The built-in planner on Kobe, for many agents and targets: every plan answers well within
/// the kernel's think time (1 s); the times are printed (run with `--release --nocapture` for
/// the figures of the docs).
#[test]
fn the_built_in_planner_answers_within_the_step() {
    let k = Kobe::new();
    let city = k.sim.city();
    let world = k.sim.world();
    let centre = omniscient(city, world);
    let think = Duration::from_millis(u64::from(city.settings.kernel.think_time_ms));
    let civilians: Vec<u32> =
        world.humans.iter().filter(|h| h.kind == HumanKind::Civilian).map(|h| h.id).step_by(20).collect();
    let roads: Vec<AreaIdx> = world.roads_with_debris().into_iter().step_by(40).collect();
    let buildings: Vec<AreaIdx> = city.buildings.iter().map(|b| b.area).step_by(75).collect();
    let mut cases = Vec::new();
    for &a in &k.agents(HumanKind::AmbulanceTeam) {
        cases.extend(civilians.iter().map(|&c| (a, Goal::Rescue { human: c, deliver: true })));
    }
    for &a in &k.agents(HumanKind::PoliceForce) {
        cases.extend(roads.iter().map(|&road| (a, Goal::Clear { road })));
    }
    let burning = buildings.iter().fold(world.clone(), |mut w, &b| {
        rescue_world::sim::fire::ignite(city, &mut w, city.slot(b).unwrap());
        w
    });
    let fire_centre = omniscient(city, &burning);
    let mut fire_cases = Vec::new();
    for &a in &k.agents(HumanKind::FireBrigade) {
        fire_cases.extend(buildings.iter().map(|&building| (a, Goal::Douse { building })));
    }
    for &a in k.agents(HumanKind::AmbulanceTeam).iter().take(5) {
        cases.extend(buildings.iter().map(|&area| (a, Goal::Scout { area })));
    }
    let (mut plans, mut problems, mut areas) = (Vec::new(), Vec::new(), Vec::new());
    let mut failed = 0;
    for (centre, cases) in [(&centre, &cases), (&fire_centre, &fire_cases)] {
        for (agent, goal) in cases {
            let start = Instant::now();
            let plan = plan::plan(city, centre, *agent, goal);
            plans.push(start.elapsed());
            let start = Instant::now();
            let problem = pddl::problem(city, centre, *agent, goal);
            problems.push(start.elapsed());
            match (plan, problem) {
                (Ok(_), Ok(p)) => areas.push(p.objects.iter().filter(|o| o.ty == "road" || o.ty == "building").count()),
                _ => failed += 1,
            }
        }
    }
    let stats = |v: &[Duration]| {
        let total: Duration = v.iter().sum();
        (total / v.len() as u32, *v.iter().max().unwrap())
    };
    let (plan_mean, plan_max) = stats(&plans);
    let (problem_mean, problem_max) = stats(&problems);
    areas.sort_unstable();
    eprintln!(
        "kobe: {} goals ({failed} without a known route): built-in plan mean {plan_mean:?}, max {plan_max:?}; \
         plan and problem mean {problem_mean:?}, max {problem_max:?}; problem areas median {}, max {}",
        plans.len(),
        areas[areas.len() / 2],
        areas[areas.len() - 1]
    );
    // The deadline is the protocol's, with a margin that holds for an unoptimised build on a
    // busy machine; the figures themselves belong to the benchmarks and the docs.
    assert!(plan_max < think / 2, "a plan took {plan_max:?}");
    assert!(problem_max < think / 2, "a problem took {problem_max:?}");
    assert!(failed < plans.len() / 2, "{failed} of {} goals had no plan", plans.len());
}

#[test]
fn what_cannot_be_planned_says_why() {
    let sim = situation();
    let city = sim.shared_city();
    let centre = omniscient(&city, sim.world());
    let rescue = |civilian| Goal::Rescue { human: civilian, deliver: true };
    let err = |agent, goal: &Goal| plan::plan(&city, &centre, agent, goal).unwrap_err().to_string();
    assert_eq!(err(1, &rescue(977)), "the centre has no report of agent 1");
    assert_eq!(err(983, &rescue(977)), "only an ambulance team can rescue, and agent 983 is a police force");
    assert_eq!(
        err(984, &Goal::Douse { building: area(&city, 959) }),
        "only a fire brigade can douse, and agent 984 is an ambulance team"
    );
    assert_eq!(err(984, &rescue(4242)), "the centre knows nothing of human 4242");
    assert_eq!(err(984, &rescue(983)), "983 is a police force: only civilians are carried to a refuge");
    assert_eq!(err(983, &Goal::Clear { road: area(&city, 254) }), "area 254 is not a road");
    assert_eq!(err(982, &Goal::Douse { building: area(&city, 976) }), "area 976 is not a building");
    assert_eq!(err(983, &Goal::Scout { area: AreaIdx(100_000) }), "the map has no area index 100000");
    // Dead, aboard another ambulance, an agent buried: as last known.
    let other = edit(&sim, |_, w| {
        human(w, 978).hp = 0;
        let (a, c) = (w.human_index(982).unwrap(), w.human_index(979).unwrap());
        w.humans[c].carried_by = Some(a as u32);
        human(w, 983).buriedness = 4;
    });
    let centre = omniscient(&city, other.world());
    let err = |agent, goal: &Goal| plan::plan(&city, &centre, agent, goal).unwrap_err().to_string();
    assert_eq!(err(984, &rescue(978)), "human 978 is dead, as last known");
    assert_eq!(err(984, &rescue(979)), "civilian 979 is aboard ambulance 982");
    assert_eq!(err(983, &Goal::Scout { area: area(&city, 976) }), "agent 983 cannot act: it is buried, as last known");
    // The city as the earthquake left it: building 254 cannot be reached from road 976.
    let rubble = started(test_city());
    let centre = omniscient(rubble.city(), rubble.world());
    let e = plan::plan(rubble.city(), &centre, 984, &rescue(977)).unwrap_err();
    assert_eq!(e, PlanError::NoPath { from: 976, to: "civilian 977 (area 254)".into() });
    assert_eq!(e.to_string(), "no known passable path from area 976 to civilian 977 (area 254)");
}

#[test]
fn goals_parse_from_the_command_line() {
    let city = test_city();
    assert_eq!(Goal::parse(&city, "rescue", 977, true), Ok(Goal::Rescue { human: 977, deliver: true }));
    assert_eq!(Goal::parse(&city, "clear", 976, false), Ok(Goal::Clear { road: area(&city, 976) }));
    assert_eq!(Goal::parse(&city, "douse", 254, false), Ok(Goal::Douse { building: area(&city, 254) }));
    assert_eq!(Goal::parse(&city, "scout", 254, false), Ok(Goal::Scout { area: area(&city, 254) }));
    assert_eq!(
        Goal::parse(&city, "clear", 254, false).map_err(|e| e.to_string()),
        Err("area 254 is not a road".into())
    );
    assert_eq!(
        Goal::parse(&city, "douse", 976, false).map_err(|e| e.to_string()),
        Err("area 976 is not a building".into())
    );
    assert_eq!(Goal::parse(&city, "scout", 1, false).map_err(|e| e.to_string()), Err("the map has no area 1".into()));
    assert_eq!(
        Goal::parse(&city, "dance", 1, false).map_err(|e| e.to_string()),
        Err("unknown goal kind \"dance\" (known: rescue, clear, douse, scout)".into())
    );
    assert_eq!(Goal::Clear { road: area(&city, 976) }.describe(&city), "clear road 976");
}

#[test]
fn the_validator_rejects_what_is_no_plan() {
    let sim = situation();
    let centre = omniscient(sim.city(), sim.world());
    let goal = Goal::Rescue { human: 977, deliver: true };
    let ex = plan::expand(sim.city(), &centre, 984, &goal, &Planner::BuiltIn).unwrap();
    let domain = pddl::domain();
    let check = |plan: &[PlanStep]| plan::validate(&domain, &ex.problem, plan).map_err(|e| e.to_string());
    assert_eq!(check(&ex.plan), Ok(()));
    let step = |t: &str| PlanStep::parse(t).unwrap();
    // A move skipped: the next one starts where the agent is not.
    let mut skipped = ex.plan.clone();
    skipped.remove(1);
    assert_eq!(
        check(&skipped),
        Err("step 1 (move ambulance984 road279 road266): its precondition (at ambulance984 road279) does not hold"
            .into())
    );
    // Through the blocked road.
    let through = [step("(move ambulance984 road976 road975)"), step("(move ambulance984 road975 road974)")];
    assert_eq!(
        check(&through),
        Err("step 1 (move ambulance984 road975 road974): its precondition (link road975 road974) does not hold".into())
    );
    assert_eq!(
        check(&[step("(fly ambulance984 road976)")]),
        Err("step 0 (fly ambulance984 road976): the domain has no action fly".into())
    );
    assert_eq!(
        check(&[step("(move ambulance984 road976)")]),
        Err("step 0 (move ambulance984 road976): move takes 3 arguments, not 2".into())
    );
    assert_eq!(
        check(&[step("(move ambulance984 road976 road1)")]),
        Err("step 0 (move ambulance984 road976 road1): the problem has no object road1".into())
    );
    assert_eq!(
        check(&[step("(move ambulance984 road976 building255)"), step("(unload ambulance984 civilian977 road976)")]),
        Err("step 1 (unload ambulance984 civilian977 road976): road976 is a road, not a building".into())
    );
    assert_eq!(
        check(&ex.plan[..ex.plan.len() - 1]),
        Err("after the plan: the goal (delivered civilian977) does not hold".into())
    );
    assert_eq!(check(&[]), Err("after the plan: the goal (unburied civilian977) does not hold".into()));
}

#[test]
fn plan_steps_become_the_simulators_actions() {
    use rescue_world::sim::Action;
    let city = test_city();
    let step = |t: &str| PlanStep::parse(t).unwrap().action(&city).map_err(|e| e.to_string());
    let (r976, b254) = (area(&city, 976), area(&city, 254));
    assert_eq!(step("(move ambulance984 road975 road976)"), Ok(Action::Move { to: r976 }));
    assert_eq!(step("(RESCUE ambulance984 civilian977 building254)"), Ok(Action::Rescue { human: 977 }));
    assert_eq!(step("(load ambulance984 civilian977 building254)"), Ok(Action::Load { human: 977 }));
    assert_eq!(step("(unload ambulance984 civilian977 building255)"), Ok(Action::Unload));
    assert_eq!(
        step("(extinguish brigade982 road976 building254)"),
        Ok(Action::Extinguish { building: b254, water: 3000 })
    );
    assert_eq!(step("(refill brigade982 building255)"), Ok(Action::Rest));
    assert_eq!(step("(clear police983 road975 road976)"), Ok(Action::Clear { road: r976 }));
    assert_eq!(step("(look police983 road975 road976)"), Ok(Action::Rest));
    assert_eq!(
        step("(move ambulance984 road975 road1)"),
        Err("plan step 0 (move ambulance984 road975 road1): road1 is no area".into())
    );
    assert_eq!(
        step("(move x road975 road976)"),
        Err("plan step 0 (move x road975 road976): its first argument is no agent".into())
    );
    assert_eq!(
        step("(jump ambulance984)"),
        Err("plan step 0 (jump ambulance984): the domain has no action jump".into())
    );
    for bad in ["move a b", "(move a b", "()", "(move (a) b)", "(mo ve!)"] {
        assert_eq!(PlanStep::parse(bad), None, "{bad}");
    }
    assert_eq!(PlanStep::parse(" (Move A B) ").unwrap().to_string(), "(move a b)");
}

#[test]
fn execution_stops_at_debris_on_the_way_and_when_a_step_cannot_succeed() {
    // The centre believes the roads clear; in truth the earthquake's debris cuts the way.
    let sim = situation();
    let believed = omniscient(sim.city(), sim.world());
    let goal = Goal::Rescue { human: 977, deliver: true };
    let plan = plan::plan(sim.city(), &believed, 984, &goal).unwrap();
    let mut rubble = edit(&started(test_city()), |_, w| human(w, 977).buriedness = 3);
    let ex = plan::execute(&mut rubble, 984, &goal, &plan, 100).unwrap();
    assert!(!ex.achieved);
    assert!(ex.refusals.is_empty(), "{ex:?}");
    assert_eq!(
        ex.stopped.as_deref(),
        Some("plan step 0 (move ambulance984 road976 road274): road 279 on the way is blocked"),
        "the true world shows the debris the centre did not know of: {ex:?}"
    );
    // A step of another agent is no step of this one.
    let mut s = sim.clone();
    let err = plan::execute(&mut s, 983, &goal, &plan, 100).unwrap_err();
    assert_eq!(err.to_string(), "plan step 0 (move ambulance984 road976 road274): it is not a step of agent 983");
    // The step limit.
    let mut s = sim.clone();
    let ex = plan::execute(&mut s, 984, &goal, &plan, 2).unwrap();
    assert_eq!((ex.achieved, ex.steps), (false, 2));
    assert!(ex.stopped.unwrap().starts_with("the limit of 2 steps came at plan step"));
    // A tank with one pour in it runs dry before a fire is out: execution stops there, and the
    // goal expanded again (refill first) is achieved. Refuges refill five times as fast as the
    // config says here, so that the fire is still burning when the brigade comes back.
    let mut fast = test_city();
    fast.settings.fire.refill_rate *= 5;
    let sim = Simulation::new(fast, 1).with_world(sim.world().clone());
    let city = sim.shared_city();
    let fire = area(&city, 958);
    let mut s = edit(&sim, |c, w| {
        rescue_world::sim::fire::ignite(c, w, c.slot(fire).unwrap());
        let b = human(w, 982);
        (b.water, b.area) = (3000, area(c, 274));
    });
    let goal = Goal::Douse { building: fire };
    // Let the fire grow first, so that one pour does not put it out.
    for _ in 0..10 {
        s.step(&[]);
    }
    let plan = plan::plan(&city, &omniscient(&city, s.world()), 982, &goal).unwrap();
    assert_eq!(show(&plan), "(extinguish brigade982 road274 building958)");
    let ex = plan::execute(&mut s, 982, &goal, &plan, 100).unwrap();
    assert!(!ex.achieved && ex.refusals.is_empty(), "{ex:?}");
    assert_eq!(ex.stopped.as_deref(), Some("plan step 0 (extinguish brigade982 road274 building958): the tank ran dry with the fire still burning: expand the goal again"));
    let again = plan::plan(&city, &omniscient(&city, s.world()), 982, &goal).unwrap();
    assert!(again.iter().any(|s| s.name == "refill"), "{}", show(&again));
    execute_ok(&mut s, 982, &goal, &again, "douse after refilling");
}

/// From what the centre was told over the radio (not the truth): every goal it suggests gets a
/// built-in plan that is a plan of its problem, or a clear error. (On the test city at step 12
/// these are clears and scouts: nobody is buried and nothing burns.)
#[test]
fn plans_from_reported_knowledge_are_plans_of_their_problems() {
    let (sim, centre) = reported(12);
    let city = sim.city();
    let goals = known_goals(&centre);
    let (mut planned, mut unplanned) = (0, Vec::new());
    for (agent, goal) in &goals {
        match plan::expand(city, &centre, *agent, goal, &Planner::BuiltIn) {
            Ok(ex) => {
                plan::validate(&pddl::domain(), &ex.problem, &ex.plan).unwrap_or_else(|e| panic!("{goal:?}: {e}"));
                planned += 1;
            }
            Err(e) => unplanned.push(e.to_string()),
        }
    }
    assert!(planned >= 10, "{planned} planned of {}: {unplanned:?}", goals.len());
    assert!(
        unplanned.iter().all(|e| e.starts_with("no known passable path") || e.contains("is dead")),
        "{unplanned:?}"
    );
}

/// The centre's reach lets a plan to a place out of reach fail without searching the city; it
/// must fail the same way, and every other plan be the same, as without it.
#[test]
fn plans_knowing_who_reaches_what_are_the_plans_without() {
    for sim in [started(test_city()), reported(12).0] {
        let city = sim.city();
        let centre = omniscient(city, sim.world());
        let mut blocked = vec![false; city.map.areas().len()];
        for a in centre.blocked_roads(city) {
            blocked[a.index()] = true;
        }
        let reach = rescue_world::sim::route::Reach::new(city, &blocked);
        let roads = rescue_world::sim::route::KnownRoads { blocked: &blocked, reach: &reach };
        let (mut same, mut no_path) = (0, 0);
        for (agent, k) in centre.agents() {
            for a in city.map.area_indices() {
                let goal = match k.value.kind {
                    HumanKind::PoliceForce if city.map.area(a).road().is_some() => Goal::Clear { road: a },
                    _ => Goal::Scout { area: a },
                };
                let without = plan::plan(city, &centre, agent, &goal);
                let knowing = plan::plan_knowing(city, &centre, roads, agent, &goal);
                assert_eq!(knowing, without, "agent {agent}, {goal:?}");
                same += 1;
                no_path += usize::from(matches!(without, Err(PlanError::NoPath { .. })));
            }
        }
        assert!(same > 100 && no_path > 0, "{same} plans, {no_path} out of reach");
    }
}
