//! The command centre running the whole system: goals formulated by the rules, ordered,
//! assigned, planned, dispatched and evaluated from what the centre knows, on the test city
//! and the Kobe preset, with lost agents, lost messages and deadlines.

// The centre crate's test support: its cities and pyperplan.
#[path = "../../centre/tests/planner_support/mod.rs"]
mod planner_support;

use framescript_runtime::goals::{Goal, State};
use planner_support::{kobe_city, pyperplan};
use rescue::run::{RunOptions, StepLine, Summary, System};
use rescue_centre::formulate::builtin_knowledge;
use rescue_centre::plan::Planner;
use rescue_world::sim::{City, HumanKind, Params};
use std::collections::HashMap;
use std::time::Duration;

/// The test city with its 2017 scenario: a fire, an aftershock.
fn test_city_2017() -> City {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/maps/test");
    let options = rescue_world::LoadOptions { scenario: Some("scenario-2017.xml".into()), ..Default::default() };
    City::from_loaded(rescue_world::load_with(dir, &options).expect("the test map"), Params::default())
}

fn system(city: City, options: &RunOptions) -> System {
    System::new(city, builtin_knowledge(), options).expect("the built-in rules hold the city")
}

/// What must hold after every step: one command per agent at most, every active goal with an
/// agent, no agent on two active goals, every history a path of the lifecycle.
fn check(system: &System, line: &StepLine) {
    let mut seen = HashMap::new();
    for c in &line.centre.commands {
        assert!(seen.insert(c.agent, ()).is_none(), "step {}: two commands for agent {}", line.time, c.agent);
    }
    let mut agents: HashMap<&str, u32> = HashMap::new();
    for g in system.centre.goals().all() {
        if g.state.is_active() {
            let agent =
                g.agent.as_deref().unwrap_or_else(|| panic!("step {}: goal {} has no agent", line.time, g.id.0));
            if let Some(other) = agents.insert(agent, g.id.0) {
                panic!("step {}: {agent} pursues goals {other} and {}", line.time, g.id.0);
            }
        }
        check_history(g);
    }
}

fn check_history(g: &Goal) {
    assert_eq!(g.history[0].to, State::Formulated);
    for pair in g.history.windows(2) {
        let (a, b) = (&pair[0], &pair[1]);
        assert!(a.time <= b.time, "goal {}: time goes back", g.id.0);
        let allowed = a.to == b.to || a.to.allows(b.to) || b.reason.starts_with("its agent");
        assert!(allowed, "goal {} went from {:?} to {:?}: {}", g.id.0, a.to, b.to, b.reason);
        assert!(!a.to.is_final(), "goal {} changed after it was final", g.id.0);
    }
}

fn run(system: &mut System, steps: u32) -> Vec<StepLine> {
    (0..steps)
        .map(|_| {
            let line = system.step().expect("a step");
            check(system, &line);
            line
        })
        .collect()
}

/// A run without its times, for snapshots.
fn timeless(s: &Summary) -> String {
    format!(
        "steps {}, goals {}, achieved {}, failed {}, dropped {}, civilians alive {} of {}, saved {}, score {:.3}",
        s.steps, s.goals, s.achieved, s.failed, s.dropped, s.civilians_alive, s.civilians, s.civilians_saved, s.score
    )
}

#[test]
fn the_test_city_runs_300_steps_with_the_built_in_rules() {
    let mut s = system(test_city_2017(), &RunOptions::default());
    let lines = run(&mut s, 300);
    let summary = Summary::of(&lines, s.civilians(), Duration::from_secs(1), s.planning());
    insta::assert_snapshot!(timeless(&summary), @"steps 300, goals 67, achieved 33, failed 0, dropped 19, civilians alive 4 of 5, saved 0, score 4.754");
    // Buildings are searched and the blocked roads agents stand by are cleared. The published
    // rules search a building before they fight its fire, and the test city's fire burns out
    // unsearched: no douse goal (the simulated expert teaches the rules otherwise,
    // docs/expert.md).
    let goals = s.centre.goals();
    let kinds = |kind: &str, state: State| goals.all().iter().filter(|g| g.kind == kind && g.state == state).count();
    assert!(kinds("scout", State::Achieved) >= 20, "{}", kinds("scout", State::Achieved));
    assert!(kinds("clear", State::Achieved) > 0);
    assert!(!goals.all().iter().any(|g| g.kind == "douse"), "the fire became a douse goal");
    // No command before the kernel takes them.
    let ignore = s.sim.city().settings.kernel.ignore_until;
    assert!(lines.iter().filter(|l| l.time < ignore).all(|l| l.commands == 0));
    let refused: Vec<_> = lines.iter().flat_map(|l| l.refusals.iter().map(move |r| (l.time, r))).collect();
    // The centre plans from what it was told: a command can meet debris it has not heard of
    // yet (the plan is then made again).
    assert!(refused.len() <= 3, "{refused:?}");
}

