//! A grounding shared by variants of one problem: each variant's task finds plans of the same
//! optimal cost as the variant grounded on its own, a variant may leave atoms out, the plans validate against the variant as
//! written and as a variant of the common problem, an atom not grounded for is refused, and one
//! search preparation serves every variant as if each had been prepared alone.

use pddl_planner::ast::{Atom, Literal, Problem};
use pddl_planner::ground::{self, GroundError};
use pddl_planner::search::{search, Algorithm, HeuristicKind, Options, Outcome, Prepared};
use pddl_planner::task::Task;
use pddl_planner::validate::{self, Step};

/// A walker on a grid whose doors (`open`, static) and start (`at`, fluent) vary, with a key
/// to pick up on the way (`key-at` fluent, `has-key` needed at the goal in some variants) and
/// a negative precondition on a static predicate (`not (pit ?y)`).
const DOMAIN: &str = "(define (domain walk)
  (:requirements :strips :typing :negative-preconditions)
  (:types cell)
  (:predicates (at ?x - cell) (link ?x ?y - cell) (open ?x - cell) (pit ?x - cell)
               (key-at ?x - cell) (has-key) (fast))
  (:action step :parameters (?x ?y - cell)
    :precondition (and (at ?x) (link ?x ?y) (open ?x) (not (pit ?y)))
    :effect (and (at ?y) (not (at ?x))))
  (:action jump :parameters (?x ?y - cell)
    :precondition (and (fast) (at ?x) (link ?x ?y))
    :effect (and (at ?y) (not (at ?x))))
  (:action take :parameters (?x - cell)
    :precondition (and (at ?x) (key-at ?x))
    :effect (and (has-key) (not (key-at ?x)))))";

const SIDE: usize = 5;

fn cell(x: usize, y: usize) -> String {
    format!("c{x}-{y}")
}

/// The common part: the cells, their links, a key, a pit; no start, no doors.
fn problem_text() -> String {
    let mut objects = String::new();
    let mut init = String::new();
    for x in 0..SIDE {
        for y in 0..SIDE {
            objects.push_str(&format!(" {}", cell(x, y)));
            for (dx, dy) in [(1, 0), (0, 1), (-1, 0), (0, -1)] {
                let (a, b) = (x as i64 + dx, y as i64 + dy);
                if (0..SIDE as i64).contains(&a) && (0..SIDE as i64).contains(&b) {
                    init.push_str(&format!(" (link {} {})", cell(x, y), cell(a as usize, b as usize)));
                }
            }
        }
    }
    init.push_str(&format!(" (key-at {}) (pit {})", cell(4, 0), cell(2, 2)));
    format!(
        "(define (problem walk-1) (:domain walk) (:objects{objects} - cell) (:init{init}) (:goal (and (at {}))))",
        cell(4, 4)
    )
}

/// A variant: where it starts, which cells are open, whether it is fast, whether the goal also
/// wants the key.
struct Variant {
    start: (usize, usize),
    closed: Vec<(usize, usize)>,
    fast: bool,
    key: bool,
}

impl Variant {
    fn atoms_text(&self) -> String {
        let mut t = format!("(at {})", cell(self.start.0, self.start.1));
        for x in 0..SIDE {
            for y in 0..SIDE {
                if !self.closed.contains(&(x, y)) {
                    t.push_str(&format!(" (open {})", cell(x, y)));
                }
            }
        }
        if self.fast {
            t.push_str(" (fast)");
        }
        t
    }

    fn goal_text(&self) -> String {
        format!("(at {}){}", cell(4, 4), if self.key { " (has-key)" } else { "" })
    }

    /// The variant as a problem of its own.
    fn problem_text(&self) -> String {
        problem_text()
            .replace("(:init", &format!("(:init {}", self.atoms_text()))
            .replace(&format!("(:goal (and (at {})))", cell(4, 4)), &format!("(:goal (and {}))", self.goal_text()))
    }
}

