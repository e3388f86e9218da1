//! The planner side by side with pyperplan and Fast Downward on the IPC benchmarks of
//! `../shared/planning`, in one run: per domain, each configuration's coverage within the time
//! limit, its total time and its plans' total length, and the ratios on the problems both of a
//! pair solve.
//!
//! - this planner: lazy GBFS with h_FF and preferred operators, and A* with LM-cut, timed in
//!   process from reading the files to a validated plan;
//! - pyperplan 2.1: GBFS with h_FF, timed as a process;
//! - Fast Downward (`up-fast-downward`): lazy greedy search with h_FF and preferred operators,
//!   and A* with LM-cut, timed as a process, its translator included.
//!
//! `PLANNER_BENCH_LIMIT_S` sets the limit per problem (default 60), `PLANNER_BENCH_TASKS` the
//! problems per domain (default all), `PLANNER_BENCH_SEARCH` the configurations (`gbfs` the
//! greedy ones, `astar` the optimal ones; default both). pyperplan and Fast Downward are found as the tests find
//! them (`PYPERPLAN`, `FAST_DOWNWARD` and `PLANNERS_PYTHON`, else the virtual environments
//! `.ci/run` makes); a missing one is left out, with a note.

use pddl_planner::search::{self, Algorithm, HeuristicKind, Options, Outcome};
use pddl_planner::{ground, validate};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

/// A solved problem: the time it took and its plan's length.
#[derive(Clone, Copy)]
struct Run {
    time: Duration,
    length: u64,
}

type Solved = Option<Run>;

#[derive(Clone, Copy, PartialEq, Eq)]
enum Config {
    OursGbfs,
    OursAstar,
    PyperplanGbfs,
    FdLazyGbfs,
    FdAstar,
}

const CONFIGS: [(Config, &str); 5] = [
    (Config::OursGbfs, "this planner, GBFS h_FF"),
    (Config::OursAstar, "this planner, A* LM-cut"),
    (Config::PyperplanGbfs, "pyperplan, GBFS h_FF"),
    (Config::FdLazyGbfs, "Fast Downward, lazy GBFS h_FF"),
    (Config::FdAstar, "Fast Downward, A* LM-cut"),
];

/// The configurations a run compares: the greedy searches, the optimal ones, or both.
#[derive(Clone, Copy)]
enum Searches {
    Gbfs,
    Astar,
    Both,
}

impl Searches {
    fn includes(self, config: Config) -> bool {
        let astar = matches!(config, Config::OursAstar | Config::FdAstar);
        match self {
            Searches::Gbfs => !astar,
            Searches::Astar => astar,
            Searches::Both => true,
        }
    }
}

struct Tools {
    pyperplan: Option<PathBuf>,
    fast_downward: Option<(PathBuf, PathBuf)>,
}

fn tools() -> Tools {
    let root = Path::new(ROOT);
    let pyperplan = std::env::var_os("PYPERPLAN")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target/pyperplan-venv/bin/pyperplan"));
    let venv = root.join("target/planners-venv");
    let python = std::env::var_os("PLANNERS_PYTHON").map(PathBuf::from).unwrap_or_else(|| venv.join("bin/python"));
    let installed = || {
        std::fs::read_dir(venv.join("lib"))
            .ok()?
            .flatten()
            .map(|e| e.path().join("site-packages/up_fast_downward/downward/fast-downward.py"))
            .find(|p| p.is_file())
    };
    let fd = std::env::var_os("FAST_DOWNWARD").map(PathBuf::from).or_else(installed);
    let pyperplan = pyperplan.is_file().then_some(pyperplan);
    let fast_downward = fd.filter(|f| f.is_file() && python.is_file()).map(|f| (python, f));
    if pyperplan.is_none() {
        eprintln!("note: pyperplan not found, left out (see .ci/run)");
    }
    if fast_downward.is_none() {
        eprintln!("note: Fast Downward not found, left out (see .ci/run)");
    }
    Tools { pyperplan, fast_downward }
}

