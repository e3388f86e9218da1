//! The planner against Fast Downward on the IPC benchmarks of `../shared/planning`, 20 s a
//! problem: on the first eight problems of each domain, every problem Fast Downward's lazy
//! greedy search with h_FF and preferred operators solves, this planner's GBFS solves; on the
//! first four, A* with LM-cut finds plans exactly as cheap as Fast Downward's A* with LM-cut
//! (optimal); and unified-planning's plan validator, a third party's, accepts every plan this
//! planner gives.

#[path = "support/fast_downward.rs"]
mod fast_downward;

use fast_downward::Tools;
use pddl_planner::search::{self, Algorithm, HeuristicKind, Options, Outcome};
use pddl_planner::{ground, validate};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const LIMIT: Duration = Duration::from_secs(20);

fn benchmark(domain: &str, task: u32) -> (PathBuf, PathBuf) {
    let dir = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared/planning")).join(domain);
    (dir.join("domain.pddl"), dir.join(format!("task{task:02}.pddl")))
}

/// This planner's plan as text and its cost, checked by its own validator.
fn ours(
    domain_file: &Path,
    problem_file: &Path,
    algorithm: Algorithm,
    heuristic: HeuristicKind,
) -> Option<(String, u64)> {
    let text = |p: &Path| std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let read = pddl_planner::read(&text(domain_file), &text(problem_file));
    let (domain, problem) = (read.domain.expect("a domain"), read.problem.expect("a problem"));
    let (task, _) = ground::ground(&domain, &problem).expect("grounds");
    let options = Options { algorithm, heuristic, deadline: Some(Instant::now() + LIMIT), lookahead: false };
    let Outcome::Plan(ops) = search::search(&task, &options).expect("searches").outcome else { return None };
    let plan: String = ops.iter().map(|&op| format!("{}\n", task.operator(op).name)).collect();
    let steps = validate::read_plan(&plan).expect("reads back");
    let cost = validate::validate(&domain, &problem, &steps).unwrap_or_else(|e| panic!("an invalid plan: {e}\n{plan}"));
    Some((plan, cost))
}

/// Fast Downward's plan cost with these search options, if it found a plan in time.
fn theirs(tools: &Tools, domain: &Path, problem: &Path, search: &[&str]) -> Option<u64> {
    // It writes its plan and its translation into the folder it runs in.
    let dir = tempfile::tempdir().expect("a temporary folder");
    let status = Command::new(&tools.python)
        .arg(&tools.fast_downward)
        .arg("--overall-time-limit")
        .arg(format!("{}s", LIMIT.as_secs()))
        .arg(domain)
        .arg(problem)
        .args(search)
        .current_dir(dir.path())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .expect("Fast Downward runs");
    if !status.success() {
        return None;
    }
    let plan = std::fs::read_to_string(dir.path().join("sas_plan")).ok()?;
    let cost = plan.lines().last()?.strip_prefix("; cost = ")?.split_whitespace().next()?.parse().ok()?;
    Some(cost)
}

const LAZY_GREEDY_FF: [&str; 4] = ["--evaluator", "h=ff()", "--search", "lazy_greedy([h], preferred=[h])"];
const ASTAR_LMCUT: [&str; 2] = ["--search", "astar(lmcut())"];

/// unified-planning's verdict on each (domain, problem, plan).
fn third_party_verdicts(tools: &Tools, plans: &[(PathBuf, PathBuf, String)]) -> Vec<String> {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let mut lines = String::new();
    for (i, (domain, problem, plan)) in plans.iter().enumerate() {
        let file = dir.path().join(format!("plan{i}"));
        std::fs::write(&file, plan).expect("writes the plan");
        lines.push_str(&format!("{} {} {}\n", domain.display(), problem.display(), file.display()));
    }
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/support/up_validate.py");
    let mut child = Command::new(&tools.python)
        .arg(script)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("unified-planning runs");
    child.stdin.take().expect("its input").write_all(lines.as_bytes()).expect("writes");
    let out = child.wait_with_output().expect("it ends");
    String::from_utf8_lossy(&out.stdout).lines().map(str::to_string).collect()
}

fn against(domain_name: &str) {
    let Some(tools) = fast_downward::tools() else { return };
    let mut plans = Vec::new();
    let mut covered = 0;
    for task in 1..=8 {
        let (domain, problem) = benchmark(domain_name, task);
        let mine = ours(&domain, &problem, Algorithm::Gbfs, HeuristicKind::Ff);
        if theirs(&tools, &domain, &problem, &LAZY_GREEDY_FF).is_some() {
            assert!(
                mine.is_some(),
                "{domain_name} task {task}: Fast Downward's GBFS solves it, this planner's does not"
            );
            covered += 1;
        }
        plans.extend(mine.map(|(plan, _)| (domain.clone(), problem.clone(), plan)));
    }
    assert!(covered >= 4, "Fast Downward's GBFS solved only {covered} of the problems");
    let mut compared = 0;
    for task in 1..=4 {
        let (domain, problem) = benchmark(domain_name, task);
        let Some(optimal) = theirs(&tools, &domain, &problem, &ASTAR_LMCUT) else { continue };
        let mine = ours(&domain, &problem, Algorithm::Astar, HeuristicKind::LmCut);
        assert_eq!(mine.as_ref().map(|(_, c)| *c), Some(optimal), "{domain_name} task {task}: A* with LM-cut");
        plans.extend(mine.map(|(plan, _)| (domain.clone(), problem.clone(), plan)));
        compared += 1;
    }
    assert!(compared >= 2, "Fast Downward's A* solved only {compared} of the problems");
    let verdicts = third_party_verdicts(&tools, &plans);
    assert_eq!(verdicts.len(), plans.len(), "a verdict per plan: {verdicts:?}");
    for ((_, problem, plan), verdict) in plans.iter().zip(&verdicts) {
        assert_eq!(verdict, "valid", "{}\n{plan}", problem.display());
    }
}

#[test]
fn on_blocks_the_planner_covers_fast_downward_and_its_plans_validate() {
    against("blocks");
}

#[test]
fn on_gripper_the_planner_covers_fast_downward_and_its_plans_validate() {
    against("gripper");
}

#[test]
fn on_logistics_the_planner_covers_fast_downward_and_its_plans_validate() {
    against("logistics");
}

#[test]
fn on_miconic_the_planner_covers_fast_downward_and_its_plans_validate() {
    against("miconic");
}