fn variants() -> Vec<Variant> {
    vec![
        Variant { start: (0, 0), closed: vec![], fast: false, key: false },
        Variant { start: (0, 4), closed: vec![(1, 3), (2, 3), (3, 3)], fast: false, key: true },
        Variant { start: (3, 1), closed: vec![(3, 2), (4, 1)], fast: false, key: false },
        // Walled in: no plan unless fast.
        Variant { start: (0, 0), closed: vec![(0, 0)], fast: false, key: false },
        Variant { start: (0, 0), closed: vec![(0, 0)], fast: true, key: true },
        // Beside the pit, which the way must go round.
        Variant { start: (2, 1), closed: vec![], fast: false, key: true },
    ]
}

fn read(problem: &str) -> (pddl_planner::ast::Domain, Problem) {
    let r = pddl_planner::read(DOMAIN, problem);
    assert!(r.diagnostics.iter().all(|(_, d)| !d.is_error()), "{:?}", r.diagnostics);
    (r.domain.unwrap(), r.problem.unwrap())
}

/// The atoms of `(:init ...)` and `(:goal (and ...))` of a problem made of `init` and `goal`.
fn parts(init: &str, goal: &str) -> (Vec<Atom>, Vec<Literal>) {
    let text = problem_text()
        .replace("(:init", &format!("(:init {init}"))
        .replace(&format!("(:goal (and (at {})))", cell(4, 4)), &format!("(:goal (and {goal}))"));
    let (_, p) = read(&text);
    let (_, common) = read(&problem_text());
    // Atoms compare with their spans: compare them as text.
    let common: Vec<String> = common.init.iter().map(Atom::to_string).collect();
    let own = p.init.into_iter().filter(|a| !common.contains(&a.to_string())).collect();
    (own, p.goal)
}

fn optimal(task: &Task) -> Outcome {
    let options =
        Options { algorithm: Algorithm::Astar, heuristic: HeuristicKind::LmCut, deadline: None, lookahead: false };
    search(task, &options).unwrap().outcome
}

fn steps(task: &Task, plan: &[pddl_planner::task::OpId]) -> Vec<Step> {
    let text: Vec<String> = plan.iter().map(|&op| task.operator(op).name.clone()).collect();
    validate::read_plan(&text.join("\n")).unwrap()
}

#[test]
fn each_variant_plans_as_if_grounded_alone() {
    let (domain, common) = read(&problem_text());
    let variants = variants();
    let own: Vec<(Vec<Atom>, Vec<Literal>)> = variants.iter().map(|v| parts(&v.atoms_text(), &v.goal_text())).collect();
    let atoms: Vec<&[Atom]> = own.iter().map(|(a, _)| a.as_slice()).collect();
    let (mut shared, _) = ground::ground_shared(&domain, &common, &atoms).unwrap();
    let validator = validate::Validator::new(&domain, &common);
    let mut solved = 0;
    for (i, (v, (atoms, goal))) in variants.iter().zip(&own).enumerate() {
        let (_, alone_problem) = read(&v.problem_text());
        let (alone, _) = ground::ground(&domain, &alone_problem).unwrap();
        let task = shared.task(atoms, goal).unwrap();
        match (optimal(task), optimal(&alone)) {
            (Outcome::Plan(p), Outcome::Plan(q)) => {
                assert_eq!(task.cost(&p), alone.cost(&q), "variant {i}");
                let plan = steps(task, &p);
                let cost = validate::validate(&domain, &alone_problem, &plan);
                assert_eq!(cost, Ok(alone.cost(&q)), "variant {i}");
                // Checked as a variant of the common problem, the same.
                assert_eq!(validator.validate_variant(atoms, goal, &plan), cost, "variant {i}");
                solved += 1;
            }
            (a, b) => assert_eq!(a, b, "variant {i}"),
        }
    }
    // Every variant but the walled-in slow one has a plan.
    assert_eq!(solved, variants.len() - 1);
}

#[test]
fn an_atom_not_grounded_for_is_refused() {
    let (domain, common) = read(&problem_text());
    let v = &variants()[0];
    let (atoms, goal) = parts(&v.atoms_text(), &v.goal_text());
    let (mut shared, _) = ground::ground_shared(&domain, &common, &[&atoms]).unwrap();
    let (fast, _) = parts("(fast)", &v.goal_text());
    let e = shared.task(&fast, &goal).unwrap_err();
    assert_eq!(e, GroundError::NotGrounded("(fast)".into()));
    // A fluent atom the relaxation never reached from the variants grounded for.
    let (key, _) = parts(&format!("(key-at {})", cell(0, 1)), &v.goal_text());
    assert_eq!(shared.task(&key, &goal).unwrap_err(), GroundError::NotGrounded(format!("(key-at {})", cell(0, 1))));
}

