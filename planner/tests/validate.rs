//! Plan validation: hand-written plans of benchmark problems are accepted at their cost, each
//! way a plan can be wrong is refused at the step where it goes wrong, and the cost is the sum
//! of the actions' costs under the `total-cost` metric and the plan's length without it.

use pddl_planner::ast::{Domain, Problem};
use pddl_planner::validate::{read_plan, validate, Invalid, Step};

fn benchmark(domain: &str, file: &str) -> String {
    let path = format!("{}/../../shared/planning/{domain}/{file}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn load(domain: &str, problem: &str) -> (Domain, Problem) {
    let r = pddl_planner::read(domain, problem);
    let errors: Vec<_> = r.diagnostics.iter().filter(|(_, d)| d.is_error()).collect();
    assert!(errors.is_empty(), "{errors:#?}");
    (r.domain.unwrap(), r.problem.unwrap())
}

fn gripper() -> (Domain, Problem) {
    load(&benchmark("gripper", "domain.pddl"), &benchmark("gripper", "task01.pddl"))
}

fn logistics() -> (Domain, Problem) {
    load(&benchmark("logistics", "domain.pddl"), &benchmark("logistics", "task01.pddl"))
}

fn check(task: &(Domain, Problem), plan: &str) -> Result<u64, Invalid> {
    validate(&task.0, &task.1, &read_plan(plan)?)
}

/// The index of the step a plan is refused at, and that step's action.
fn refused_at(result: Result<u64, Invalid>) -> (usize, String) {
    match result {
        Err(Invalid::Step { index, step, .. }) => (index, step.action),
        other => panic!("expected a refused step, got {other:?}"),
    }
}

/// The four balls across, two at a time.
const GRIPPER_PLAN: &str = "\
(pick ball1 rooma left)
(pick ball2 rooma right)
(move rooma roomb)
(drop ball1 roomb left)
(drop ball2 roomb right)
(move roomb rooma)
(pick ball3 rooma left)
(pick ball4 rooma right)
(move rooma roomb)
(drop ball3 roomb left)
(drop ball4 roomb right)
";

/// obj11 and obj13 by truck to the airport of city 1; obj21 and obj23 by truck to the airport
/// of city 2, by air to city 1, and by city 1's truck to pos1.
const LOGISTICS_PLAN: &str = "\
(load-truck obj11 tru1 pos1)
(load-truck obj13 tru1 pos1)
(drive-truck tru1 pos1 apt1 cit1)
(unload-truck obj11 tru1 apt1)
(unload-truck obj13 tru1 apt1)
(load-truck obj21 tru2 pos2)
(load-truck obj23 tru2 pos2)
(drive-truck tru2 pos2 apt2 cit2)
(unload-truck obj21 tru2 apt2)
(unload-truck obj23 tru2 apt2)
(load-airplane obj21 apn1 apt2)
(load-airplane obj23 apn1 apt2)
(fly-airplane apn1 apt2 apt1)
(unload-airplane obj21 apn1 apt1)
(unload-airplane obj23 apn1 apt1)
(load-truck obj21 tru1 apt1)
(load-truck obj23 tru1 apt1)
(drive-truck tru1 apt1 pos1 cit1)
(unload-truck obj21 tru1 pos1)
(unload-truck obj23 tru1 pos1)
";

#[test]
fn a_correct_gripper_plan_costs_its_length() {
    assert_eq!(check(&gripper(), GRIPPER_PLAN), Ok(11));
}

#[test]
fn a_correct_logistics_plan_costs_its_length() {
    assert_eq!(check(&logistics(), LOGISTICS_PLAN), Ok(20));
}

#[test]
fn plan_steps_are_read_in_lower_case_with_their_lines() {
    let steps = read_plan("(LOAD-TRUCK Obj11 tru1 pos1)\n\n(drive-truck  tru1\tpos1 apt1 cit1)").unwrap();
    assert_eq!(
        steps,
        [
            Step { action: "load-truck".into(), args: vec!["obj11".into(), "tru1".into(), "pos1".into()], line: 1 },
            Step {
                action: "drive-truck".into(),
                args: vec!["tru1".into(), "pos1".into(), "apt1".into(), "cit1".into()],
                line: 3
            },
        ]
    );
    // Case does not matter to the validator either.
    assert_eq!(check(&logistics(), &LOGISTICS_PLAN.to_uppercase()), Ok(20));
}

#[test]
fn comments_and_blank_lines_are_ignored() {
    let commented: String = GRIPPER_PLAN
        .lines()
        .enumerate()
        .map(|(i, l)| if i % 3 == 0 { format!("; step {i}\n\n{l} ; why\n") } else { format!("  {l}\n") })
        .collect();
    let commented = format!("; a plan of gripper task01\n{commented}\n; cost = 11 (unit cost)\n");
    assert_eq!(read_plan(&commented).unwrap().len(), 11);
    assert_eq!(check(&gripper(), &commented), Ok(11));
}

#[test]
fn an_unknown_action_is_refused_at_its_step() {
    let plan = GRIPPER_PLAN.replace("(move roomb rooma)", "(teleport roomb rooma)");
    assert_eq!(refused_at(check(&gripper(), &plan)), (5, "teleport".into()));
}

#[test]
fn a_wrong_number_of_arguments_is_refused_at_its_step() {
    let plan = GRIPPER_PLAN.replace("(drop ball1 roomb left)", "(drop ball1 roomb)");
    let result = check(&gripper(), &plan);
    let message = result.clone().unwrap_err().to_string();
    assert!(message.contains("takes 3 arguments"), "{message}");
    assert_eq!(refused_at(result), (3, "drop".into()));
}

#[test]
fn an_unknown_object_is_refused_at_its_step() {
    let plan = GRIPPER_PLAN.replace("(pick ball4 rooma right)", "(pick ball5 rooma right)");
    let result = check(&gripper(), &plan);
    let message = result.clone().unwrap_err().to_string();
    assert!(message.contains("no object ball5"), "{message}");
    assert_eq!(refused_at(result), (7, "pick".into()));
}

#[test]
fn an_object_of_the_wrong_type_is_refused_at_its_step() {
    // A truck where the package goes, though `(at tru1 pos1)` holds as the precondition wants.
    let plan = LOGISTICS_PLAN.replace("(load-truck obj13 tru1 pos1)", "(load-truck tru1 tru1 pos1)");
    let result = check(&logistics(), &plan);
    let message = result.clone().unwrap_err().to_string();
    assert!(message.contains("tru1 is a truck, and ?pkg is a package"), "{message}");
    assert_eq!(refused_at(result), (1, "load-truck".into()));
}

#[test]
fn an_object_of_a_subtype_is_accepted() {
    // `?loc-from` and `?loc-to` are places: pos1 is a location and apt1 an airport, both
    // kinds of place. The steps apply, and only the goal is left unmet.
    let (domain, _) = logistics();
    assert!(domain.is_a("location", "place") && domain.is_a("airport", "place"));
    let plan = "(drive-truck tru1 pos1 apt1 cit1)\n(drive-truck tru1 apt1 pos1 cit1)";
    assert_eq!(check(&logistics(), plan), Err(Invalid::GoalUnmet("(at obj11 apt1)".into())));
}

#[test]
fn a_precondition_that_does_not_hold_is_refused_at_its_step() {
    // The second ball cannot go in the gripper the first is in.
    let plan = GRIPPER_PLAN.replace("(pick ball2 rooma right)", "(pick ball2 rooma left)");
    let result = check(&gripper(), &plan);
    let message = result.clone().unwrap_err().to_string();
    assert!(message.contains("(free left) does not hold"), "{message}");
    assert_eq!(refused_at(result), (1, "pick".into()));
}

#[test]
fn a_plan_that_ends_before_the_goal_is_refused() {
    let (first_half, _) = GRIPPER_PLAN.split_at(GRIPPER_PLAN.find("(move roomb rooma)").unwrap());
    // Balls 1 and 2 are across; the goal's first atom, ball 4, is not.
    assert_eq!(check(&gripper(), first_half), Err(Invalid::GoalUnmet("(at ball4 roomb)".into())));
    assert_eq!(check(&gripper(), ""), Err(Invalid::GoalUnmet("(at ball4 roomb)".into())));
}

#[test]
fn a_malformed_line_is_refused_with_its_line_number() {
    let plan = GRIPPER_PLAN.replace("(move rooma roomb)\n(drop ball1", "move rooma roomb\n(drop ball1");
    assert_eq!(read_plan(&plan), Err(Invalid::Malformed { line: 3, text: "move rooma roomb".into() }));
    assert_eq!(read_plan("; fine\n()\n"), Err(Invalid::Malformed { line: 2, text: "()".into() }));
    assert_eq!(
        read_plan("(pick ball1 rooma left"),
        Err(Invalid::Malformed { line: 1, text: "(pick ball1 rooma left".into() })
    );
}

const STEPS: &str = "\
(define (domain steps)
  (:requirements :strips :action-costs)
  (:predicates (at ?x) (next ?x ?y))
  (:functions (total-cost) - number)
  (:action step
    :parameters (?x ?y)
    :precondition (and (at ?x) (next ?x ?y))
    :effect (and (not (at ?x)) (at ?y) (increase (total-cost) 3)))
  (:action wait
    :parameters (?x)
    :precondition (at ?x)
    :effect (at ?x)))
