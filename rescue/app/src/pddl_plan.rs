//! `rescue plan`: a PDDL domain and problem read and checked, grounded, searched, and the plan
//! validated against the domain and problem before it is printed, in the IPC form (one
//! `(action args)` a line, then `; cost = N`). Statistics go to standard error.

use diagnostics::SourceFile;
use pddl_planner::search::{self, Algorithm, HeuristicKind, Options, Outcome};
use pddl_planner::{ground, validate, File};
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// What to plan, and how.
#[derive(Debug, Clone)]
pub struct Request {
    pub domain: PathBuf,
    pub problem: PathBuf,
    pub algorithm: Algorithm,
    pub heuristic: HeuristicKind,
    pub timeout: Option<Duration>,
    /// GBFS: apply each relaxed plan as far as it applies.
    pub lookahead: bool,
}

/// How it ended, as the command's exit status.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ending {
    /// A plan, validated.
    Planned = 0,
    /// Bad PDDL, or a problem proven to have no plan.
    NoPlan = 1,
    /// A file that cannot be read, or options that do not go together.
    Usage = 2,
    OutOfTime = 3,
}

/// What the command prints: the plan (standard output) and the rest (standard error).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Printed {
    pub out: String,
    pub err: String,
}

pub fn plan(request: &Request) -> (Ending, Printed) {
    let mut printed = Printed::default();
    let ending = run(request, &mut printed);
    (ending, printed)
}

fn run(request: &Request, printed: &mut Printed) -> Ending {
    let start = Instant::now();
    let deadline = request.timeout.map(|t| start + t);
    let read_file = |path: &PathBuf, err: &mut String| match std::fs::read_to_string(path) {
        Ok(text) => Some(text),
        Err(e) => {
            err.push_str(&format!("error: cannot read {}: {e}\n", path.display()));
            None
        }
    };
    let (Some(domain_text), Some(problem_text)) =
        (read_file(&request.domain, &mut printed.err), read_file(&request.problem, &mut printed.err))
    else {
        return Ending::Usage;
    };
    if request.algorithm == Algorithm::Astar && !request.heuristic.is_admissible() {
        printed.err.push_str(&format!(
            "error: A* gives optimal plans only with an admissible heuristic (max, lmcut or blind), not {:?}\n",
            request.heuristic
        ));
        return Ending::Usage;
    }
    if request.lookahead && (request.algorithm != Algorithm::Gbfs || request.heuristic != HeuristicKind::Ff) {
        printed.err.push_str("error: a lookahead applies h_FF's relaxed plans: it needs --search gbfs with ff\n");
        return Ending::Usage;
    }
    let read = pddl_planner::read(&domain_text, &problem_text);
    let domain_file = SourceFile::new(request.domain.display().to_string(), domain_text);
    let problem_file = SourceFile::new(request.problem.display().to_string(), problem_text);
    for (file, d) in &read.diagnostics {
        let source = match file {
            File::Domain => &domain_file,
            File::Problem => &problem_file,
        };
        printed.err.push_str(&source.render(d, false));
    }
    let (Some(domain), Some(problem)) = (read.domain, read.problem) else {
        return Ending::NoPlan;
    };
    let parsed = start.elapsed();
    let (task, grounded) = match ground::ground(&domain, &problem) {
        Ok(t) => t,
        Err(e) => {
            printed.err.push_str(&format!("error: {e}\n"));
            return Ending::NoPlan;
        }
    };
    let ground_time = start.elapsed() - parsed;
    printed.err.push_str(&format!(
        "grounded: {} facts, {} actions ({} atoms reached) in {:.3} s\n",
        task.facts.len(),
        task.operators.len(),
        grounded.reached,
        ground_time.as_secs_f64()
    ));
    let options =
        Options { algorithm: request.algorithm, heuristic: request.heuristic, deadline, lookahead: request.lookahead };
    let searched = match search::search(&task, &options) {
        Ok(s) => s,
        Err(e) => {
            printed.err.push_str(&format!("error: {e}\n"));
            return Ending::Usage;
        }
    };
    let s = searched.stats;
    printed.err.push_str(&format!(
        "search: {} states expanded, {} evaluated, {} generated in {:.3} s\n",
        s.expanded,
        s.evaluated,
        s.generated,
        (start.elapsed() - parsed - ground_time).as_secs_f64()
    ));
    let ending = match searched.outcome {
        Outcome::Plan(ops) => {
            // A lookahead's detours that come back are cut, as the centre cuts them.
            let ops = if request.lookahead { search::without_loops(&task, &ops) } else { ops };
            let text: String = ops.iter().map(|&op| format!("{}\n", task.operator(op).name)).collect();
            let steps = match validate::read_plan(&text) {
                Ok(steps) => steps,
                Err(e) => {
                    printed.err.push_str(&format!("error: the plan found does not read back: {e}\n"));
                    return Ending::NoPlan;
                }
            };
            match validate::validate(&domain, &problem, &steps) {
                Ok(cost) if cost != task.cost(&ops) => {
                    let grounded = task.cost(&ops);
                    printed.err.push_str(&format!(
                        "error: the plan costs {cost} by the domain and problem, {grounded} by the grounded task\n"
                    ));
                    Ending::NoPlan
                }
                Ok(cost) => {
                    printed.out.push_str(&text);
                    printed.out.push_str(&format!("; cost = {cost} ({})\n", cost_kind(&problem)));
                    printed.err.push_str(&format!("plan: {} steps, cost {cost}, valid\n", steps.len()));
                    Ending::Planned
                }
                Err(e) => {
                    printed.err.push_str(&format!("error: the plan found is not valid: {e}\n"));
                    Ending::NoPlan
                }
            }
        }
        Outcome::Unsolvable => {
            printed.err.push_str("no plan: the problem has none\n");
            Ending::NoPlan
        }
        Outcome::OutOfTime => {
            printed.err.push_str("out of time\n");
            Ending::OutOfTime
        }
    };
    printed.err.push_str(&format!("total time: {:.3} s\n", start.elapsed().as_secs_f64()));
    ending
}

fn cost_kind(problem: &pddl_planner::ast::Problem) -> &'static str {
    match problem.minimize_cost {
        true => "general cost",
        false => "unit cost",
    }
}
