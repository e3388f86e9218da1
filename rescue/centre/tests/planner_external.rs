//! External planners (`--planner CMD`): pyperplan, installed by `.ci/run`, solves the emitted
//! problems of every goal kind on the test city and on the Kobe preset, its plans are valid for
//! the problems, and carried out in the simulator they achieve the goals with no command
//! refused. A planner that cannot be run, prints garbage, fails, gives no plan or takes too
//! long gives a clear error, never a panic; the plan formats of other planners are read too.

mod planner_support;

use planner_support::*;
use rescue_centre::goal::Goal;
use rescue_centre::plan::external::{self, External};
use rescue_centre::plan::pddl;
use rescue_centre::plan::{self, PlanError, PlanStep, Planner};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn with(command: &str, dir: &Path) -> Planner {
    Planner::External(External { command: command.into(), dir: dir.into(), timeout: Duration::from_secs(60) })
}

/// Expands with pyperplan, checks the plan against the built-in one's problem, executes it.
fn pyperplan_achieves(pyperplan: &Path, goals: Vec<(rescue_world::sim::Simulation, u32, Goal, &str)>) {
    let dir = tempfile::tempdir().unwrap();
    let planner = with(&pyperplan.display().to_string(), dir.path());
    for (mut sim, agent, goal, what) in goals {
        let centre = omniscient(sim.city(), sim.world());
        let start = Instant::now();
        let ex = plan::expand(sim.city(), &centre, agent, &goal, &planner).unwrap_or_else(|e| panic!("{what}: {e}"));
        let took = start.elapsed();
        // `expand` validated it already; so does this, independently of the planner's run.
        plan::validate(&pddl::domain(), &ex.problem, &ex.plan).unwrap();
        let built_in = plan::plan(sim.city(), &centre, agent, &goal).unwrap();
        assert!(ex.plan.len() <= built_in.len(), "{what}: pyperplan's plan is longer than the built-in one");
        let areas = ex.problem.objects.iter().filter(|o| o.ty == "road" || o.ty == "building").count();
        eprintln!(
            "{what}: pyperplan {:.0} ms, {areas} areas, {} init facts, plan of {} steps (built-in {})",
            took.as_secs_f64() * 1e3,
            ex.problem.init.len(),
            ex.plan.len(),
            built_in.len()
        );
        execute_ok(&mut sim, agent, &goal, &ex.plan, what);
    }
}

#[test]
fn pyperplan_solves_every_goal_kind_on_the_test_city() {
    let Some(pyperplan) = pyperplan() else { return };
    pyperplan_achieves(&pyperplan, test_city_goals());
}

#[test]
fn pyperplan_gives_the_empty_plan_when_the_goal_holds() {
    let Some(pyperplan) = pyperplan() else { return };
    let dir = tempfile::tempdir().unwrap();
    let sim = situation();
    let centre = omniscient(sim.city(), sim.world());
    for (agent, goal) in already_holding(sim.city()) {
        let planner = with(&pyperplan.display().to_string(), dir.path());
        let ex = plan::expand(sim.city(), &centre, agent, &goal, &planner).unwrap_or_else(|e| panic!("{goal:?}: {e}"));
        assert_eq!(ex.plan, [], "{goal:?}");
    }
}

#[test]
fn pyperplan_solves_every_goal_kind_on_kobe() {
    let Some(pyperplan) = pyperplan() else { return };
    pyperplan_achieves(&pyperplan, kobe_goals(&Kobe::new()));
}

/// From what the centre was told over the radio: pyperplan solves the problems of the goals it
/// suggests, as well as the built-in planner does (plans as short or shorter).
#[test]
fn pyperplan_solves_problems_of_reported_knowledge() {
    let Some(pyperplan) = pyperplan() else { return };
    let dir = tempfile::tempdir().unwrap();
    let planner = with(&pyperplan.display().to_string(), dir.path());
    let (sim, centre) = reported(12);
    let city = sim.city();
    let mut solved = 0;
    // One goal in seven keeps the test short (clears and scouts: see the built-in test).
    for (agent, goal) in known_goals(&centre).into_iter().step_by(7) {
        let Ok(built_in) = plan::plan(city, &centre, agent, &goal) else { continue };
        let ex = plan::expand(city, &centre, agent, &goal, &planner).unwrap_or_else(|e| panic!("{goal:?}: {e}"));
        assert!(ex.plan.len() <= built_in.len(), "{goal:?}");
        solved += 1;
    }
    assert!(solved >= 3, "{solved} solved");
}

/// The files of a small problem, for the planners below.
fn files(dir: &Path) -> (PathBuf, PathBuf) {
    let sim = situation();
    let centre = omniscient(sim.city(), sim.world());
    pddl::write_for(sim.city(), &centre, 984, &Goal::Rescue { human: 977, deliver: false }, dir).unwrap()
}

/// An executable shell script in `dir`.
fn script(dir: &Path, name: &str, body: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, format!("#!/bin/sh\n{body}\n")).unwrap();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    path.display().to_string()
}

fn run(command: &str, dir: &Path) -> Result<Vec<PlanStep>, PlanError> {
    let (d, p) = files(dir);
    external::plan(command, &d, &p, Duration::from_secs(20))
}