fn env_number(name: &str, default: u64) -> u64 {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

fn ours(domain: &Path, problem: &Path, algorithm: Algorithm, heuristic: HeuristicKind, limit: Duration) -> Solved {
    let start = Instant::now();
    let text = |p: &Path| std::fs::read_to_string(p).expect("a benchmark file");
    let read = pddl_planner::read(&text(domain), &text(problem));
    let (domain, problem) = (read.domain?, read.problem?);
    let (task, _) = ground::ground(&domain, &problem).ok()?;
    let options = Options { algorithm, heuristic, deadline: Some(start + limit), lookahead: false };
    let Outcome::Plan(ops) = search::search(&task, &options).ok()?.outcome else { return None };
    let plan: String = ops.iter().map(|&op| format!("{}\n", task.operator(op).name)).collect();
    let cost = validate::validate(&domain, &problem, &validate::read_plan(&plan).ok()?).ok()?;
    Some(Run { time: start.elapsed(), length: cost })
}

/// Runs a planner as a process in its own folder, within the limit; the plan's length read from
/// the file it writes there. The planner leads a process group of its own, killed whole at the
/// limit: Fast Downward's driver runs the search as a child, which would outlive it and take
/// the machine from the problems after.
fn process(mut command: Command, dir: &Path, plan_file: &str, limit: Duration) -> Solved {
    use std::os::unix::process::CommandExt;
    let start = Instant::now();
    let mut child =
        command.current_dir(dir).stdout(Stdio::null()).stderr(Stdio::null()).process_group(0).spawn().ok()?;
    loop {
        if let Some(status) = child.try_wait().ok()? {
            let elapsed = start.elapsed();
            if !status.success() && !dir.join(plan_file).is_file() {
                return None;
            }
            let plan = std::fs::read_to_string(dir.join(plan_file)).ok()?;
            let steps = plan.lines().filter(|l| l.trim_start().starts_with('(')).count() as u64;
            return Some(Run { time: elapsed, length: steps });
        }
        if start.elapsed() > limit {
            // The group's id is the planner's pid; never signal group 0 or 1.
            if child.id() > 1 {
                let group = format!("-{}", child.id());
                let _ = Command::new("kill").args(["-s", "KILL", "--", &group]).status();
            }
            let _ = child.kill();
            let _ = child.wait();
            return None;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

fn theirs(tools: &Tools, config: Config, domain: &Path, problem: &Path, limit: Duration) -> Option<Solved> {
    let dir = std::env::temp_dir().join(format!("planner-bench-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).ok()?;
    let copy = dir.join("problem.pddl");
    std::fs::copy(problem, &copy).ok()?;
    let solved = match config {
        Config::PyperplanGbfs => {
            let mut c = Command::new(tools.pyperplan.as_ref()?);
            c.args(["-s", "gbf", "-H", "hff"]).arg(domain).arg(&copy);
            process(c, &dir, "problem.pddl.soln", limit)
        }
        Config::FdLazyGbfs | Config::FdAstar => {
            let (python, fd) = tools.fast_downward.as_ref()?;
            let mut c = Command::new(python);
            c.arg(fd).arg(domain).arg(&copy);
            match config {
                Config::FdLazyGbfs => c.args(["--evaluator", "h=ff()", "--search", "lazy_greedy([h], preferred=[h])"]),
                _ => c.args(["--search", "astar(lmcut())"]),
            };
            process(c, &dir, "sas_plan", limit)
        }
        Config::OursGbfs | Config::OursAstar => None,
    };
    let _ = std::fs::remove_dir_all(&dir);
    Some(solved)
}

fn main() {
    let limit = Duration::from_secs(env_number("PLANNER_BENCH_LIMIT_S", 60));
    let per_domain = env_number("PLANNER_BENCH_TASKS", u64::MAX) as usize;
    let searches = match std::env::var("PLANNER_BENCH_SEARCH").as_deref() {
        Ok("gbfs") => Searches::Gbfs,
        Ok("astar") => Searches::Astar,
        Ok("") | Err(_) => Searches::Both,
        Ok(other) => panic!("PLANNER_BENCH_SEARCH is gbfs or astar, not {other}"),
    };
    let tools = tools();
    let planning = Path::new(ROOT).join("../shared/planning");
    println!("limit {} s per problem\n", limit.as_secs());
    println!("| domain | configuration | solved | total time (s) | total plan length |");
    println!("|---|---|---|---|---|");
    let mut all: Vec<Vec<Option<Solved>>> = vec![Vec::new(); CONFIGS.len()];
    for domain_name in ["blocks", "gripper", "logistics", "miconic"] {
        let dir = planning.join(domain_name);
        let domain = dir.join("domain.pddl");
        let mut tasks: Vec<PathBuf> = std::fs::read_dir(&dir)
            .expect("the benchmarks")
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.file_name().is_some_and(|n| n.to_string_lossy().starts_with("task")))
            .collect();
        tasks.sort();
        tasks.truncate(per_domain);
        let mut results: Vec<Vec<Option<Solved>>> = vec![Vec::new(); CONFIGS.len()];
        for task in &tasks {
            for (i, (config, _)) in CONFIGS.iter().enumerate() {
                let r = match config {
                    _ if !searches.includes(*config) => None,
                    Config::OursGbfs => Some(ours(&domain, task, Algorithm::Gbfs, HeuristicKind::Ff, limit)),
                    Config::OursAstar => Some(ours(&domain, task, Algorithm::Astar, HeuristicKind::LmCut, limit)),
                    _ => theirs(&tools, *config, &domain, task, limit),
                };
                results[i].push(r);
            }
        }
        for (i, (_, name)) in CONFIGS.iter().enumerate() {
            row(domain_name, name, &results[i], tasks.len());
            all[i].extend(results[i].iter().cloned());
        }
    }
    let n = all[0].len();
    for (i, (_, name)) in CONFIGS.iter().enumerate() {
        row("all", name, &all[i], n);
    }
    println!("\nRatios on the problems both solve (time, then plan length; below 1: this planner less):\n");
    println!("| this planner | against | problems | time ratio | length ratio |");
    println!("|---|---|---|---|---|");
    for (ours_i, against_i) in [(0, 2), (0, 3), (1, 4)] {
        let pairs: Vec<(Run, Run)> =
            all[ours_i].iter().zip(&all[against_i]).filter_map(|(a, b)| Some(((*a)??, (*b)??))).collect();
        if pairs.is_empty() {
            continue;
        }
        let seconds = |runs: &mut dyn Iterator<Item = Run>| -> f64 { runs.map(|r| r.time.as_secs_f64()).sum() };
        let length = |runs: &mut dyn Iterator<Item = Run>| -> f64 { runs.map(|r| r.length as f64).sum() };
        println!(
            "| {} | {} | {} | {:.3} | {:.3} |",
            CONFIGS[ours_i].1,
            CONFIGS[against_i].1,
            pairs.len(),
            seconds(&mut pairs.iter().map(|p| p.0)) / seconds(&mut pairs.iter().map(|p| p.1)),
            length(&mut pairs.iter().map(|p| p.0)) / length(&mut pairs.iter().map(|p| p.1))
        );
    }
}

fn row(domain: &str, name: &str, results: &[Option<Solved>], tasks: usize) {
    if results.iter().all(Option::is_none) {
        return;
    }
    let solved: Vec<Run> = results.iter().filter_map(|r| (*r)?).collect();
    let time: f64 = solved.iter().map(|s| s.time.as_secs_f64()).sum();
    let length: u64 = solved.iter().map(|s| s.length).sum();
    println!("| {domain} | {name} | {} of {tasks} | {time:.2} | {length} |", solved.len());
}
