//! The PDDL of goal expansion: the rescue domain and a problem of a small situation on the test
//! city, as text (snapshots); object names; which links a problem has when roads are blocked;
//! and the built-in plan is a plan of the problem for every goal kind.

mod planner_support;

use planner_support::*;
use rescue_centre::goal::Goal;
use rescue_centre::plan::pddl::{self, Atom};
use rescue_centre::plan::{self, names, PlanError};
use rescue_world::sim::{HumanKind, Simulation};

/// The test city after the earthquake with the debris cleared but on road 929 (a blocked dead
/// end beside the ambulance), civilian 977 buried 3 deep in building 254, and the ambulance on
/// road 976, two links and a road from the building and beside refuge 255.
fn rescue_situation() -> Simulation {
    let sim = started(test_city());
    let city = sim.shared_city();
    let mut world = sim.world().clone();
    let keep = area(&city, 929);
    for b in world.blockades.iter_mut().filter(|b| b.road != keep) {
        b.repair_cost = 0;
    }
    let civilian = world.human_index(977).unwrap();
    world.humans[civilian].buriedness = 3;
    sim.with_world(world)
}

#[test]
fn the_domain_as_text() {
    insta::assert_snapshot!("domain", pddl::domain().to_string());
}

#[test]
fn a_rescue_problem_as_text() {
    let sim = rescue_situation();
    let centre = omniscient(sim.city(), sim.world());
    let goal = Goal::Rescue { human: 977, deliver: true };
    let problem = pddl::problem(sim.city(), &centre, 984, &goal).unwrap();
    insta::assert_snapshot!("problem_rescue", problem.to_string());
    let plan = plan::plan(sim.city(), &centre, 984, &goal).unwrap();
    insta::assert_snapshot!("plan_rescue", show(&plan));
    plan::validate(&pddl::domain(), &problem, &plan).unwrap();
}

#[test]
fn a_douse_problem_with_an_empty_tank_as_text() {
    let sim = rescue_situation();
    let city = sim.shared_city();
    let mut world = sim.world().clone();
    let brigade = world.human_index(982).unwrap();
    world.humans[brigade].area = area(&city, 976);
    world.humans[brigade].water = 0;
    rescue_world::sim::fire::ignite(&city, &mut world, city.slot(area(&city, 956)).unwrap());
    let centre = omniscient(&city, &world);
    let goal = Goal::Douse { building: area(&city, 956) };
    let problem = pddl::problem(&city, &centre, 982, &goal).unwrap();
    insta::assert_snapshot!("problem_douse", problem.to_string());
    let plan = plan::plan(&city, &centre, 982, &goal).unwrap();
    insta::assert_snapshot!("plan_douse", show(&plan));
    plan::validate(&pddl::domain(), &problem, &plan).unwrap();
}

#[test]
fn object_names_stand_for_their_entities() {
    let city = test_city();
    for a in city.map.area_indices() {
        let name = names::area_name(&city, a);
        assert_eq!(names::parse_area(&city, &name), Some(a), "{name}");
    }
    let (road, building) = (area(&city, 976), area(&city, 254));
    assert_eq!(names::area_name(&city, road), "road976");
    assert_eq!(names::area_name(&city, building), "building254");
    // A name of the wrong kind, or of no area, stands for nothing.
    for bad in ["building976", "road254", "road1", "road", "976", "roadx", "road-976"] {
        assert_eq!(names::parse_area(&city, bad), None, "{bad}");
    }
    assert_eq!(names::agent_name(HumanKind::FireBrigade, 982), "brigade982");
    assert_eq!(names::parse_human("ambulance984"), Some(984));
    assert_eq!(names::parse_human("civilian977"), Some(977));
    assert_eq!(names::parse_human("984"), None);
    assert_eq!(names::parse_human("civilian"), None);
}

#[test]
fn a_blocked_road_is_entered_but_not_left() {
    let sim = rescue_situation();
    let city = sim.city();
    let centre = omniscient(city, sim.world());
    assert!(centre.blocked_roads(city).contains(&area(city, 929)));
    let problem = pddl::problem(city, &centre, 984, &Goal::Rescue { human: 977, deliver: false }).unwrap();
    let has = |a: &str, b: &str| problem.init.contains(&Atom::new("link", &[a, b]));
    assert!(has("road976", "road929"), "a blocked road can be entered");
    assert!(!has("road929", "road976"), "but not left");
    assert!(!has("road929", "building958"), "nor walked through");
    // Where the agent stands it may leave, blocked or not.
    let mut world = sim.world().clone();
    let ambulance = world.human_index(984).unwrap();
    world.humans[ambulance].area = area(city, 929);
    let centre = omniscient(city, &world);
    let problem = pddl::problem(city, &centre, 984, &Goal::Rescue { human: 977, deliver: false }).unwrap();
    assert!(problem.init.contains(&Atom::new("link", &["road929", "road976"])));
    assert!(problem.init.contains(&Atom::new("at", &["ambulance984", "road929"])));
}

#[test]
fn problems_hold_the_route_and_its_neighbours_only() {
    let sim = rescue_situation();
    let city = sim.city();
    let centre = omniscient(city, sim.world());
    let problem = pddl::problem(city, &centre, 984, &Goal::Rescue { human: 977, deliver: true }).unwrap();
    let areas: Vec<&str> =
        problem.objects.iter().filter(|o| o.ty == "road" || o.ty == "building").map(|o| o.name.as_str()).collect();
    // The route 976, 975, 974, 254, 255 and what lies beside it; not the far side of the city.
    for near in ["road976", "road975", "road974", "building254", "building255", "road262", "road929"] {
        assert!(areas.contains(&near), "{near} in {areas:?}");
    }
    for far in ["road297", "building298", "road273"] {
        assert!(!areas.contains(&far), "{far} in {areas:?}");
    }
    // One agent, one civilian.
    assert_eq!(problem.objects.iter().filter(|o| o.ty == "ambulance").count(), 1);
    assert_eq!(problem.objects.iter().filter(|o| o.ty == "civilian").count(), 1);
}

#[test]
fn write_for_writes_both_files() {
    let sim = rescue_situation();
    let centre = omniscient(sim.city(), sim.world());
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("made/here");
    let goal = Goal::Rescue { human: 977, deliver: true };
    let (d, p) = pddl::write_for(sim.city(), &centre, 984, &goal, &out).unwrap();
    assert_eq!((d.clone(), p.clone()), (out.join("domain.pddl"), out.join("problem.pddl")));
    assert_eq!(std::fs::read_to_string(d).unwrap(), pddl::domain().to_string());
    let text = std::fs::read_to_string(p).unwrap();
    assert!(text.contains("(define (problem rescue-ambulance984-civilian977)"), "{text}");
    // A goal that cannot be expanded writes nothing and says why.
    let goal = Goal::Rescue { human: 12345, deliver: false };
    let err = pddl::write_for(sim.city(), &centre, 984, &goal, &dir.path().join("no")).unwrap_err();
    assert_eq!(err, PlanError::Target("the centre knows nothing of human 12345".into()));
    assert!(!dir.path().join("no").exists());
}