#[test]
fn without_variants_it_is_the_problem_grounded() {
    let (domain, common) = read(&Variant { start: (1, 1), closed: vec![], fast: false, key: true }.problem_text());
    let (alone, _) = ground::ground(&domain, &common).unwrap();
    let (mut shared, _) = ground::ground_shared(&domain, &common, &[]).unwrap();
    let task = shared.task(&[], &common.goal).unwrap();
    assert_eq!(task, &alone);
}

#[test]
fn one_preparation_serves_every_variant() {
    let (domain, common) = read(&problem_text());
    let variants = variants();
    let own: Vec<(Vec<Atom>, Vec<Literal>)> = variants.iter().map(|v| parts(&v.atoms_text(), &v.goal_text())).collect();
    let atoms: Vec<&[Atom]> = own.iter().map(|(a, _)| a.as_slice()).collect();
    let (mut shared, _) = ground::ground_shared(&domain, &common, &atoms).unwrap();
    let searches = [
        (Algorithm::Gbfs, HeuristicKind::Ff, false),
        (Algorithm::Gbfs, HeuristicKind::Ff, true),
        (Algorithm::Gbfs, HeuristicKind::Add, false),
        (Algorithm::Astar, HeuristicKind::Max, false),
        (Algorithm::Astar, HeuristicKind::LmCut, false),
        (Algorithm::Astar, HeuristicKind::Blind, false),
    ];
    for (algorithm, heuristic, lookahead) in searches {
        let options = Options { algorithm, heuristic, deadline: None, lookahead };
        let mut prepared = Prepared::new(shared.current()).unwrap();
        // Twice round, so that each variant follows another's goal.
        for (i, (atoms, goal)) in own.iter().chain(&own).enumerate() {
            let task = shared.task(atoms, goal).unwrap();
            let alone = search(task, &options).unwrap();
            assert_eq!(prepared.search(task, &options).unwrap(), alone, "{options:?}, variant {i}");
        }
    }
    // A goal that cannot hold adds a fact to the task, and the preparation follows.
    let v = &own[0];
    let impossible = parts("", &format!("(at {}) (fast)", cell(4, 4))).1;
    let mut prepared = Prepared::new(shared.task(&v.0, &v.1).unwrap()).unwrap();
    let options = Options::new(Algorithm::Gbfs, HeuristicKind::Ff);
    let task = shared.task(&v.0, &impossible).unwrap();
    assert_eq!(prepared.search(task, &options).unwrap().outcome, Outcome::Unsolvable);
    let task = shared.task(&v.0, &v.1).unwrap();
    assert_eq!(prepared.search(task, &options).unwrap(), search(task, &options).unwrap());
}

/// The walker's domain with a move that needs no door but may not enter where a key lies (a
/// negative precondition on a fluent atom), for the extension tests.
fn sneaking_domain() -> String {
    DOMAIN.strip_suffix(')').expect("the domain ends its define").to_string()
        + "
  (:action sneak :parameters (?x ?y - cell)
    :precondition (and (at ?x) (link ?x ?y) (not (key-at ?y)))
    :effect (and (at ?y) (not (at ?x)))))"
}

/// A square world of `side` cells a side: its links, doors open but for `closed`, keys and
/// pits; as the common part of a problem whose goal is the far corner.
fn world(side: usize, closed: &[(usize, usize)], keys: &[(usize, usize)], pits: &[(usize, usize)]) -> String {
    let mut objects = String::new();
    let mut init = String::new();
    for x in 0..side {
        for y in 0..side {
            objects.push_str(&format!(" {}", cell(x, y)));
            if !closed.contains(&(x, y)) {
                init.push_str(&format!(" (open {})", cell(x, y)));
            }
            for (dx, dy) in [(1, 0), (0, 1), (-1, 0), (0, -1)] {
                let (a, b) = (x as i64 + dx, y as i64 + dy);
                if (0..side as i64).contains(&a) && (0..side as i64).contains(&b) {
                    init.push_str(&format!(" (link {} {})", cell(x, y), cell(a as usize, b as usize)));
                }
            }
        }
    }
    for &(x, y) in keys {
        init.push_str(&format!(" (key-at {})", cell(x, y)));
    }
    for &(x, y) in pits {
        init.push_str(&format!(" (pit {})", cell(x, y)));
    }
    let corner = cell(side - 1, side - 1);
    format!(
        "(define (problem walk-1) (:domain walk) (:objects{objects} - cell) (:init{init}) (:goal (and (at {corner}))))"
    )
}