#[cfg(unix)]
#[test]
fn bad_planners_give_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let err = |command: &str| run(command, d).unwrap_err().to_string();
    assert_eq!(err("  "), "the planner command is empty");
    let missing = d.join("no-such-planner").display().to_string();
    assert_eq!(err(&missing), format!("cannot run the planner `{missing}`: No such file or directory (os error 2)"));
    let failing = script(d, "failing", "echo 'parse error in domain' >&2; exit 3");
    assert_eq!(
        err(&failing),
        format!("the planner `{failing}` failed (exit status: 3); it said:\nparse error in domain")
    );
    let silent = script(d, "silent", "echo 'No solution could be found' >&2");
    assert_eq!(err(&silent), format!("the planner `{silent}` gave no plan: none on its output and no plan file; it said:\nNo solution could be found"));
    let garbage = script(d, "garbage", "echo 'hello'; echo '((( x'");
    assert_eq!(
        err(&garbage),
        format!("the planner `{garbage}` wrote a malformed plan step (its output, line 2): \"((( x\"")
    );
    let bad_file = script(d, "bad-file", "printf '(move a b c)\\nmove a b c\\n' > \"$2.soln\"");
    let soln = d.join("problem.pddl.soln").display().to_string();
    assert_eq!(
        err(&bad_file),
        format!("the planner `{bad_file}` wrote a malformed plan step ({soln}, line 2): \"move a b c\"")
    );
    // Steps that parse but are no plan of the problem: `expand` rejects them.
    let nonsense = script(d, "nonsense", "echo '(fly ambulance984 road976)'");
    let sim = situation();
    let centre = omniscient(sim.city(), sim.world());
    let goal = Goal::Rescue { human: 977, deliver: false };
    let e = plan::expand(sim.city(), &centre, 984, &goal, &with(&nonsense, &d.join("x"))).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "the plan of `{nonsense}` is not valid: step 0 (fly ambulance984 road976): the domain has no action fly"
        )
    );
    let short = script(d, "short", "echo '(move ambulance984 road976 road274)'");
    let e = plan::expand(sim.city(), &centre, 984, &goal, &with(&short, &d.join("y"))).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!("the plan of `{short}` is not valid: after the plan: the goal (unburied civilian977) does not hold")
    );
}

#[cfg(unix)]
#[test]
fn a_planner_that_takes_too_long_is_stopped() {
    let dir = tempfile::tempdir().unwrap();
    let (d, p) = files(dir.path());
    // The script's child holds the pipes too: it must be stopped with it.
    let slow = script(dir.path(), "slow", "sleep 30 & sleep 30; echo '(move a b c)'");
    let start = Instant::now();
    let e = external::plan(&slow, &d, &p, Duration::from_millis(300)).unwrap_err();
    let took = start.elapsed();
    assert_eq!(e, PlanError::Timeout { command: slow.clone(), seconds: 0.3 });
    assert_eq!(e.to_string(), format!("the planner `{slow}` gave no plan within 0.3 s and was stopped"));
    assert!(took < Duration::from_secs(5), "took {took:?}");
}

#[cfg(unix)]
#[test]
fn plans_are_read_from_the_output_or_the_planners_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let plan = "(move ambulance984 road976 road274)\n(move ambulance984 road274 road279)";
    let expected: Vec<PlanStep> = plan.lines().map(|l| PlanStep::parse(l).unwrap()).collect();
    // On the output, among chatter, numbered or with costs, in capitals.
    let chatty = script(d, "chatty", "echo 'Plan found:'; echo '0: (MOVE ambulance984 road976 road274) [1]'; echo '1: (move ambulance984 road274 road279)'; echo '; cost = 2'");
    assert_eq!(run(&chatty, d), Ok(expected.clone()));
    // pyperplan's `<problem>.soln`, with arguments passed before the files.
    let soln = script(
        d,
        "soln",
        &format!("[ \"$1\" = -s ] || exit 9; printf '{}\\n' > \"$4.soln\"", plan.replace('\n', "\\n")),
    );
    assert_eq!(run(&format!("{soln} -s bfs"), d), Ok(expected.clone()));
    // A stale `.soln` is never read: a planner that writes none gives no plan.
    std::fs::write(d.join("problem.pddl.soln"), plan).unwrap();
    let silent = script(d, "silent", "true");
    assert!(matches!(run(&silent, d), Err(PlanError::NoPlan { .. })));
    // Fast Downward's `sas_plan` in the working directory (the problem's), with its comment.
    let sas =
        script(d, "sas", &format!("printf '{}\\n; cost = 2 (unit cost)\\n' > sas_plan", plan.replace('\n', "\\n")));
    assert_eq!(run(&sas, d), Ok(expected));
    // An empty plan file is the empty plan (the goal holds already).
    let empty = script(d, "empty", ": > \"$2.soln\"");
    assert_eq!(run(&empty, d), Ok(vec![]));
}

#[test]
fn plan_text_is_parsed_strictly_in_files() {
    let text = "; a comment\n\n(move a b c)\n  2: (look a b c) [1] ; seen\n";
    let steps = external::parse(text, true).unwrap();
    assert_eq!(steps.iter().map(|s| s.to_string()).collect::<Vec<_>>(), ["(move a b c)", "(look a b c)"]);
    assert_eq!(external::parse("(move a b c)\nsolved!\n", true), Err((2, "solved!".into())));
    assert_eq!(external::parse("solved!\n(move a b c)\n", false).unwrap().len(), 1);
    assert_eq!(external::parse("(move a (b) c)\n", false), Err((1, "(move a (b) c)".into())));
}
