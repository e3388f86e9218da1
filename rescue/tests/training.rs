//! A run under the trainer's control: rewound to a past step, the world and what the centre
//! knew are as they were then, and corrections use them.

use rescue::command::formulate::builtin_knowledge;
use rescue::command::run::{RunOptions, System};
use rescue::command::training::Training;
use rescue::command::view::InstanceView;
use rescue::sim::{City, Params};

fn training() -> Training {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared/maps/test");
    let options = rescue::LoadOptions { scenario: Some("scenario-2017.xml".into()), ..Default::default() };
    let city = City::from_loaded(rescue::load_with(dir, &options).unwrap(), Params::default());
    Training::new(System::new(city, builtin_knowledge(), &RunOptions::default()).unwrap())
}

#[test]
fn rewinding_restores_the_world_what_the_centre_knew_and_the_goals() {
    let mut t = training();
    let mut digests = Vec::new();
    let mut known = Vec::new();
    let mut lines = Vec::new();
    for _ in 0..20 {
        digests.push(t.system.sim.world().digest());
        known.push(t.system.uplink.centre.clone());
        lines.push(t.step().unwrap());
    }
    let end = t.system.sim.world().digest();
    t.rewind(8).unwrap();
    assert_eq!(t.time(), 8);
    assert_eq!(t.system.sim.world().digest(), digests[8]);
    assert_eq!(t.system.uplink.centre, known[8]);
    let goals = t.system.centre.goals().all();
    assert_eq!(goals.len(), lines[7].goals_total, "the goals formulated by step 7");
    assert!(goals.iter().all(|g| g.history.iter().all(|h| h.time <= 7)));
    // With the same rules, the run goes on as it went.
    for line in &lines[8..] {
        let again = t.step().unwrap();
        assert_eq!(
            (again.time, again.goals_total, again.achieved_total),
            (line.time, line.goals_total, line.achieved_total)
        );
    }
    assert_eq!(t.system.sim.world().digest(), end);
    assert!(t.rewind(21).is_err());
    assert_eq!(t.rewind(30).unwrap_err().to_string(), "step 30 has not been run yet (the run is at step 20)");
}

#[test]
fn a_correction_after_rewinding_sees_the_world_as_the_centre_saw_it_then() {
    let mut t = training();
    for _ in 0..20 {
        t.step().unwrap();
    }
    // A building the centre has heard of by step 20, but not when it decided step 0.
    let city = t.system.sim.city();
    let (_, area, _) = city
        .map
        .buildings()
        .find(|(a, _, _)| t.system.uplink.centre.building(*a).is_some_and(|k| k.known_at >= 1))
        .expect("a building seen later");
    let name = format!("building_{}", area.id);
    let now = InstanceView::of(&mut t.system.centre, &name).unwrap();
    assert_eq!(now.slots[0], ("scouted".to_string(), Some("yes".to_string())));
    t.rewind(1).unwrap();
    let then = InstanceView::of(&mut t.system.centre, &name).unwrap();
    assert_eq!(then.slots[0], ("scouted".to_string(), Some("no".to_string())));
    assert_eq!(then.goal.value.map(|v| v.to_string()).as_deref(), Some("scout"));
}

#[test]
fn on_kobe_a_rewound_run_goes_on_as_it_went() {
    let spec = rescue::generate::Spec::preset("kobe").unwrap();
    let g = rescue::generate::City::generate(&spec).unwrap();
    let city = City::new(g.map, g.scenario, spec.settings(), Params::default());
    let mut t = Training::new(System::new(city, builtin_knowledge(), &RunOptions::default()).unwrap());
    let lines: Vec<_> = (0..40).map(|_| t.step().unwrap()).collect();
    let end = t.system.sim.world().digest();
    t.rewind(25).unwrap();
    for line in &lines[25..] {
        let again = t.step().unwrap();
        assert_eq!(
            (again.goals_total, again.achieved_total, again.commands),
            (line.goals_total, line.achieved_total, line.commands),
            "step {}",
            line.time
        );
    }
    assert_eq!(t.system.sim.world().digest(), end);
}
