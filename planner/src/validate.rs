//! A plan checked against the domain and problem as written, not against the grounded task, so
//! that it checks grounding and search rather than repeating them: from the initial state each
//! step names an action of the domain with objects of the right types, its preconditions hold
//! (negative ones and equalities included), its effects apply (deletes, then adds) and it costs
//! what the metric says; at the end the goal holds.

use crate::ast::{Atom, Cost, Domain, Literal, Problem, Term, Typed};
use rustc_hash::{FxHashMap as HashMap, FxHashSet as HashSet};
use std::borrow::Cow;
use std::fmt;

/// A step of a plan as text: `(action arg ...)`, in lower case.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Step {
    pub action: String,
    pub args: Vec<String>,
    /// The line of the plan's text it was on, 1-based.
    pub line: usize,
}

impl fmt::Display for Step {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({}", self.action)?;
        for a in &self.args {
            write!(f, " {a}")?;
        }
        write!(f, ")")
    }
}

/// Why a plan is not a plan of the problem.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum Invalid {
    #[error("line {line}: `{text}` is not a step `(action arg ...)`")]
    Malformed { line: usize, text: String },
    #[error("step {index} (line {}): {step}: {reason}", step.line)]
    Step { index: usize, step: Step, reason: String },
    #[error("after the last step the goal does not hold: {0}")]
    GoalUnmet(String),
}

/// The steps of a plan in the IPC form: one `(action args)` a line, `;` comments.
pub fn read_plan(text: &str) -> Result<Vec<Step>, Invalid> {
    let mut steps = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.split(';').next().unwrap_or_default().trim();
        if line.is_empty() {
            continue;
        }
        let malformed = || Invalid::Malformed { line: i + 1, text: raw.trim().to_string() };
        let inner = line.strip_prefix('(').and_then(|l| l.strip_suffix(')')).ok_or_else(malformed)?;
        // One step a line, of names only.
        if inner.contains(['(', ')']) {
            return Err(malformed());
        }
        let mut words = inner.split_whitespace().map(str::to_lowercase);
        let action = words.next().ok_or_else(malformed)?;
        steps.push(Step { action, args: words.collect(), line: i + 1 });
    }
    Ok(steps)
}

type Ground = (String, Vec<String>);

/// Checks `plan`; gives its cost (the sum of its actions' costs, or its length without a
/// cost metric).
pub fn validate(domain: &Domain, problem: &Problem, plan: &[Step]) -> Result<u64, Invalid> {
    Validator::new(domain, problem).validate_variant(&[], &problem.goal, plan)
}

/// A problem made ready for checking many plans, each of a variant of it whose initial state
/// adds atoms of its own and whose goal is its own (as [`crate::ground::ground_shared`] plans
/// them): the problem's initial state is read once ([`ReadProblem`], which validators may
/// share). Objects and atoms added for a while ([`Validator::with_additions`], as
/// [`crate::ground::Shared::extend_with`] grounds them) are read once too.
pub struct Validator<'a> {
    domain: &'a Domain,
    problem: Cow<'a, ReadProblem>,
    added: Option<Layer>,
    /// The problem's atoms left out of the initial state.
    left_out: HashSet<Ground>,
}

/// A problem's objects, initial atoms, numeric values and metric, read for validation.
#[derive(Debug, Clone)]
pub struct ReadProblem {
    minimize_cost: bool,
    values: HashMap<Ground, u64>,
    layer: Layer,
}

impl ReadProblem {
    pub fn new(domain: &Domain, problem: &Problem) -> ReadProblem {
        ReadProblem {
            minimize_cost: problem.minimize_cost,
            values: problem.assignments.iter().map(|a| (ground(&a.function), a.value)).collect(),
            layer: Layer::new(problem.all_objects(domain), &problem.init),
        }
    }

    /// Adds `objects` and `init` to the problem, as [`crate::ground::Shared::add_to_problem`].
    pub fn add(&mut self, objects: &[Typed], init: &[Atom]) {
        self.layer.types.extend(objects.iter().map(|o| (o.name.text.clone(), o.ty.text.clone())));
        self.layer.init.extend(init.iter().map(ground));
    }
}

/// Objects with their types, and initial atoms.
#[derive(Debug, Clone)]
struct Layer {
    types: HashMap<String, String>,
    init: HashSet<Ground>,
}

impl Layer {
    fn new<'t>(objects: impl Iterator<Item = &'t Typed>, init: &[Atom]) -> Layer {
        Layer {
            types: objects.map(|o| (o.name.text.clone(), o.ty.text.clone())).collect(),
            init: init.iter().map(ground).collect(),
        }
    }
}

/// A state as changes to the problem's initial one.
struct Overlay<'v> {
    base: &'v [&'v Layer],
    /// The base's atoms left out of it, whichever layer has them.
    left_out: &'v HashSet<Ground>,
    added: HashSet<Ground>,
    removed: HashSet<Ground>,
}

impl Overlay<'_> {
    fn contains(&self, g: &Ground) -> bool {
        if self.added.contains(g) {
            return true;
        }
        self.base.iter().any(|l| l.init.contains(g)) && !self.left_out.contains(g) && !self.removed.contains(g)
    }

    fn insert(&mut self, g: Ground) {
        self.removed.remove(&g);
        self.added.insert(g);
    }

    fn remove(&mut self, g: Ground) {
        self.added.remove(&g);
        self.removed.insert(g);
    }
}

