//! The centre's planning through PDDL: the shipped rescue domain reads and says how each action
//! is carried out; the step's problems, grounded once, give every goal kind a plan that the
//! validator accepts and that, carried out in the simulator, achieves its goal; a changed
//! domain changes the plans; a domain the centre cannot carry out is refused with diagnostics.

mod planner_support;

use planner_support::*;
use rescue_centre::goal::Goal;
use rescue_centre::plan::domain::{RescueDomain, StepKind, SHIPPED};
use rescue_centre::plan::problem::{base, StepProblems};
use rescue_centre::plan::step_planner::{StepGrounding, StepPlanner};
use rescue_centre::plan::{self, names, PlanError, PlanStep};
use rescue_world::sim::Simulation;
use std::sync::Arc;
use std::time::{Duration, Instant};

fn plan_all(sim: &Simulation, domain: &RescueDomain, goals: &[(u32, Goal)]) -> Vec<Result<Vec<PlanStep>, PlanError>> {
    let city = sim.city();
    let centre = omniscient(city, sim.world());
    let problems = StepProblems::new(
        city,
        domain,
        Arc::new(base(city, domain)),
        &centre,
        None,
        goals,
        sim.world().time,
        &Default::default(),
    );
    let mut grounding = StepGrounding::new(domain, problems).unwrap();
    let mut planner = StepPlanner::new(domain, &mut grounding);
    goals
        .iter()
        .enumerate()
        .map(|(i, (agent, _))| {
            let kind = centre.agent(*agent).map(|k| k.value.kind).unwrap();
            let me = names::agent_name(kind, *agent);
            planner.plan(i, &me, Instant::now() + Duration::from_secs(30))
        })
        .collect()
}

#[test]
fn the_shipped_domain_says_how_each_action_is_carried_out() {
    let d = RescueDomain::shipped();
    assert_eq!(d.text, SHIPPED);
    let kinds: Vec<(&str, Option<StepKind>)> =
        ["move", "rescue", "load", "unload", "extinguish", "refill", "clear", "look", "fly"]
            .map(|a| (a, d.kind(a)))
            .into();
    assert_eq!(
        kinds,
        [
            ("move", Some(StepKind::Move { to: 1 })),
            ("rescue", Some(StepKind::Rescue { human: 0 })),
            ("load", Some(StepKind::Load { civilian: 0 })),
            ("unload", Some(StepKind::Unload { civilian: 0, at: 1 })),
            ("extinguish", Some(StepKind::Extinguish { building: 1 })),
            ("refill", Some(StepKind::Refill)),
            ("clear", Some(StepKind::Clear { road: 1 })),
            ("look", Some(StepKind::Look { area: 1 })),
            ("fly", None),
        ]
    );
}

#[test]
fn every_goal_kind_is_planned_in_one_grounding_and_achieved() {
    let sim = situation();
    let city = sim.shared_city();
    let fire = area(&city, 944);
    let burning = edit(&sim, |c, w| {
        rescue_world::sim::fire::ignite(c, w, c.slot(fire).unwrap());
        human(w, 982).area = area(c, 273);
    });
    let goals = [
        (984, Goal::Rescue { human: 977, deliver: true }),
        (983, Goal::Clear { road: area(&city, 975) }),
        (982, Goal::Douse { building: fire }),
    ];
    let plans = plan_all(&burning, RescueDomain::shipped_ref(), &goals);
    for ((agent, goal), plan) in goals.iter().zip(plans) {
        let plan = plan.unwrap_or_else(|e| panic!("{goal:?}: {e}"));
        assert!(plan.iter().all(|s| s.agent() == Some(*agent)), "{}", show(&plan));
        execute_ok(&mut burning.clone(), *agent, goal, &plan, &format!("{goal:?}"));
    }
    // Around the blocked road, not through it, and the whole rescue.
    let plans = plan_all(&sim, RescueDomain::shipped_ref(), &goals[..1]);
    let plan = plans[0].as_ref().unwrap();
    assert!(!plan.iter().any(|s| s.name == "move" && s.args[1..].iter().any(|a| a == "road975")), "{}", show(plan));
    let acts: Vec<&str> = plan.iter().filter(|s| s.name != "move").map(|s| s.name.as_str()).collect();
    assert_eq!(acts, ["rescue", "load", "unload"]);
    // Any agent scouts, and where it stands it only looks.
    let scouts = [(983, Goal::Scout { area: area(&city, 298) }), (984, Goal::Scout { area: area(&city, 976) })];
    let plans = plan_all(&sim, RescueDomain::shipped_ref(), &scouts);
    let far = plans[0].as_ref().unwrap();
    assert_eq!(far.last().unwrap().name, "look");
    execute_ok(&mut sim.clone(), 983, &scouts[0].1, far, "scout");
    assert_eq!(show(plans[1].as_ref().unwrap()), "(look ambulance984 road976 road976)");
}