/// A walker's own part in a world: where it starts, whether it is fast, whether the goal
/// wants the key; its atoms, its goal, and the world with them as one problem.
struct Walker {
    start: (usize, usize),
    fast: bool,
    key: bool,
}

impl Walker {
    fn parts(&self, domain: &str, world: &str, side: usize) -> (Vec<Atom>, Vec<Literal>, Problem) {
        let mut atoms = format!("(at {})", cell(self.start.0, self.start.1));
        if self.fast {
            atoms.push_str(" (fast)");
        }
        let corner = cell(side - 1, side - 1);
        let goal = format!("(at {corner}){}", if self.key { " (has-key)" } else { "" });
        let alone = world
            .replace("(:init", &format!("(:init {atoms}"))
            .replace(&format!("(:goal (and (at {corner})))"), &format!("(:goal (and {goal}))"));
        let (_, alone) = read_with(domain, &alone);
        let own = alone.init[..if self.fast { 2 } else { 1 }].to_vec();
        (own, alone.goal.clone(), alone)
    }
}

fn read_with(domain: &str, problem: &str) -> (pddl_planner::ast::Domain, Problem) {
    let r = pddl_planner::read(domain, problem);
    assert!(r.diagnostics.iter().all(|(_, d)| !d.is_error()), "{:?}", r.diagnostics);
    (r.domain.unwrap(), r.problem.unwrap())
}

fn walkers() -> Vec<Walker> {
    vec![
        Walker { start: (0, 0), fast: false, key: false },
        Walker { start: (0, 1), fast: false, key: true },
        Walker { start: (2, 0), fast: true, key: true },
    ]
}

/// Each operator of `fresh` is in `extended` by name, with the same preconditions and adds
/// and, of negative preconditions and deletes, at least the same: the others only atoms that
/// `fresh` never reached. Facts compare by name, as the tasks number them differently.
fn assert_covers(extended: &Task, fresh: &Task) {
    let names = |t: &Task, fs: &[pddl_planner::task::FactId]| -> Vec<String> {
        let mut v: Vec<String> = fs.iter().map(|f| t.facts[f.index()].clone()).collect();
        v.sort();
        v
    };
    let by_name: std::collections::HashMap<&str, &pddl_planner::task::Operator> =
        extended.operators.iter().map(|o| (o.name.as_str(), o)).collect();
    let reached: std::collections::HashSet<&String> = fresh.facts.iter().collect();
    for o in &fresh.operators {
        let e = by_name.get(o.name.as_str()).unwrap_or_else(|| panic!("{} is missing", o.name));
        assert_eq!(names(extended, &e.pre), names(fresh, &o.pre), "{}", o.name);
        assert_eq!(names(extended, &e.add), names(fresh, &o.add), "{}", o.name);
        for (ours, theirs) in [(&e.pre_false, &o.pre_false), (&e.del, &o.del)] {
            let (ours, theirs) = (names(extended, ours), names(fresh, theirs));
            for f in &theirs {
                assert!(ours.contains(f), "{}: {f} is missing", o.name);
            }
            for f in ours.iter().filter(|f| !theirs.contains(f)) {
                assert!(!reached.contains(f), "{}: {f} is extra, and reachable", o.name);
            }
        }
    }
    assert_eq!(names(extended, &extended.init), names(fresh, &fresh.init));
}

/// `problem`'s objects and initial atoms that `base` does not have, compared as text.
fn additions(base: &Problem, problem: &Problem) -> (Vec<pddl_planner::ast::Typed>, Vec<Atom>) {
    let objects: Vec<&str> = base.objects.iter().map(|o| o.name.text.as_str()).collect();
    let init: std::collections::HashSet<String> = base.init.iter().map(Atom::to_string).collect();
    (
        problem.objects.iter().filter(|o| !objects.contains(&o.name.text.as_str())).cloned().collect(),
        problem.init.iter().filter(|a| !init.contains(&a.to_string())).cloned().collect(),
    )
}

