//! The embedded rules give the interpreter's answers.

use framescript::interp::Interpreter;
use framescript::kb::Value;
use rescue_rules_example::{buildings, commanders, goal_order, humans, rescue_goals, roads};

fn interpreter_answer(file: &str, instance: &str, slot: &str, args: &[&str]) -> Option<String> {
    let path = format!("{}/../../tests/golden/{file}", env!("CARGO_MANIFEST_DIR"));
    let (_, checked) = framescript::check::check_source(&std::fs::read_to_string(path).unwrap());
    let kb = &checked.kb;
    let interp = Interpreter::new(kb);
    let args: Vec<Value> = args.iter().map(|a| interp.argument(a).unwrap()).collect();
    interp.query(kb.instance(instance).unwrap(), slot, &args).unwrap().value.map(|v| v.to_string())
}

#[test]
fn buildings_decide_as_the_interpreter() {
    use buildings::{Building, BuildingFieryness as F, BuildingScouted as S};
    let cases = [
        ("building_1", Building { scouted: Some(S::No), fieryness: Some(F::Unburnt), goal: None }),
        ("building_2", Building { scouted: Some(S::Yes), fieryness: Some(F::Burning), goal: None }),
        ("building_3", Building { scouted: Some(S::Yes), fieryness: Some(F::Unburnt), goal: None }),
    ];
    for (name, b) in &cases {
        assert_eq!(b.goal().map(|g| g.to_string()), interpreter_answer("buildings.fs", name, "goal", &[]), "{name}");
    }
    let mut out = [None; 3];
    let all: Vec<Building> = cases.iter().map(|(_, b)| b.clone()).collect();
    Building::goal_batch(&all, &mut out);
    assert_eq!(out.map(|g| g.map(|g| g.as_str())), [Some("scout"), Some("douse"), Some("none")]);
}

