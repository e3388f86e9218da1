//! Goal formulation: the centre's world mirrored into the rescue rules' instances, and the
//! goals their compiled rules decide.

use rescue_centre::formulate::Mirror;
use rescue_centre::goal::{GoalKind, Target};
use rescue_centre::Uplink;
use rescue_world::sim::{City, HumanKind, Params, Policy, Simulation};

fn test_city(scenario: Option<&str>) -> City {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/maps/test");
    let options = rescue_world::LoadOptions { scenario: scenario.map(Into::into), ..Default::default() };
    City::from_loaded(rescue_world::load_with(dir, &options).expect("the test map"), Params::default())
}

fn kinds(goals: &[rescue_centre::formulate::Formulated], kind: GoalKind) -> usize {
    goals.iter().filter(|g| g.kind == kind).count()
}

#[test]
fn with_nothing_known_every_building_is_to_be_scouted() {
    let city = test_city(None);
    let mut mirror = Mirror::builtin(&city);
    let goals = mirror.goals().unwrap();
    assert_eq!(kinds(&goals, GoalKind::Scout), 37);
    assert_eq!(goals.len(), 37, "no fire, burial or blocked road is known");
    assert!(matches!(goals[0].target, Target::Area(_)));
}

#[test]
fn what_agents_report_becomes_goals_and_only_changes_are_written() {
    let sim = Simulation::new(test_city(Some("scenario-2017.xml")), 6);
    let mut world = sim.world().clone();
    // A buried civilian next to the ambulance team, so that it is seen at once.
    let ambulance = world.humans.iter().position(|h| h.kind == HumanKind::AmbulanceTeam).unwrap();
    let civilian = world.humans.iter().position(|h| !h.kind.is_agent()).unwrap();
    world.humans[civilian].area = world.humans[ambulance].area;
    world.humans[civilian].buriedness = 30;
    let mut sim = sim.with_world(world);
    let city = sim.shared_city();
    let mut uplink = Uplink::new(&city, 6);
    let mut mirror = Mirror::builtin(&city);
    for _ in 0..3 {
        uplink.step(&city, sim.world());
        let commands = Policy.commands(sim.city(), sim.world());
        sim.step(&commands);
    }
    let written = mirror.update(&city, &uplink.centre).unwrap();
    assert!(written > 0);
    let goals = mirror.goals().unwrap();
    let buried_id = sim.world().humans[civilian].id;
    assert!(goals.iter().any(|g| g.kind == GoalKind::Rescue && g.target == Target::Human(buried_id)), "{goals:?}");
    let fires: Vec<_> = uplink.centre.fires();
    for area in &fires {
        assert!(goals.iter().any(|g| g.kind == GoalKind::Douse && g.target == Target::Area(*area)), "{goals:?}");
    }
    // Scouted are the buildings searched: reported from, or from next to; others seen from afar
    // are known, not scouted.
    let scouted = 37 - kinds(&goals, GoalKind::Scout);
    let searched = city.map.buildings().filter(|&(a, _, _)| uplink.centre.searched(&city, a)).count();
    assert_eq!(scouted, searched, "every building searched is scouted");
    assert!(searched < uplink.centre.buildings().count(), "some buildings are known only from afar");
    // Nothing new: nothing written, the same goals.
    assert_eq!(mirror.update(&city, &uplink.centre).unwrap(), 0);
    assert_eq!(mirror.goals().unwrap(), goals);
}

#[test]
fn a_blocked_road_with_civilians_beside_it_is_to_be_cleared() {
    let city = test_city(None);
    let mut sim = Simulation::new(city, 2);
    let shared = sim.shared_city();
    let mut uplink = Uplink::new(&shared, 2);
    let mut mirror = Mirror::builtin(&shared);
    let mut cleared = 0;
    for _ in 0..30 {
        uplink.step(&shared, sim.world());
        mirror.update(&shared, &uplink.centre).unwrap();
        let goals = mirror.goals().unwrap();
        for g in goals.iter().filter(|g| g.kind == GoalKind::Clear) {
            let Target::Area(road) = g.target else { panic!("a road is an area") };
            assert!(uplink.centre.blocked_roads(&shared).contains(&road), "{g:?} is not known blocked");
            cleared += 1;
        }
        let commands = Policy.commands(sim.city(), sim.world());
        sim.step(&commands);
    }
    assert!(cleared > 0, "the earthquake blocks roads near the civilians of the test city");
}

/// The built-in rules are what training gives: the rules and cornerstone cases that the golden
/// training replays (tests/golden/train/) end with, so that the two cannot drift apart. (The
/// built-in frames declare more slots and goal classes than the examples of the language
/// reference, for training beyond them.)
#[test]
fn the_built_in_rules_are_the_trained_examples() {
    let golden = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/golden/train");
    for name in ["human", "buildings", "roads_kobe", "goal_order"] {
        let text = std::fs::read_to_string(format!("{golden}/{name}.out.fs")).unwrap();
        let rules = &text[text.find("        if_needed").unwrap()..];
        let rules = &rules[..rules.find("\n\n").unwrap_or(rules.len())];
        let cases = text.lines().filter(|l| l.starts_with("case("));
        for part in std::iter::once(rules).chain(cases) {
            assert!(
                rescue_centre::formulate::RULES.contains(part.trim_end()),
                "{name}.out.fs: {part} is not in rescue/centre/rules/rescue.fs"
            );
        }
    }
}

/// Rules saved before the mirror wrote a human's `place` and a road's `to_refuge`, and before
/// the goal classes below the kinds: they load, formulate as before and order by the kinds.
#[test]
fn rules_saved_before_the_newer_slots_still_run() {
    let old = rescue_centre::formulate::RULES
        .replace("    place:\n        range [refuge, building, road, ambulance]\n", "")
        .replace("    to_refuge:\n        range [yes, no]\n", "")
        .replace("range [none, unbury, carry]", "range [none, unbury]")
        .replace("criticalRescueGoal ako rescueGoal;\n", "")
        .replace("refugeClearGoal ako clearGoal;\n", "");
    assert!(!old.contains("    place:") && !old.contains("to_refuge") && !old.contains("criticalRescueGoal"));
    let city = test_city(Some("scenario-2017.xml"));
    let mut sim = Simulation::new(city, 2);
    let shared = sim.shared_city();
    let mut uplink = Uplink::new(&shared, 2);
    let knowledge = framescript_runtime::Knowledge::parse("old.fs", &old).unwrap();
    let mut mirror = Mirror::new(knowledge, &shared).expect("old rules hold the city");
    let mut builtin = Mirror::builtin(&shared);
    for _ in 0..10 {
        uplink.step(&shared, sim.world());
        mirror.update(&shared, &uplink.centre).unwrap();
        builtin.update(&shared, &uplink.centre).unwrap();
        assert_eq!(mirror.goals().unwrap(), builtin.goals().unwrap());
        let commands = Policy.commands(sim.city(), sim.world());
        sim.step(&commands);
    }
}