";

fn steps_problem(metric: bool) -> String {
    let metric = if metric { "\n  (:metric minimize (total-cost))" } else { "" };
    format!(
        "(define (problem three)
  (:domain steps)
  (:objects a b c d)
  (:init (at a) (next a b) (next b c) (next c d) (= (total-cost) 0))
  (:goal (at d)){metric})"
    )
}

const STEPS_PLAN: &str = "(step a b)\n(wait b)\n(step b c)\n(step c d)\n";

#[test]
fn a_fixed_action_cost_is_summed_under_the_metric() {
    // `wait` increases nothing, so it is free.
    assert_eq!(check(&load(STEPS, &steps_problem(true)), STEPS_PLAN), Ok(3 * 3));
}

#[test]
fn without_the_metric_each_step_costs_one() {
    assert_eq!(check(&load(STEPS, &steps_problem(false)), STEPS_PLAN), Ok(4));
}

const ROADS: &str = "\
(define (domain roads)
  (:requirements :strips :typing :action-costs)
  (:types place)
  (:predicates (at ?p - place) (road ?a - place ?b - place))
  (:functions (total-cost) - number (road-length ?a - place ?b - place) - number)
  (:action drive
    :parameters (?a - place ?b - place)
    :precondition (and (at ?a) (road ?a ?b))
    :effect (and (not (at ?a)) (at ?b) (increase (total-cost) (road-length ?a ?b)))))