/// The part of the walkers' worlds that stays: the cells of a side of 4, their links, a pit.
fn unchanging() -> String {
    let full = world(4, &[], &[], &[(2, 2)]);
    let opens: Vec<String> = (0..4).flat_map(|x| (0..4).map(move |y| format!(" (open {})", cell(x, y)))).collect();
    opens.iter().fold(full, |text, open| text.replacen(open, "", 1))
}

/// Each walker's task in the extended grounding covers its task in the fresh one (see
/// [`assert_covers`]), its A* plan costs what the walker's problem alone costs, and the plan
/// validates against that problem and through `validator`.
fn assert_plans_as_if_fresh(
    domain: &pddl_planner::ast::Domain,
    extended: &mut ground::Shared,
    fresh: &mut ground::Shared,
    walkers: &[(Vec<Atom>, Vec<Literal>, Problem)],
    validator: &validate::Validator,
) {
    for (i, (atoms, goal, alone_problem)) in walkers.iter().enumerate() {
        let (alone, _) = ground::ground(domain, alone_problem).unwrap();
        assert_covers(extended.task(atoms, goal).unwrap(), fresh.task(atoms, goal).unwrap());
        let task = extended.task(atoms, goal).unwrap();
        match (optimal(task), optimal(&alone)) {
            (Outcome::Plan(p), Outcome::Plan(q)) => {
                assert_eq!(task.cost(&p), alone.cost(&q), "walker {i}");
                let plan = steps(task, &p);
                assert_eq!(validate::validate(domain, alone_problem, &plan), Ok(alone.cost(&q)), "walker {i}");
                assert_eq!(validator.validate_variant(atoms, goal, &plan), Ok(alone.cost(&q)), "walker {i}");
            }
            (a, b) => panic!("walker {i}: {a:?} against {b:?}"),
        }
    }
}

#[test]
fn a_grounding_extended_to_a_larger_world_plans_as_if_grounded_afresh() {
    let domain_text = sneaking_domain();
    let (domain, base) = read_with(&domain_text, &unchanging());
    let before = world(4, &[(1, 1)], &[(3, 0)], &[(2, 2)]);
    // More cells, another key (which old moves may no longer sneak onto), and a door that
    // was open now closed.
    let after = world(5, &[(2, 1)], &[(3, 0), (0, 3)], &[(2, 2)]);
    let (_, first) = read_with(&domain_text, &before);
    let (_, second) = read_with(&domain_text, &after);
    let first_parts: Vec<_> = walkers().iter().map(|w| w.parts(&domain_text, &before, 4)).collect();
    let atoms: Vec<&[Atom]> = first_parts.iter().map(|(a, _, _)| a.as_slice()).collect();
    let (objects, init) = additions(&base, &first);
    let (mut shared, _) = ground::ground_shared_keeping(&domain, &base, &[], &["open"]).unwrap();
    shared.extend_with(&domain, &objects, &init, &[], &atoms).unwrap();
    // Without the doors kept as facts, the closed door is refused.
    let (mut strict, _) = ground::ground_shared(&domain, &base, &[]).unwrap();
    strict.extend_with(&domain, &objects, &init, &[], &atoms).unwrap();
    let second_parts: Vec<_> = walkers().iter().map(|w| w.parts(&domain_text, &after, 5)).collect();
    let atoms: Vec<&[Atom]> = second_parts.iter().map(|(a, _, _)| a.as_slice()).collect();
    let (objects, init) = additions(&base, &second);
    assert_eq!(
        strict.extend_with(&domain, &objects, &init, &[], &atoms).unwrap_err(),
        GroundError::NotExtensible(format!("the static atom (open {}) no longer holds", cell(2, 1)))
    );
    shared.extend_with(&domain, &objects, &init, &[], &atoms).unwrap();
    let (mut fresh, _) = ground::ground_shared_keeping(&domain, &second, &atoms, &["open"]).unwrap();
    let read = validate::ReadProblem::new(&domain, &base);
    let validator = validate::Validator::over(&domain, &read).with_additions(&objects, &init, &[]);
    assert_plans_as_if_fresh(&domain, &mut shared, &mut fresh, &second_parts, &validator);
}