#[test]
fn the_same_seed_gives_the_same_goals() {
    let book = || {
        let mut s = system(test_city_2017(), &RunOptions::default());
        run(&mut s, 60);
        s.centre
            .goals()
            .all()
            .iter()
            .map(|g| (g.kind.clone(), g.target.clone(), g.state, g.history.len()))
            .collect::<Vec<_>>()
    };
    assert_eq!(book(), book());
}

#[test]
fn buried_civilians_are_dug_out_and_carried_to_refuges_before_scouting() {
    let mut s = system(kobe_city(), &RunOptions::default());
    run(&mut s, 120);
    let goals = s.centre.goals().all();
    let rescued: Vec<&Goal> = goals.iter().filter(|g| g.kind == "rescue" && g.state == State::Achieved).collect();
    assert!(rescued.len() >= 5, "{} rescued", rescued.len());
    // A rescue goal takes its ambulance from scouting.
    let preempted = goals
        .iter()
        .filter(|g| g.kind == "scout")
        .flat_map(|g| &g.history)
        .any(|t| t.to == State::Preempted && t.reason.contains("(rescue human_"));
    assert!(preempted, "no scouting ambulance was taken for a rescue");
    // Each one rescued is alive in a refuge, and its plan went there.
    let world = s.sim.world();
    for g in rescued {
        let id: u32 = g.target.trim_start_matches("human_").parse().unwrap();
        let h = &world.humans[world.human_index(id).unwrap()];
        if h.kind == HumanKind::Civilian {
            assert!(h.alive() && h.buriedness == 0 && s.sim.city().is_refuge(h.area), "{} is not saved", g.target);
            assert!(g.plan.iter().any(|step| step.starts_with("(unload")), "{:?}", g.plan);
        }
    }
}

#[test]
fn a_plan_that_fails_falls_back_on_an_expansion_kept_before_planning_again() {
    let mut s = system(kobe_city(), &RunOptions::default());
    let lines = run(&mut s, 300);
    let fallbacks: usize = lines.iter().map(|l| l.centre.fallbacks).sum();
    let replans: usize = lines.iter().map(|l| l.centre.replans).sum();
    assert!(fallbacks > 0 && fallbacks <= replans, "{fallbacks} fallbacks of {replans} plans made again");
    let mut seen = 0;
    for g in s.centre.goals().all() {
        for (i, t) in g.history.iter().enumerate() {
            if t.reason.contains("kept to fall back on: ") {
                assert!(t.to == State::Committed && t.reason.starts_with("commits to "), "{t:?}");
            }
            if !t.reason.contains(": falls back on ") {
                continue;
            }
            seen += 1;
            // After a failure, to a plan kept, checked again from where the agent got to, and
            // committed to at once.
            assert!(t.reason.starts_with("its plan failed (") && t.to == State::Expanded, "{t:?}");
            assert!(t.reason.contains("another ") && t.reason.contains("checked from where the agent is now"), "{t:?}");
            let before = &g.history[i - 1];
            assert!(matches!(before.to, State::Committed | State::Dispatched), "goal {}: {before:?}", g.id.0);
            let after = &g.history[i + 1];
            assert_eq!((after.to, after.time), (State::Committed, t.time), "goal {}", g.id.0);
        }
    }
    assert_eq!(seen, fallbacks, "every fallback is in a goal's history");
}

