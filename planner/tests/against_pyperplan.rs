//! The planner against pyperplan on the IPC benchmarks of `../shared/planning` (the first eight
//! problems of each domain, 20 s each): every problem pyperplan's GBFS with h_FF solves, this
//! planner's GBFS solves; every plan of either planner passes this planner's validator; and on
//! the first four problems of each domain A* with LM-cut finds plans as cheap as pyperplan's
//! A* with LM-cut, which is optimal.

#[path = "support/pyperplan.rs"]
mod pyperplan_location;

use pddl_planner::ast::{Domain, Problem};
use pddl_planner::search::{self, Algorithm, HeuristicKind, Options, Outcome};
use pddl_planner::{ground, validate};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

const LIMIT: Duration = Duration::from_secs(20);

fn benchmark(domain: &str, task: u32) -> (PathBuf, PathBuf) {
    let dir = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared/planning")).join(domain);
    (dir.join("domain.pddl"), dir.join(format!("task{task:02}.pddl")))
}

fn read(domain: &Path, problem: &Path) -> (Domain, Problem) {
    let text = |p: &Path| std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let read = pddl_planner::read(&text(domain), &text(problem));
    assert!(read.diagnostics.iter().all(|(_, d)| !d.is_error()), "{:?}", read.diagnostics);
    (read.domain.expect("a domain"), read.problem.expect("a problem"))
}

/// This planner's plan as text and its cost, validated.
fn ours(domain: &Domain, problem: &Problem, algorithm: Algorithm, heuristic: HeuristicKind) -> Option<(String, u64)> {
    let (task, _) = ground::ground(domain, problem).expect("grounds");
    let options = Options { algorithm, heuristic, deadline: Some(Instant::now() + LIMIT), lookahead: false };
    let Outcome::Plan(ops) = search::search(&task, &options).expect("searches").outcome else { return None };
    let text: String = ops.iter().map(|&op| format!("{}\n", task.operator(op).name)).collect();
    let steps = validate::read_plan(&text).expect("reads back");
    let cost = validate::validate(domain, problem, &steps).unwrap_or_else(|e| panic!("an invalid plan: {e}\n{text}"));
    assert_eq!(cost, task.cost(&ops), "the domain's cost and the task's");
    Some((text, cost))
}

/// pyperplan's plan as text, if it found one within the limit.
fn theirs(pyperplan: &Path, domain: &Path, problem: &Path, search: &str, heuristic: &str) -> Option<String> {
    // pyperplan writes its plan beside the problem: a copy in a folder of the test's own.
    let dir = tempfile::tempdir().expect("a temporary folder");
    let copy = dir.path().join("problem.pddl");
    std::fs::copy(problem, &copy).expect("copies the problem");
    let mut child = Command::new(pyperplan)
        .args(["-s", search, "-H", heuristic])
        .arg(domain)
        .arg(&copy)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("pyperplan runs");
    let start = Instant::now();
    while child.try_wait().expect("waits").is_none() {
        if start.elapsed() > LIMIT {
            let _ = child.kill();
            let _ = child.wait();
            return None;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    std::fs::read_to_string(dir.path().join("problem.pddl.soln")).ok()
}

fn against_gbfs(domain_name: &str) {
    let Some(pyperplan) = pyperplan_location::pyperplan() else { return };
    let mut compared = 0;
    for task in 1..=8 {
        let (domain_file, problem_file) = benchmark(domain_name, task);
        let (domain, problem) = read(&domain_file, &problem_file);
        let mine = ours(&domain, &problem, Algorithm::Gbfs, HeuristicKind::Ff);
        if let Some(plan) = theirs(&pyperplan, &domain_file, &problem_file, "gbf", "hff") {
            assert!(mine.is_some(), "{domain_name} task {task}: pyperplan solves it, this planner does not");
            let steps = validate::read_plan(&plan).expect("pyperplan's plan reads");
            let cost = validate::validate(&domain, &problem, &steps);
            assert_eq!(cost, Ok(steps.len() as u64), "{domain_name} task {task}: pyperplan's plan\n{plan}");
            compared += 1;
        }
    }
    assert!(compared >= 4, "pyperplan solved only {compared} of the problems");
}

fn against_astar(domain_name: &str) {
    let Some(pyperplan) = pyperplan_location::pyperplan() else { return };
    let mut compared = 0;
    for task in 1..=4 {
        let (domain_file, problem_file) = benchmark(domain_name, task);
        let (domain, problem) = read(&domain_file, &problem_file);
        let Some(plan) = theirs(&pyperplan, &domain_file, &problem_file, "astar", "lmcut") else { continue };
        let optimal = validate::read_plan(&plan).expect("pyperplan's plan reads").len() as u64;
        let mine = ours(&domain, &problem, Algorithm::Astar, HeuristicKind::LmCut);
        assert_eq!(mine.map(|(_, c)| c), Some(optimal), "{domain_name} task {task}");
        compared += 1;
    }
    assert!(compared >= 2, "pyperplan's A* solved only {compared} of the problems");
}

#[test]
fn on_blocks_gbfs_solves_what_pyperplan_solves() {
    against_gbfs("blocks");
}

#[test]
fn on_gripper_gbfs_solves_what_pyperplan_solves() {
    against_gbfs("gripper");
}

#[test]
fn on_logistics_gbfs_solves_what_pyperplan_solves() {
    against_gbfs("logistics");
}

#[test]
fn on_miconic_gbfs_solves_what_pyperplan_solves() {
    against_gbfs("miconic");
}

#[test]
fn on_blocks_astar_is_as_cheap_as_pyperplans_optimal_plans() {
    against_astar("blocks");
}

#[test]
fn on_gripper_astar_is_as_cheap_as_pyperplans_optimal_plans() {
    against_astar("gripper");
}

#[test]
fn on_logistics_astar_is_as_cheap_as_pyperplans_optimal_plans() {
    against_astar("logistics");
}

#[test]
fn on_miconic_astar_is_as_cheap_as_pyperplans_optimal_plans() {
    against_astar("miconic");
}