impl<'a> Validator<'a> {
    pub fn new(domain: &'a Domain, problem: &Problem) -> Validator<'a> {
        Validator {
            domain,
            problem: Cow::Owned(ReadProblem::new(domain, problem)),
            added: None,
            left_out: HashSet::default(),
        }
    }

    /// A validator of a problem read already, of `domain`.
    pub fn over(domain: &'a Domain, problem: &'a ReadProblem) -> Validator<'a> {
        Validator { domain, problem: Cow::Borrowed(problem), added: None, left_out: HashSet::default() }
    }

    /// The problem with `objects` and `init` added and the atoms `without` left out (in place
    /// of any added and left out before), read once for the plans checked after.
    pub fn with_additions(mut self, objects: &[Typed], init: &[Atom], without: &[Atom]) -> Validator<'a> {
        self.added = Some(Layer::new(objects.iter(), init));
        self.left_out = without.iter().map(ground).collect();
        self
    }

    /// Checks `plan` from the problem's initial state with `extra` added, to `goal`; gives its
    /// cost.
    pub fn validate_variant(&self, extra: &[Atom], goal: &[Literal], plan: &[Step]) -> Result<u64, Invalid> {
        let layers: Vec<&Layer> = std::iter::once(&self.problem.layer).chain(&self.added).collect();
        self.check(&layers, extra, goal, plan)
    }

    fn check(&self, layers: &[&Layer], extra: &[Atom], goal: &[Literal], plan: &[Step]) -> Result<u64, Invalid> {
        let (domain, problem) = (self.domain, &self.problem);
        let mut state = Overlay {
            base: layers,
            left_out: &self.left_out,
            added: extra.iter().map(ground).collect(),
            removed: HashSet::default(),
        };
        let mut cost = 0;
        for (index, step) in plan.iter().enumerate() {
            let fail = |reason: String| Invalid::Step { index, step: step.clone(), reason };
            let action = domain.action(&step.action).ok_or_else(|| fail("the domain has no such action".into()))?;
            if action.params.len() != step.args.len() {
                return Err(fail(format!("the action takes {} arguments", action.params.len())));
            }
            let mut binding: HashMap<&str, &str> = HashMap::default();
            for (p, a) in action.params.iter().zip(&step.args) {
                let ty = layers
                    .iter()
                    .find_map(|l| l.types.get(a))
                    .ok_or_else(|| fail(format!("there is no object {a}")))?;
                if !domain.is_a(ty, &p.ty.text) {
                    return Err(fail(format!("{a} is a {ty}, and {} is a {}", p.name.text, p.ty.text)));
                }
                binding.insert(&p.name.text, a);
            }
            let value = |t: &Term| -> String {
                match t {
                    Term::Var(n) => binding.get(n.text.as_str()).map_or_else(|| n.text.clone(), |v| v.to_string()),
                    Term::Object(n) => n.text.clone(),
                }
            };
            let bound = |a: &Atom| -> Ground { (a.predicate.text.clone(), a.args.iter().map(value).collect()) };
            for l in &action.precondition {
                if !holds(l, &state, &bound, &value) {
                    return Err(fail(format!("its precondition {} does not hold", show(l, &bound, &value))));
                }
            }
            cost += match (&action.cost, problem.minimize_cost) {
                (_, false) => 1,
                (None, true) => 0,
                (Some(Cost::Number(n, _)), true) => *n,
                (Some(Cost::Function(f)), true) => {
                    let key = bound(f);
                    *problem.values.get(&key).ok_or_else(|| fail(format!("its cost ({} ...) has no value", key.0)))?
                }
            };
            for a in &action.del {
                state.remove(bound(a));
            }
            for a in &action.add {
                state.insert(bound(a));
            }
        }
        let same = |a: &Atom| ground(a);
        let objects = |t: &Term| t.name().text.clone();
        for l in goal {
            if !holds(l, &state, &same, &objects) {
                return Err(Invalid::GoalUnmet(show(l, &same, &objects)));
            }
        }
        Ok(cost)
    }
}

fn ground(a: &Atom) -> Ground {
    (a.predicate.text.clone(), a.args.iter().map(|t| t.name().text.clone()).collect())
}

fn holds(l: &Literal, state: &Overlay, atom: &dyn Fn(&Atom) -> Ground, term: &dyn Fn(&Term) -> String) -> bool {
    match l {
        Literal::Holds(a) => state.contains(&atom(a)),
        Literal::NotHolds(a) => !state.contains(&atom(a)),
        Literal::Equal(x, y) => term(x) == term(y),
        Literal::NotEqual(x, y) => term(x) != term(y),
    }
}

fn show(l: &Literal, atom: &dyn Fn(&Atom) -> Ground, term: &dyn Fn(&Term) -> String) -> String {
    let atom_text = |a: &Atom| {
        let (p, args) = atom(a);
        if args.is_empty() {
            format!("({p})")
        } else {
            format!("({p} {})", args.join(" "))
        }
    };
    match l {
        Literal::Holds(a) => atom_text(a),
        Literal::NotHolds(a) => format!("(not {})", atom_text(a)),
        Literal::Equal(x, y) => format!("(= {} {})", term(x), term(y)),
        Literal::NotEqual(x, y) => format!("(not (= {} {}))", term(x), term(y)),
    }
}