#[test]
fn a_grounding_is_not_extended_where_it_would_be_wrong_and_stays_as_it_was() {
    let domain_text = sneaking_domain();
    let (domain, base) = read_with(&domain_text, &unchanging());
    let before = world(5, &[], &[(3, 0)], &[(2, 2)]);
    let (_, first) = read_with(&domain_text, &before);
    let parts: Vec<_> = walkers().iter().map(|w| w.parts(&domain_text, &before, 5)).collect();
    let atoms: Vec<&[Atom]> = parts.iter().map(|(a, _, _)| a.as_slice()).collect();
    let (mut shared, _) = ground::ground_shared_keeping(&domain, &base, &[], &["open"]).unwrap();
    let (objects, init) = additions(&base, &first);
    shared.extend_with(&domain, &objects, &init, &[], &atoms).unwrap();
    let task = shared.task(&parts[1].0, &parts[1].1).unwrap().clone();
    let refused = [
        // The added cells' links gone.
        (
            world(4, &[], &[(3, 0)], &[(2, 2)]),
            format!("the static atom (link {} {}) no longer holds", cell(0, 3), cell(0, 4)),
        ),
        // A new static atom that a precondition negates: moves onto it were grounded.
        (
            world(5, &[], &[(3, 0)], &[(2, 2), (1, 2)]),
            format!("the new static atom (pit {}) is on a predicate an action's precondition negates", cell(1, 2)),
        ),
    ];
    for (text, why) in refused {
        let (_, problem) = read_with(&domain_text, &text);
        let (objects, init) = additions(&base, &problem);
        let refused = shared.extend_with(&domain, &objects, &init, &[], &atoms).unwrap_err();
        assert_eq!(refused, GroundError::NotExtensible(why));
        assert_eq!(shared.task(&parts[1].0, &parts[1].1).unwrap(), &task);
    }
    // The same additions again change nothing.
    shared.extend_with(&domain, &objects, &init, &[], &atoms).unwrap();
    assert_eq!(shared.task(&parts[1].0, &parts[1].1).unwrap(), &task);
}

