//! `rescue plan` as a user runs it: the plan on standard output in the IPC form, validated;
//! the statistics and diagnostics on standard error; and its exit status for each ending.

use std::path::Path;
use std::process::Command;

const PLANNING: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/planning");

fn rescue(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_rescue")).args(args).output().unwrap();
    (out.status.code().unwrap_or(-1), String::from_utf8(out.stdout).unwrap(), String::from_utf8(out.stderr).unwrap())
}

fn benchmark(domain: &str, task: &str) -> (String, String) {
    let dir = Path::new(PLANNING).join(domain);
    (dir.join("domain.pddl").display().to_string(), dir.join(task).display().to_string())
}

/// Files of a small domain and problem written for the test.
fn files(domain: &str, problem: &str) -> (tempfile::TempDir, String, String) {
    let dir = tempfile::tempdir().unwrap();
    let (d, p) = (dir.path().join("domain.pddl"), dir.path().join("problem.pddl"));
    std::fs::write(&d, domain).unwrap();
    std::fs::write(&p, problem).unwrap();
    (dir, d.display().to_string(), p.display().to_string())
}

const SWITCH: &str = "(define (domain switch) (:requirements :strips)
  (:predicates (on) (off))
  (:action flip :parameters () :precondition (off) :effect (and (on) (not (off)))))";

#[test]
fn a_plan_is_printed_in_the_ipc_form_with_its_cost() {
    let (domain, problem) = benchmark("gripper", "task01.pddl");
    let (code, out, err) = rescue(&["plan", &domain, &problem, "--search", "astar"]);
    assert_eq!(code, 0, "{err}");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.last(), Some(&"; cost = 11 (unit cost)"), "{out}");
    assert_eq!(lines.len(), 12, "11 steps and the cost: {out}");
    assert!(lines[..11].iter().all(|l| l.starts_with('(') && l.ends_with(')')), "{out}");
    for word in ["grounded:", "search:", "plan: 11 steps, cost 11, valid", "total time:"] {
        assert!(err.contains(word), "{word} in {err}");
    }
}

#[test]
fn bad_pddl_exits_1_with_a_located_diagnostic() {
    let (_dir, domain, problem) = files(
        &SWITCH.replace("(on) (not (off))", "(lit) (not (off))"),
        "(define (problem p) (:domain switch) (:init (off)) (:goal (on)))",
    );
    let (code, out, err) = rescue(&["plan", &domain, &problem]);
    assert_eq!((code, out.as_str()), (1, ""));
    assert!(err.contains("the predicate `lit` is not declared"), "{err}");
    assert!(err.contains("domain.pddl:3:"), "the file and line: {err}");
}

#[test]
fn a_problem_without_a_plan_exits_1() {
    let (_dir, domain, problem) =
        files(SWITCH, "(define (problem p) (:domain switch) (:init (on)) (:goal (and (on) (off))))");
    let (code, out, err) = rescue(&["plan", &domain, &problem]);
    assert_eq!((code, out.as_str()), (1, ""));
    assert!(err.contains("no plan: the problem has none"), "{err}");
}

#[test]
fn a_file_that_is_not_there_or_options_that_do_not_go_together_exit_2() {
    let (domain, problem) = benchmark("gripper", "task01.pddl");
    let (code, _, err) = rescue(&["plan", &domain, "no-such-problem.pddl"]);
    assert_eq!(code, 2);
    assert!(err.contains("cannot read no-such-problem.pddl"), "{err}");
    let (code, _, err) = rescue(&["plan", &domain, &problem, "--search", "astar", "--heuristic", "ff"]);
    assert_eq!(code, 2);
    assert!(err.contains("admissible heuristic"), "{err}");
    let (code, _, err) = rescue(&["plan", &domain, &problem, "--search", "astar", "--lookahead"]);
    assert_eq!(code, 2);
    assert!(err.contains("a lookahead applies h_FF's relaxed plans"), "{err}");
}

#[test]
fn a_lookahead_plan_is_valid_too() {
    let (domain, problem) = benchmark("logistics", "task05.pddl");
    let (code, out, err) = rescue(&["plan", &domain, &problem, "--lookahead"]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains(", valid"), "{err}");
    assert!(out.lines().last().is_some_and(|l| l.starts_with("; cost = ")), "{out}");
}

#[test]
fn running_out_of_time_exits_3() {
    let (domain, problem) = benchmark("logistics", "task10.pddl");
    let (code, out, err) = rescue(&["plan", &domain, &problem, "--search", "astar", "--timeout", "0"]);
    assert_eq!((code, out.as_str()), (3, ""), "{err}");
    assert!(err.contains("out of time"), "{err}");
}