#[test]
fn a_changed_domain_changes_the_plans() {
    let sim = situation();
    let goal = [(984, Goal::Rescue { human: 977, deliver: true })];
    let shipped = plan_all(&sim, RescueDomain::shipped_ref(), &goal).remove(0).unwrap();
    // Without the refuge precondition, the ambulance sets the civilian down where it dug.
    let anywhere = SHIPPED.replace("(and (at ?x) (carrying ?c) (is-refuge ?x))", "(and (at ?x) (carrying ?c))");
    assert_ne!(anywhere, SHIPPED);
    let domain = RescueDomain::parse("anywhere.pddl", &anywhere).unwrap();
    let plan = plan_all(&sim, &domain, &goal).remove(0).unwrap();
    let tail: Vec<String> = plan.iter().rev().take(3).rev().map(|s| s.to_string()).collect();
    assert_eq!(
        tail,
        [
            "(rescue ambulance984 civilian977 building254)",
            "(load ambulance984 civilian977 building254)",
            "(unload ambulance984 civilian977 building254)"
        ],
        "{}",
        show(&plan)
    );
    assert!(plan.len() < shipped.len());
    // A new action: an ambulance that carries a civilian may take any link, blocked or not.
    let carry_out = SHIPPED.replace(
        "  (:action rescue",
        "  (:action carry-out\n    :parameters (?c - civilian ?x ?y - area)\n    \
         :precondition (and (ambulance) (at ?x) (carrying ?c) (link ?x ?y))\n    \
         :effect (and (at ?y) (not (at ?x))))\n\n  (:action rescue",
    );
    let domain = RescueDomain::parse("carry-out.pddl", &carry_out).unwrap();
    assert_eq!(domain.kind("carry-out"), Some(StepKind::Move { to: 2 }));
    let plan = plan_all(&sim, &domain, &goal).remove(0).unwrap();
    assert!(plan.iter().any(|s| s.name == "carry-out"), "{}", show(&plan));
    // It is carried out as a move; the dispatcher still refuses to walk through a road known
    // blocked, so the plan stops there and its goal is expanded again.
    let ex = plan::execute_in(&mut sim.clone(), &domain, 984, &goal[0].1, &plan, 400).unwrap();
    let stop = ex.stopped.unwrap_or_default();
    assert!(stop.ends_with("road 975 on the way is blocked"), "{stop}\n{}", show(&plan));
}

#[test]
fn a_domain_the_centre_cannot_carry_out_is_refused() {
    let dance = SHIPPED.replace(
        "  (:action rescue",
        "  (:action dance\n    :parameters (?x - area)\n    :precondition (at ?x)\n    :effect (open ?x))\n\n  (:action rescue",
    );
    let e = RescueDomain::parse("dance.pddl", &dance).unwrap_err();
    assert!(e.rendered.contains("[R0104] Error: `dance` adds nothing the centre can carry out"), "{}", e.rendered);
    assert!(e.rendered.contains("dance.pddl:"), "{}", e.rendered);
    let wrong = SHIPPED.replace("(at ?x - area)\n", "(at ?a - agent ?x - area)\n");
    let e = RescueDomain::parse("wrong.pddl", &wrong).unwrap_err();
    assert!(e.rendered.contains("[R0101] Error: the centre fills `at` as (at ?area)"), "{}", e.rendered);
    let broken = SHIPPED.replace("(:action move", "(:action");
    let e = RescueDomain::parse("broken.pddl", &broken).unwrap_err();
    assert!(e.rendered.contains("broken.pddl:"), "{}", e.rendered);
}