/// Harms the agent of an active goal of `kind` at step 30 and runs 40 steps more: the goal's
/// history shows the agent lost with `why`, and the goal goes to another agent (or ends).
fn lose_an_agent(kind: &str, harm: fn(&mut rescue_world::sim::Human), why: &str) {
    let mut s = system(kobe_city(), &RunOptions::default());
    run(&mut s, 30);
    let (agent, goal) = s
        .centre
        .goals()
        .all()
        .iter()
        .filter(|g| g.kind == kind && g.state.is_active())
        .find_map(|g| {
            let name = g.agent.clone()?;
            let id: u32 = name.trim_start_matches(|c: char| c.is_ascii_alphabetic()).parse().ok()?;
            Some((id, g.id))
        })
        .unwrap_or_else(|| panic!("an agent on a {kind} goal at step 30"));
    let mut world = s.sim.world().clone();
    let i = world.human_index(agent).unwrap();
    harm(&mut world.humans[i]);
    s.sim = s.sim.clone().with_world(world);
    run(&mut s, 40);
    let g = s.centre.goals().get(goal).unwrap();
    let lost = g.history.iter().position(|t| t.reason.contains(why)).unwrap_or_else(|| panic!("{:?}", g.history));
    let after: Vec<_> = g.history[lost..].iter().filter_map(|t| t.agent.as_deref()).collect();
    assert!(
        g.state.is_final() || after.iter().any(|a| !a.ends_with(&agent.to_string())),
        "goal {} stayed without another agent: {:?}",
        goal.0,
        g.history.last()
    );
    assert_eq!(s.centre.task_of(agent), None, "a lost agent gets no task");
}

#[test]
fn the_goal_of_an_agent_that_gets_buried_goes_to_another() {
    // Its own report says it is buried.
    lose_an_agent("rescue", |h| h.buriedness = 40, "is lost: buried");
}

#[test]
fn the_goal_of_an_agent_that_dies_goes_to_another() {
    // The dead report nothing, and the kernel refuses their commands.
    lose_an_agent("clear", |h| h.hp = 0, "is lost: dead");
}

#[test]
fn lost_messages_never_break_the_centre_and_civilians_are_saved_at_30_percent() {
    for drop in [0.0, 0.1, 0.3, 0.5] {
        let mut s = system(kobe_city(), &RunOptions { drop: Some(drop), ..RunOptions::default() });
        let steps = if drop == 0.3 { 150 } else { 50 };
        let lines = run(&mut s, steps);
        if drop == 0.3 {
            let saved = lines.last().unwrap().civilians_saved;
            assert!(saved >= 3, "{saved} civilians saved at 30 % loss");
        }
    }
}

#[test]
fn a_step_past_its_deadline_is_counted_late_and_plans_nothing_more() {
    let mut s = system(test_city_2017(), &RunOptions { deadline: Duration::ZERO, ..RunOptions::default() });
    let lines = run(&mut s, 10);
    assert!(lines.iter().all(|l| l.centre.late && l.centre.expansions == 0 && l.commands == 0));
    assert_eq!(s.centre.late_steps(), 10);
}

/// An external planner that is this shell script, in `dir`.
#[cfg(unix)]
fn script_planner(dir: &std::path::Path, script: &str) -> Planner {
    use std::os::unix::fs::PermissionsExt;
    let path = dir.join("planner");
    std::fs::write(&path, format!("#!/bin/sh\n{script}\n")).unwrap();
    std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).unwrap();
    Planner::External(rescue_centre::plan::external::External {
        command: path.display().to_string(),
        dir: dir.to_path_buf(),
        timeout: Duration::from_secs(30),
    })
}

/// The planner is stopped when its part of the step's planning time is gone, and the route
/// search plans its goal and the goals after it; the step is not late.
#[cfg(unix)]
#[test]
fn a_planner_too_slow_for_the_planning_time_gives_way_to_the_built_in_plan() {
    let dir = tempfile::tempdir().unwrap();
    let planner = script_planner(dir.path(), "sleep 5");
    let options = RunOptions {
        deadline: Duration::from_secs(2),
        planning: Some(Duration::from_millis(100)),
        planner,
        ..RunOptions::default()
    };
    let mut s = system(test_city_2017(), &options);
    for l in steps_planned_by_the_route_search(&mut s, 4) {
        assert!(!l.centre.late && l.centre.unplanned == 0, "{l:?}");
    }
}

