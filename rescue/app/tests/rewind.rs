//! A run under the trainer's control: rewound to a past step, the world and what the centre
//! knew are as they were then, and corrections use them.

use rescue::rewind::RewindableRun;
use rescue::run::{RunOptions, System};
use rescue::view::InstanceView;
use rescue_centre::formulate::builtin_knowledge;
use rescue_world::sim::{City, Params};

fn training() -> RewindableRun {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/maps/test");
    let options = rescue_world::LoadOptions { scenario: Some("scenario-2017.xml".into()), ..Default::default() };
    let city = City::from_loaded(rescue_world::load_with(dir, &options).unwrap(), Params::default());
    RewindableRun::new(System::new(city, builtin_knowledge(), &RunOptions::default()).unwrap())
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
    let spec = rescue_world::generate::Spec::preset("kobe").unwrap();
    let g = rescue_world::generate::GeneratedCity::generate(&spec).unwrap();
    let city = City::new(g.map, g.scenario, spec.settings(), Params::default());
    let mut t = RewindableRun::new(System::new(city, builtin_knowledge(), &RunOptions::default()).unwrap());
    // Each goal's state, agent and, while it is carried out, plan after each step.
    let book = |t: &RewindableRun| -> Vec<_> {
        use framescript_runtime::goals::State;
        let carried = |s: State| matches!(s, State::Expanded | State::Committed | State::Dispatched);
        let goals = t.system.centre.goals().all();
        goals
            .iter()
            .map(|g| (g.state, g.agent.clone(), if carried(g.state) { g.plan.clone() } else { vec![] }))
            .collect()
    };
    let mut books = Vec::new();
    let lines: Vec<_> = (0..40)
        .map(|_| {
            let line = t.step().unwrap();
            books.push(book(&t));
            line
        })
        .collect();
    let end = t.system.sim.world().digest();
    t.rewind(25).unwrap();
    assert_eq!(book(&t), books[24], "the book as it stood, plans included");
    for line in &lines[25..] {
        let again = t.step().unwrap();
        assert_eq!(book(&t), books[line.time as usize], "step {}", line.time);
        assert_eq!(
            (again.goals_total, again.achieved_total, again.commands),
            (line.goals_total, line.achieved_total, line.commands),
            "step {}",
            line.time
        );
        // The very commands: the agents go on with their plans where they were.
        assert_eq!(again.centre.commands, line.centre.commands, "step {}", line.time);
    }
    assert_eq!(t.system.sim.world().digest(), end);
}

/// The built-in rules without the human rule, with `buriedness` ranging over `range`.
fn rules_with_buriedness(range: &str) -> framescript_runtime::Knowledge {
    let rules = rescue_centre::formulate::RULES
        .replace(
            "                except\n                if this buriedness == buried then unbury because case_brigade_1\n",
            "",
        )
        .replace("case(case_brigade_1, [human], [buriedness: buried, health: injured, type: agent]);\n", "")
        .replace("range [non_buried, buried]", range);
    framescript_runtime::Knowledge::parse("rules", &rules).unwrap()
}

#[test]
fn a_step_that_fails_leaves_the_run_where_it_was_and_other_rules_go_on_from_there() {
    let city = || {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/maps/test");
        let options = rescue_world::LoadOptions { scenario: Some("scenario-2017.xml".into()), ..Default::default() };
        City::from_loaded(rescue_world::load_with(dir, &options).unwrap(), Params::default())
    };
    let fixed = || rules_with_buriedness("range [non_buried, buried]");
    // Rules that cannot say a human is not buried: the first human heard of stops the run.
    let broken = rules_with_buriedness("range [trapped, buried]");
    let mut t = RewindableRun::new(System::new(city(), broken, &RunOptions::default()).unwrap());
    let mut lines = Vec::new();
    let error = loop {
        let (digest, known) = (t.system.sim.world().digest(), t.system.uplink.centre.clone());
        match t.step() {
            Ok(line) => lines.push(line),
            Err(e) => {
                assert_eq!((t.system.sim.world().digest(), &t.system.uplink.centre), (digest, &known));
                break e.to_string();
            }
        }
        assert!(lines.len() < 50, "a human is heard of in 50 steps");
    };
    assert!(error.contains("non_buried"), "{error}");
    let stopped_at = t.time();
    assert_eq!(t.step().unwrap_err().to_string(), error, "the same step fails the same way");
    assert_eq!(t.time(), stopped_at);
    // Rules that can: the run goes on from the step that failed exactly as a run that had
    // them from the start.
    let s = &mut t.system;
    s.centre.use_rules(fixed(), s.sim.city(), &s.uplink.centre).unwrap();
    let mut clean = RewindableRun::new(System::new(city(), fixed(), &RunOptions::default()).unwrap());
    for line in &lines {
        let again = clean.step().unwrap();
        assert_eq!((again.goals_total, again.commands), (line.goals_total, line.commands));
    }
    for _ in 0..10 {
        let (a, b) = (t.step().unwrap(), clean.step().unwrap());
        assert_eq!(
            (a.time, a.goals_total, a.achieved_total, a.commands),
            (b.time, b.goals_total, b.achieved_total, b.commands)
        );
    }
    assert_eq!(t.system.sim.world().digest(), clean.system.sim.world().digest());
    t.rewind(0).unwrap();
    assert_eq!(t.time(), 0);
}
