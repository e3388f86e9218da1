//! A plan checked symbolically against its PDDL problem, as a validator does.

use super::pddl::{Atom, Domain, Problem};
use super::step::{Invalid, PlanStep};
use std::collections::{HashMap, HashSet};

/// Checks a plan symbolically: from the problem's initial state, each step's action exists,
/// its arguments are objects of the right types and its preconditions hold; its effects are
/// applied (deletes, then adds, as STRIPS has it); at the end the goal holds.
pub fn validate(domain: &Domain, problem: &Problem, plan: &[PlanStep]) -> Result<(), Invalid> {
    let objects: HashMap<&str, &str> = problem.objects.iter().map(|o| (o.name.as_str(), o.ty.as_str())).collect();
    let mut state: HashSet<Atom> = problem.init.iter().cloned().collect();
    for (i, step) in plan.iter().enumerate() {
        let fail = |reason: String| Invalid { step: Some(i), text: Some(step.to_string()), reason };
        let schema =
            domain.action(&step.name).ok_or_else(|| fail(format!("the domain has no action {}", step.name)))?;
        if step.args.len() != schema.params.len() {
            return Err(fail(format!(
                "{} takes {} arguments, not {}",
                schema.name,
                schema.params.len(),
                step.args.len()
            )));
        }
        let mut binding: HashMap<&str, &str> = HashMap::new();
        for (p, a) in schema.params.iter().zip(&step.args) {
            let ty = objects.get(a.as_str()).ok_or_else(|| fail(format!("the problem has no object {a}")))?;
            if !domain.is_a(ty, &p.ty) {
                return Err(fail(format!("{a} is a {ty}, not a {}", p.ty)));
            }
            binding.insert(&p.name, a);
        }
        let ground = |atom: &Atom| Atom {
            predicate: atom.predicate.clone(),
            args: atom.args.iter().map(|v| binding.get(v.as_str()).map_or(v.clone(), |o| o.to_string())).collect(),
        };
        if let Some(missing) = schema.precondition.iter().map(ground).find(|p| !state.contains(p)) {
            return Err(fail(format!("its precondition {missing} does not hold")));
        }
        for d in &schema.delete {
            state.remove(&ground(d));
        }
        state.extend(schema.add.iter().map(ground));
    }
    match problem.goal.iter().find(|g| !state.contains(g)) {
        Some(g) => Err(Invalid { step: None, text: None, reason: format!("the goal {g} does not hold") }),
        None => Ok(()),
    }
}