/// The steps of a run of `steps` that planned, each of whose plans is checked to be the
/// route search's.
fn steps_planned_by_the_route_search(s: &mut System, steps: u32) -> Vec<StepLine> {
    let lines = run(s, steps);
    let planned: Vec<StepLine> = lines.iter().filter(|l| l.centre.expansions > 0).cloned().collect();
    assert!(!planned.is_empty(), "{lines:?}");
    for l in &planned {
        assert!(l.centre.routed >= l.centre.expansions, "every plan is the route search's: {l:?}");
    }
    planned
}

#[test]
fn with_less_than_the_least_planning_time_left_for_the_planner_the_route_search_plans_every_goal() {
    // 60 ms to plan: the PDDL planner's part, 45 ms, is under the least planning time (50 ms
    // of the second), less than the step's grounding and the first search's preparation,
    // which cannot stop halfway, take on a large city.
    let options = RunOptions { planning: Some(Duration::from_millis(60)), ..RunOptions::default() };
    assert!(matches!(options.planner, Planner::Pddl(_)));
    let mut s = system(test_city_2017(), &options);
    steps_planned_by_the_route_search(&mut s, 6);
}

#[test]
fn pyperplan_expands_the_centre_s_goals() {
    let Some(pyperplan) = pyperplan() else { return };
    let dir = tempfile::tempdir().unwrap();
    let planner = Planner::External(rescue_centre::plan::external::External {
        command: pyperplan.display().to_string(),
        dir: dir.path().to_path_buf(),
        timeout: Duration::from_secs(30),
    });
    let options = RunOptions { deadline: Duration::from_secs(60), planner, ..RunOptions::default() };
    let mut s = system(test_city_2017(), &options);
    let lines = run(&mut s, 8);
    assert!(lines.iter().map(|l| l.centre.expansions).sum::<usize>() > 0);
    assert!(lines.iter().all(|l| !l.centre.late && l.refused == 0));
    assert!(lines.iter().any(|l| l.commands > 0));
}

/// The agents of every kind the earthquake buried, alive, by entity id.
fn buried_agents(system: &System) -> Vec<(u32, HumanKind)> {
    let world = system.sim.world();
    world.humans.iter().filter(|h| h.kind.is_agent() && h.buriedness > 0 && h.alive()).map(|h| (h.id, h.kind)).collect()
}

/// Agents placed inside buildings, as real scenarios place them, and buried by the earthquake:
/// ambulance teams dig out every one, never load one, and each goes back to work; no target's
/// goals fail more than three times. (A city where debris does not shut the buried in for
/// good: the road rules of `docs/language.md` clear only roads beside agents and civilians, so in
/// other cities some stay out of reach.)
#[test]
fn buried_agents_of_every_kind_are_dug_out_and_go_back_to_work() {
    let spec =
        rescue_world::generate::Spec { agents_inside: 40, ..rescue_world::generate::Spec::new(300, 700, 30, 60, 22) };
    let generated = rescue_world::generate::GeneratedCity::generate(&spec).unwrap();
    let city = City::new(generated.map, generated.scenario, spec.settings(), Params::default());
    let mut s = system(city, &RunOptions { seed: 22, ..RunOptions::default() });
    let buried = buried_agents(&s);
    for kind in [HumanKind::FireBrigade, HumanKind::PoliceForce, HumanKind::AmbulanceTeam] {
        assert!(buried.iter().any(|&(_, k)| k == kind), "no {} is buried: {buried:?}", kind.name());
    }
    let mut dug_out: HashMap<u32, u32> = HashMap::new();
    let mut working_after = 0;
    for _ in 0..200 {
        let line = s.step().expect("a step");
        check(&s, &line);
        for c in &line.centre.commands {
            if let rescue_world::sim::Action::Load { human } = c.action {
                assert!(buried.iter().all(|&(id, _)| id != human), "step {}: agent {human} loaded", line.time);
            }
            if dug_out.get(&c.agent).is_some_and(|&t| t < line.time) {
                working_after += 1;
            }
        }
        let world = s.sim.world();
        for &(id, _) in &buried {
            if world.humans[world.human_index(id).unwrap()].buriedness == 0 {
                dug_out.entry(id).or_insert(line.time);
            }
        }
    }
    let left: Vec<_> = buried.iter().filter(|(id, _)| !dug_out.contains_key(id)).collect();
    assert!(left.is_empty(), "still buried after 200 steps: {left:?}");
    assert!(working_after > 0, "the agents dug out are given work");
    for &(id, _) in &buried {
        let target = format!("human_{id}");
        let achieved = s.centre.goals().all().iter().any(|g| g.target == target && g.state == State::Achieved);
        assert!(achieved, "{target}: its rescue goal is achieved");
    }
    let mut failed: HashMap<&str, usize> = HashMap::new();
    for g in s.centre.goals().all().iter().filter(|g| g.state == State::Failed) {
        *failed.entry(g.target.as_str()).or_default() += 1;
    }
    assert!(failed.values().all(|&n| n <= 3), "{failed:?}");
}