#[test]
fn a_grounding_extended_from_step_to_step_plans_what_a_fresh_one_plans() {
    let domain = RescueDomain::shipped_ref();
    let mut sim = Simulation::new(test_city(), 1);
    let mut uplink = rescue_centre::Uplink::new(sim.city(), 1);
    let policy = rescue_world::sim::Policy;
    let city = sim.shared_city();
    let base = Arc::new(base(&city, domain));
    let mut kept: Option<StepGrounding> = None;
    let (mut extended, mut planned) = (0, 0);
    for step in 0..24u32 {
        let commands = policy.commands(sim.city(), sim.world());
        sim.step(&commands);
        uplink.step(sim.city(), sim.world());
        if step % 3 != 2 {
            continue;
        }
        // Each agent's goals in turn, one a step, so that targets come and go.
        let mut goals: Vec<(u32, Goal)> = Vec::new();
        let all = known_goals(&uplink.centre);
        for (agent, _) in uplink.centre.agents() {
            let mine: Vec<&Goal> = all.iter().filter(|(a, _)| *a == agent).map(|(_, g)| g).collect();
            if !mine.is_empty() {
                goals.push((agent, mine[(step as usize / 3) % mine.len()].clone()));
            }
        }
        let time = sim.world().time;
        let earlier = kept.as_ref().map(|g| g.problems.statics.clone()).unwrap_or_default();
        let problems = StepProblems::new(&city, domain, base.clone(), &uplink.centre, None, &goals, time, &earlier);
        let mut grounding = match kept.take() {
            Some(g) => g.advance(domain, problems).unwrap(),
            None => StepGrounding::new(domain, problems).unwrap(),
        };
        extended += usize::from(!grounding.fresh);
        let alone =
            StepProblems::new(&city, domain, base.clone(), &uplink.centre, None, &goals, time, &Default::default());
        let mut fresh = StepGrounding::new(domain, alone).unwrap();
        let deadline = Instant::now() + Duration::from_secs(30);
        {
            let problems = grounding.problems.clone();
            let mut ours = StepPlanner::new(domain, &mut grounding);
            let mut theirs = StepPlanner::new(domain, &mut fresh);
            for (i, (agent, goal)) in goals.iter().enumerate() {
                let kind = uplink.centre.agent(*agent).map(|k| k.value.kind).unwrap();
                let me = names::agent_name(kind, *agent);
                match (ours.plan(i, &me, deadline), theirs.plan(i, &me, deadline)) {
                    (Ok(plan), Ok(_)) => {
                        // Checked again on the variant as a problem of its own.
                        let problem = problems.problem(i).unwrap();
                        let steps: Vec<_> = plan
                            .iter()
                            .map(|s| pddl_planner::validate::Step {
                                action: s.name.clone(),
                                args: s.args[1..].to_vec(),
                                line: 0,
                            })
                            .collect();
                        let checked = pddl_planner::validate::validate(&domain.ast, &problem, &steps);
                        assert!(checked.is_ok(), "step {step}, {goal:?}: {checked:?}\n{}", show(&plan));
                        planned += 1;
                    }
                    (ours, theirs) => assert_eq!(ours.err(), theirs.err(), "step {step}, {goal:?}"),
                }
            }
        }
        kept = Some(grounding);
    }
    assert!(extended >= 6, "only {extended} steps extended the grounding");
    assert!(planned >= 12, "only {planned} plans");
}