#[test]
fn a_buried_human_is_unburied() {
    use humans::{Human, HumanBuriedness, HumanGoal};
    let h = Human { buriedness: Some(HumanBuriedness::Buried), ..Human::default() };
    assert_eq!(h.goal(), Some(HumanGoal::Unbury));
    assert_eq!(Human::default().goal(), Some(HumanGoal::None));
    assert_eq!("unbury".parse::<HumanGoal>(), Ok(HumanGoal::Unbury));
    assert!("dig".parse::<HumanGoal>().unwrap_err().contains("[none, unbury]"));
    assert_eq!(serde_json::to_string(&h).unwrap(), r#"{"type":null,"buriedness":"buried","health":null,"goal":null}"#);
}

#[test]
fn roads_are_unblocked_when_requested_or_with_civilians() {
    use roads::{Road, RoadBlocked as B, RoadGoal as G, RoadHasCivilians as C, RoadRequested as R};
    let road = |r, b, c| Road { requested: Some(r), blocked: Some(b), has_civilians: Some(c), goal: None };
    assert_eq!(road(R::Yes, B::Yes, C::No).goal(), Some(G::Unblock));
    assert_eq!(road(R::No, B::Yes, C::Yes).goal(), Some(G::Unblock));
    assert_eq!(road(R::No, B::Yes, C::No).goal(), Some(G::None));
    assert_eq!(road(R::Yes, B::No, C::Yes).goal(), Some(G::None));
}

#[test]
fn the_goal_order_is_a_function_of_two_frames() {
    use goal_order::{Frame, GoalOrder};
    let order = GoalOrder::default();
    for (a, b, fa, fb) in [
        ("g1", "g2", Frame::RescueGoal, Frame::ScoutGoal),
        ("g3", "g2", Frame::DouseGoal, Frame::ScoutGoal),
        ("g2", "g1", Frame::ScoutGoal, Frame::RescueGoal),
    ] {
        let native = order.before(fa, fb).map(|v| v.to_string());
        assert_eq!(native, interpreter_answer("goal_order.fs", "order", "before", &[a, b]), "before({a}, {b})");
    }
}

#[test]
fn exists_looks_through_the_world_in_creation_order() {
    use commanders::{Commander, CommanderAlarm, Human, HumanHealth, Named, Person, PersonBuriedness};
    let buried = |name: &str, health| Named::new(name, Human { buriedness: Some(PersonBuriedness::Buried), health });
    let centre = Commander::default();
    assert_eq!(centre.alarm(&[]), Some(CommanderAlarm::Quiet));
    let world = [
        Named::new("p1", Person { buriedness: Some(PersonBuriedness::NonBuried) }),
        buried("h1", Some(HumanHealth::Dead)),
    ];
    assert_eq!(centre.alarm(&world), Some(CommanderAlarm::Quiet), "the only buried person is dead");
    let unknown = [world[0].clone(), buried("h2", None)];
    assert_eq!(centre.alarm(&unknown), Some(CommanderAlarm::Quiet), "a missing health makes `!= dead` false");
    let world = [world[0].clone(), world[1].clone(), buried("h3", Some(HumanHealth::Injured))];
    assert_eq!(centre.alarm(&world), Some(CommanderAlarm::Alert));
}

#[test]
fn a_conclusion_names_the_instance_exists_found() {
    use rescue_goals::{Commander, CommanderGoal, Decided, Human, Named, PersonBuriedness};
    let human = |name: &str, b| Named::new(name, Human { buriedness: Some(b), ..Human::default() });
    let centre = Commander::default();
    let world = [
        human("h1", PersonBuriedness::NonBuried),
        human("h2", PersonBuriedness::Buried),
        human("h3", PersonBuriedness::Buried),
    ];
    let goal = centre.goal(&world);
    assert_eq!(goal, Some(Decided { value: CommanderGoal::Unbury, args: [Some(&world[1])] }));
    assert_eq!(goal.and_then(|d| d.args[0]).map(|p| p.name.as_str()), Some("h2"));
    let nobody = [human("h1", PersonBuriedness::NonBuried)];
    assert_eq!(centre.goal(&nobody), Some(Decided { value: CommanderGoal::Explore, args: [None] }));
    assert_eq!(
        interpreter_answer("rescue_goals.fs", "centre_1", "goal", &[]).as_deref(),
        Some("unbury(human_937073426)")
    );
}

#[test]
fn references_are_followed_through_the_world() {
    use rescue_rules_example::ambulances::{
        Ambulance, AmbulanceGoal, Human, HumanBuriedness as B, HumanHealth as H, Named,
    };
    let human = |name: &str, b, h| Named::new(name, Human { buriedness: Some(b), health: Some(h) });
    let world = [
        human("h1", B::Buried, H::Injured),
        human("h2", B::NonBuried, H::Critical),
        human("h3", B::Buried, H::Healthy),
    ];
    let to = |patient: &str| Ambulance { patient: Some(patient.into()), ..Ambulance::default() };
    assert_eq!(to("h1").goal(&world), Some(AmbulanceGoal::Unbury));
    assert_eq!(to("h2").goal(&world), Some(AmbulanceGoal::Carry));
    assert_eq!(to("nobody").goal(&world), Some(AmbulanceGoal::Idle), "a name not in the world refers to nothing");
    assert_eq!(Ambulance::default().goal(&world), Some(AmbulanceGoal::Idle));
    // The first buried human other than the patient, by name.
    assert_eq!(to("h1").next(&world), Some("h3"));
    assert_eq!(to("h2").next(&world), Some("h1"));
    // An answer may be a stored name, so it borrows the instances as well as the world.
    let ambulances = [to("h1"), to("h3")];
    let mut out = [None; 2];
    Ambulance::next_batch(&ambulances, &world, &mut out);
    assert_eq!(out, [Some("h3"), Some("h1")]);
}

#[test]
fn names_are_read_as_borrowed_text() {
    use rescue_rules_example::dispatch::{Brigade, BrigadeGoal};
    let b = Brigade { target: Some("station_b".into()), ..Brigade::default() };
    assert_eq!(b.target(), Some("station_b"));
    assert_eq!(b.call_sign(), Some("engine"));
    assert_eq!(b.goal(), Some(BrigadeGoal::Douse));
    let all = [b, Brigade::default()];
    let mut out = [None; 2];
    Brigade::goal_batch(&all, &mut out);
    assert_eq!(out, [Some(BrigadeGoal::Douse), Some(BrigadeGoal::Wait)]);
}