/// A planner that always fails: every goal's plans fail three times and the goal fails, once.
/// It is not formulated again while nothing it depends on changes (what the centre knows of
/// its target, or a road known blocked that opens); a scout target stays unknown, so its goal
/// fails once in the whole run, not every few steps.
#[cfg(unix)]
#[test]
fn a_goal_whose_plans_keep_failing_is_not_formulated_again_in_a_loop() {
    use rescue_centre::centre::Failure;
    let dir = tempfile::tempdir().unwrap();
    let planner = script_planner(dir.path(), "echo 'no plan today' >&2\nexit 3");
    let options = RunOptions { deadline: Duration::from_secs(60), planner, ..RunOptions::default() };
    let mut s = system(test_city_2017(), &options);
    let lines = run(&mut s, 60);
    let summary = Summary::of(&lines, s.civilians(), Duration::from_secs(60), s.planning());
    assert!(summary.failed >= 3, "goals failed: {summary:?}");
    assert_eq!(summary.failed_by.get(&Failure::NoPlan), Some(&summary.failed), "{:?}", summary.failed_by);
    let mut failed: HashMap<(&str, &str), usize> = HashMap::new();
    for g in s.centre.goals().all().iter().filter(|g| g.state == State::Failed) {
        assert!(g.history.last().unwrap().reason.starts_with("its plan failed 3 times: the planner"), "{g:?}");
        *failed.entry((g.kind.as_str(), g.target.as_str())).or_default() += 1;
    }
    let scouts: Vec<(&str, usize)> =
        failed.iter().filter(|((k, _), _)| *k == "scout").map(|((_, t), &n)| (*t, n)).collect();
    assert!(scouts.len() >= 3, "{failed:?}");
    assert!(scouts.iter().all(|&(_, n)| n == 1), "scout goals failed more than once: {scouts:?}");
}

/// The centre through the PDDL planner, over the shipped domain and over one whose `unload`
/// has lost its refuge precondition: the same goals get other plans, and the ambulances set
/// civilians down where they dug them out.
#[test]
fn a_changed_domain_changes_the_plans_the_centre_dispatches() {
    use rescue_centre::plan::domain::{RescueDomain, SHIPPED};
    let anywhere = SHIPPED.replace("(and (at ?x) (carrying ?c) (is-refuge ?x))", "(and (at ?x) (carrying ?c))");
    let plans = |domain: RescueDomain| {
        let options = RunOptions { planner: Planner::Pddl(std::sync::Arc::new(domain)), ..RunOptions::default() };
        let mut s = system(kobe_city(), &options);
        let lines = run(&mut s, 60);
        let rescues: Vec<Vec<String>> = s
            .centre
            .goals()
            .all()
            .iter()
            .filter(|g| g.kind == "rescue" && g.plan.iter().any(|p| p.starts_with("(unload")))
            .map(|g| g.plan.clone())
            .collect();
        let commands: Vec<_> = lines.iter().map(|l| format!("{:?}", l.centre.commands)).collect();
        (rescues, commands)
    };
    let (shipped, shipped_commands) = plans(RescueDomain::shipped());
    let (changed, changed_commands) = plans(RescueDomain::parse("anywhere.pddl", &anywhere).unwrap());
    assert!(!shipped.is_empty() && !changed.is_empty());
    // Over the shipped domain the civilian is carried away from where it was loaded; over the
    // changed one it is set down there.
    let area = |step: &str| step.trim_end_matches(')').rsplit(' ').next().unwrap_or_default().to_string();
    let set_down_where_loaded = |plan: &Vec<String>| {
        let load = plan.iter().find(|s| s.starts_with("(load")).map(|s| area(s));
        let unload = plan.iter().find(|s| s.starts_with("(unload")).map(|s| area(s));
        load.is_some() && load == unload
    };
    assert!(!shipped.iter().any(set_down_where_loaded), "{shipped:?}");
    assert!(changed.iter().any(set_down_where_loaded), "{changed:?}");
    assert_ne!(shipped_commands, changed_commands);
}