#[test]
fn a_problem_grown_and_with_facts_left_out_plans_as_if_grounded_afresh() {
    let domain_text = sneaking_domain();
    // Every door open in the problem; the closed ones are left out.
    let (domain, base) = read_with(&domain_text, &world(4, &[], &[], &[(2, 2)]));
    let (mut shared, _) = ground::ground_shared_keeping(&domain, &base, &[], &["open"]).unwrap();
    let mut read = validate::ReadProblem::new(&domain, &base);
    let atom = |text: &str| {
        read_with(&domain_text, &world(4, &[], &[], &[]).replace("(:init", &format!("(:init {text}"))).1.init[0].clone()
    };
    let before = world(4, &[(1, 1)], &[(3, 0)], &[(2, 2)]);
    let parts: Vec<_> = walkers().iter().map(|w| w.parts(&domain_text, &before, 4)).collect();
    let atoms: Vec<&[Atom]> = parts.iter().map(|(a, _, _)| a.as_slice()).collect();
    let closed = [atom(&format!("(open {})", cell(1, 1)))];
    shared.extend_with(&domain, &[], &[atom(&format!("(key-at {})", cell(3, 0)))], &closed, &atoms).unwrap();
    // A static atom cannot be left out.
    let link = atom(&format!("(link {} {})", cell(0, 0), cell(0, 1)));
    assert_eq!(
        shared.extend_with(&domain, &[], &[], &[link], &atoms).unwrap_err(),
        GroundError::NotExtensible(format!(
            "the atom (link {} {}) left out is not a fact of the problem",
            cell(0, 0),
            cell(0, 1)
        ))
    );
    // The world grows for good, another door closes and the first opens, another key lies.
    let after = world(5, &[(2, 1)], &[(3, 0), (0, 3)], &[(2, 2)]);
    let (_, second) = read_with(&domain_text, &after);
    let (_, grown) = read_with(&domain_text, &world(5, &[], &[], &[(2, 2)]));
    let (objects, init) = additions(&base, &grown);
    shared.add_to_problem(&domain, &objects, &init).unwrap();
    read.add(&objects, &init);
    let parts: Vec<_> = walkers().iter().map(|w| w.parts(&domain_text, &after, 5)).collect();
    let atoms: Vec<&[Atom]> = parts.iter().map(|(a, _, _)| a.as_slice()).collect();
    let keys = [atom(&format!("(key-at {})", cell(3, 0))), atom(&format!("(key-at {})", cell(0, 3)))];
    let closed = [atom(&format!("(open {})", cell(2, 1)))];
    shared.extend_with(&domain, &[], &keys, &closed, &atoms).unwrap();
    let (mut fresh, _) = ground::ground_shared_keeping(&domain, &second, &atoms, &["open"]).unwrap();
    let validator = validate::Validator::over(&domain, &read).with_additions(&[], &keys, &closed);
    assert_plans_as_if_fresh(&domain, &mut shared, &mut fresh, &parts, &validator);
    // The validator holds the closed door closed: no step leaves it.
    let out = validate::read_plan(&format!("(step {} {})", cell(2, 1), cell(3, 1))).unwrap();
    let start = [atom(&format!("(at {})", cell(2, 1)))];
    let there = [Literal::Holds(atom(&format!("(at {})", cell(3, 1))))];
    assert!(matches!(validator.validate_variant(&start, &there, &out), Err(validate::Invalid::Step { index: 0, .. })));
    let open = validate::Validator::over(&domain, &read).with_additions(&[], &keys, &[]);
    assert_eq!(open.validate_variant(&start, &there, &out), Ok(1));
    // A door both added and left out is closed, to the grounding as to the validator.
    let both: Vec<Atom> = keys.iter().cloned().chain(closed.iter().cloned()).collect();
    shared.extend_with(&domain, &[], &both, &closed, &atoms).unwrap();
    let validator = validate::Validator::over(&domain, &read).with_additions(&[], &both, &closed);
    assert_plans_as_if_fresh(&domain, &mut shared, &mut fresh, &parts, &validator);
}

#[test]
fn a_variant_leaving_out_atoms_plans_without_them_and_refuses_a_static_one() {
    let (domain, common) = read(&problem_text());
    let v = &variants()[0];
    let (atoms, goal) = parts(&v.atoms_text(), &v.goal_text());
    let (mut shared, _) = ground::ground_shared(&domain, &common, &[&atoms]).unwrap();
    let task = shared.task(&atoms, &goal).unwrap();
    let Outcome::Plan(first) = optimal(task) else { panic!("variant 0 has a plan") };
    let first = steps(task, &first);
    // The cells the first way passes through, but its start: none may be left on the second.
    let passed: Vec<String> = first.iter().skip(1).map(|s| s.args[0].clone()).collect();
    assert!(!passed.is_empty());
    let left_out: Vec<Atom> =
        parts(&passed.iter().map(|c| format!("(open {c})")).collect::<String>(), &v.goal_text()).0;
    let task = shared.task_leaving_out(&atoms, &left_out, &goal).unwrap();
    let Outcome::Plan(second) = optimal(task) else { panic!("a way round the first one") };
    let second = steps(task, &second);
    for s in &second {
        assert!(!passed.contains(&s.args[0]), "{} leaves a cell the first way passed: {second:?}", s.args[0]);
    }
    // It is a plan of the variant as it stands, with nothing left out.
    let validator = validate::Validator::new(&domain, &common);
    assert_eq!(validator.validate_variant(&atoms, &goal, &second), Ok(second.len() as u64));
    // The task as it was, once asked for again without leaving anything out.
    let again = shared.task(&atoms, &goal).unwrap();
    assert!(matches!(optimal(again), Outcome::Plan(p) if p.len() == first.len()));
    // A link is static: grounded away, it cannot be left out.
    let link = common.init.iter().find(|a| a.predicate.text == "link").unwrap().clone();
    let e = shared.task_leaving_out(&atoms, std::slice::from_ref(&link), &goal).unwrap_err();
    assert_eq!(e, GroundError::NotLeftOut(link.to_string()));
}