";

fn roads_problem(metric: bool) -> String {
    let metric = if metric { "\n  (:metric minimize (total-cost))" } else { "" };
    format!(
        "(define (problem trip)
  (:domain roads)
  (:objects home shop park lake - place)
  (:init (at home) (road home shop) (road shop park) (road home park) (road park lake)
    (= (road-length home shop) 2) (= (road-length shop park) 5) (= (road-length home park) 9))
  (:goal (at park)){metric})"
    )
}

#[test]
fn a_function_cost_is_summed_under_the_metric() {
    let task = load(ROADS, &roads_problem(true));
    assert_eq!(check(&task, "(drive home shop)\n(drive shop park)"), Ok(2 + 5));
    assert_eq!(check(&task, "(drive home park)"), Ok(9));
}

#[test]
fn a_function_cost_without_the_metric_costs_one_a_step() {
    let task = load(ROADS, &roads_problem(false));
    assert_eq!(check(&task, "(drive home shop)\n(drive shop park)"), Ok(2));
}

#[test]
fn a_function_cost_with_no_value_is_refused_at_its_step() {
    // The road to the lake has no length.
    let task = load(ROADS, &roads_problem(true));
    let result = check(&task, "(drive home park)\n(drive park lake)");
    let message = result.clone().unwrap_err().to_string();
    assert!(message.contains("has no value"), "{message}");
    assert_eq!(refused_at(result), (1, "drive".into()));
}