/// Whatever decides the rules, the centre does the same: the compiled functions, and the
/// reference interpreter one changed instance at a time or every instance every step, give
/// the same goals, commands and outcome step by step.
#[test]
fn the_centre_deciding_through_the_interpreter_runs_as_the_compiled_one() {
    use rescue::run::Deciding;
    for (city, steps) in [(test_city_2017(), 300), (kobe_city(), 40)] {
        let run = |decide: Deciding| {
            // No planning time to run out of: the interpreter's slower steps plan as much.
            let options = RunOptions { decide, deadline: Duration::from_secs(3600), ..RunOptions::default() };
            let mut s = system(city.clone(), &options);
            (0..steps)
                .map(|_| {
                    let l = s.step().expect("a step");
                    let interpreted = matches!(s.centre.mirror().kb().serving("building", "goal"), Some(Err(_)));
                    assert_eq!(interpreted, decide != Deciding::Compiled);
                    // Every step, every building and road is decided anew, or only what changed.
                    let decided = s.centre.mirror_mut().kb_mut().take_decided();
                    let areas = s.sim.city().map.areas().len();
                    if decide == Deciding::InterpretedEveryStep {
                        assert!(decided >= areas, "step {}: {decided} decided", l.time);
                    } else if l.time > 5 {
                        assert!(decided < areas, "step {}: {decided} decided", l.time);
                    }
                    let commands: Vec<String> = l.centre.commands.iter().map(|c| format!("{c:?}")).collect();
                    (l.time, l.goals_total, l.achieved_total, l.failed_total, commands, l.score.to_bits())
                })
                .collect::<Vec<_>>()
        };
        let compiled = run(Deciding::Compiled);
        assert!(compiled.last().unwrap().1 > 0);
        assert_eq!(run(Deciding::Interpreted), compiled);
        assert_eq!(run(Deciding::InterpretedEveryStep), compiled);
    }
}

/// Following only what changed since the last step (the conclusions that came and went, the
/// goals of the targets reported) gives, step by step, what looking at every conclusion and
/// every open goal gives: the same goals, states, histories, commands and outcome.
#[test]
fn following_what_changed_gives_the_steps_of_looking_at_everything() {
    let spec = rescue_world::generate::Spec { fires: 4, ..rescue_world::generate::Spec::new(3_000, 6_300, 600, 40, 2) };
    let generated = rescue_world::generate::GeneratedCity::generate(&spec).unwrap();
    let big = City::new(generated.map, generated.scenario, spec.settings(), Params::default());
    for (city, steps, planner) in [
        (test_city_2017(), 300, Planner::default()),
        (kobe_city(), 120, Planner::default()),
        (kobe_city(), 120, Planner::BuiltIn),
        (big, 60, Planner::default()),
    ] {
        let run = |afresh: bool| {
            // No deadline to run out of: both do all of every step's work.
            let options =
                RunOptions { planner: planner.clone(), deadline: Duration::from_secs(3600), ..RunOptions::default() };
            let mut s = system(city.clone(), &options);
            s.centre.set_every_step_afresh(afresh);
            let lines: Vec<_> = (0..steps)
                .map(|_| {
                    let l = s.step().expect("a step");
                    check(&s, &l);
                    let c = &l.centre;
                    let commands: Vec<String> = c.commands.iter().map(|c| format!("{c:?}")).collect();
                    let counts =
                        [c.formulated, c.achieved, c.dropped, c.assigned, c.preempted, c.writes, c.deferred, c.active];
                    (l.time, l.goals_total, l.achieved_total, l.failed_total, counts, commands, l.score.to_bits())
                })
                .collect();
            let book: Vec<String> = s.centre.goals().all().iter().map(|g| format!("{g:?}")).collect();
            (lines, book)
        };
        let (lines, book) = run(false);
        assert!(lines.last().unwrap().1 > 0);
        let (lines_afresh, book_afresh) = run(true);
        for (a, b) in lines.iter().zip(&lines_afresh) {
            assert_eq!(a, b, "step {}", a.0);
        }
        assert_eq!(book, book_afresh);
    }
}