#[test]
fn expansions_vary_the_first_plan_and_one_resumes_from_where_the_agent_got_to() {
    use rescue_centre::plan::alternatives::Variation;
    let sim = situation();
    let city = sim.shared_city();
    let domain = RescueDomain::shipped_ref();
    let goal = Goal::Rescue { human: 977, deliver: true };
    let grounding = |sim: &Simulation| {
        let centre = omniscient(sim.city(), sim.world());
        let problems = StepProblems::new(
            sim.city(),
            domain,
            Arc::new(base(sim.city(), domain)),
            &centre,
            None,
            &[(984, goal.clone())],
            sim.world().time,
            &Default::default(),
        );
        StepGrounding::new(domain, problems).unwrap()
    };
    let mut g = grounding(&sim);
    let mut planner = StepPlanner::new(domain, &mut g);
    let long = Duration::from_secs(30);
    let deadline = Instant::now() + long;
    // With no search to spare, the first plan alone.
    let alone = planner.expand(domain, 0, "ambulance984", deadline, 0).unwrap();
    assert_eq!((alone.len(), planner.varied), (1, 0));
    let expansions = planner.expand(domain, 0, "ambulance984", deadline, 10).unwrap();
    assert_eq!(alone[0], expansions[0]);
    // A refuge and two legs to vary.
    assert_eq!(planner.varied, 3);
    let variations: Vec<String> = expansions.iter().map(|e| e.variation.to_string()).collect();
    assert_eq!(expansions[0].variation, Variation::First, "{variations:?}");
    let refuge = |plan: &[PlanStep]| plan.iter().find(|s| s.name == "unload").map(|s| s.args[2].clone()).unwrap();
    let first = &expansions[0].steps;
    // Another refuge than the first plan's: the city has two.
    let other = expansions
        .iter()
        .find(
            |e| matches!(&e.variation, Variation::OtherPlace { means: "refuge", instead } if *instead == refuge(first)),
        )
        .unwrap_or_else(|| panic!("no other refuge: {variations:?}"));
    assert_ne!(refuge(&other.steps), refuge(first));
    // Another way on the longest leg (to the civilian, here), round the middle half of the
    // areas the first way there crosses.
    let route = expansions.iter().find(|e| matches!(e.variation, Variation::OtherRoute { .. }));
    let route = route.unwrap_or_else(|| panic!("no other route: {variations:?} {}", show(first)));
    let Variation::OtherRoute { to, avoided } = &route.variation else { unreachable!() };
    assert_eq!(to, "building254");
    let leg: Vec<&str> = first.iter().take_while(|s| s.name == "move").map(|s| s.args[2].as_str()).collect();
    assert_eq!(leg.last(), Some(&"building254"), "{}", show(first));
    let crossed = &leg[..leg.len() - 1];
    let middle = &crossed[crossed.len() / 4..crossed.len() - crossed.len() / 4];
    assert_eq!(*avoided, middle.len());
    for s in route.steps.iter().filter(|s| s.name == "move") {
        assert!(!middle.contains(&s.args[1].as_str()), "{} leaves {}: {}", s, s.args[1], show(&route.steps));
    }
    // Every expansion is a whole plan: carried out, it achieves the goal.
    for e in &expansions {
        assert_eq!(e.cost, e.steps.len() as u64);
        execute_ok(&mut sim.clone(), 984, &goal, &e.steps, &e.variation.to_string());
    }
    // From where it stands, a plan resumes from its start; it is not one that leads elsewhere.
    assert_eq!(planner.resume(0, first), Ok((0, first.clone())));
    drop(planner);
    // Two moves on, the first plan resumes from its third step.
    let there = names::parse_area(&city, &first[1].args[2]).unwrap();
    assert!(first[..2].iter().all(|s| s.name == "move"), "{}", show(first));
    let moved = edit(&sim, |_, w| human(w, 984).area = there);
    let mut g = grounding(&moved);
    let planner = StepPlanner::new(domain, &mut g);
    assert_eq!(planner.resume(0, first), Ok((2, first[2..].to_vec())));
    // A plan of another agent does not resume at all.
    let others: Vec<PlanStep> = first
        .iter()
        .map(|s| PlanStep::new(&s.name, [vec!["ambulance1".into()], s.args[1..].to_vec()].concat()))
        .collect();
    assert!(planner.resume(0, &others).is_err());
}
